#!/usr/bin/env bash
# Install the Debian packages varp needs (only the missing ones; silent when none is missing),
# then configure and build the Release tree (build/release). Sourced by test.sh and reproduce.sh.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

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

log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! cmake --preset release >"$log" 2>&1; then cat "$log" >&2; exit 1; fi
if ! cmake --build --preset release -j"$(nproc)" >"$log" 2>&1; then cat "$log" >&2; exit 1; fi
