"""Angle of repose against the friction coefficient: a heap poured from a narrow source onto a
floor between two side walls, for each μ, settled, its surface fitted on both flanks;
the angles drawn with matplotlib into repose_angle.png.

    python examples/python/friction_sweep.py [--quick]

Discs without rolling resistance make low heaps that spread to the walls; the point is the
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
{walls}
[[sources]]
name = "hopper"
region = [[-0.01, 0.22], [0.01, 0.26]]
rate = {rate}
initial = 1
size = {{ uniform = {{ min = 0.0035, max = 0.0045 }} }}
material = "grain"
velocity = [0.0, -0.5]
end = {pour}
[output]
interval = 0.5
vtu = false
"""

HALF_WIDTH = 0.15  # m: the floor and side walls of the bin, x from -0.15 to 0.15 m


def walls():
    """The bin: a floor and two side walls, as [[walls]] entries."""
    w = HALF_WIDTH
    return "\n".join(
        f"[[walls]]\nname = \"{name}\"\np = [{p[0]}, {p[1]}]\nq = [{q[0]}, {q[1]}]\nmaterial = \"grain\""
        for name, p, q in (
            ("floor", (-w, 0.0), (w, 0.0)),
            ("left", (-w, 0.0), (-w, 0.3)),
            ("right", (w, 0.0), (w, 0.3)),
        )
    )


def surface_angle(x, top, side):
    """Angle (degrees) of the heap's flank on `side` (-1 left, +1 right): the top of each
    1-cm column (disc centre + radius) from the peak to the wall, fitted by a line between
    20 % and 90 % of the rise from the lowest column to the peak."""
    cols = np.floor(x / 0.01).astype(int)
    heights = {c: top[cols == c].max() for c in np.unique(cols)}
    peak = max(heights, key=heights.get)
    flank = [(c, h) for c, h in heights.items() if (c - peak) * side >= 0]
    low = min(h for _, h in flank)
    rise = heights[peak] - low
    pts = [((c + 0.5) * 0.01, h) for c, h in flank if 0.2 * rise <= h - low <= 0.9 * rise]
    if len(pts) < 3:
        return math.nan
    px, py = np.array(pts).T
    return math.degrees(math.atan(abs(np.polyfit(px, py, 1)[0])))


def heap_angle(mu, quick):
    pour, end, rate = (2.0, 3.0, 200.0) if quick else (4.0, 6.0, 250.0)
    text = HEAP.format(end=end, pour=pour, rate=rate, walls=walls())
    sc = dem2d.Scenario.from_toml(text, "heap.toml")
    sc.set("materials[0].friction", mu)
    sim = dem2d.Simulation(sc)
    sim.run(progress=True)
    x, y, r = sim.positions[:, 0], sim.positions[:, 1], sim.radii
    angles = [surface_angle(x, y + r, s) for s in (-1, 1)]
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
