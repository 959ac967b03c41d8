"""dem2d: a 2D Discrete Element Method simulator (soft inelastic frictional discs,
Cundall–Strack contacts), driven from Python.

>>> import dem2d
>>> sc = dem2d.Scenario.load("scenarios/collapse.toml")
>>> sc.set("time.end", 0.5)
>>> sim = dem2d.Simulation(sc)
>>> sim.run()
>>> sim.state_hash()          # the `state-hash:` line of `dem2d run ... --set time.end=0.5`

All quantities are SI (m, kg, s, N, J, rad). Arrays returned are NumPy copies: changing
them never changes the simulation. See docs/python.md.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _dem2d
from ._dem2d import RunStopped, Scenario, ScenarioError, __version__

__all__ = [
    "Scenario",
    "Simulation",
    "ScenarioError",
    "RunStopped",
    "read_run",
    "read_snapshot",
    "fields",
    "__version__",
]


def _floats(a: Any, name: str, ndim: int) -> np.ndarray:
    """`a` as a C-contiguous float64 array of `ndim` dimensions, or ValueError."""
    arr = np.asarray(a)
    if arr.dtype.kind != "f":
        raise ValueError(
            f"{name}: expected an array of floats, got dtype {arr.dtype}"
            + (" (integers are refused: give e.g. 1.0, not 1)" if arr.dtype.kind in "iu" else "")
        )
    if arr.ndim != ndim:
        shape = "(N, 2)" if ndim == 2 else "(N,)"
        raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise ValueError(f"{name}: not finite at index {tuple(int(i) for i in bad)}")
    return arr


class Simulation:
    """A simulation of a `Scenario`, stepped by the same driver as `dem2d run`.

    `Simulation(scenario, out=None, force=False, quiet=True)`: with `out`, the run's files
    are written into that folder as `dem2d run SCENARIO --out DIR` writes them (a folder
    holding a run is refused unless `force`). Everything not defined here (`run`, `step`,
    `time`, `step_count`, `positions`, `contacts()`, `state_hash()`, ...) is the compiled
    `_dem2d.Simulation`'s; see the stubs (`__init__.pyi`) and docs/python.md.
    """

    __slots__ = ("_s",)

    def __init__(
        self,
        scenario: Scenario,
        out: Optional[Union[str, os.PathLike]] = None,
        force: bool = False,
        quiet: bool = True,
    ) -> None:
        self._s = _dem2d.Simulation(
            scenario, None if out is None else os.fspath(out), force, quiet
        )

    @classmethod
    def resume(
        cls,
        path: Union[str, os.PathLike],
        scenario: Optional[Scenario] = None,
        end: Optional[float] = None,
        quiet: bool = True,
    ) -> "Simulation":
        """Continues a run folder (as `dem2d run --resume DIR`; `end` sets time.end, s) or a
        checkpoint file written by `checkpoint` (with `scenario`, or the run.toml of the run
        folder it lies in)."""
        obj = cls.__new__(cls)
        obj._s = _dem2d.Simulation.resume(os.fspath(path), scenario, end, quiet)
        return obj

    def __getattr__(self, name: str) -> Any:
        return getattr(self._s, name)

    def __len__(self) -> int:
        return len(self._s)

    def __repr__(self) -> str:
        return repr(self._s)

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *args: Any) -> bool:
        self._s.close()
        return False

    def checkpoint(self, path: Union[str, os.PathLike]) -> None:
        """Writes a checkpoint of the complete state to the file `path`."""
        self._s.checkpoint(os.fspath(path))

    def set_velocities(self, v: Any) -> None:
        """Sets every disc's velocity (m/s): a float array of shape (N, 2), in the order of
        `positions`. ValueError for a wrong shape, a non-float array or a non-finite value."""
        self._s.set_velocities(_floats(v, "velocities", 2))

    def set_omega(self, omega: Any) -> None:
        """Sets every disc's spin (rad/s): a float array of shape (N,)."""
        self._s.set_omega(_floats(omega, "omega", 1))

    def add_discs(
        self,
        positions: Any,
        radii: Any,
        material: Union[str, int],
        velocities: Any = None,
        tolerance: float = 1e-3,
    ) -> np.ndarray:
        """Adds discs at `positions` (K, 2) (m) with `radii` (K,) (m) of `material` (name
        or index), at rest or with `velocities` (K, 2) (m/s); returns their ids. Refused
        with nothing added (ValueError) if one overlaps a disc or wall by more than
        `tolerance` x the smaller radius."""
        p = _floats(np.atleast_2d(np.asarray(positions)), "positions", 2)
        r = _floats(np.atleast_1d(np.asarray(radii)), "radii", 1)
        v = None if velocities is None else _floats(np.atleast_2d(velocities), "velocities", 2)
        return self._s.add_discs(p, r, material, v, float(tolerance))

    def remove_discs(self, ids: Any) -> int:
        """Removes the discs with these ids; returns how many were removed."""
        arr = np.atleast_1d(np.asarray(ids))
        if arr.size == 0:
            return 0
        if arr.dtype.kind not in "iu":
            raise ValueError(f"ids: expected integers, got dtype {arr.dtype}")
        if arr.min() < 0 or arr.max() > 2**32 - 1:
            raise ValueError("ids: expected values from 0 to 2**32 - 1")
        return self._s.remove_discs([int(i) for i in arr])

    def set_external_forces(self, forces: Any, torques: Any = None) -> None:
        """Sets an external force (N) on every disc, (N, 2), and optionally a torque (N m),
        (N,); they act in every step from the next until changed or cleared
        (`clear_external_forces`). Not saved in checkpoints."""
        f = _floats(forces, "forces", 2)
        t = None if torques is None else _floats(torques, "torques", 1)
        self._s.set_external_forces(f, t)


