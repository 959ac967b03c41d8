"""A run driven from Python ends in the same state, bit for bit, as `dem2d run`."""

import numpy as np

import dem2d
from conftest import cli_hash, scenario_path


def test_collapse_to_half_a_second_matches_the_cli(dem2d_bin, tmp_path):
    path = scenario_path("collapse.toml")
    sc = dem2d.Scenario.load(path)
    sc.set("time.end", 0.5)
    sim = dem2d.Simulation(sc)
    sim.run()
    # The run went somewhere: the tower has fallen (its top was at 0.89 m).
    assert sim.positions[:, 1].max() < 0.85
    want = cli_hash(dem2d_bin, path, "--out", str(tmp_path / "cli"), "--set", "time.end=0.5")
    assert sim.state_hash() == want


def test_source_and_sink_match_the_cli_with_the_same_files(dem2d_bin, tmp_path):
    path = scenario_path("source_sink.toml")
    sc = dem2d.Scenario.load(path)
    py_dir = tmp_path / "py"
    with dem2d.Simulation(sc, out=py_dir) as sim:
        sim.run()
        h = sim.state_hash()
    cli_dir = tmp_path / "cli"
    assert h == cli_hash(dem2d_bin, path, "--out", str(cli_dir))
    # Discs were both inserted and removed.
    run = dem2d.read_run(py_dir, snapshots=False)
    ts = run["timeseries"]
    n = np.asarray(ts["particles"])
    assert n.max() > n[0]
    snaps = dem2d.read_run(py_dir)["snapshots"]
    ever = set().union(*(s["ids"].tolist() for s in snaps))
    assert len(ever) > len(snaps[-1]["ids"]), "the sink removed nothing"
    for name in ("timeseries.csv", "particles.pvd", "particles_000003.vtu", "run.toml"):
        assert (py_dir / name).read_bytes() == (cli_dir / name).read_bytes(), name


def test_stepping_in_pieces_is_the_same_as_in_one_go():
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    a = dem2d.Simulation(sc)
    a.run(until=0.1)
    b = dem2d.Simulation(sc)
    n = a.step_count
    while b.step_count < n:
        b.step(min(137, n - b.step_count))
    assert b.step_count == n
    assert a.state_hash() == b.state_hash()
