"""A live analysis loop: the paper's tower collapse (scenarios/collapse.toml), stepped 10 ms at
a time from Python; at each stop the kinetic energy (from the arrays), the mean coordination
number (from the contacts), the front of the heap, and a custom action: discs that reach
|x| > 0.4 m are taken out with remove_discs (an outlet made in the script).

    python examples/python/live_analysis.py [--until 1.0]
"""

import argparse
import pathlib

import numpy as np

import dem2d

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--until", type=float, default=1.0, help="end time (s)")
    args = ap.parse_args()
    sc = dem2d.Scenario.load(ROOT / "scenarios" / "collapse.toml")
    sim = dem2d.Simulation(sc)
    print(f"{'t (s)':>6} {'discs':>6} {'E_kin (J)':>10} {'Z':>5} {'front (m)':>9}")
    t = 0.0
    while t < args.until - 1e-12:
        t += 0.01
        sim.run(until=t)
        v, m = sim.velocities, sim.masses
        e_kin = 0.5 * np.sum(m * np.sum(v * v, axis=1))
        c = sim.contacts()
        pairs = np.count_nonzero(c["j"] >= 0)
        z = 2.0 * pairs / max(len(sim), 1)
        x = sim.positions[:, 0]
        out = sim.ids[np.abs(x) > 0.4]
        if len(out):
            sim.remove_discs(out)
        print(f"{sim.time:6.2f} {len(sim):6d} {e_kin:10.3e} {z:5.2f} {x.max():9.4f}"
              + (f"  removed {len(out)}" if len(out) else ""))


if __name__ == "__main__":
    main()
