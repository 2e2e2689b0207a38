#!/usr/bin/env bash
# The measurements behind docs/scaling.md (issue 18), side by side on this machine: the cost of
# one sweep point on 1 and 2 cores, rank 0's cost per point under mpirun, and the loader's cost
# and memory per grid point on rank 0. Prints medians of REPEAT runs (default 3).
#   bash bench/scaling/measure.sh [build/release/vsaopt]
set -euo pipefail
cd "$(dirname "$0")/../.."
cli=${1:-build/release/vsaopt}
repeat=${REPEAT:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# Wall seconds of a command, the median of $repeat runs.
median_s() {
  local times=()
  for _ in $(seq "$repeat"); do
    rm -rf "$out/run"
    local t0=$(date +%s.%N)
    "$@" > /dev/null 2>&1
    times+=("$(echo "$(date +%s.%N) - $t0" | bc -l)")
  done
  printf '%s\n' "${times[@]}" | sort -g | sed -n "$(( (repeat + 1) / 2 ))p"
}

per_point() {  # LABEL POINTS SECONDS
  printf '%-46s %8.3f s  %10.2f ms/point\n' "$1" "$3" "$(echo "1000 * $3 / $2" | bc -l)"
}

qa="examples/qa_joint.yaml --set control.motor_velocity=40deg/s:135deg/s:5deg/s"  # 20 points
cheap="examples/case_a.yaml --set control.motor_velocity=0.5:2.495:0.005"            # 400 points

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "-- one sweep point, by the default method (auto)"
for cores in 1 2; do
  mask=$([ "$cores" = 1 ] && echo 0 || echo 0,1)
  per_point "QA throw, auto, $cores core(s)" 20 \
    "$(median_s taskset -c "$mask" "$cli" sweep $qa --out "$out/run")"
  per_point "QA throw, switching_time, $cores core(s)" 20 \
    "$(median_s taskset -c "$mask" "$cli" sweep $qa --set solver.method=switching_time --out "$out/run")"
  per_point "case A, pmp (cheapest), $cores core(s)" 400 \
    "$(median_s taskset -c "$mask" "$cli" sweep $cheap --out "$out/run")"
done

echo "-- the QA throws (auto) over MPI: each rank has its own IPOPT, none waits for another's"
per_point "mpirun -n 3 (2 solving), QA throw, auto" 20 \
  "$(median_s mpirun --oversubscribe -n 3 "$cli" sweep $qa --out "$out/run")"

echo "-- rank 0's cost per point: 400 case-A points (163 us solves), one process vs mpirun"
one=$(median_s "$cli" sweep $cheap --out "$out/run")
per_point "one process, 2 cores" 400 "$one"
for n in 2 3; do
  per_point "mpirun -n $n ($((n - 1)) solving)" 400 \
    "$(median_s mpirun --oversubscribe -n "$n" "$cli" sweep $cheap --out "$out/run")"
done
per_point "mpirun -n 3, 20 points of 0 s (startup)" 20 \
  "$(median_s mpirun --oversubscribe -n 3 "$cli" sweep examples/case_a.yaml \
      --set control.motor_velocity=0.5:0.595:0.005 --out "$out/run")"

echo "-- rank 0 reads the grid: expand + validate, and its memory (10000 points, 1 core)"
/usr/bin/time -f "%e s %M kB" taskset -c 0 "$cli" sweep examples/case_a.yaml \
  --set control.motor_velocity=0.5:1.4999:0.0001 --out "$out/run" 2>&1 >/dev/null | tail -1
/usr/bin/time -f "%e s %M kB" taskset -c 0 "$cli" sweep examples/case_a.yaml \
  --set control.motor_velocity=0.5:0.50099:0.00001 --out "$out/run" 2>&1 >/dev/null | tail -1
ls -l "$out/run/sweep.csv" "$out/run/sweep.journal" | awk '{print $5, $9}'
