#!/usr/bin/env bash
# The CPU time of a clean build of the release preset, into results/bench/build_time.md: configures
# a fresh tree (build/build-time, removed afterwards; ccache off), builds everything with
# `ninja -j$(nproc)`, and writes the user+sys CPU seconds of the build, its wall time, and the sum of
# the build steps' times from .ninja_log with the ten longest steps. The sum of the steps equals
# the CPU time only when nothing else runs: compare builds by user+sys, measured in one session on
# one machine (the file names the machine and the load before and after). Assumes the packages are
# installed (scripts/setup.sh). Written under a temporary name, renamed when complete.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
tree=build/build-time
out=results/bench/build_time.md
tmp="$out.tmp-$$"
trap 'rm -f "$tmp" "$tree.time"' EXIT
rm -rf "$tree"
mkdir -p results/bench
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
echo "build_time: configuring $tree (release preset, ccache off)"
CCACHE_DISABLE=1 cmake --preset release -B "$tree" -DCMAKE_CXX_COMPILER_LAUNCHER= > /dev/null
echo "build_time: building with ninja -j$(nproc) (a few minutes)"
CCACHE_DISABLE=1 /usr/bin/time -f '%U %S %e' -o "$tree.time" ninja -C "$tree" -j"$(nproc)" > /dev/null
read -r user sys wall < "$tree.time"
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
cpu_model=$(grep -m1 '^model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//' || uname -m)
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
if ! git diff --quiet HEAD -- 2>/dev/null; then commit="$commit (with uncommitted changes)"; fi
/usr/bin/python3 - "$tree/.ninja_log" "$user" "$sys" "$wall" "$cpu_model" "$(nproc)" "$commit" \
    "$load_before" "$load_after" > "$tmp" <<'PY'
import collections, sys
log, user, sys_s, wall, cpu, cores, commit, before, after = sys.argv[1:]
steps = {}
for line in open(log):
    if line.startswith('#'):
        continue
    start, end, _, out, _ = line.split('\t')
    steps[out.strip()] = (int(end) - int(start)) / 1000.0  # the last build of each output
by_dir = collections.defaultdict(float)
for out, t in steps.items():
    by_dir[out.split('/')[0] if '/' in out else '(top)'] += t
print('# Clean build of the release preset\n')
print(f'Commit {commit}; {cpu}, {cores} cores; load average before {before}, after {after}.\n')
print('| measure | seconds |\n|---|---|')
print(f'| CPU, user + sys | {float(user) + float(sys_s):.1f} |')
print(f'| wall | {float(wall):.1f} |')
print(f'| sum of the steps (.ninja_log) | {sum(steps.values()):.1f} |\n')
print('| folder | sum of its steps (s) |\n|---|---|')
for d, t in sorted(by_dir.items(), key=lambda kv: -kv[1]):
    if t >= 0.5:
        print(f'| `{d}/` | {t:.1f} |')
print('\n| longest steps | s |\n|---|---|')
for out, t in sorted(steps.items(), key=lambda kv: -kv[1])[:10]:
    print(f'| `{out}` | {t:.1f} |')
PY
mv "$tmp" "$out"
rm -rf "$tree"
echo "build_time: CPU $(awk -v u="$user" -v s="$sys" 'BEGIN{printf "%.1f", u+s}') s, wall $wall s -> $out"
