#!/usr/bin/env bash
# bench/mpi_pairs.sh [PAIRS [CASE [PARTICLES [STEPS [BIN]]]]] — dem2d-mpi on 2 ranks against 1
# rank, PAIRS alternated pairs (1 rank, then 2 ranks), both under `chrt -f 10` (nothing else
# runs on the two cores meanwhile), with the mpirun line of bench/mpi_compare.sh (docs/mpi.md,
# "Measured speed"). Defaults: 7 pairs of the dense case, 1e6 discs, 200 steps. Prints each
# run's rate line and every rank's phases (engine steps, reductions with their waiting, ghost
# exchange, redistribution), each pair's ratio of the wall times of the timed steps, and
# their median. BIN: a dem2d-mpi built with --features mpi (default target/release/dem2d-mpi).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/.."
pairs=${1:-7}
case_=${2:-dense}
n=${3:-1000000}
steps=${4:-200}
bin=${5:-$root/target/release/dem2d-mpi}
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); dem2d $(cd "$root" && git rev-parse --short HEAD); $case_ $n discs, $steps steps"
ratios=()
seconds() { sed -nE 's/.* in ([0-9.]+) s: .*particle-steps\/s.*/\1/p' | tail -n 1; }
for p in $(seq 1 "$pairs"); do
    one=$(chrt -f 10 "${mpirun[@]}" -np 1 "$bin" bench --case "$case_" --particles "$n" --steps "$steps" 2>&1 >/dev/null)
    two=$(chrt -f 10 "${mpirun[@]}" -np 2 "$bin" bench --case "$case_" --particles "$n" --steps "$steps" 2>&1 >/dev/null)
    echo "$one" | sed "s/^/pair $p np1: /"
    echo "$two" | sed "s/^/pair $p np2: /"
    r=$(python3 -c "print(f'{$(echo "$one" | seconds)/$(echo "$two" | seconds):.3f}')")
    ratios+=("$r")
    echo "pair $p: 2 ranks / 1 rank = $r"
done
echo "ratios: ${ratios[*]}; median $(printf '%s\n' "${ratios[@]}" | sort -n | python3 -c "import sys, statistics; print(f'{statistics.median(float(x) for x in sys.stdin):.3f}')")"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
