"""Shared helpers of the Python tests: the repository, its scenarios, the `dem2d` binary."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
DATA = pathlib.Path(__file__).resolve().parent / "data"


def scenario_path(name: str) -> str:
    """A scenario of the repository (scenarios/NAME) or of the tests (tests/data/NAME)."""
    for d in (ROOT / "scenarios", DATA):
        if (d / name).is_file():
            return str(d / name)
    raise FileNotFoundError(name)


@pytest.fixture(scope="session")
def dem2d_bin() -> str:
    """The `dem2d` command: $DEM2D_BIN, else target/{debug,release}/dem2d, else built."""
    env = os.environ.get("DEM2D_BIN")
    if env:
        return env
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "dem2d"
        if p.is_file():
            return str(p)
    subprocess.run(["cargo", "build", "-p", "dem2d-cli"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "debug" / "dem2d")


def cli_run(dem2d_bin: str, *args: str) -> subprocess.CompletedProcess:
    """Runs `dem2d ARGS`, returning the completed process (text output)."""
    return subprocess.run([dem2d_bin, *args], capture_output=True, text=True)


def cli_hash(dem2d_bin: str, *args: str) -> str:
    """The `state-hash:` of `dem2d run ARGS --quiet`."""
    p = cli_run(dem2d_bin, "run", *args, "--quiet")
    assert p.returncode == 0, p.stderr
    lines = [l for l in p.stdout.splitlines() if l.startswith("state-hash: ")]
    assert len(lines) == 1, p.stdout
    return lines[0].split(": ")[1]
