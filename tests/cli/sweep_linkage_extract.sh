#!/usr/bin/env bash
# A sample of a sweep over a linkage scenario, extracted and validated on
# its own (docs/sweeps.md, "One sample on its own"): its summary.json gives
# the DAE's final error and peak input the sweep's samples.csv row holds,
# to the last digit.
#   sweep_linkage_extract.sh FIVEBAR WORKDIR
set -uo pipefail
fivebar=$1 work=$2
sweep=$(dirname "${BASH_SOURCE[0]}")/sweep-linkage.yaml
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
"$fivebar" sweep "$sweep" --out sweep >/dev/null || fail "the sweep"
"$fivebar" sweep extract "$sweep" --sample 5 --out five.yaml >/dev/null || fail "extract"
grep -q "file:" five.yaml && fail "the extracted sample names a file: it must carry its robot"
# the run's own verdict is fail (it does not settle in 0.2 s): exit 1
"$fivebar" validate five.yaml --out five >/dev/null; rc=$?
[ $rc -eq 1 ] || fail "validate exited $rc, expected 1 (the controller verdict fails)"
row=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i } NR == 7 { print $col["final_error"] "," $col["peak_torque"] }' sweep/samples.csv)
run=$(/usr/bin/python3 -c "import json; m = json.load(open('five/summary.json'))['metrics']['dae']; print(repr(m['final_error']) + ',' + repr(m['peak_input']))")
[ -n "$row" ] && [ "$row" = "$run" ] || fail "samples.csv row 5 gives $row, the extracted run $run"
echo "ok"
