#!/usr/bin/env bash
# The run lifecycle under a hostile user and a flaky machine
# (docs/validation.md, "Files"): one case per call,
#   lifecycle.sh FIVEBAR SCENARIOS WORKDIR CASE
# Exits 0 when the case holds, 1 with a message when it does not, 77 when
# it cannot run here (ctest reports it as skipped).
set -uo pipefail
fivebar=$1 scenarios=$2 work=$3 case=$4
dir=$work/$case
rm -rf "$dir" && mkdir -p "$dir" || exit 1
cd "$dir" || exit 1

fail() { echo "FAIL ($case): $*" >&2; exit 1; }
skip() { echo "SKIPPED ($case): $*" >&2; exit 77; }
# a scenario that runs for many seconds (for kills, locks and signals)
long=$dir/long.yaml
sed -e 's/^name: .*/name: long/' -e 's/t_end: 3.0/t_end: 400.0/' "$scenarios/pd-gravity.yaml" >"$long"
grep -q 't_end: 400.0' "$long" || fail "could not make the long scenario"
short=$scenarios/free-fall.yaml
# expect CODE PATTERN -- command...: exit code and a line of stderr/stdout
expect() {
  local code=$1 pattern=$2; shift 3
  local out; out=$("$@" 2>&1); local rc=$?
  [ "$rc" -eq "$code" ] || fail "exit $rc, expected $code: $* -> $out"
  [ -z "$pattern" ] || grep -qE -- "$pattern" <<<"$out" || fail "no '$pattern' in: $out"
}
no_staging() { [[ $(ls -a "$1") != *staging* ]] || fail "a staging directory was left in $1: $(ls -a "$1")"; }
wait_for_rows() {  # until the long run has integrated for a while (its staging CSV grows)
  for _ in $(seq 1 100); do
    if ls "$1"/.*.staging-*/dae.csv >/dev/null 2>&1; then sleep 1; return 0; fi
    sleep 0.1
  done
  fail "the run did not start"
}

