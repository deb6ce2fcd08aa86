#!/usr/bin/env bash
# Install the Debian packages varp needs (only the missing ones; silent when none is missing),
# then configure and build a tree: `bash scripts/setup.sh [PRESET]`, PRESET one of
# CMakePresets.json's (default release: build/release). Run by test.sh, reproduce.sh, bench.sh
# (release) and sanitize.sh (sanitize).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
preset="${1:-release}"

VARP_PACKAGES=(
  g++ cmake ninja-build pkg-config git
  libeigen3-dev            # Eigen 3.4: fixed-size 3-vectors and 3x3 matrices
  libsundials-dev          # SUNDIALS 6.4.1: CVODE, ARKODE (brings Open MPI)
  libnlopt-cxx-dev         # NLopt: gain optimisation
  libboost-program-options-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  openmpi-bin libopenmpi-dev
  python3-matplotlib python3-numpy   # figures: studies/plots/*.py (run with /usr/bin/python3)
)

missing=()
for p in "${VARP_PACKAGES[@]}"; do
  case "$p" in \#*) continue ;; esac
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Wall time of a clean build on 2 cores without ccache (the Sanitize tree is ASan + UBSan at -O1).
case "$preset" in
  release) took="about 6 min" ;;
  sanitize) took="about 15 min" ;;
  *) took="a few minutes" ;;
esac
echo "setup: configuring and building the $preset tree (build/$preset; from clean $took on 2 cores)" >&2
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! cmake --preset "$preset" >"$log" 2>&1; then cat "$log" >&2; exit 1; fi
if ! cmake --build --preset "$preset" -j"$(nproc)" >"$log" 2>&1; then cat "$log" >&2; exit 1; fi
