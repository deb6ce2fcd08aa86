#!/usr/bin/env bash
# Install the Debian packages varp needs (only the missing ones; silent when none is missing),
# then configure and build a tree: `bash scripts/setup.sh [PRESET]`, PRESET one of
# CMakePresets.json's (default release: build/release). Run by test.sh, reproduce.sh, bench.sh
# (release) and sanitize.sh (debug, the sanitizer build).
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

say() { echo "setup: $*" >&2; }
elapsed() { printf '%dm%02ds' $((SECONDS / 60)) $((SECONDS % 60)); }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
fail() { say "$1 failed; its output:"; tail -n 60 "$log" >&2; exit 1; }

missing=()
for p in "${VARP_PACKAGES[@]}"; do
  case "$p" in \#*) continue ;; esac
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  say "installing ${#missing[@]} Debian packages and what they need (2-5 min on a fresh machine): ${missing[*]}"
  say "apt-get update"
  $SUDO apt-get update -qq >"$log" 2>&1 || fail "apt-get update"
  # One line per package as apt sets it up, so that a long install is never silent.
  SECONDS=0
  if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}" 2>&1 \
      | tee "$log" | while IFS= read -r line; do
          case "$line" in "Setting up "*) say "  $(elapsed) ${line%% (*}" ;; esac
        done; then
    fail "apt-get install"
  fi
  grep -q "^E:" "$log" && fail "apt-get install"
  say "packages installed in $(elapsed)"
fi

# Wall time of a clean build on 2 cores without ccache (the debug tree is ASan + UBSan at -O1).
case "$preset" in
  release) took="about 6 min" ;;
  debug) took="about 10 min" ;;
  *) took="a few minutes" ;;
esac
SECONDS=0
say "configuring the $preset tree (build/$preset)"
cmake --preset "$preset" >"$log" 2>&1 || fail "configuring"
say "building the $preset tree (from clean $took on 2 cores; an up-to-date tree takes seconds)"
# Ninja prints [done/total] per step: report every 10 % and at least every 30 s.
last_pct=-1 last_t=0
while IFS= read -r line; do
  echo "$line" >>"$log"
  if [[ "$line" =~ ^\[([0-9]+)/([0-9]+)\] ]]; then
    done_=${BASH_REMATCH[1]} total=${BASH_REMATCH[2]}
    pct=$((100 * done_ / total))
    if ((pct / 10 > last_pct / 10 || SECONDS - last_t >= 30)); then
      say "  $(elapsed) built $pct % ($done_/$total steps)"
      last_pct=$pct last_t=$SECONDS
    fi
  fi
done < <(cmake --build --preset "$preset" -j"$(nproc)" 2>&1; echo "varp-build-exit=$?")
tail -n 1 "$log" | grep -q "^varp-build-exit=0$" || fail "building"
say "$preset tree built in $(elapsed)"
