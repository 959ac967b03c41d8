"""The state as NumPy arrays: shapes and dtypes as documented, and copies."""

import numpy as np
import pytest

import dem2d
from conftest import scenario_path


@pytest.fixture
def sim():
    s = dem2d.Simulation(dem2d.Scenario.load(scenario_path("smoke.toml")))
    s.run(until=0.05)
    return s


def test_shapes_and_dtypes(sim):
    n = len(sim)
    assert n > 60  # the lattice and what the source inserted
    for name, shape, dtype in [
        ("positions", (n, 2), np.float64),
        ("velocities", (n, 2), np.float64),
        ("forces", (n, 2), np.float64),
        ("omega", (n,), np.float64),
        ("theta", (n,), np.float64),
        ("radii", (n,), np.float64),
        ("masses", (n,), np.float64),
        ("ids", (n,), np.uint32),
        ("materials", (n,), np.uint16),
    ]:
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == dtype, (name, a.shape, a.dtype)
    c = sim.contacts()
    m = len(c["i"])
    assert m > 0
    for k in ("normal", "force", "point", "branch"):
        assert c[k].shape == (m, 2) and c[k].dtype == np.float64
    for k in ("normal_force", "tangential_force", "overlap"):
        assert c[k].shape == (m,)
    # Settling discs press on each other and on the floor: compression is positive.
    assert (c["normal_force"] >= 0).all() and c["normal_force"].max() > 0
    assert np.allclose(np.linalg.norm(c["normal"], axis=1), 1.0, rtol=1e-12)
    # A disc pair's branch vector is x_j - x_i.
    pair = np.flatnonzero(c["j"] >= 0)[0]
    x = sim.positions
    assert np.array_equal(c["branch"][pair], x[c["j"][pair]] - x[c["i"][pair]])
    # The disc mass model: m = rho pi R^2 t, one material and thickness, so m / R^2 is one.
    k = sim.masses / sim.radii**2
    assert np.allclose(k, k[0], rtol=1e-14) and len(np.unique(sim.radii)) == 2


def test_forces_balance_against_the_walls(sim):
    # Newton's third law: disc-disc forces cancel in the sum, so the total of the contact
    # forces on the discs is what the walls exert: minus the sum of the walls' forces.
    walls = sim.summary()["wall_forces"]
    total_walls = np.sum([f for f in walls.values()], axis=0)
    total = sim.forces.sum(axis=0)
    assert np.allclose(total, -total_walls, rtol=1e-9, atol=1e-12)
    assert abs(total[1]) > 0


def test_arrays_are_copies(sim):
    h = sim.state_hash()
    x = sim.positions
    x[:] = 0.0
    v = sim.velocities
    v *= 100.0
    sim.radii[:] = 1.0
    assert sim.state_hash() == h
    assert not np.array_equal(sim.positions, x)
    # And they do not dangle when discs are removed or added.
    ids = sim.ids
    sim.remove_discs(ids[:5])
    assert len(ids) == len(sim) + 5
    sim.step(10)
    assert sim.state_hash() != h


def test_summary_is_the_row_the_csv_would_hold(tmp_path):
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    # Records every 300 steps exactly: at steps 0, 300, 600, 900.
    sc.set("output.interval", 300 * sc.dt)
    sim = dem2d.Simulation(sc, out=tmp_path / "run")
    sim.step(900)
    row = sim.summary()
    assert sim.step_count == 900, "summary() stepped the simulation"
    sim.step(1)  # the record step of step 900 writes its row
    sim.close()
    ts = dem2d.read_run(tmp_path / "run", snapshots=False)["timeseries"]
    last = {k: np.asarray(ts[k])[-1] for k in ts.keys()}
    assert last["step"] == 900 and row["step"] == 900
    for k in ("time", "kinetic_energy", "elastic_energy", "potential_energy",
              "granular_temperature"):
        assert last[k] == pytest.approx(row[k], rel=1e-9, abs=1e-15), k
    # No [domain]: no mean stress, in the file and in the row.
    assert np.isnan(last["stress_xy"]) and np.isnan(row["stress_xy"])
    assert int(last["contacts"]) == row["contacts"]
