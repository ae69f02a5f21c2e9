"""Type stubs of the native extension ``mre._mre`` (Rust, pyo3). Units are SI."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__: List[str]
#: Name of the fixed-base configuration (a plant, not a controller).
FIXED_BASE: str
#: Standard gravity (m/s²).
G: float

_ArrayLike = npt.ArrayLike
_FloatOrArray = Union[float, npt.NDArray[np.float64]]
_ConfigLike = Union[None, str, PathLike[str], Mapping[str, Any]]

class MreError(ValueError):
    """Bad input: the message names what is wrong and where."""

class MreFileError(OSError, MreError):
    """A file that cannot be read; ``filename`` holds the path."""

@final
class Record:
    def __reduce__(self) -> Any: ...
    """A uniformly sampled ground acceleration (m/s²), sample ``i`` at ``t = i·dt``."""

    def __new__(cls, accel: _ArrayLike, dt: float, name: Optional[str] = None) -> Record: ...
    @property
    def name(self) -> str: ...
    @property
    def dt(self) -> float:
        """Sample step (s)."""
    @property
    def accel(self) -> npt.NDArray[np.float64]:
        """Samples (m/s²)."""
    @property
    def time(self) -> npt.NDArray[np.float64]:
        """Sample times (s)."""
    @property
    def pga_g(self) -> float:
        """Peak ground acceleration (g)."""
    @property
    def pga(self) -> float:
        """Peak ground acceleration (m/s²)."""
    @property
    def duration(self) -> float:
        """(n − 1)·dt (s)."""
    @property
    def source(self) -> str: ...
    def scaled(self, factor: float) -> Record: ...
    def scaled_to_pga(self, pga_g: float) -> Record: ...
    def truncated(self, duration: float) -> Record: ...
    def spectrum(
        self, periods: Optional[Sequence[float]] = None, zeta: Optional[float] = None
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(periods s, pseudo-acceleration m/s²), 5 % damping by default."""
    def accel_at(self, t: _ArrayLike) -> _FloatOrArray:
        """Acceleration (m/s²) at times ``t`` (s), interpolated as the simulator does."""
    def __len__(self) -> int: ...
    def _repr_html_(self) -> str: ...

def load_record(path: Union[str, PathLike[str]]) -> Record:
    """Reads a PEER ``.AT2`` (g) or a two-column ``.csv`` with a stated unit."""

def el_centro(version: Optional[str] = None) -> Record:
    """The bundled El Centro 1940 N–S record: ``"peer"`` (0.01 s) or ``"chopra"`` (0.02 s)."""

@final
class Isolator:
    def __reduce__(self) -> Any: ...
    """The MRE mounts: ``F = k(I)·x + c(I)·v + α(I)·x³``; every method broadcasts.
    Parameters left None take the article's values (``Isolator().params``)."""

    def __new__(
        cls,
        *,
        k1: Optional[float] = None,
        k0: Optional[float] = None,
        sigma2: Optional[float] = None,
        sigma1: Optional[float] = None,
        sigma0: Optional[float] = None,
        alpha2: Optional[float] = None,
        alpha1: Optional[float] = None,
        alpha0: Optional[float] = None,
        i_max: Optional[float] = None,
        min_stiffness_ratio: Optional[float] = None,
        envelope_m: Optional[float] = None,
    ) -> Isolator: ...
    @property
    def params(self) -> Dict[str, float]: ...
    @property
    def limits(self) -> Dict[str, float]: ...
    def force(self, x: _ArrayLike, v: _ArrayLike, current: _ArrayLike) -> _FloatOrArray:
        """MRE force (N) at deflection x (m), velocity v (m/s), current (A)."""
    def tangent_stiffness(self, x: _ArrayLike, current: _ArrayLike) -> _FloatOrArray:
        """∂F/∂x (N/m)."""
    def band(self, x: _ArrayLike, v: _ArrayLike) -> Tuple[_FloatOrArray, _FloatOrArray]:
        """Achievable (f_min, f_max) (N) over the safe currents."""
    def inverse(self, x: _ArrayLike, v: _ArrayLike, force: _ArrayLike) -> _FloatOrArray:
        """Current (A) in [0, safe_current(x)] giving the force nearest ``force`` (N)."""
    def safe_current(self, x: _ArrayLike) -> _FloatOrArray:
        """Largest current (A) keeping the tangent stiffness ≥ ratio·k0."""
    def clamp_current(self, x: _ArrayLike, current: _ArrayLike) -> _FloatOrArray:
        """Current (A) clamped into [0, safe_current(x)]."""

@final
class Structure:
    def __reduce__(self) -> Any: ...
    """Shear building of 1–6 floors: masses (kg), storey stiffness (N/m), damping (N·s/m)."""

    def __new__(
        cls,
        masses: Optional[Sequence[float]] = None,
        stiffness: Optional[Sequence[float]] = None,
        damping: Optional[Sequence[float]] = None,
    ) -> Structure: ...
    @property
    def n_floors(self) -> int: ...
    @property
    def masses(self) -> npt.NDArray[np.float64]: ...
    @property
    def stiffness(self) -> npt.NDArray[np.float64]: ...
    @property
    def damping(self) -> npt.NDArray[np.float64]: ...
    @property
    def total_mass(self) -> float: ...
    def modal_frequencies(self, base_stiffness: Optional[float] = None) -> npt.NDArray[np.float64]:
        """Undamped natural frequencies (Hz), ascending; fixed base by default."""
    def mass_matrix(self) -> npt.NDArray[np.float64]: ...
    def stiffness_matrix(self, base: Optional[str] = None) -> npt.NDArray[np.float64]: ...
    def damping_matrix(self, base: Optional[str] = None) -> npt.NDArray[np.float64]: ...

