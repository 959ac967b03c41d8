#!/usr/bin/env bash
# bench/mpi_vs_lammps_pairs.sh [PAIRS [CASE [BIN]]] — per-rank rate at 2 ranks, dem2d-mpi against
# LAMMPS (pair gran/hooke/history, bench/lammps/run_lammps.sh CASE 1e5 2 default hooke) on the
# 1e5 deck of CASE (default settling), PAIRS alternated pairs (dem2d, then LAMMPS); prints each
# pair's per-rank rates and their ratio, and the median ratio. Run it under `chrt -f 10`: the
# host moves a single pair by ±20 %, read the median. BIN: a dem2d-mpi built with
# --features mpi (default target/release/dem2d-mpi).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/.."
pairs=${1:-8}
case_=${2:-settling}
bin=${3:-$root/target/release/dem2d-mpi}
[ -x "$bin" ] || { echo "no dem2d-mpi at $bin (cargo build --release -p dem2d-mpi --features mpi)" >&2; exit 1; }
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
echo "# $(date -u +%FT%TZ) dem2d $(cd "$root" && git rev-parse --short HEAD) ($bin), $case_ 1e5 at 2 ranks, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
ratios=()
for p in $(seq 1 "$pairs"); do
    line=$("${mpirun[@]}" -np 2 "$bin" bench --case "$case_" --particles 100000 2>&1 >/dev/null | grep 'particle-steps/s' | tail -n 1)
    d=$(echo "$line" | sed -E 's/.*: ([0-9.e+]+) particle-steps\/s.*/\1/')
    l=$("$here/lammps/run_lammps.sh" "$case_" 1e5 2 default hooke | grep '^particle-steps/s/core:' | awk '{print $2}')
    r=$(python3 -c "print(f'{$d / 2 / $l:.2f}')")
    ratios+=("$r")
    echo "pair $p: dem2d per rank $(python3 -c "print(f'{$d / 2:.3e}')") lammps per core $l ratio $r"
done
echo "# median ratio over $pairs pairs: $(python3 -c "import statistics,sys; print(f'{statistics.median(map(float, sys.argv[1:])):.2f}')" "${ratios[@]}"); load after: $(cut -d' ' -f1-3 /proc/loadavg)"
