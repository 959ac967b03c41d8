"""Changes between steps from Python: velocities, discs added and removed, external forces."""

import numpy as np
import pytest

import dem2d
from conftest import scenario_path

FREE_DISC = """
[time]
end = 1.0
dt = 1e-4
[[materials]]
name = "steel"
density = 7800.0
k_n = 1e6
[contact]
gravity = [0.0, 0.0]
[[discs]]
position = [0.0, 0.0]
radius = 0.01
material = "steel"
[output]
vtu = false
"""


def test_constant_external_force_gives_f_t2_over_2m():
    sim = dem2d.Simulation(dem2d.Scenario.from_toml(FREE_DISC, "free.toml"))
    m = sim.masses[0]
    f = np.array([[3e-2, -1e-2]])
    a = f / m
    # At rest at t = 0 in the leapfrog's half-step velocities: v(-dt/2) = -a dt/2.
    sim.set_velocities(-0.5 * sim.dt * a)
    sim.set_external_forces(f)
    sim.run(until=0.5)
    t = sim.time
    assert t == pytest.approx(0.5, abs=1e-12)
    want = 0.5 * a[0] * t * t
    got = sim.positions[0]
    assert np.all(np.abs((got - want) / want) < 1e-9), (got, want)


def test_set_velocities_refuses_bad_arrays_with_value_error():
    sim = dem2d.Simulation(dem2d.Scenario.load(scenario_path("smoke.toml")))
    sim.step(100)
    h = sim.state_hash()
    n = len(sim)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        sim.set_velocities(np.zeros(n))
    with pytest.raises(ValueError, match=rf"shape \({n}, 2\)"):
        sim.set_velocities(np.zeros((n + 1, 2)))
    bad = np.zeros((n, 2))
    bad[4, 1] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        sim.set_velocities(bad)
    with pytest.raises(ValueError, match="floats.*int64"):
        sim.set_velocities(np.zeros((n, 2), dtype=np.int64))
    with pytest.raises(ValueError, match="floats"):
        sim.set_velocities([["a", "b"]] * n)
    assert sim.state_hash() == h
    # A good one: the discs now move as told (and float32 is accepted).
    sim.set_velocities(np.tile(np.array([0.0, 0.1], dtype=np.float32), (n, 1)))
    assert np.all(sim.velocities[:, 1] == np.float64(np.float32(0.1)))


def test_add_discs_that_overlap_raise_and_change_nothing():
    sim = dem2d.Simulation(dem2d.Scenario.load(scenario_path("smoke.toml")))
    sim.step(200)
    h, n = sim.state_hash(), len(sim)
    x = sim.positions
    with pytest.raises(ValueError, match="overlaps disc id"):
        sim.add_discs([[0.05, 0.09], x[10] + [0.001, 0.0]], [0.003, 0.003], "glass")
    with pytest.raises(ValueError, match="overlaps wall 'box"):
        sim.add_discs([[0.05, 0.001]], [0.003], "glass")
    with pytest.raises(ValueError, match="material 'sand' is not in the scenario"):
        sim.add_discs([[0.05, 0.09]], [0.003], "sand")
    assert sim.state_hash() == h and len(sim) == n
    ids = sim.add_discs([[0.05, 0.09], [0.06, 0.09]], [0.003, 0.003], "glass",
                        velocities=[[0.0, -0.1], [0.0, -0.1]])
    assert ids.dtype == np.uint32 and len(ids) == 2 and len(sim) == n + 2
    assert set(ids.tolist()) <= set(sim.ids.tolist())
    sim.step(500)
    assert sim.remove_discs(ids) == 2
    assert len(sim) == n
    with pytest.raises(ValueError, match="no disc with id"):
        sim.remove_discs([int(ids[0])])
    sim.step(10)


def test_scenario_errors_carry_file_line_and_key(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(FREE_DISC.replace("dt = 1e-4", "dt = -1e-4"))
    with pytest.raises(dem2d.ScenarioError) as e:
        dem2d.Scenario.load(p)
    assert e.value.file == str(p) and e.value.key == "time.dt" and e.value.line == 4
    assert isinstance(e.value, ValueError)
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    with pytest.raises(dem2d.ScenarioError) as e:
        sc.set("time.ned", 1.0)
    assert "time.ned" in str(e.value)
    with pytest.raises(dem2d.ScenarioError):
        sc.set("materials[0].k_n", -5.0)
    assert sc.overrides == []
    sc.set("time.end", 0.05)
    sc.set("contact.gravity", [0.0, -1.0])
    assert sc.end_time == 0.05 and sc.overrides == ["time.end=0.05", "contact.gravity=[0.0, -1.0]"]
    c = sc.check()
    assert c["discs"] == 60 and c["steps"] == sc.steps and c["dt"] == sc.dt
    assert c["dt"] / c["dt_critical"] == pytest.approx(0.1, rel=1e-12)
    assert "time step Δt (s)" in c["report"]


def test_a_python_run_folder_is_guarded_like_the_cli(tmp_path):
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    sc.set("time.end", 0.02)
    with dem2d.Simulation(sc, out=tmp_path / "r") as sim:
        sim.run()
    with pytest.raises(ValueError, match="holds a run"):
        dem2d.Simulation(sc, out=tmp_path / "r")
    dem2d.Simulation(sc, out=tmp_path / "r", force=True).close()