case $case in
  kill_keeps_previous_run)
    # SIGKILL in the middle of a --force run: the previous run stays whole
    "$fivebar" validate "$short" --out out >/dev/null || fail "first run"
    cp out/summary.json before.json
    "$fivebar" validate "$long" --out out --force >/dev/null 2>&1 &
    pid=$!
    wait_for_rows .
    kill -KILL $pid; wait $pid 2>/dev/null
    cmp -s out/summary.json before.json || fail "summary.json changed"
    expect 0 "" -- "$fivebar" report out
    # the next run clears what the killed one left staged
    "$fivebar" validate "$short" --out out --force >/dev/null || fail "run after the kill"
    no_staging . ;;
  second_run_is_locked_out)
    "$fivebar" validate "$long" --out out >/dev/null 2>&1 &
    pid=$!
    wait_for_rows .
    expect 2 "in use by another fivebar run \(pid $pid" -- "$fivebar" validate "$short" --out out --force
    kill -TERM $pid; wait $pid
    [ -f out/summary.json ] || fail "the first run's files are missing" ;;
  out_is_checked_before_the_run)
    touch afile; ln -s nowhere dangling
    # each refused at once, not after integrating 400 s (timeout 20 would end it)
    expect 2 "exists and is not a directory" -- timeout 20 "$fivebar" validate "$long" --out afile
    expect 2 "exists and is not a directory" -- timeout 20 "$fivebar" validate "$long" --out /dev/null
    expect 2 "is a symbolic link" -- timeout 20 "$fivebar" validate "$long" --out dangling
    expect 2 "at most 231 are allowed" -- timeout 20 "$fivebar" validate "$long" --out "$(printf 'x%.0s' $(seq 1 250))"
    expect 2 "[Nn]ot a directory" -- timeout 20 "$fivebar" validate "$long" --out afile/sub
    mkdir keep && echo mine >keep/notes.txt
    expect 2 "holds 'notes.txt', which is not a fivebar run's file" -- timeout 20 "$fivebar" validate "$long" --out keep --force
    [ "$(cat keep/notes.txt)" = mine ] || fail "a user's file was touched" ;;
  read_only_directory)
    [ "$(id -u)" -eq 0 ] || skip "needs root for a read-only mount"
    command -v unshare >/dev/null || skip "no unshare"
    unshare -m true 2>/dev/null || skip "cannot make a mount namespace here"
    mkdir ro
    out=$(unshare -m sh -c "mount -t tmpfs -o size=1m,ro tmpfs ro && timeout 20 '$fivebar' validate '$long' --out ro/run" 2>&1); rc=$?
    [ $rc -eq 2 ] || fail "exit $rc: $out"
    grep -q "cannot write in ro.*Read-only file system" <<<"$out" || fail "$out" ;;
  full_disk_is_a_clean_write_error)
    [ "$(id -u)" -eq 0 ] || skip "needs root for a small tmpfs"
    unshare -m true 2>/dev/null || skip "cannot make a mount namespace here"
    mkdir small
    # 200 KiB: the short run's files (about 560 KB) do not fit; an earlier
    # small run there must survive the failed --force run
    out=$(unshare -m sh -c "mount -t tmpfs -o size=200k tmpfs small && mkdir small/out && echo keep > small/out/summary.json \
      && '$fivebar' validate '$short' --out small/out --force; echo rc=\$?; cat small/out/summary.json; echo staged=\$(ls -a small | grep -c staging)" 2>&1)
    grep -q "rc=3" <<<"$out" || fail "$out"
    grep -q "No space left on device" <<<"$out" || fail "$out"
    grep -qx "keep" <<<"$out" || fail "the earlier run was touched: $out"
    grep -q "staged=0" <<<"$out" || fail "staged files left: $out" ;;
  file_size_limit_is_a_clean_write_error)
    out=$(ulimit -f 64; "$fivebar" validate "$short" --out big 2>&1); rc=$?
    [ $rc -eq 3 ] || fail "exit $rc (SIGXFSZ kills with 153): $out"
    grep -q "File too large" <<<"$out" || fail "$out"
    [ ! -e big ] || fail "a partial run directory appeared"
    no_staging . ;;
  planted_symlinks_are_not_followed)
    echo precious >victim
    "$fivebar" validate "$short" --out out >/dev/null || fail "run"
    ln -s "$dir/victim" out/report.html.tmp
    expect 0 "" -- "$fivebar" report out
    ln -sf "$dir/victim" out/dae.csv.tmp
    expect 2 "is not a fivebar run's file" -- "$fivebar" validate "$short" --out out --force
    [ "$(cat victim)" = precious ] || fail "the symlink's target was written" ;;
  sigint_writes_what_was_computed)
    for sig in INT TERM; do
      "$fivebar" validate "$long" --out "out-$sig" >log 2>&1 &
      pid=$!
      wait_for_rows .
      kill -$sig $pid; wait $pid; rc=$?
      [ $rc -eq 3 ] || fail "SIG$sig: exit $rc: $(cat log)"
      python3 - "out-$sig" "$sig" <<'PY' || fail "SIG$sig: summary"
import json, sys
s = json.load(open(sys.argv[1] + "/summary.json"))
assert s["complete"] is False and s["verdict"] == "aborted", s["verdict"]
# the plant that sees the flag first is interrupted, the other stops with it
statuses = {s["solver"][p]["status"] for p in ("dae", "ode")}
assert "interrupted" in statuses and statuses <= {"interrupted", "partner_stopped"}, statuses
assert 0 < s["solver"]["dae"]["t_reached"] < 400
for p in ("dae", "ode"):
    rows = sum(1 for _ in open(sys.argv[1] + "/" + p + ".csv")) - 1
    assert rows == s["run"]["files"][p + ".csv"]["rows"] > 1, rows