def read_snapshot(path: Union[str, os.PathLike]) -> Dict[str, Any]:
    """One particle snapshot (`particles_NNNNNN.vtu`) as a dict of arrays."""
    return _dem2d.read_snapshot(os.fspath(path))


def read_run(directory: Union[str, os.PathLike], snapshots: bool = True) -> Dict[str, Any]:
    """Reads a run folder: `timeseries` (a pandas DataFrame when pandas is installed, else a
    dict of column name -> array), `snapshot_times` (s) and, with `snapshots`, `snapshots`
    (a list of dicts of arrays, see `read_snapshot`)."""
    d = os.fspath(directory)
    out: Dict[str, Any] = {}
    if os.path.isfile(os.path.join(d, "timeseries.csv")):
        header, rows = _dem2d.read_timeseries(d)
        cols = {name: rows[:, k].copy() for k, name in enumerate(header)}
        try:
            import pandas as pd  # type: ignore

            out["timeseries"] = pd.DataFrame(cols)
        except ImportError:
            out["timeseries"] = cols
    else:
        out["timeseries"] = None
    listed: List = []
    if os.path.isfile(os.path.join(d, "particles.pvd")):
        listed = _dem2d.snapshot_list(d)
    out["snapshot_times"] = np.array([t for t, _ in listed], dtype=np.float64)
    if snapshots:
        out["snapshots"] = [_dem2d.read_snapshot(os.fspath(p)) for _, p in listed]
    return out


def fields(
    directory: Union[str, os.PathLike],
    width: Optional[float] = None,
    spacing: Optional[float] = None,
    kernel: str = "gaussian",
    window: int = 1,
    every: int = 1,
    out: Optional[Union[str, os.PathLike]] = None,
    maps: bool = False,
) -> Dict[str, Any]:
    """`dem2d fields DIR`: coarse-grained fields of a finished run written into DIR/fields
    (or `out`); kernel width `width` (m, default the mean diameter), grid `spacing` (m,
    default width/2), `window` snapshots per frame (0: all), every `every`-th snapshot.
    Returns the report (grid, frames, files)."""
    return _dem2d.fields(
        os.fspath(directory),
        width,
        spacing,
        kernel,
        window,
        every,
        None if out is None else os.fspath(out),
        maps,
    )
