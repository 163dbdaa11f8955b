#!/usr/bin/env bash
# Sweep throughput and parallel efficiency (docs/benchmarks.md, "Sweeps"):
# runs one shard of a sweep REPEATS times with --jobs 1 and --jobs 2, taken
# in turn, and prints each wall time, the medians, samples per second and
# the efficiency T1 / (2 T2). Needs a Release build (build/fivebar).
#   bench/sweep_efficiency.sh [SWEEP] [SHARD] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
sweep=${1:-scenarios/sweeps/basin-L.yaml} shard=${2:-1/16} repeats=${3:-4}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
for _ in $(seq 1 "$repeats"); do
  for jobs in 1 2; do
    start=$(date +%s.%N)
    build/fivebar sweep "$sweep" --shard "$shard" --jobs "$jobs" --out "$work/j$jobs" --force >/dev/null || [ $? -eq 1 ]
    end=$(date +%s.%N)
    awk -v a="$start" -v b="$end" 'BEGIN {printf "%.2f\n", b - a}' >>"$work/t$jobs"
    echo "jobs $jobs: $(tail -1 "$work/t$jobs") s"
  done
done
samples=$(($(wc -l <"$work/j1/samples.csv") - 1))
t1=$(median <"$work/t1") t2=$(median <"$work/t2")
echo "$samples samples; median wall: $t1 s with 1 job, $t2 s with 2"
awk -v n="$samples" -v a="$t1" -v b="$t2" 'BEGIN {
  printf "samples per second: %.1f (1 job), %.1f (2 jobs, %.1f per core)\n", n / a, n / b, n / b / 2
  printf "parallel efficiency at 2 jobs: %.2f\n", a / (2 * b) }'