PY
      expect 0 "" -- "$fivebar" report "out-$sig"
      no_staging .
      ! pgrep -P $$ gnuplot >/dev/null || fail "a gnuplot child is left"
    done ;;
  second_sigint_exits_at_once)
    "$fivebar" validate "$long" --out out >log 2>&1 &
    pid=$!
    wait_for_rows .
    kill -INT $pid; kill -INT $pid
    wait $pid; rc=$?
    # the first asks for a clean stop, the second ends the program by SIGINT
    # (130), unless the clean stop was already through (3)
    [ $rc -eq 130 ] || [ $rc -eq 3 ] || fail "exit $rc" ;;
  budgets_stop_cleanly)
    expect 3 "timeout" -- "$fivebar" validate "$long" --out t --timeout 1
    grep -q '"status": "timeout"' t/summary.json || fail "no timeout status"
    sed 's/^simulation:/simulation:\n  max_steps: 50/' "$scenarios/pd-gravity.yaml" >budget.yaml
    expect 3 "step_limit" -- "$fivebar" validate budget.yaml --out b
    grep -q '"status": "step_limit"' b/summary.json || fail "no step_limit status"
    printf 'name: hang\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, 160]}\ncontroller: {type: none, period: 1e-300}\n' >hang.yaml
    expect 2 "controller.period: t_end / period" -- timeout 10 "$fivebar" validate hang.yaml --out h ;;
  mechanism_stops_cleanly)
    # a linkage run stops at its next step on SIGINT and at --timeout, its
    # rows so far written and consistent with summary.json (exit 3)
    four="$scenarios/robots/four-bar.yaml"
    "$fivebar" mechanism "$four" --t-end 20000 --dt 0.01 --kp 0.5 --kd 0.05 --target-deg 90 --max-steps 100000000 --out m >log 2>&1 &
    pid=$!
    wait_for_rows .
    kill -INT $pid; wait $pid; rc=$?
    [ $rc -eq 3 ] || fail "SIGINT: exit $rc: $(cat log)"
    grep -q "interrupted" log || fail "no word of the interrupt: $(cat log)"
    expect 3 "timeout" -- "$fivebar" mechanism "$four" --t-end 20000 --dt 0.01 --kp 0.5 --kd 0.05 --target-deg 90 --max-steps 100000000 --timeout 1 --out t
    python3 - <<'PY' || fail "summaries"
import json
for d, status in (("m", "interrupted"), ("t", "timeout")):
    s = json.load(open(d + "/summary.json"))
    assert s["verdict"] == "aborted", (d, s["verdict"])
    for p in ("dae", "ode"):
        assert s["plants"][p]["status"] == status, (d, s["plants"][p])
        assert 0 < s["plants"][p]["t_reached"] < 20000, (d, s["plants"][p])
        rows = sum(1 for _ in open(d + "/" + p + ".csv")) - 1
        assert rows == s["run"]["files"][p + ".csv"]["rows"] > 1, (d, p, rows)
