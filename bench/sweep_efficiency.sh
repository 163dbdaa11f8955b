#!/usr/bin/env bash
# Sweep throughput and parallel efficiency (docs/benchmarks.md, "Sweeps"):
# runs one shard of a sweep REPEATS times with --jobs 1, --jobs 2 and, in a
# build with FIVEBAR_MPI, `mpirun -n 2` (each rank computes on one thread,
# rank 0 deals and writes besides: the same two cores as --jobs 2), taken
# in turn, and prints
# each wall time, the medians, samples per second, the efficiency
# T1 / (2 T2) and MPI's time over the threads'; then the same shard with
# --jobs 2 on the DAE plant alone and on the ODE plant alone (the sweep's
# `plants:` replaced in a copy next to it), for samples per second per core
# per plant configuration. Needs a Release build (build/fivebar).
#   bench/sweep_efficiency.sh [SWEEP] [SHARD] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-scenarios/sweeps/basin-L.yaml} shard=${2:-1/16} repeats=${3:-4}
work=$(mktemp -d)
single=$(dirname "$sweep")/.bench-plants-$$.yaml  # beside the sweep: its base path is relative
trap 'rm -rf "$work" "$single"' EXIT
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
configs="1 2"
if grep -q '^FIVEBAR_MPI:BOOL=ON' build/CMakeCache.txt 2>/dev/null && command -v mpirun >/dev/null; then
  configs="1 2 mpi"
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
for _ in $(seq 1 "$repeats"); do
  for c in $configs; do
    if [ "$c" = mpi ]; then cmd=(mpirun -n 2 build/fivebar); else cmd=(build/fivebar); fi
    jobs=(); [ "$c" = mpi ] || jobs=(--jobs "$c")
    start=$(date +%s.%N)
    "${cmd[@]}" sweep "$sweep" --shard "$shard" "${jobs[@]}" --out "$work/j$c" --force >/dev/null || [ $? -eq 1 ]
    end=$(date +%s.%N)
    awk -v a="$start" -v b="$end" 'BEGIN {printf "%.2f\n", b - a}' >>"$work/t$c"
    # the sweep's own time (summary.json), without process start-up and
    # the report: mpirun takes 2 s more to end a job whose exit code is not 0
    sed -n 's/.*"wall_time_s": \([0-9.e+-]*\).*/\1/p' "$work/j$c/summary.json" | tail -1 >>"$work/w$c"
    echo "$c: $(tail -1 "$work/t$c") s (the sweep itself $(tail -1 "$work/w$c") s)"
  done
done
samples=$(($(wc -l <"$work/j1/samples.csv") - 1))
t1=$(median <"$work/t1") t2=$(median <"$work/t2")
echo "$samples samples; median wall: $t1 s with 1 job, $t2 s with 2"
awk -v n="$samples" -v a="$t1" -v b="$t2" 'BEGIN {
  printf "samples per second: %.1f (1 job), %.1f (2 jobs, %.1f per core)\n", n / a, n / b, n / b / 2
  printf "parallel efficiency at 2 jobs: %.2f\n", a / (2 * b) }'
if [ -f "$work/tmpi" ]; then
  tm=$(median <"$work/tmpi") wm=$(median <"$work/wmpi") w2=$(median <"$work/w2")
  awk -v n="$samples" -v m="$tm" -v b="$t2" -v wm="$wm" -v w2="$w2" 'BEGIN {
    printf "mpirun -n 2: median %.2f s, %.1f samples per second, %.3f x the time of --jobs 2\n", m, n / m, m / b
    printf "the sweep itself (summary.json wall_time_s): %.2f s with mpirun -n 2, %.2f s with --jobs 2: %.3f x\n", wm, w2, wm / w2 }'
fi
for plants in dae ode; do
  if grep -q '^plants:' "$sweep"; then sed "s/^plants:.*/plants: $plants/" "$sweep" >"$single"; else { cat "$sweep"; echo "plants: $plants"; } >"$single"; fi
  for _ in $(seq 1 "$repeats"); do
    start=$(date +%s.%N)
    build/fivebar sweep "$single" --shard "$shard" --jobs 2 --out "$work/p$plants" --force >/dev/null || [ $? -eq 1 ]
    end=$(date +%s.%N)
    awk -v a="$start" -v b="$end" 'BEGIN {printf "%.2f\n", b - a}' >>"$work/tp$plants"
  done
  tp=$(median <"$work/tp$plants")
  awk -v n="$samples" -v m="$tp" -v p="$plants" 'BEGIN {
    printf "plants %s, 2 jobs: median %.2f s, %.1f samples per second per core\n", p, m, n / m / 2 }'
done
awk -v n="$samples" -v b="$t2" 'BEGIN { printf "plants both, 2 jobs: %.1f samples per second per core\n", n / b / 2 }'
