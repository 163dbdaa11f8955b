# Shared by the sweep command-line tests (sweep_lifecycle.sh, sweep_mpi.sh),
# sourced with their arguments FIVEBAR WORKDIR CASE: the case's own empty
# directory (the working directory from here on), fail(), the sweep file and
# the samples.csv helpers.
set -uo pipefail
fivebar=$1 work=$2 case=$3
dir=$work/$case
rm -rf "$dir" && mkdir -p "$dir" || exit 1
cd "$dir" || exit 1
fail() { echo "FAIL ($case): $*" >&2; exit 1; }

# 205 samples of T_END (default 0.05 s) with PD + gravity: milliseconds each
make_sweep() {  # make_sweep FILE COUNT [T_END]: a sweep with COUNT random draws per grid point
  cat >"$1" <<YAML
name: lifecycle
base:
  name: pd
  initial: {q_deg: [90, 100]}
  target: {q_deg: [120, 110]}
  controller: {type: pd_gravity, kp: [20, 20], kd: [2, 2]}
  simulation: {t_end: ${3:-0.05}, output_dt: 0.01}
grid:
  - path: initial.q_deg[0]
    from: 70
    to: 110
    count: 41
  - {path: "controller.kp[0]", values: [5, 10, 20, 40, 80]}
random:
  - {path: "controller.kd[0]", uniform: {low: 1, high: 3}}
count: $2
seed: 3
group_by: ["controller.kp[0]"]
YAML
}
strip_wall() { sed 's/,[^,]*$//' "$1"; }
rows() { [ -f "$1/samples.csv" ] && echo $(($(wc -l <"$1/samples.csv") - 1)) || echo 0; }
wait_rows() {  # wait_rows DIR N: until N samples are on disk
  for _ in $(seq 1 300); do [ "$(rows "$1")" -ge "$2" ] && return 0; sleep 0.05; done
  fail "fewer than $2 samples after 15 s in $1"
}

