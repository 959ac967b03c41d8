#!/usr/bin/env bash
# bench/lammps/measure.sh [REPEATS] -- runs the LAMMPS matrix (cases x sizes x ranks x pair
# styles, standard step counts) REPEATS times (default 2) and prints a markdown table of the best
# particle-steps/s/core of the repeats, plus the physics numbers. Raw output: $OUT (default
# /tmp/lammps_measure.txt).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
reps="${1:-2}"; out="${OUT:-/tmp/lammps_measure.txt}"
: > "$out"
# "case N steps": STEPS=default gives the standard counts; the defaults below are reduced
# (dense/flowing 3000/500/100, settling 1e5 1000) to keep the matrix short; settling 1e4 is the full
# 20000-step settle. Override with RUNS="dense 1e5 1000;settling 1e4 20000".
IFS=';' read -r -a runs <<< "${RUNS:-dense 1e4 3000;dense 1e5 500;dense 1e6 100;settling 1e4 20000;settling 1e5 1000;flowing 1e4 3000;flowing 1e5 500}"
for rep in $(seq "$reps"); do
  for r in "${runs[@]}"; do
    for ranks in 1 2; do
      for pair in hooke granular; do
        set -- $r
        res="$("$here/run_lammps.sh" "$1" "$2" "$ranks" "$3" "$pair" | tr '\n' ' ')"
        echo "rep=$rep case=$1 n=$2 ranks=$ranks pair=$pair $res" | tee -a "$out"
      done
    done
  done
done
python3 - "$out" <<'PY'
import re, sys, collections
best = collections.defaultdict(float); phys = {}
for line in open(sys.argv[1]):
    kv = dict(re.findall(r'(\w+)=(\S+)', line))
    m = re.search(r'particle-steps/s/core: (\S+)', line)
    key = (kv['case'], kv['n'], kv['ranks'], kv['pair'])
    best[key] = max(best[key], float(m.group(1)))
    steps = re.search(r'steps: (\d+)', line).group(1)
    p = {k: v for k, v in re.findall(r'(kinetic_energy|rotational_energy|contacts|wall_contacts|runout|cpu_use_percent): (\S+)', line)}
    phys.setdefault(key, []).append((steps, p))
print("| case | N | steps | 1 rank hooke | 1 rank granular | 2 ranks hooke (per core) | 2 ranks granular (per core) | 2r/1r hooke | 2r/1r granular |")
print("|---|---|---|---|---|---|---|---|---|")
seen = []
for (c, n, _, _) in best:
    if (c, n) not in seen: seen.append((c, n))
for c, n in seen:
    g = lambda r, p: best.get((c, n, r, p), float('nan'))
    st = phys[(c, n, '1', 'hooke')][0][0]
    print(f"| {c} | {n} | {st} | {g('1','hooke'):.3g} | {g('1','granular'):.3g} | {g('2','hooke'):.3g} | {g('2','granular'):.3g} "
          f"| {2*g('2','hooke')/g('1','hooke'):.2f} | {2*g('2','granular')/g('1','granular'):.2f} |")
print()
print("| case | N | ranks | pair | steps | kinetic_energy (J) | rotational_energy (J) | contacts | wall_contacts | runout (m) | LAMMPS % CPU use |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for key, lst in phys.items():
    for st, p in lst:
        print(f"| {key[0]} | {key[1]} | {key[2]} | {key[3]} | {st} | {p.get('kinetic_energy')} | {p.get('rotational_energy')} | {p.get('contacts')} | {p.get('wall_contacts')} | {p.get('runout','')} | {p.get('cpu_use_percent')} |")
PY
