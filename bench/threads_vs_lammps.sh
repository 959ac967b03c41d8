#!/usr/bin/env bash
# bench/threads_vs_lammps.sh [ROUNDS [CASE [BIN [MODEL]]]] — how two cores scale, dem2d's two threads
# against LAMMPS's two MPI ranks, on the same deck in the same run (the 1e5 case of CASE, default
# dense). Each round runs, one after the other: dem2d 1 thread, dem2d 2 threads, LAMMPS 1 rank,
# LAMMPS 2 ranks (pair gran/hooke/history, bench/lammps/run_lammps.sh), and prints both codes'
# 2/1 ratios of particle-steps per wall second; the medians at the end. Run it under
# `chrt -f 10` so that nothing else takes the cores (the host's clock still moves a round by
# ±10 %: read the medians). BIN: a dem2d binary (default target/release/dem2d). MODEL: linear
# (default) or hertz_mindlin — dem2d's `--model hertz_mindlin` (the general sweep) against
# LAMMPS's `pair granular hertz/material … mindlin_rescale … tsuji` with the same restitution
# (bench/hertz_compare.sh). STEPS (env): the timed steps of both codes (default: the case's
# standard count for linear, 300 for hertz_mindlin). TWO_PROGRAMS=1 (env): each round also runs
# two one-thread dem2d runs of half the discs each (5e4, the same steps) side by side, each
# pinned to a core, and prints their summed rate over the one-thread rate of all 1e5 ("2
# halves"): what the host's two cores give the two halves of the problem with no
# synchronisation at all in that round — the ceiling of two threads — and that sum over twice
# the rate of one half alone ("side by side/alone": below 1 by what the two busy cores take
# from each other; the rest of the ceiling is the smaller problem's own speed).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/.."
rounds=${1:-5}
case_=${2:-dense}
bin=${3:-$root/target/release/dem2d}
model=${4:-linear}
[ -x "$bin" ] || { echo "no dem2d binary at $bin (cargo build --release)" >&2; exit 1; }
rate() { grep '^particle-steps/s:' | awk '{print $2}'; }
case "$model" in
  linear) pair=hooke; steps=${STEPS:-default}; lvars="" ;;
  hertz_mindlin)
    pair=hertz; steps=${STEPS:-300}
    # LAMMPS's Tsuji e for dem2d's restitution 0.6 (as bench/hertz_compare.sh).
    read -r _ elmp _ _ < <(python3 "$here/lammps/hertz_damping.py" 0.6)
    lvars="-var elmp $elmp" ;;
  *) echo "unknown MODEL '$model' (linear|hertz_mindlin)" >&2; exit 2 ;;
esac
dsteps=(); [ "$steps" = default ] || dsteps=(--steps "$steps")
echo "# $(date -u +%FT%TZ) dem2d $(cd "$root" && git rev-parse --short HEAD) ($bin), case $case_ 1e5, model $model, steps $steps, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
d_all=(); l_all=(); p_all=(); i_all=()
for r in $(seq 1 "$rounds"); do
    one=$("$bin" bench --case "$case_" --particles 1e5 --threads 1 --model "$model" "${dsteps[@]}")
    d1=$(rate <<< "$one")
    two=""
    if [ "${TWO_PROGRAMS:-0}" = 1 ]; then
        n_steps=$(sed -n 's/.* steps: \([0-9]*\) .*/\1/p' <<< "$one" | head -1)
        half=(bench --case "$case_" --particles 5e4 --threads 1 --model "$model" --steps "$n_steps")
        alone=$(taskset -c 0 "$bin" "${half[@]}" | rate)
        side="$(mktemp)"
        taskset -c 0 "$bin" "${half[@]}" | rate > "$side" &
        pb=$(taskset -c 1 "$bin" "${half[@]}" | rate)
        wait
        pa=$(cat "$side"); rm -f "$side"
        pr=$(python3 -c "print(f'{($pa + $pb)/$d1:.3f}')")
        pi=$(python3 -c "print(f'{($pa + $pb)/(2*$alone):.3f}')")
        p_all+=("$pr"); i_all+=("$pi")
        two="; dem2d 2 halves/1t $pr (side by side/alone $pi)"
    fi
    d2=$("$bin" bench --case "$case_" --particles 1e5 --threads 2 --model "$model" "${dsteps[@]}" | rate)
    l1=$(LMP_VARS="$lvars" "$here/lammps/run_lammps.sh" "$case_" 1e5 1 "$steps" "$pair" | rate)
    l2=$(LMP_VARS="$lvars" "$here/lammps/run_lammps.sh" "$case_" 1e5 2 "$steps" "$pair" | rate)
    dr=$(python3 -c "print(f'{$d2/$d1:.3f}')"); lr=$(python3 -c "print(f'{$l2/$l1:.3f}')")
    d_all+=("$dr"); l_all+=("$lr")
    echo "round $r: dem2d 1t $d1 2t $d2 (2t/1t $dr); lammps 1 rank $l1 2 ranks $l2 (2/1 $lr)$two"
done
med() { python3 -c "import statistics,sys; print(f'{statistics.median(map(float, sys.argv[1:])):.3f}')" "$@"; }
twos=""; [ ${#p_all[@]} -eq 0 ] || twos=", dem2d 2 halves/1t $(med "${p_all[@]}") (side by side/alone $(med "${i_all[@]}"))"
echo "# medians over $rounds rounds: dem2d 2t/1t $(med "${d_all[@]}"), lammps 2 ranks/1 rank $(med "${l_all[@]}")$twos; load after: $(cut -d' ' -f1-3 /proc/loadavg)"
