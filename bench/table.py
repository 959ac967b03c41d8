#!/usr/bin/env python3
"""Turns the raw lines of bench/compare.sh into markdown tables (speed and physics)."""
import re
import sys
from collections import OrderedDict

rows = OrderedDict()
for line in open(sys.argv[1]):
    kv = dict(re.findall(r'(\w+)=(\S+)', line))
    if 'code' not in kv:
        continue
    m = re.search(r'particle-steps/s: (\S+)', line)
    if not m:
        continue
    rate = float(m.group(1))
    t = int(kv['threads'])
    phys = dict(re.findall(r'(kinetic_energy|contacts|wall_contacts|runout|bytes_per_disc|stress_xy): (\S+)', line))
    rows.setdefault((kv['case'], kv['n'], kv['steps']), {})[(kv['code'], t)] = (rate / t, phys)

print("| case | N | steps | dem2d 1 thread | dem2d 2 threads (per core) | LAMMPS 1 rank (best style) | LAMMPS 2 ranks (per core) | dem2d/LAMMPS 1 | dem2d/LAMMPS 2 | dem2d 2t/1t | dem2d bytes/disc | native 1 thread | native/LAMMPS 1 | native 2 threads (per core) | native/LAMMPS 2 |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for (case, n, steps), r in rows.items():
    d1 = r.get(('dem2d', 1), (float('nan'), {}))[0]
    d2 = r.get(('dem2d', 2), (float('nan'), {}))[0]
    l1 = max(r.get(('lammps-hooke', 1), (0, {}))[0], r.get(('lammps-granular', 1), (0, {}))[0])
    l2 = max(r.get(('lammps-hooke', 2), (0, {}))[0], r.get(('lammps-granular', 2), (0, {}))[0])
    mem = r.get(('dem2d', 1), (0, {}))[1].get('bytes_per_disc', '')
    n1 = r.get(('dem2d-native', 1), (float('nan'), {}))[0]
    n2 = r.get(('dem2d-native', 2), (float('nan'), {}))[0]
    ratio = lambda a, b: a / b if b else float('nan')
    print(f"| {case} | {int(float(n)):.0e} | {steps} | {d1:.3g} | {d2:.3g} | {l1:.3g} | {l2:.3g} | "
          f"{ratio(d1, l1):.2f} | {ratio(d2, l2):.2f} | {2 * d2 / d1:.2f} | {mem} | "
          f"{n1:.3g} | {ratio(n1, l1):.2f} | {n2:.3g} | {ratio(n2, l2):.2f} |")
print()
print("| case | N | code | threads | contacts | wall contacts | kinetic energy (J) | runout (m) | stress_xy (N/m) |")
print("|---|---|---|---|---|---|---|---|---|")
for (case, n, steps), r in rows.items():
    if case == 'dense':
        continue
    for (code, t), (_, p) in r.items():
        print(f"| {case} | {int(float(n)):.0e} | {code} | {t} | {p.get('contacts', '')} | {p.get('wall_contacts', '')} | "
              f"{p.get('kinetic_energy', '')} | {p.get('runout', '') if case == 'flowing' else ''} | {p.get('stress_xy', '')} |")
