"""What driving dem2d from Python costs (a benchmark, not a test):

1. per step, 1e5 discs: `Simulation.run` against `dem2d run` on the same scenario, each run
   in turn ROUNDS times (the machine's speed drifts); each per-step time is taken from two
   runs of different lengths, so that start-up, world building, the first neighbour build and
   the records at the start and the end cancel; CPU time (user + system), not wall-clock
   time, so that other programs on the machine disturb it less;
2. `sim.positions` on 1e6 discs (the fastest of 20 reads).

    python examples/python/overhead.py [--dem2d target/release/dem2d] [--rounds 3]

Build both in release first: `cargo build --release -p dem2d-cli` and
`pip install ./crates/python` (or `maturin develop --release -m crates/python/Cargo.toml`).
"""

import argparse
import pathlib
import resource
import subprocess
import tempfile
import time

import dem2d

ROOT = pathlib.Path(__file__).resolve().parents[2]

LATTICE = """
seed = 1
[time]
end = {end}
dt = 2e-6
[[materials]]
name = "m"
density = 2500.0
k_n = 1e5
friction = 0.5
damping_ratio = 0.1
[contact]
gravity = [0.0, -9.81]
[[boxes]]
min = [0.0, 0.0]
max = [{w}, {h}]
material = "m"
[[lattices]]
kind = "hex"
origin = [0.001, 0.001]
nx = {n}
ny = {n}
radius = 0.001
spacing = 0.0021
material = "m"
[output]
interval = 1.0
vtu = false
plots = false
"""


def cpu(who):
    """User + system CPU seconds of this process or of its finished children: less
    disturbed than wall-clock time by other programs on a shared machine."""
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def toml(n, steps):
    side = 0.0021 * n + 0.004
    return LATTICE.format(end=steps * 2e-6, n=n, w=side, h=side)


def cli_seconds(dem2d_bin, text, tmp):
    path = pathlib.Path(tmp) / "lattice.toml"
    path.write_text(text)
    c0 = cpu(resource.RUSAGE_CHILDREN)
    subprocess.run([dem2d_bin, "run", str(path), "--out", str(pathlib.Path(tmp) / "cli"),
                    "--quiet", "--force"], check=True, capture_output=True)
    return cpu(resource.RUSAGE_CHILDREN) - c0


def python_seconds(text):
    sim = dem2d.Simulation(dem2d.Scenario.from_toml(text, "lattice.toml"))
    c0 = cpu(resource.RUSAGE_SELF)
    sim.run()
    return cpu(resource.RUSAGE_SELF) - c0, sim.step_count


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dem2d", default=str(ROOT / "target" / "release" / "dem2d"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    n = 316  # 316 x 316 = 99 856 discs
    short, long = 20, args.steps
    cli, py = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            a = cli_seconds(args.dem2d, toml(n, short), tmp)
            b = cli_seconds(args.dem2d, toml(n, long), tmp)
            cli.append((b - a) / (long - short))
            sa, na = python_seconds(toml(n, short))
            sb, nb = python_seconds(toml(n, long))
            py.append((sb - sa) / (nb - na))
    c, p = min(cli), min(py)
    print(f"1e5 discs, CPU time per step: CLI {c * 1e3:.3f} ms/step, Python {p * 1e3:.3f} ms/step, "
          f"Python/CLI = {p / c:.4f} (best of {args.rounds}; all CLI "
          f"{[round(x * 1e3, 3) for x in cli]}, Python {[round(x * 1e3, 3) for x in py]})")
    big = dem2d.Simulation(dem2d.Scenario.from_toml(toml(1000, 1), "big.toml"))
    reads = []
    for _ in range(20):
        t0 = time.perf_counter()
        x = big.positions
        reads.append(time.perf_counter() - t0)
    print(f"sim.positions on {len(big)} discs: {min(reads) * 1e3:.2f} ms "
          f"(median {sorted(reads)[10] * 1e3:.2f} ms), shape {x.shape}")


if __name__ == "__main__":
    main()
