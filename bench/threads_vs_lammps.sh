#!/usr/bin/env bash
# bench/threads_vs_lammps.sh [ROUNDS [CASE [BIN]]] — how two cores scale, dem2d's two threads
# against LAMMPS's two MPI ranks, on the same deck in the same run (the 1e5 case of CASE, default
# dense). Each round runs, one after the other: dem2d 1 thread, dem2d 2 threads, LAMMPS 1 rank,
# LAMMPS 2 ranks (pair gran/hooke/history, bench/lammps/run_lammps.sh), and prints both codes'
# 2/1 ratios of particle-steps per wall second; the medians at the end. Run it under
# `chrt -f 10` so that nothing else takes the cores (the host's clock still moves a round by
# ±10 %: read the medians). BIN: a dem2d binary (default target/release/dem2d).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/.."
rounds=${1:-5}
case_=${2:-dense}
bin=${3:-$root/target/release/dem2d}
[ -x "$bin" ] || { echo "no dem2d binary at $bin (cargo build --release)" >&2; exit 1; }
rate() { grep '^particle-steps/s:' | awk '{print $2}'; }
echo "# $(date -u +%FT%TZ) dem2d $(cd "$root" && git rev-parse --short HEAD) ($bin), case $case_ 1e5, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
d_all=(); l_all=()
for r in $(seq 1 "$rounds"); do
    d1=$("$bin" bench --case "$case_" --particles 1e5 --threads 1 | rate)
    d2=$("$bin" bench --case "$case_" --particles 1e5 --threads 2 | rate)
    l1=$("$here/lammps/run_lammps.sh" "$case_" 1e5 1 default hooke | rate)
    l2=$("$here/lammps/run_lammps.sh" "$case_" 1e5 2 default hooke | rate)
    dr=$(python3 -c "print(f'{$d2/$d1:.3f}')"); lr=$(python3 -c "print(f'{$l2/$l1:.3f}')")
    d_all+=("$dr"); l_all+=("$lr")
    echo "round $r: dem2d 1t $d1 2t $d2 (2t/1t $dr); lammps 1 rank $l1 2 ranks $l2 (2/1 $lr)"
done
med() { python3 -c "import statistics,sys; print(f'{statistics.median(map(float, sys.argv[1:])):.3f}')" "$@"; }
echo "# medians over $rounds rounds: dem2d 2t/1t $(med "${d_all[@]}"), lammps 2 ranks/1 rank $(med "${l_all[@]}"); load after: $(cut -d' ' -f1-3 /proc/loadavg)"
