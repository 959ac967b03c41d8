#!/usr/bin/env bash
# bench/hertz_compare.sh [REPEATS] — dem2d against LAMMPS `pair granular hertz/material … tangential
# mindlin_rescale … damping tsuji [rolling sds]` on the same decks, in one run on this machine:
#   1. physics: the settling bed (1e4 discs), contacts and kinetic energy after 5000, 10000 and
#      20000 steps (0.08, 0.16, 0.32 s), without and with rolling resistance (dem2d EPSD against
#      LAMMPS sds). The two codes draw the initial jitter from their own generators, and once
#      the bed has formed its kinetic energy is chaotic (it changes by large factors with the
#      summation order alone, bench/lammps/README.md): compare the early kinetic energy, while
#      the bed builds up, and the contact count at every time;
#   2. speed: dense 1e5 (300 steps), one thread / one rank, dem2d --model hertz_mindlin and
#      LAMMPS alternated REPEATS times (default 3), and dem2d with and without EPSD rolling
#      resistance alternated, ratios per round.
# Writes bench/results/hertz_<date>_<time>.md (with the commit and the LAMMPS version).
# Env: SETTLE_STEPS (default "5000 10000 20000"), DENSE_STEPS (default 300).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
reps="${1:-3}"
settle_steps="${SETTLE_STEPS:-5000 10000 20000}"
dense_steps="${DENSE_STEPS:-300}"
mkdir -p "$here/results"
stamp="$(date +%Y%m%d_%H%M%S)"
out="$here/results/hertz_${stamp}.md"
raw="$here/results/hertz_${stamp}.txt"
: > "$raw"
(cd "$root" && cargo build --release -p dem2d-cli --quiet)
dem2d="$root/target/release/dem2d"
command -v lmp >/dev/null 2>&1 || bash "$here/lammps/install.sh"

# The damping: dem2d's zeta for restitution 0.6 (crates/bench hertz_materials), and the e that
# gives LAMMPS's Tsuji polynomial the same dashpot.
read -r zeta elmp _ _ < <(python3 "$here/lammps/hertz_damping.py" 0.6)
# Rolling: dem2d EPSD has k_r = 2.25 mu_r^2 R*^2 S_n (N m/rad), S_n = 2 E* a, and the dashpot
# 2 eta_r sqrt(I* k_r) (eta_r = 0.3); LAMMPS sds has M = R* (k_roll xi + gamma_roll v_roll),
# xi = R* theta, so k_roll = 2.25 mu_r^2 S_n and gamma_roll = 2 eta_r sqrt(I* k_roll) / R*. S_n
# varies with the contact; it is taken at a typical contact of the settled 1e4 bed, the weight of
# a quarter of the 100-row column, F = 25 m g, on the Hertz law.
read -r kroll groll < <(python3 - <<'PY'
import math
E, nu, r, rho, g, mur, etar = 5e7, 0.25, 0.004, 2650.0, 9.8, 0.1, 0.3
m = 4.0 / 3.0 * math.pi * r**3 * rho
estar = E / (2 * (1 - nu * nu))
rs = r / 2
f = 25 * m * g
delta = (f / (4.0 / 3.0 * estar * math.sqrt(rs))) ** (2.0 / 3.0)
a = math.sqrt(rs * delta)
sn = 2 * estar * a
kroll = 2.25 * mur**2 * sn
istar = 0.5 * (0.5 * m * r * r)
print(kroll, 2 * etar * math.sqrt(istar * kroll) / rs)
PY
)
lvars="-var elmp $elmp"
rvars="-var rolling sds -var kroll $kroll -var groll $groll -var mur 0.1"
{
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "dem2d: $(cd "$root" && git rev-parse --short HEAD)$(cd "$root" && git diff --quiet HEAD -- crates || echo '+changes')  lammps: $(lmp -h 2>/dev/null | grep -m1 'Simulator' | sed 's/.*Simulator - //' | xargs)"
  echo "zeta: $zeta  elmp: $elmp  kroll: $kroll  groll: $groll"
} | tee -a "$raw"

