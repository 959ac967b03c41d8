#!/usr/bin/env bash
# bench/mpi_compare.sh [BIN] — dem2d-mpi against LAMMPS over MPI on the same decks, 1 and 2
# ranks (docs/mpi.md): the standard dense and settling cases of 1e5 discs (crates/bench,
# bench/lammps/*.in), LAMMPS with pair gran/hooke/history (`run_lammps.sh CASE N RANKS default`,
# `mpirun -np RANKS lmp` for 2). Prints one line per run: code, case, ranks, particle-steps/s
# in total and per rank. BIN: a dem2d-mpi built with --features mpi (default
# target/release/dem2d-mpi). The rates of a machine shared with other jobs vary by 2×: note the
# load average printed before and after.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/.."
bin=${1:-$root/target/release/dem2d-mpi}
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); dem2d $(cd "$root" && git rev-parse --short HEAD)"
for case_ in dense settling; do
    for ranks in 1 2; do
        line=$("${mpirun[@]}" -np "$ranks" "$bin" bench --case "$case_" --particles 100000 2>&1 >/dev/null | grep 'particle-steps/s' | tail -n 1)
        rate=$(echo "$line" | sed -E 's/.*: ([0-9.e+]+) particle-steps\/s.*/\1/')
        echo "code=dem2d-mpi case=$case_ ranks=$ranks particle-steps/s=$rate per-rank=$(python3 -c "print(f'{$rate/$ranks:.3e}')")"
        res=$("$here/lammps/run_lammps.sh" "$case_" 1e5 "$ranks" default hooke | tr '\n' ' ')
        echo "code=lammps-hooke case=$case_ ranks=$ranks $res"
    done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
