#!/usr/bin/env bash
# The whole test suite: install what is missing, build, run every test (ctest).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
ctest --preset release "$@"
