#!/usr/bin/env bash
# `mpirun -n P fivebar sweep` (docs/sweeps.md, "MPI"): one case per call,
#   sweep_mpi.sh FIVEBAR WORKDIR CASE
# Exits 0 when the case holds, 1 with a message when it does not.
# Open MPI refuses to run as root unless told; on a 2-core machine three
# ranks need --oversubscribe.
source "$(dirname "${BASH_SOURCE[0]}")/sweep_helpers.sh" "$@"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Open MPI's TCP transport on loopback only: no probing of other networks
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
mpi() { local n=$1; shift; mpirun -n "$n" --oversubscribe "$fivebar" "$@"; }
make_sweep sweep.yaml 1

case $case in
  same_samples_as_threads)
    "$fivebar" sweep sweep.yaml --out threads --jobs 2 >/dev/null || fail "threaded run"
    for n in 2 3; do
      out=$(mpi $n sweep sweep.yaml --out "mpi$n" 2>&1) || fail "mpirun -n $n: $out"
      grep -q "205 of 205 samples" <<<"$out" || fail "mpirun -n $n said: $out"
      [ "$(grep -c 'samples in' <<<"$out")" -eq 1 ] || fail "mpirun -n $n: more than rank 0 printed: $out"
      diff <(strip_wall threads/samples.csv) <(strip_wall "mpi$n/samples.csv") >/dev/null || fail "mpirun -n $n: samples.csv differs from the threaded one"
      grep -q '"kind": "mpi"' "mpi$n/summary.json" || fail "mpirun -n $n: summary.json does not say mpi"
      grep -q "\"ranks\": $n" "mpi$n/summary.json" || fail "mpirun -n $n: summary.json does not give the ranks"
    done ;;
  a_dead_rank_fails_clearly_and_keeps_the_samples)
    # 2050 samples (ten draws per grid point): some 2 s of work on two
    # cores, so that the kill after the first 20 rows lands half-way. With
    # 205 (0.3 s of work) the whole sweep could end before the kill, and
    # did once on CI (a complete summary.json).
    make_sweep sweep.yaml 10 2.0
    "$fivebar" sweep sweep.yaml --out fresh --jobs 2 >/dev/null || fail "threaded run"
    mpi 3 sweep sweep.yaml --out cut >log 2>&1 &
    launcher=$!
    wait_rows cut 20
    victim=
    for p in $(pgrep -f "sweep sweep.yaml --out cut"); do
      tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1' && victim=$p
    done
    [ -n "$victim" ] || fail "no rank 1 to stop"
    kill -KILL "$victim"
    wait $launcher; rc=$?
    [ $rc -ne 0 ] || fail "the job exited 0 with a dead rank"
    grep -q "rank 1 .*exited on signal 9" log || fail "the launcher did not name the dead rank: $(cat log)"
    # rank 0's summary and message are best effort: Open MPI kills it about
    # a second after the dead rank (odls_base_sigkill_timeout); the synced
    # samples are the guarantee
    if [ -f cut/summary.json ]; then grep -q '"complete": false' cut/summary.json || fail "summary.json not marked incomplete"; fi
    kept=$(rows cut)  # whole rows; a row cut by the kill has no newline yet
    [ "$kept" -ge 20 ] && [ "$kept" -lt 2050 ] || fail "$kept samples kept"
    diff <(strip_wall cut/samples.csv | head -n $((kept + 1))) <(strip_wall fresh/samples.csv | head -n $((kept + 1))) >/dev/null ||
      fail "the kept rows are not the fresh file's first $kept"
    out=$(mpi 2 sweep sweep.yaml --out cut --resume 2>&1) || fail "resume under mpirun: $out"
    grep -q "2050 of 2050 samples, $kept of them from the earlier run" <<<"$out" || fail "resume said: $out"
    diff <(strip_wall fresh/samples.csv) <(strip_wall cut/samples.csv) >/dev/null || fail "resumed samples.csv differs from the fresh one" ;;
  a_linkage_sweep_gives_the_threads_samples)
    # the general plants' samples are as deterministic as the five-bar's
    linkage=$(dirname "${BASH_SOURCE[0]}")/sweep-linkage.yaml
    "$fivebar" sweep "$linkage" --out threads --jobs 2 >/dev/null || fail "threaded run"
    out=$(mpi 2 sweep "$linkage" --out mpi2 2>&1) || fail "mpirun -n 2: $out"
    grep -q "6 of 6 samples" <<<"$out" || fail "mpirun -n 2 said: $out"
    diff <(strip_wall threads/samples.csv) <(strip_wall mpi2/samples.csv) >/dev/null || fail "samples.csv differs from the threaded one" ;;
  bad_input_exits_2_once)
    sed 's/path: initial.q_deg\[0\]/path: controller.nope/' sweep.yaml >bad.yaml
    mpi 2 sweep bad.yaml --out b >out 2>err; rc=$?
    [ $rc -eq 2 ] || fail "exit $rc, expected 2: $(cat err)"
    [ "$(grep -c 'controller.nope' err)" -eq 1 ] || fail "the error is not printed once: $(cat err)"
    [ ! -e b ] || fail "a directory was made for a refused sweep" ;;
  *) fail "unknown case" ;;
esac
echo "ok ($case)"
