"""Angle of repose against the friction coefficient: a heap poured from a narrow source onto a
floor, for each μ, settled, its surface fitted on both flanks; the angles drawn with
matplotlib into repose_angle.png.

    python examples/python/friction_sweep.py [--quick]

Discs without rolling resistance make low heaps (about 10-20 degrees); the point is the
trend with μ and how a sweep is written.
"""

import argparse
import math

import numpy as np

import dem2d

HEAP = """
seed = 3
[time]
end = {end}
safety_factor = 0.2
[[materials]]
name = "grain"
density = 2500.0
k_n = 2e5
k_s = 2e5
friction = 0.5
damping_ratio = 0.3
[contact]
global_damping = 0.5
gravity = [0.0, -9.81]
[[walls]]
name = "floor"
p = [-0.5, 0.0]
q = [0.5, 0.0]
material = "grain"
[[sources]]
name = "hopper"
region = [[-0.01, 0.30], [0.01, 0.34]]
rate = {rate}
initial = 1
radius = {{ min = 0.0035, max = 0.0045 }}
material = "grain"
velocity = [0.0, -0.5]
end = {pour}
[output]
interval = 0.5
vtu = false
"""


def surface_angle(x, y, r, side):
    """Angle (degrees) of the heap's flank on `side` (-1 left, +1 right): the top disc of
    each 1-cm column, fitted by a line between 20 % and 80 % of the flank's reach."""
    peak = x[np.argmax(y)]
    sel = (x - peak) * side > 0
    xs, ys = x[sel], (y + r)[sel]
    if len(xs) < 10:
        return math.nan
    bins = np.floor(xs / 0.01)
    tops = [(xs[bins == b].mean(), ys[bins == b].max()) for b in np.unique(bins)]
    tx, ty = np.array(tops).T
    reach = np.abs(tx - peak)
    keep = (reach > 0.2 * reach.max()) & (reach < 0.8 * reach.max())
    slope = np.polyfit(tx[keep], ty[keep], 1)[0]
    return math.degrees(math.atan(abs(slope)))


def heap_angle(mu, quick):
    pour, end, rate = (1.5, 2.5, 200.0) if quick else (4.0, 6.0, 250.0)
    sc = dem2d.Scenario.from_toml(HEAP.format(end=end, pour=pour, rate=rate), "heap.toml")
    sc.set("materials[0].friction", mu)
    sim = dem2d.Simulation(sc)
    sim.run(progress=True)
    x, y, r = sim.positions[:, 0], sim.positions[:, 1], sim.radii
    on_floor = y < 0.3
    angles = [surface_angle(x[on_floor], y[on_floor], r[on_floor], s) for s in (-1, 1)]
    return float(np.nanmean(angles)), len(sim)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="a smaller, shorter pour")
    args = ap.parse_args()
    mus = [0.1, 0.3, 0.5, 0.8] if args.quick else [0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.0]
    rows = []
    for mu in mus:
        angle, n = heap_angle(mu, args.quick)
        print(f"mu = {mu:.2f}: {n} discs, angle of repose {angle:.1f} deg")
        rows.append((mu, angle))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mu, angle = np.array(rows).T
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(mu, angle, "o-")
    ax.set_xlabel("friction coefficient μ")
    ax.set_ylabel("angle of repose (degrees)")
    ax.set_title("heap poured onto a floor (dem2d)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig("repose_angle.png", dpi=150)
    print("wrote repose_angle.png")


if __name__ == "__main__":
    main()