PY
    no_staging .
    expect 0 "" -- "$fivebar" report m
    expect 2 "timeout .--timeout. must be a positive number" -- "$fivebar" mechanism "$four" --t-end 1 --timeout 0 --out z ;;
  non_finite_values_are_refused_or_stopped)
    base='name: nf\ninitial: {q_deg: [90, 100]%s}\ntarget: {q_deg: [150, 160]}\ncontroller: {%s}\n%s'
    printf "$base" ", dq: [1e300, 0]" "type: none" "" >dq.yaml
    expect 2 "is not finite at the start" -- "$fivebar" validate dq.yaml --out dq
    printf "$base" "" "type: output_feedback, L: 1e160" "" >L.yaml
    out=$("$fivebar" validate L.yaml --out L 2>&1); rc=$?
    [ $rc -eq 2 ] || [ $rc -eq 3 ] || fail "L = 1e160: exit $rc: $out"
    if [ $rc -eq 3 ]; then grep -q '"status": "diverged"' L/summary.json || fail "L = 1e160: no diverged status"; fi
    printf "$base" "" "type: none" "simulation: {dae: {formulation: index1, baumgarte_alpha: 1e300, baumgarte_beta: 1e300}}\n" >bg.yaml
    out=$("$fivebar" validate bg.yaml --out bg 2>&1); rc=$?
    [ $rc -ne 134 ] && [ $rc -ne 139 ] || fail "crash: $out"
    ! grep -q "internal error" <<<"$out" || fail "$out"
    for f in */*.csv; do ! grep -qiE 'nan|inf' "$f" || fail "NaN in $f"; done ;;
  inputs_are_checked)
    cp "$short" "$(printf 'bad-\xff.yaml')"
    expect 2 "not valid UTF-8" -- "$fivebar" validate "$(printf 'bad-\xff.yaml')" --out u
    expect 2 "is a device" -- timeout 10 "$fivebar" validate /dev/zero --out z
    expect 2 "unknown DAE formulation ''" -- "$fivebar" validate "$short" --formulation '' --out f
    head -c 2000000 /dev/zero | tr '\0' '#' >huge.yaml
    expect 2 "larger than the limit of 1048576 bytes" -- "$fivebar" validate huge.yaml --out huge ;;
  report_never_outlives_its_run)
    # a gnuplot that hangs, interrupted while drawing: the new run goes in
    # without a page, and neither the earlier run's page nor the child is left
    "$fivebar" validate "$short" --out out >/dev/null || fail "first run"
    [ -f out/report.html ] || fail "no first report"
    printf '#!/bin/sh\nexec sleep 60\n' >slow-gnuplot && chmod +x slow-gnuplot
    FIVEBAR_GNUPLOT=$dir/slow-gnuplot "$fivebar" validate "$short" --out out --force >log 2>&1 &
    pid=$!
    for _ in $(seq 1 200); do pgrep -P $pid >/dev/null && break; sleep 0.1; done
    child=$(pgrep -P $pid) || fail "gnuplot never started: $(cat log)"
    kill -INT $pid; wait $pid; rc=$?
    [ $rc -eq 3 ] || fail "exit $rc: $(cat log)"
    grep -q "interrupted while drawing the report" log || fail "$(cat log)"
    [ ! -e out/report.html ] || fail "a report.html is beside the new run"
    ! kill -0 "$child" 2>/dev/null || fail "the gnuplot child $child is still running"
    expect 0 "" -- "$fivebar" report out
    no_staging . ;;
  memory_stays_flat)
    # 5e3 and 5e4 rows per plant: peak RSS must not grow with the rows (it
    # grew 1.3 KB a row before the rows were streamed: +58 MB here)
    [ -x /usr/bin/time ] || skip "no /usr/bin/time (Debian package time)"
    # under AddressSanitizer freed memory waits in a quarantine, so the peak
    # RSS follows what was ever allocated, not what is live: nothing to measure
    # (ldd's output read whole: `ldd | grep -q` under pipefail fails at
    # random when grep exits first and ldd dies of SIGPIPE)
    libs=$(ldd "$fivebar" 2>/dev/null || true)
    case $libs in *libasan*) skip "an ASan build: its quarantine keeps freed memory resident" ;; esac
    sed -e 's/^name: .*/name: rows/' -e 's/t_end: 3.0/t_end: 5.0/' "$scenarios/pd-gravity.yaml" >small.yaml
    sed -e 's/^name: .*/name: rows/' -e 's/t_end: 3.0/t_end: 50.0/' "$scenarios/pd-gravity.yaml" >big.yaml
    /usr/bin/time -f %M -o small.rss "$fivebar" validate small.yaml --out small >/dev/null 2>&1 || fail "small run"
    /usr/bin/time -f %M -o big.rss "$fivebar" validate big.yaml --out big >/dev/null 2>&1 || fail "big run"
    small=$(tail -1 small.rss) big=$(tail -1 big.rss)
    echo "peak RSS: 5e3 rows $small KB, 5e4 rows $big KB"
    [ $((big)) -le $((small * 13 / 10 + 10240)) ] || fail "peak RSS grew from $small KB to $big KB with the rows" ;;
  report_refuses_mixed_files)
    "$fivebar" validate "$short" --out a >/dev/null || fail "run a"
    sed 's/t_end: 0.5/t_end: 0.3/' "$short" >shorter.yaml
    "$fivebar" validate shorter.yaml --out b >/dev/null || fail "run b"
    cp b/ode.csv a/ode.csv
    expect 2 "mixes files of different runs" -- "$fivebar" report a ;;
  *) fail "unknown case" ;;
esac
echo "ok ($case)"
