#!/usr/bin/env bash
# The main job: install what is missing, build, and reproduce the paper's experiments into results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh
build/release/bin/varp reproduce --out results "$@"