@final
class Controller:
    def __reduce__(self) -> Any: ...
    """A registered controller stepped from Python (state [x1, x2, x3, v1, v2, v3])."""

    def __new__(cls, name: str, config: _ConfigLike = None, **settings: Any) -> Controller: ...
    @property
    def name(self) -> str: ...
    def step(
        self, state: _ArrayLike, ground_accel: float, t: Optional[float] = None
    ) -> Tuple[float, Optional[float], Dict[str, Any]]:
        """(current A, desired force N or None, info) for one control period."""
    def reset(self) -> None: ...

@final
class Plant:
    def __reduce__(self) -> Any: ...
    """The RK4 plant of the simulator: isolated (default) or fixed base."""

    def __new__(cls, config: _ConfigLike = None, base: Optional[str] = None) -> Plant: ...
    @property
    def n_floors(self) -> int: ...
    def step(
        self,
        state: _ArrayLike,
        dt: float,
        ground_accel: Sequence[float],
        current: Optional[float] = None,
    ) -> npt.NDArray[np.float64]:
        """One RK4 step of dt (s) with the ground acceleration at t, t + dt/2, t + dt."""
    def absolute_accel(
        self, state: _ArrayLike, ground_accel: float, current: Optional[float] = None
    ) -> npt.NDArray[np.float64]: ...
    def isolator_force(self, state: _ArrayLike, current: Optional[float] = None) -> float: ...

def controllers() -> List[str]:
    """``fixed-base`` and the registered controller names."""

def _simulate(
    controller: str,
    record: Any = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
    settings: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]: ...
def _bound(
    record: Any = None,
    objective: Optional[str] = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
    settings: Optional[Dict[str, Any]] = None,
    weights: Optional[Sequence[float]] = None,
    rate_penalty: Optional[float] = None,
    max_time_s: Optional[float] = None,
    max_iter: Optional[int] = None,
    starts: Optional[Sequence[str]] = None,
    coarse_blocks: Optional[Sequence[int]] = None,
    lbfgs_memory: Optional[int] = None,
) -> Dict[str, Any]: ...
def _record(accel: List[float], dt: float, name: str, source: str) -> Record: ...
def _controller(name: str, config: str) -> Controller: ...
def _plant(config: str, base: str) -> Plant: ...
def _simulate_planar(
    controller: str,
    record: Any = None,
    scale: Optional[float] = None,
    pga_g: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
    settings: Optional[Dict[str, Any]] = None,
    tie_pads: Optional[bool] = None,
    currents: Any = None,
    swap: Optional[bool] = None,
    eccentricity: Optional[Sequence[float]] = None,
) -> Dict[str, Any]: ...
def _simulate_external(
    controller: Any,
    name: str,
    record: Any = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
    settings: Optional[Dict[str, Any]] = None,
) -> Dict[str, Any]: ...
def _compare(
    variants: Optional[List[Tuple[str, str, Optional[Dict[str, Any]]]]] = None,
    record: Any = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
    settings: Optional[Dict[str, Any]] = None,
) -> Tuple[List[Tuple[str, str]], Optional[Tuple[str, str]]]: ...
def _compare_main(
    record: Any = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: _ConfigLike = None,
) -> Tuple[List[Tuple[str, str]], Optional[Tuple[str, str]]]: ...
def _config_json(config: _ConfigLike = None) -> str: ...
def _counter_names() -> List[str]: ...
def _floor_spectra(
    time: npt.NDArray[np.float64],
    ground_accel: npt.NDArray[np.float64],
    acceleration: npt.NDArray[np.float64],
    periods: Optional[Sequence[float]] = None,
    zeta: Optional[float] = None,
) -> Dict[str, Any]: ...
def _read_timeseries(path: Union[str, PathLike[str]], floors: int) -> npt.NDArray[np.float64]: ...
def _index_columns() -> List[Tuple[str, str, str]]: ...
def _run_jobs(jobs: List[Dict[str, Any]]) -> List[Dict[str, Any]]: ...
def _save_run(
    dir: Union[str, PathLike[str]],
    summary_json: str,
    time: npt.NDArray[np.float64],
    ground_accel: npt.NDArray[np.float64],
    displacement: npt.NDArray[np.float64],
    velocity: npt.NDArray[np.float64],
    acceleration: npt.NDArray[np.float64],
    current: npt.NDArray[np.float64],
    force_desired: npt.NDArray[np.float64],
    force_isolator: npt.NDArray[np.float64],
) -> None: ...
def _campaign(
    out: Union[str, PathLike[str]],
    seed: Optional[int] = None,
    isolator: Optional[Isolator] = None,
    noise: Optional[float] = None,
    preset: Optional[str] = None,
) -> Tuple[int, int, int]: ...
def _identify(
    data: Union[str, PathLike[str]],
    method: Optional[str] = None,
    seed: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    estimate_velocity: Optional[bool] = None,
    velocity_window: Optional[int] = None,
    bounds: Any = None,
) -> str: ...
def _identify_defaults() -> Dict[str, Any]: ...
def _train_defaults() -> Dict[str, Any]: ...
def _train_inverse(
    data: Optional[Union[str, PathLike[str]]] = None,
    inputs: Optional[npt.NDArray[np.float64]] = None,
    current: Optional[List[float]] = None,
    seed: Optional[int] = None,
    max_epochs: Optional[int] = None,
    max_fail: Optional[int] = None,
    train_rows: Optional[int] = None,
    threads: Optional[int] = None,
    time_limit_s: Optional[float] = None,
    sample_period_s: Optional[float] = None,
) -> Dict[str, Any]: ...
