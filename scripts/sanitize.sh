#!/usr/bin/env bash
# The suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer: install
# what is missing, configure and build the debug tree (build/debug: -O1 -g1, assertions on,
# the `varp` command the cli tests drive sanitized too), then `ctest --preset debug`, which runs
# every test but those labelled heavy (tests/CMakeLists.txt) with the ASAN/UBSAN/LSAN_OPTIONS of
# CMakePresets.json: any report fails its test. Extra arguments go to ctest (e.g. -R so3).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/setup.sh debug
echo "sanitize: running the suite under ASan + UBSan without the heavy tests (about 5 min on 2 cores)" >&2
ctest --preset debug "$@"
