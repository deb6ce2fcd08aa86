#!/usr/bin/env bash
# The installable package and the example that uses it: install this build tree into a fresh
# prefix, configure, build and run examples/custom_law against it (find_package(varp CONFIG)),
# then check what it printed:
#  - the paper's law's numbers equal those of the same studies run through `varp` (hover
#    abscissa from `varp stability`, convergence orders from `varp converge`, the Monte Carlo
#    success rate and median peak effort from `varp montecarlo`), to 1e-12 relative;
#  - the example's own law (a PD law on SO(3) x R^3) is stable at hover, converges at the
#    schemes' orders (within 0.3) and settles its Monte Carlo flights.
# Usage: custom_law_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
varp="$build/bin/varp"

echo "package: installing $build into $work/prefix" >&2
cmake --install "$build" --prefix "$work/prefix" >/dev/null
echo "package: building examples/custom_law against it" >&2
cmake -S "$src/examples/custom_law" -B "$work/example" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/example" >/dev/null
"$work/example/custom_law" >"$work/example.txt"
cat "$work/example.txt" >&2

echo "package: the same studies of double-varp through varp" >&2
cd "$work"
"$varp" stability --scenario horizontal --analyses hover --variants double-varp/world --quiet --out st
"$varp" converge --scenario horizontal --sim.tf=4 --schemes lie-euler,rkmk4 --dts 0.02,0.01,0.005,0.0025 \
  --repeats 1 --jobs 1 --quiet --out cv
"$varp" montecarlo --scenario horizontal --sim.tf=30 --samples 8 --seed 1 --jobs 2 --quiet --out mc

/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
got = {}
for line in open(f"{w}/example.txt"):
    law, what, x = line.split()
    got[(law, what)] = float(x)
def close(a, b, rel=1e-12):
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b))
fail = []
hover = json.load(open(f"{w}/st/hover.json"))
want = {("double-varp", "hover_abscissa"): hover["variants"][0]["spectral_abscissa"]}
orders = json.load(open(f"{w}/cv/orders.json"))
for s in ("lie-euler", "rkmk4"):
    want[("double-varp", "order_" + s)] = orders[s]["order"]
mc = json.load(open(f"{w}/mc/summary.json"))
want[("double-varp", "montecarlo_success_rate")] = mc["success_rate"]
want[("double-varp", "montecarlo_median_peak_effort")] = mc["distributions"]["peak_effort"]["median"]
for k, v in want.items():
    if k not in got or not close(got[k], v):
        fail.append(f"{k}: example {got.get(k)} against varp {v}")
pd = lambda what: got[("pd-so3", what)]
if not pd("hover_abscissa") < 0: fail.append(f"pd-so3 hover abscissa {pd('hover_abscissa')} is not negative")
if abs(pd("order_lie-euler") - 1) > 0.3: fail.append(f"pd-so3 lie-euler order {pd('order_lie-euler')}")
if abs(pd("order_rkmk4") - 4) > 0.3: fail.append(f"pd-so3 rkmk4 order {pd('order_rkmk4')}")
if not pd("montecarlo_success_rate") == 1: fail.append(f"pd-so3 success rate {pd('montecarlo_success_rate')}")
if fail:
    print("package: FAILED\n  " + "\n  ".join(fail), file=sys.stderr)
    sys.exit(1)
print(f"package: ok ({len(want)} numbers of the paper's law equal varp's; the PD law is stable and converges)", file=sys.stderr)
PY
