"""Checkpoints from Python continue bit-identically, and interoperate with `dem2d run`."""

import os
import signal
import threading

import pytest

import dem2d
from conftest import cli_hash, cli_run, scenario_path


def test_checkpoint_file_resumes_bit_identically(tmp_path):
    sc = dem2d.Scenario.load(scenario_path("smoke.toml"))
    a = dem2d.Simulation(sc)
    a.run(until=0.07)
    ck = tmp_path / "state.ckpt"
    a.checkpoint(ck)
    a.run()
    b = dem2d.Simulation.resume(ck, scenario=sc)
    assert b.time == pytest.approx(0.07, abs=sc.dt)
    b.run()
    assert a.state_hash() == b.state_hash()
    with pytest.raises(ValueError, match="give scenario="):
        dem2d.Simulation.resume(ck)


def test_python_resumes_a_cli_run_and_the_cli_a_python_run(dem2d_bin, tmp_path):
    path = scenario_path("smoke.toml")
    straight = cli_hash(dem2d_bin, path, "--out", str(tmp_path / "s"))
    # The CLI runs to 0.1 s with checkpoints; Python extends it to 0.2 s.
    cli_hash(dem2d_bin, path, "--out", str(tmp_path / "c"), "--set", "time.end=0.1",
             "--set", "output.checkpoint_interval=0.05")
    sim = dem2d.Simulation.resume(tmp_path / "c", end=0.2)
    sim.run()
    assert sim.state_hash() == straight
    sim.close()
    # Python runs to 0.1 s with checkpoints; the CLI extends it.
    sc = dem2d.Scenario.load(path)
    sc.set("time.end", 0.1)
    sc.set("output.checkpoint_interval", 0.05)
    with dem2d.Simulation(sc, out=tmp_path / "p") as s:
        s.run()
    assert cli_hash(dem2d_bin, "--resume", str(tmp_path / "p"), "--set", "time.end=0.2") == straight
    # A too-early end is refused with the checkpoint's time.
    with pytest.raises(ValueError, match="later than the new end"):
        dem2d.Simulation.resume(tmp_path / "p", end=0.05)


def test_ctrl_c_interrupts_a_long_run_cleanly():
    sc = dem2d.Scenario.load(scenario_path("collapse.toml"))
    sim = dem2d.Simulation(sc)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    timer.join()
    # Stopped well before the end, between steps, and it steps on.
    n = sim.step_count
    assert 0 < n < sc.steps
    sim.step(3)
    assert sim.step_count == n + 3
