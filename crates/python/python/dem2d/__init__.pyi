"""Type stubs of the dem2d package. All quantities are SI: m, kg, s, N, N m, J, rad."""

import os
import pathlib
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike]
F64 = npt.NDArray[np.float64]

class ScenarioError(ValueError):
    """A refused scenario or override."""

    file: str
    line: Optional[int]
    column: Optional[int]
    key: str
    problem: str
    allowed: str

class RunStopped(RuntimeError):
    """The run stopped on a physics check (blow-up); the message holds the diagnosis."""

class Scenario:
    """A validated scenario (docs/scenario.md)."""

    @staticmethod
    def load(path: PathLike) -> "Scenario": ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>.toml") -> "Scenario": ...
    def set(self, key: str, value: Union[bool, int, float, str, List[Any]]) -> None:
        """Override a key as `--set key=value` does; raises ScenarioError (nothing changed)."""
    def check(self) -> Dict[str, Any]:
        """What `dem2d check` prints: discs, walls, materials, sources, sinks, dt (s),
        dt_critical (s or None), safety_factor, steps, end_time (s), output_interval (s),
        report {label: text}."""
    def to_toml(self) -> str: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def file(self) -> str: ...
    @property
    def end_time(self) -> float:
        """time.end (s)."""
    @property
    def dt(self) -> float:
        """Time step (s)."""
    @property
    def steps(self) -> int: ...
    @property
    def material_names(self) -> List[str]: ...

class Simulation:
    """A simulation stepped by the run driver of `dem2d run`."""

    def __init__(
        self,
        scenario: Scenario,
        out: Optional[PathLike] = None,
        force: bool = False,
        quiet: bool = True,
    ) -> None: ...
    @classmethod
    def resume(
        cls,
        path: PathLike,
        scenario: Optional[Scenario] = None,
        end: Optional[float] = None,
        quiet: bool = True,
    ) -> "Simulation": ...
    def run(self, until: Optional[float] = None, progress: bool = False) -> None:
        """Step to `until` (s), or to time.end as `dem2d run` does. GIL released; Ctrl-C
        raises KeyboardInterrupt after the step in progress."""
    def step(self, n: int = 1) -> None: ...
    @property
    def time(self) -> float:
        """Simulated time (s)."""
    @property
    def step_count(self) -> int: ...
    @property
    def dt(self) -> float:
        """Time step (s)."""
    @property
    def end_time(self) -> float:
        """time.end (s)."""
    @property
    def out(self) -> Optional[pathlib.Path]:
        """The output folder, or None."""
    def __len__(self) -> int: ...
    def state_hash(self) -> str:
        """16 hex digits: the `state-hash:` line of `dem2d run`."""
    def summary(self) -> Dict[str, Any]:
        """The time-series row of the current state: time (s), step, particles, contacts,
        wall_contacts, the energies (J), max_overlap_ratio, stress_xx/xy/yy (N/m, NaN without a
        [domain]), granular_temperature (m²/s²), sink_removed, sink_mass_removed (kg),
        wall_forces {name: (fx, fy)} (N) and wall_torques {name: torque} (N·m)."""
    @property
    def positions(self) -> F64:
        """(N, 2) float64, m; a copy."""
    @property
    def velocities(self) -> F64:
        """(N, 2) float64, m/s; a copy."""
    @property
    def omega(self) -> F64:
        """(N,) float64, rad/s; a copy."""
    @property
    def theta(self) -> F64:
        """(N,) float64, rad; a copy."""
    @property
    def radii(self) -> F64:
        """(N,) float64, m; a copy."""
    @property
    def masses(self) -> F64:
        """(N,) float64, kg; a copy."""
    @property
    def ids(self) -> npt.NDArray[np.uint32]:
        """(N,) uint32; stable disc ids."""
    @property
    def materials(self) -> npt.NDArray[np.uint16]:
        """(N,) uint16 material indices."""
    @property
    def forces(self) -> F64:
        """(N, 2) float64, N: sum of contact forces of the last step."""
    def contacts(self) -> Dict[str, npt.NDArray[Any]]:
        """i, j, id_i, id_j, wall (int64; -1 where not applicable), normal (M, 2), force
        (M, 2) N, normal_force (M,) N, tangential_force (M,) N, overlap (M,) m, point (M, 2)
        m, branch (M, 2) m."""
    def set_velocities(self, v: npt.ArrayLike) -> None: ...
    def set_omega(self, omega: npt.ArrayLike) -> None: ...
    def add_discs(
        self,
        positions: npt.ArrayLike,
        radii: npt.ArrayLike,
        material: Union[str, int],
        velocities: Optional[npt.ArrayLike] = None,
        tolerance: float = 1e-3,
    ) -> npt.NDArray[np.uint32]: ...
    def remove_discs(self, ids: npt.ArrayLike) -> int: ...
    def set_external_forces(
        self, forces: npt.ArrayLike, torques: Optional[npt.ArrayLike] = None
    ) -> None: ...
    def clear_external_forces(self) -> None: ...
    def checkpoint(self, path: PathLike) -> None: ...
    def fields(
        self,
        width: float,
        spacing: Optional[float] = None,
        kernel: str = "gaussian",
        region: Optional[Tuple[float, float, float, float]] = None,
    ) -> Dict[str, Any]:
        """x (nx,), y (ny,) m; density (ny, nx) kg/m², number_density 1/m², area_fraction,
        velocity (ny, nx, 2) m/s, stress (ny, nx, 2, 2) N/m, pressure (ny, nx) N/m."""
    def close(self) -> None: ...
    def __enter__(self) -> "Simulation": ...
    def __exit__(self, *args: Any) -> bool: ...

def read_snapshot(path: PathLike) -> Dict[str, Any]: ...
def read_run(directory: PathLike, snapshots: bool = True) -> Dict[str, Any]: ...
def fields(
    directory: PathLike,
    width: Optional[float] = None,
    spacing: Optional[float] = None,
    kernel: str = "gaussian",
    window: int = 1,
    every: int = 1,
    out: Optional[PathLike] = None,
    maps: bool = False,
) -> Dict[str, Any]: ...