val() { grep -m1 "^$1:" <<<"$2" | awk '{print $2}'; }
ratio() { python3 -c "print(f'{$1/$2:.3f}')"; }
# dem2d's particle-steps per CPU-second of its timed steps (the bench report's line).
cpu() { grep -m1 "particle-steps/cpu-s:" <<<"$1" | sed 's/.*particle-steps\/cpu-s: //' | awk '{print $1}'; }
phys=()
for model in hertz_mindlin hertz_mindlin_epsd; do
  for steps in $settle_steps; do
    d="$("$dem2d" bench --case settling --particles 1e4 --steps "$steps" --model "$model")"
    echo "code=dem2d model=$model steps=$steps $(tr '\n' ' ' <<<"$d")" >> "$raw"
    if [ "$model" = hertz_mindlin ]; then v="$lvars"; else v="$lvars $rvars"; fi
    l="$(LMP_VARS="$v" "$here/lammps/run_lammps.sh" settling 1e4 1 "$steps" hertz)"
    echo "code=lammps model=$model steps=$steps $(tr '\n' ' ' <<<"$l")" >> "$raw"
    cd_="$(val contacts "$d")"; cl="$(val contacts "$l")"
    kd="$(val kinetic_energy "$d")"; kl="$(val kinetic_energy "$l")"
    phys+=("| $model | $steps | $cd_ | $cl | $(ratio "$cd_" "$cl") | $kd | $kl | $(ratio "$kd" "$kl") |")
  done
done

speed=()
for k in $(seq 1 "$reps"); do
  d="$("$dem2d" bench --case dense --particles 1e5 --steps "$dense_steps" --model hertz_mindlin)"
  echo "round=$k code=dem2d model=hertz_mindlin $(tr '\n' ' ' <<<"$d")" >> "$raw"
  l="$(LMP_VARS="$lvars" "$here/lammps/run_lammps.sh" dense 1e5 1 "$dense_steps" hertz)"
  echo "round=$k code=lammps model=hertz_mindlin $(tr '\n' ' ' <<<"$l")" >> "$raw"
  e="$("$dem2d" bench --case dense --particles 1e5 --steps "$dense_steps" --model hertz_mindlin_epsd)"
  echo "round=$k code=dem2d model=hertz_mindlin_epsd $(tr '\n' ' ' <<<"$e")" >> "$raw"
  sd="$(val particle-steps/s/core "$d")"; sl="$(val particle-steps/s/core "$l")"; se="$(val particle-steps/s/core "$e")"
  cd_="$(cpu "$d")"; ce="$(cpu "$e")"; pl="$(val cpu_use_percent "$l")"
  cl="$(python3 -c "print(f'{$sl/($pl/100):.4e}')")"
  speed+=("| $k | $sd | $sl | $(ratio "$sd" "$sl") | $cd_ | $cl | $(ratio "$cd_" "$cl") | $se | $ce | $(python3 -c "print(f'{$cd_/$ce - 1:+.1%}')") | $pl |")
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$raw"

{
  echo "# dem2d against LAMMPS, Hertz–Mindlin ($stamp)"
  echo
  sed 's/^/- /' "$raw" | grep -v '^- code=\|^- round='
  echo
  echo "## Settling bed, 1e4 discs (dem2d model; LAMMPS: rolling sds for hertz_mindlin_epsd)"
  echo
  echo "| model | steps | contacts dem2d | contacts LAMMPS | ratio | kinetic energy dem2d (J) | LAMMPS (J) | ratio |"
  echo "|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${phys[@]}"
  echo
  echo "## Dense 1e5, $dense_steps steps, one thread / one rank, alternated"
  echo
  echo "Particle-steps per second of wall time (per core: one thread / one rank), and per CPU-second"
  echo "(dem2d: its threads' CPU time over the timed steps; LAMMPS: the rate over its \"% CPU use\")."
  echo "EPSD cost: the CPU time of dem2d hertz_mindlin_epsd over hertz_mindlin, minus one."
  echo
  echo "| round | dem2d HM wall | LAMMPS wall | ratio | dem2d HM cpu | LAMMPS cpu | ratio | dem2d HM+EPSD wall | HM+EPSD cpu | EPSD cost | LAMMPS % CPU |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${speed[@]}"
  echo
  echo "Raw lines: \`$(basename "$raw")\`."
} > "$out"
cat "$out"
