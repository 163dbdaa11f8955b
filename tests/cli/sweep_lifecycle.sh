#!/usr/bin/env bash
# fivebar sweep on the command line (docs/sweeps.md): one case per call,
#   sweep_lifecycle.sh FIVEBAR WORKDIR CASE
# Exits 0 when the case holds, 1 with a message when it does not, 77 when it
# cannot run here (ctest reports it as skipped).
source "$(dirname "${BASH_SOURCE[0]}")/sweep_helpers.sh" "$@"
skip() { echo "SKIPPED ($case): $*" >&2; exit 77; }

make_sweep sweep.yaml 1
case $case in
  signals_then_resume_give_the_fresh_file)
    # 2050 samples (ten draws per grid point), some seconds on one thread:
    # the stop after the first 20 rows lands half-way on any machine (205
    # of them took 0.3 s, a race with the stop)
    make_sweep sweep.yaml 10 0.2
    "$fivebar" sweep sweep.yaml --out fresh --jobs 2 >/dev/null || fail "fresh run"
    for sig in INT KILL; do
      "$fivebar" sweep sweep.yaml --out "cut-$sig" --jobs 1 >"log-$sig" 2>&1 &
      pid=$!
      wait_rows "cut-$sig" 20
      kill -"$sig" $pid
      wait $pid; rc=$?
      if [ $sig = INT ]; then
        [ $rc -eq 3 ] || fail "SIGINT: exit $rc, expected 3: $(cat log-$sig)"
        grep -q '"complete": false' "cut-$sig/summary.json" || fail "SIGINT: summary.json not marked incomplete"
        grep -q 'with --resume continues' "log-$sig" || fail "SIGINT: no word on --resume: $(cat log-$sig)"
      else
        [ $rc -eq 137 ] || fail "SIGKILL: exit $rc"
      fi
      kept=$(rows "cut-$sig")
      [ "$kept" -ge 20 ] && [ "$kept" -lt 2050 ] || fail "$sig: $kept samples kept"
      out=$("$fivebar" sweep sweep.yaml --out "cut-$sig" --jobs 2 --resume) || fail "$sig: resume failed: $out"
      grep -q "2050 of 2050 samples, $kept of them from the earlier run" <<<"$out" || fail "$sig: resume said: $out"
      diff <(strip_wall fresh/samples.csv) <(strip_wall "cut-$sig/samples.csv") >/dev/null || fail "$sig: resumed samples.csv differs from the fresh one"
      grep -q '"complete": true' "cut-$sig/summary.json" || fail "$sig: summary.json not complete after the resume"
    done ;;
  shards_merge_to_the_threaded_file)
    "$fivebar" sweep sweep.yaml --out whole --jobs 2 >/dev/null || fail "whole run"
    for k in 1 2 3; do "$fivebar" sweep sweep.yaml --out "part$k" --shard $k/3 --jobs 1 >/dev/null || fail "shard $k"; done
    "$fivebar" sweep merge part1 part2 part3 --out merged >/dev/null || fail "merge"
    diff <(strip_wall whole/samples.csv) <(strip_wall merged/samples.csv) >/dev/null || fail "merged samples.csv differs"
    "$fivebar" sweep merge part1 part2 --out half >/dev/null 2>&1; rc=$?
    [ $rc -eq 3 ] || fail "merging 2 of 3 shards: exit $rc, expected 3 (incomplete)"
    grep -q '"complete": false' half/summary.json || fail "the partial merge is not marked incomplete" ;;
  extract_reproduces_the_row)
    "$fivebar" sweep sweep.yaml --out s --jobs 2 >/dev/null || fail "sweep"
    "$fivebar" sweep extract sweep.yaml --sample 57 --out one.yaml >/dev/null || fail "extract"
    "$fivebar" validate one.yaml --out v >/dev/null; rc=$?
    [ $rc -le 1 ] || fail "validate of the extracted sample: exit $rc"
    python3 - s/samples.csv v/summary.json <<'PY' || fail "the extracted sample's metrics differ from its row"
import csv, json, sys
row = next(r for r in csv.DictReader(open(sys.argv[1])) if r["index"] == "57")
m = json.load(open(sys.argv[2]))["metrics"]
pairs = {"final_error": "final_error", "peak_torque": "peak_torque", "peak_velocity": "peak_velocity",
         "min_margin": "min_singularity_margin", "drift": "max_constraint_drift_position",
         "disagreement": "max_model_disagreement_q", "energy_balance_dae": "energy_balance_dae",
         "energy_balance_ode": "energy_balance_ode", "settling_time": "settling_time_dae"}
bad = [k for k, j in pairs.items() if (row[k] == "" and m.get(j) is not None) or (row[k] != "" and float(row[k]) != m.get(j))]
sys.exit(1 if bad else 0)
PY
    ;;
  memory_is_independent_of_the_sample_count)
    # peak RSS at 2000 samples within 10 % of 200 (the rows of a sample are folded, never kept)
    [ -x /usr/bin/time ] || skip "no /usr/bin/time (Debian package time)"
    # under AddressSanitizer freed memory waits in a quarantine: the peak RSS
    # follows what was ever allocated, not what is live (as in lifecycle.sh)
    libs=$(ldd "$fivebar" 2>/dev/null || true)
    case $libs in *libasan*) skip "an ASan build: its quarantine keeps freed memory resident" ;; esac
    make_sweep s200.yaml 1
    make_sweep s2000.yaml 10
    sed -i 's/from: 70/from: 70.5/' s200.yaml  # a different sweep, the same kind of samples
    # one malloc arena: per-thread arenas add up to a megabyte of noise at random
    export MALLOC_ARENA_MAX=1
    /usr/bin/time -f %M -o rss200 "$fivebar" sweep s200.yaml --out m200 --jobs 2 >/dev/null || fail "200"
    /usr/bin/time -f %M -o rss2000 "$fivebar" sweep s2000.yaml --out m2000 --jobs 2 >/dev/null || fail "2000"
    [ "$(rows m2000)" -eq 2050 ] || fail "$(rows m2000) samples, expected 2050"
    a=$(tail -1 rss200) b=$(tail -1 rss2000)
    [ $((b * 10)) -le $((a * 11)) ] || fail "peak RSS $b kB at 2050 samples against $a kB at 205" ;;
  bad_input_exits_2_before_anything_runs)
    printf 'name: x\nbase: nowhere.yaml\ngrid:\n  - {path: controller.L, values: [5]}\n' >bad.yaml
    out=$("$fivebar" sweep bad.yaml --out b 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "missing base: exit $rc"
    grep -q 'bad.yaml:2:7: base: .*nowhere.yaml: cannot open' <<<"$out" || fail "missing base said: $out"
    [ ! -e b ] || fail "the refused sweep made its directory"
    sed 's/values: \[5, 10, 20, 40, 80\]/values: [5, -1]/' sweep.yaml >neg.yaml
    out=$("$fivebar" sweep neg.yaml --out b 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "negative gain: exit $rc"
    grep -qE 'neg.yaml:[0-9]+:[0-9]+: grid\[1\]: controller.kp\[0\] = -1 is refused by the scenario' <<<"$out" || fail "negative gain said: $out"
    "$fivebar" sweep sweep.yaml --out s --shard 4/3 >/dev/null 2>&1; rc=$?
    [ $rc -eq 2 ] || fail "--shard 4/3: exit $rc" ;;
  *) fail "unknown case" ;;
esac
echo "ok ($case)"
