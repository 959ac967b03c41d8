#!/usr/bin/env bash
# bench/lammps/run_lammps.sh CASE N THREADS STEPS [pair]
#   CASE    dense | settling | flowing | shear
#   N       1e4 | 1e5 | 1e6 (or 10000, 100000, 1000000)  -> nx x nrows from the standard table (crates/bench)
#   THREADS number of MPI ranks (1 -> plain lmp, >1 -> mpirun -np THREADS lmp)
#   STEPS   number of timesteps, or 'default' for the standard count of the case
#   pair    hooke (pair gran/hooke/history, default) | granular (pair granular) | hertz (pair granular
#           hertz/material + mindlin_rescale + tsuji, hertz_physics.in: needs LMP_VARS="-var elmp E"
#           and optionally "-var rolling sds -var kroll K -var groll G -var mur M"; see bench/hertz_compare.sh)
# Extra LAMMPS -var settings can be passed through LMP_VARS, e.g. LMP_VARS="-var skin 0.0005".
# Prints (parsed from the LAMMPS log; the rate uses the loop time of the timed 'run' only,
# without setup):
#   particle-steps/s: <total>   particle-steps/s/core: <total/ranks>
#   kinetic_energy: <J, translational>  rotational_energy: <J>  contacts: <disc-disc>
#   wall_contacts: <n>  runout: <m, max x of the disc centres>  (flowing)
#   shear: stress_xx, stress_xy, stress_yy (N/m, Cauchy), granular_temperature (m²/s²), offset (m)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
case_="${1:?usage: run_lammps.sh CASE N THREADS STEPS [pair]}"
n="${2:?N}"; ranks="${3:?THREADS}"; steps="${4:?STEPS}"; pair="${5:-hooke}"

case "$n" in
  1e4|10000) nx=100;  nrows=100;  tag=1e4 ;;
  1e5|100000) nx=400; nrows=250;  tag=1e5 ;;
  1e6|1000000) nx=1000; nrows=1000; tag=1e6 ;;
  *) echo "unknown N '$n' (1e4|1e5|1e6)" >&2; exit 2 ;;
esac
case "$case_" in
  dense|flowing) ;;
  shear) nrows=$((nrows + nrows % 2)) ;;  # as dem2d bench: rows rounded up to an even number
  settling) [ "$tag" = 1e6 ] && echo "note: settling 1e6 is not in the standard table; running 1000x1000" >&2 ;;
  *) echo "unknown CASE '$case_' (dense|settling|flowing|shear)" >&2; exit 2 ;;
esac
case "$pair" in hooke|granular|hertz) ;; *) echo "unknown pair '$pair' (hooke|granular|hertz)" >&2; exit 2 ;; esac
if [ "$steps" = default ]; then
  case "$case_:$tag" in
    dense:1e4|flowing:1e4|shear:1e4) steps=10000 ;;
    dense:1e5|flowing:1e5|shear:1e5) steps=1000 ;;
    dense:1e6|flowing:1e6|shear:1e6) steps=200 ;;
    settling:1e4) steps=20000 ;;
    settling:1e5) steps=2000 ;;
    settling:1e6) steps=200 ;;
  esac
fi

command -v lmp >/dev/null 2>&1 || bash "$here/install.sh"

work="$(mktemp -d "${TMPDIR:-/tmp}/lmpbench.XXXXXX")"
trap 'rm -rf "$work"' EXIT
log="$work/log.lammps"
args=(-in "$here/$case_.in" -log "$log" -screen none -nocite
      -var dir "$here" -var nx "$nx" -var nrows "$nrows" -var nsteps "$steps" -var pair "$pair")
# shellcheck disable=SC2206
extra=(${LMP_VARS:-})
export OMP_NUM_THREADS=1
if [ "$ranks" -le 1 ]; then
  (cd "$work" && lmp "${args[@]}" "${extra[@]}") || { tail -20 "$log" >&2; exit 1; }
else
  (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$ranks" \
      --bind-to core lmp "${args[@]}" "${extra[@]}") || { tail -20 "$log" >&2; exit 1; }
fi
if [ -n "${KEEP_LOG:-}" ]; then cp "$log" "$KEEP_LOG"; fi

# first "Loop time" line = the timed run:  Loop time of X on P procs for S steps with A atoms
read -r t procs s atoms < <(awk '/^Loop time of/ {print $4, $6, $9, $12; exit}' "$log")
awk -v t="$t" -v p="$procs" -v s="$s" -v a="$atoms" -v c="$case_" -v n="$nx x $nrows" -v pr="$pair" 'BEGIN {
  r = a * s / t
  printf "case: %s  discs: %d (%s)  steps: %d  ranks: %d  pair: %s  loop_time_s: %.4f\n", c, a, n, s, p, pr, t
  printf "particle-steps/s: %.6g\n", r
  printf "particle-steps/s/core: %.6g\n", r / p
}'
# LAMMPS's own "% CPU use": well below 100 % means the ranks did not get their cores (shared machine)
awk '/CPU use with/ {print "cpu_use_percent: " $1+0; exit}' "$log"
grep '^RESULT ' "$log" | sed 's/^RESULT //' | { if [ "$case_" = flowing ]; then cat; else grep -v '^runout:'; fi; }
