#!/usr/bin/env bash
# bench/compare.sh [quick|full] — dem2d against LAMMPS on the standard cases of `dem2d bench`, side by side in one
# run on this machine. Builds dem2d (release), installs LAMMPS if missing, runs every case with
# 1 and 2 threads (dem2d) and 1 and 2 MPI ranks (LAMMPS, both pair styles), and prints:
#   - a markdown table of particle-steps/s per core and the ratios dem2d / LAMMPS (the faster
#     LAMMPS pair style), and dem2d's 2-thread speed-up;
#   - the physics cross-check: contacts and kinetic energy after the settling, runout of the
#     collapse (flowing), for both codes;
#   - before and after, how fast each core runs with both busy against one alone (the
#     `cores` example: arithmetic only), which bounds any program's 2-thread speed-up here.
# quick: reduced step counts (a few minutes); full (default): the standard step counts.
# NATIVE=1: also a dem2d built with -C target-cpu=native (column "native").
# Raw output goes to $OUT (default bench/results/compare_<date>.txt).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
mode="${1:-full}"
mkdir -p "$here/results"
out="${OUT:-$here/results/compare_$(date +%Y%m%d_%H%M%S).txt}"
: > "$out"
(cd "$root" && cargo build --release -p dem2d-cli --quiet && cargo build --release -p dem2d-bench --example cores --quiet)
dem2d="$root/target/release/dem2d"
cores="$root/target/release/examples/cores"
# NATIVE=1 also builds and runs dem2d for this CPU (-C target-cpu=native, the opt-in build for
# users; CI and the default build stay portable). Results are the same bits either way.
if [ "${NATIVE:-0}" = 1 ]; then
  (cd "$root" && RUSTFLAGS="-C target-cpu=native" cargo build --release -p dem2d-cli --quiet --target-dir "$root/target/native")
  native="$root/target/native/release/dem2d"
fi
command -v lmp >/dev/null 2>&1 || bash "$here/lammps/install.sh"

if [ "$mode" = quick ]; then
  runs=("dense 10000 2000" "dense 100000 300" "dense 1000000 50" "settling 10000 20000" "settling 100000 500" "flowing 10000 2000" "flowing 100000 300" "shear 100000 300")
else
  runs=("dense 10000 10000" "dense 100000 1000" "dense 1000000 200" "settling 10000 20000" "settling 100000 2000" "flowing 10000 10000" "flowing 100000 1000" "flowing 1000000 200" "shear 10000 10000" "shear 100000 1000")
fi

{
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo "dem2d: $(cd "$root" && git rev-parse --short HEAD 2>/dev/null || echo unknown)  lammps: $(lmp -h 2>/dev/null | grep -m1 'Simulator' | sed 's/.*Simulator - //' | xargs)"
} | tee -a "$out"
# How fast each core runs with both busy, before and after (a machine limit on 2 threads).
echo "cores before: $("$cores" 2)" | tee -a "$out"
for r in "${runs[@]}"; do
  set -- $r
  for t in 1 2; do
    res="$("$dem2d" bench --case "$1" --particles "$2" --threads "$t" --steps "$3" | tr '\n' ' ')"
    echo "code=dem2d case=$1 n=$2 threads=$t steps=$3 $res" | tee -a "$out"
    if [ -n "${native:-}" ]; then
      res="$("$native" bench --case "$1" --particles "$2" --threads "$t" --steps "$3" | tr '\n' ' ')"
      echo "code=dem2d-native case=$1 n=$2 threads=$t steps=$3 $res" | tee -a "$out"
    fi
    for pair in hooke granular; do
      res="$("$here/lammps/run_lammps.sh" "$1" "$2" "$t" "$3" "$pair" | tr '\n' ' ')"
      echo "code=lammps-$pair case=$1 n=$2 threads=$t steps=$3 $res" | tee -a "$out"
    done
  done
done
echo "cores after: $("$cores" 2)" | tee -a "$out"
python3 "$here/table.py" "$out" | tee "${out%.txt}.md"
grep '^cores ' "$out" | sed 's/^/- /' | tee -a "${out%.txt}.md"
