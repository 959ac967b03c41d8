"""Reading a run folder and its coarse-grained fields from Python."""

import numpy as np

import dem2d
from conftest import scenario_path


def test_read_run_and_fields(tmp_path):
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    sc.set("time.end", 0.1)
    out = tmp_path / "run"
    with dem2d.Simulation(sc, out=out) as sim:
        sim.run()
        n_end = len(sim)
        live = sim.fields(width=0.008)
    r = dem2d.read_run(out)
    ts = r["timeseries"]
    times = np.asarray(ts["time"])
    assert np.allclose(times, np.arange(6) * 0.02, atol=sc.dt)  # the first step at or after k × 0.02 s
    assert len(r["snapshots"]) == 6 and np.allclose(r["snapshot_times"], times, rtol=1e-12)
    last = r["snapshots"][-1]
    assert last["positions"].shape == (n_end, 2) and last["ids"].dtype == np.uint32
    rep = dem2d.fields(out, width=0.008)
    assert len(rep["frames"]) == 6 and rep["width"] == 0.008
    f = rep["frames"][-1]
    assert abs(f["mass_on_grid"] - f["disc_mass"]) < 0.02 * f["disc_mass"]
    # The live fields of the last state: the grid mass is the disc mass.
    dx = live["x"][1] - live["x"][0]
    dy = live["y"][1] - live["y"][0]
    mass = live["density"].sum() * dx * dy
    disc_mass = last["masses"].sum()
    assert abs(mass - disc_mass) < 0.02 * disc_mass
    assert live["stress"].shape == live["density"].shape + (2, 2)
