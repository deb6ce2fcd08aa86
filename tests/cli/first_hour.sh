#!/usr/bin/env bash
# The first hour of a new user: the nine everyday tasks, done through the command line as the
# README and --help describe them, each checked on the output a newcomer reads (stdout, the
# summary, the files). A failing step says which task broke and what it saw.
#   bash tests/cli/first_hour.sh build/release/bin/varp
# ctest runs it as `first_hour.TheNineTasksOfANewUser` (label cli: a few seconds; it also runs
# under the sanitizers).
set -euo pipefail

VARP=$(realpath "${1:?usage: first_hour.sh VARP_EXE}")
PY=/usr/bin/python3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

task() { printf '\n== %s\n' "$*"; }
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
# Run varp, keeping stdout/stderr in out.txt/err.txt and the exit status in $rc.
v() {
  set +e
  "$VARP" "$@" >out.txt 2>err.txt
  rc=$?
  set -e
  # In the sanitizer build, a report fails the walk whatever the exit status.
  if grep -qE "Sanitizer:|runtime error:" err.txt; then fail "varp $*: sanitizer report: $(cat err.txt)"; fi
  cat out.txt
}
expect_rc() { [[ $rc == "$1" ]] || fail "exit status $rc, expected $1: $(cat err.txt)"; }
expect_out() { grep -qF -- "$1" out.txt || fail "stdout lacks '$1': $(cat out.txt)"; }
expect_err() { grep -qF -- "$1" err.txt || fail "stderr lacks '$1': $(cat err.txt)"; }
# A value of a varp JSON file: json FILE key[.key...]
json() { "$PY" -c 'import json,sys
d=json.load(open(sys.argv[1]))
for k in sys.argv[2].split("."): d=d[k]
print(d)' "$1" "$2"; }
# A column of a CSV file, one value per line: column FILE NAME
column() { "$PY" -c 'import csv,sys
for r in csv.DictReader(open(sys.argv[1])): print(r[sys.argv[2]])' "$1" "$2"; }
check() { "$PY" -c "import sys; sys.exit(0 if ($1) else 1)" || fail "$2"; }

task "1. fly a scenario and read its rotor speeds"
v simulate --scenario above --out fly
expect_rc 0
expect_out "ok: "
w=$(json fly/summary.json max_rotor_speed)
rpm=$(json fly/summary.json max_rpm)
check "abs($rpm - $w * 60 / (2 * 3.141592653589793)) < 1e-9 * $rpm" "max_rpm $rpm is not max_rotor_speed $w rad/s in rpm"
head -1 fly/trajectory.csv | grep -q rpm1 || fail "trajectory.csv has no rotor speed columns"
v plot fly
expect_rc 0
[[ -s fly/figures/control.png ]] || fail "varp plot did not draw fly/figures/control.png"

task "2. compare two gain sets"
v simulate --scenario above --gains.C1=2 --quiet --out c1-2
v simulate --scenario above --gains.C1=6 --quiet --out c1-6
v diff c1-2 c1-6
expect_rc 1  # like diff(1): 1 = the runs differ
expect_out "gains.C1"
grep -q "gains.C2" out.txt && fail "diff lists gains.C2, which both runs share"
grep -q "time_to_target\|first_arrival" out.txt || fail "diff shows no change of the time to target"
v diff c1-2 c1-2
expect_rc 0

task "3. find the largest stable step"
v stability --analyses dt --schemes lie-euler,rkmk4 --out st
expect_rc 0
expect_out "max dt lie-euler"
for s in lie-euler rkmk4; do
  dt=$("$PY" -c 'import csv,sys
print([r["dt_stable"] for r in csv.DictReader(open("st/max_dt.csv")) if r["scheme"] == sys.argv[1]][0])' "$s")
  check "0 < $dt < 2" "$s: largest stable step $dt s"
done

task "4. measure an order"
v converge --problem rigid-body --init.omega=1,0.5,2 --sim.tf=0.5 --schemes rkmk4 --repeats 1 --out cv
expect_rc 0
order=$(awk '$1 == "rkmk4" {print $3}' out.txt)
[[ -n $order ]] || fail "converge printed no order for rkmk4"
check "3.7 < $order < 4.3" "rkmk4's fitted order is $order, not 4"

task "5. run a Monte Carlo"
v montecarlo --scenario horizontal-random --samples 8 --out mc
expect_rc 0
expect_out "8 flights"
expect_out "success rate"
[[ $(json mc/summary.json success_rule) == met_target_within_limits ]] || fail "montecarlo does not name its success rule"
n=$(column mc/samples.csv success | grep -c 1 || true)
[[ $(json mc/summary.json successes) == "$n" ]] || fail "successes is not the count of successful rows ($n)"

task "6. sweep a gain"
v sweep --method vector --from C1=2 --to C1=6 --steps 2 --out sw
expect_rc 0
expect_out "3 evaluations"
[[ $(column sw/sweep.csv status | sort -u) == ok ]] || fail "a sweep point did not fly"
[[ $(column sw/sweep.csv time_to_target | sort -u | wc -l) == 3 ]] || fail "the gain changed nothing"

task "7. compare laws"
v compare --laws double-varp,geometric-se3 --scenarios horizontal --out cmp
expect_rc 0
expect_out "2 laws x 1 flight"
[[ $(column cmp/compare.csv law | sort -u | tr '\n' ' ') == "double-varp geometric-se3 " ]] || fail "compare.csv lacks a law"

task "8. optimise under a tighter band and fly the result"
v optimize --scenarios above --vehicle.w_max=420 --budget 8 --validate 4 --out opt
expect_rc 0
expect_out "in-sample"
expect_out "held-out"
v simulate --config opt/best_config.ini --scenario above --out best
expect_rc 0
searched=$(column opt/best_flights.csv band_violation | head -1)
flown=$(json best/summary.json band_violation)
check "$searched == $flown" "the replay's band margin $flown is not the search's $searched"
check "abs($flown - ($(json best/summary.json max_rotor_speed) - 420)) < 1e-9" "the replay did not fly the band w_max = 420"

task "9. make the common mistakes"
v simulate --scenario above --gains.c2=1 --out x
expect_rc 2
expect_err "did you mean '--gains.C2'"
v simulate --scenario above --gains.C1=0 --out x
expect_rc 2
expect_err "--gains.C1"
v montecarlo --seed abc --out x
expect_rc 2
expect_err "--seed: expected a non-negative integer, got 'abc'"
v compare --scenario above --out x
expect_rc 2
expect_err "did you mean '--scenarios'"
v simulate --scenario above --out mc
expect_rc 2
expect_err "holds the output of 'varp montecarlo'"
[[ -s mc/samples.csv ]] || fail "simulate --out mc lost the Monte Carlo's samples"
v simulate --target.q=0,0,0 --out x
expect_rc 2
expect_err "measures nothing"
[[ ! -e x ]] || fail "a refused run left x behind"
v simulate --out default
expect_rc 0
[[ $(json default/summary.json scenario) == horizontal ]] || fail "the default flight is not the scenario horizontal"
[[ $(json default/summary.json first_arrival) != None ]] || fail "the default flight does not arrive"
v simulate --config fly/config.ini --out replay
expect_rc 0
[[ $(json replay/summary.json scenario) == above ]] || fail "the replay lost its scenario's name"
cmp -s fly/trajectory.csv replay/trajectory.csv || fail "the replay is not the same flight"

printf '\nfirst hour: the nine tasks passed\n'
