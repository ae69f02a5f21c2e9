"""mre: semi-active base isolation with a BTU-MRE isolator, from Python.

Thin bindings over the Rust toolkit (crates ``mre-model``, ``mre-control``, ``mre-sim``):
every number is computed in Rust; this package shapes the results as numpy arrays, and
offers pandas and matplotlib views when those packages are installed.

Units are SI throughout: m, s, kg, N, A; accelerations in m/s² (records in g are converted
with g = 9.80665 m/s²). Displacements and velocities are relative to the ground; accelerations
of the floors are absolute. Floor 1 rests on the isolator.

Quick start::

    import mre
    result = mre.simulate(mre.el_centro(), controller="passive", current_a=1.0)
    print(result.summary["peak_abs_accel_mps2"])
    fig, axes = result.plot()

Errors: bad input raises :class:`MreError` (a ``ValueError``), an unreadable file
:class:`MreFileError` (an ``OSError`` and an ``MreError``, with ``filename`` set); the message
is the Rust one and names what is wrong and where.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._mre import (
    FIXED_BASE,
    G,
    Controller,
    Isolator,
    MreError,
    MreFileError,
    Plant,
    Record,
    Structure,
    __version__,
    _compare,
    _identify,
    _identify_defaults,
    _simulate,
    _simulate_external,
    _train_defaults,
    _train_inverse,
    controllers,
    el_centro,
    load_record,
)

__all__ = [
    "Comparison",
    "DivergedWarning",
    "Controller",
    "FIXED_BASE",
    "G",
    "Isolator",
    "MreError",
    "MreFileError",
    "Plant",
    "Record",
    "SimulationResult",
    "Structure",
    "__version__",
    "compare",
    "controllers",
    "el_centro",
    "Identification",
    "InverseTraining",
    "identify",
    "identify_defaults",
    "load_record",
    "simulate",
    "train_defaults",
    "train_inverse",
]

RecordLike = Union[None, str, "PathLike[str]", Record]
ConfigLike = Union[None, str, "PathLike[str]", Mapping[str, Any]]

#: The controller `simulate` runs when none is named: MPC with the neural-network inverse
#: (the article's). Until it is registered in the Rust registry, name one of `controllers()`.
DEFAULT_CONTROLLER = "mpc-nn"


def _require_pandas():
    try:
        import pandas as pd  # type: ignore[import-untyped]
    except ImportError as e:  # pragma: no cover - exercised only without pandas
        raise ImportError(
            "to_pandas() needs pandas, which is not installed: pip install pandas"
        ) from e
    return pd


def _require_pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError(
            "plot() needs matplotlib, which is not installed: pip install matplotlib"
        ) from e
    return plt


class DivergedWarning(RuntimeWarning):
    """A run was stopped because it diverged (non-finite state or stroke past the stop):
    its figures end at ``diverged_at_s`` and are no result."""


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One closed-loop run (python-control style: one object, documented orientation).

    Every time history has one row per plant step (``dt``, 1 ms by default): ``time`` has
    shape ``(n_steps,)``; ``displacement``, ``velocity`` and ``acceleration`` have shape
    ``(n_steps, n_floors)`` (C-contiguous, float64, column ``i`` is floor ``i + 1``).

    Attributes:
        controller: the controller name (or ``"fixed-base"``).
        time: time (s), ``(n_steps,)``.
        ground_accel: ground acceleration (m/s²), ``(n_steps,)``.
        displacement: floor displacements relative to the ground (m), ``(n_steps, n_floors)``.
        velocity: floor velocities relative to the ground (m/s), ``(n_steps, n_floors)``.
        acceleration: absolute floor accelerations (m/s²), ``(n_steps, n_floors)``.
        current: coil current (A), ``(n_steps,)``; NaN on the fixed base.
        force_desired: isolator force the controller asked for (N); NaN where it asks none.
        force_isolator: isolator force produced, MRE plus rolling resistance (N); NaN on the
            fixed base.
        summary: the ``summary.json`` of the run as a dict (same keys and values as the CLI).
        counters: controller counters (control steps, clamped steps, solver failures, ...).
        diverged_at_s: time (s) the run was stopped for divergence, or None.
    """

    controller: str
    time: np.ndarray
    ground_accel: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    current: np.ndarray
    force_desired: np.ndarray
    force_isolator: np.ndarray
    summary: Dict[str, Any]
    counters: Dict[str, int] = field(default_factory=dict)
    diverged_at_s: Optional[float] = None

    @property
    def n_steps(self) -> int:
        """Number of rows (plant steps, including t = 0)."""
        return int(self.time.shape[0])

    @property
    def n_floors(self) -> int:
        """Number of floors."""
        return int(self.displacement.shape[1])

    @property
    def states(self) -> np.ndarray:
        """The state ``[x1..xn, v1..vn]`` (m, m/s) per step, ``(n_steps, 2·n_floors)``."""
        return np.ascontiguousarray(np.hstack([self.displacement, self.velocity]))

    def to_pandas(self):
        """The time histories as a ``pandas.DataFrame`` indexed by ``t_s``, with the columns
        of ``timeseries.csv`` (``ag_mps2``, ``x1_m``…, ``v1_mps``…, ``a1_mps2``…,
        ``current_a``, ``f_desired_n``, ``f_isolator_n``). Needs pandas."""
        pd = _require_pandas()
        cols: Dict[str, np.ndarray] = {"ag_mps2": self.ground_accel}
        for name, arr, unit in (
            ("x", self.displacement, "m"),
            ("v", self.velocity, "mps"),
            ("a", self.acceleration, "mps2"),
        ):
            for i in range(self.n_floors):
                cols[f"{name}{i + 1}_{unit}"] = arr[:, i]
        cols["current_a"] = self.current
        cols["f_desired_n"] = self.force_desired
        cols["f_isolator_n"] = self.force_isolator
        return pd.DataFrame(cols, index=pd.Index(self.time, name="t_s"))

    def plot(self, floors: Optional[Sequence[int]] = None):
        """Plots ground acceleration, floor displacements (mm), absolute floor accelerations and,
        on the isolator, current and forces, against time. ``floors`` are 1-based (default all).
        Returns ``(fig, axes)``. Needs matplotlib; works headless (``MPLBACKEND=Agg``)."""
        plt = _require_pyplot()
        floors = list(floors) if floors is not None else list(range(1, self.n_floors + 1))
        for f in floors:
            if not 1 <= f <= self.n_floors:
                raise MreError(f"floor {f} out of range 1..{self.n_floors}")
        isolated = bool(np.isfinite(self.current).any())
        n = 4 if isolated else 3
        fig, axes = plt.subplots(n, 1, sharex=True, figsize=(9, 2.2 * n), squeeze=False)
        axes = axes[:, 0]
        t = self.time
        axes[0].plot(t, self.ground_accel, color="0.3", lw=0.8)
        axes[0].set_ylabel("ground a (m/s²)")
        for f in floors:
            axes[1].plot(t, 1e3 * self.displacement[:, f - 1], lw=0.8, label=f"floor {f}")
            axes[2].plot(t, self.acceleration[:, f - 1], lw=0.8, label=f"floor {f}")
        axes[1].set_ylabel("x rel. (mm)")
        axes[2].set_ylabel("a abs. (m/s²)")
        axes[1].legend(loc="upper right", fontsize="small")
        if isolated:
            ax = axes[3]
            ax.plot(t, self.current, lw=0.8, color="tab:red", label="current (A)")
            ax.set_ylabel("current (A)")
            ax2 = ax.twinx()
            ax2.plot(t, self.force_isolator, lw=0.6, color="tab:blue", label="force (N)")
            if np.isfinite(self.force_desired).any():
                ax2.plot(t, self.force_desired, lw=0.6, ls="--", color="tab:green",
                         label="desired (N)")
            ax2.set_ylabel("force (N)")
        axes[-1].set_xlabel("time (s)")
        fig.suptitle(
            f"{self.controller} — {self.summary.get('record', '')} ×{self.summary.get('scale', '')}"
        )
        fig.tight_layout()
        return fig, axes

    def __repr__(self) -> str:
        diverged = (
            f", DIVERGED at {self.diverged_at_s:.3f} s" if self.diverged_at_s is not None else ""
        )
        return (
            f"SimulationResult(controller={self.controller!r}, "
            f"record={self.summary.get('record')!r}, pga_g={self.summary.get('pga_g', 0.0):.4f}, "
            f"n_steps={self.n_steps}, n_floors={self.n_floors}, "
            f"peak_abs_accel_mps2={self.summary['peak_abs_accel_mps2']}{diverged})"
        )


def simulate(
    record: RecordLike = None,
    controller: Any = DEFAULT_CONTROLLER,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    **settings: Any,
) -> SimulationResult:
    """Runs one closed loop (or the fixed base) and returns a :class:`SimulationResult`.

    Args:
        record: ``None`` (the configuration's record, El Centro PEER by default),
            ``"elcentro"``, ``"elcentro-chopra"``, a path to a ``.AT2``/``.csv`` file, or a
            :class:`Record`.
        controller: a name from :func:`controllers` (``"fixed-base"`` for the plant without
            isolator; the default ``"mpc-nn"`` is the article's controller), or your own
            controller: any object with ``step(t, state, ground_accel) -> current`` (s, the
            state ``[x1..xn, v1..vn]`` in m and m/s relative to the ground, m/s² → A) and
            optionally ``reset()``. It runs in the same Rust loop as the built-in ones, with
            the same safety clamp (its current is limited to ``[0, I_safe(x1)]``, a
            non-finite one gives 0 A and counts as a fallback), counters, divergence stop and
            summary; it is named by its ``name`` attribute, else its class name. An exception
            it raises stops the run and is raised here.
        scale: factor on the record's accelerations (–); default the configuration's (1.0).
        duration: seconds to simulate; default the whole record.
        config: a TOML file path or a dict of the same layout
            (``{"isolator": {"k0": 5e4}, "sim": {"ts": 0.01}}``).
        **settings: ``dt``, ``ts``, ``stop_stroke_m`` (s, s, m) for the simulator; any other key
            goes to the controller's settings table (e.g. ``current_a=1.0`` A for ``passive``).

    The integration runs in Rust with the GIL released. Raises :class:`MreError` for bad input
    (unknown controller or setting, bad numbers) and :class:`MreFileError` for unreadable files.
    """
    if isinstance(controller, str):
        raw = _simulate(controller, record, scale, duration, config, settings or None)
    else:
        name = getattr(controller, "name", None) or type(controller).__name__
        raw = _simulate_external(
            controller, str(name), record, scale, duration, config, settings or None
        )
    summary = json.loads(raw.pop("summary_json"))
    result = SimulationResult(summary=summary, **raw)
    if duration is not None and duration > summary["duration_s"] + 1e-9:
        warnings.warn(
            f"duration {duration} s is longer than the record ({summary['duration_s']:.3f} s): "
            "the run stops at the record's end",
            RuntimeWarning,
            stacklevel=2,
        )
    if result.diverged_at_s is not None:
        warnings.warn(
            f"{result.controller} on {summary['record']} diverged at "
            f"{result.diverged_at_s:.3f} s: its figures stop there",
            DivergedWarning,
            stacklevel=2,
        )
    return result


class Comparison(dict):
    """The result of :func:`compare`: controller name → summary dict (the ``summary.json``
    keys), in run order, with the comparison table, a DataFrame view and a bar chart.

    Attributes:
        table: when the fixed base is among the runs, one dict per configuration with the
            columns of ``mre-sim compare``'s ``table.csv`` (peaks, and reductions in % against
            the fixed base, computed in Rust); otherwise None.
    """

    def __init__(self, runs=(), table: Optional[List[Dict[str, Any]]] = None):
        super().__init__(runs)
        self.table = table

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` indexed by configuration: the ``table.csv``
        columns when the fixed base was run (see :attr:`table`), else the summaries with
        per-floor lists as columns ``<key>_<floor>`` (``peak_abs_accel_mps2_1`` …).
        Needs pandas."""
        pd = _require_pandas()
        if self.table is not None:
            df = pd.DataFrame(self.table)
            return df.set_index("name").rename_axis("configuration")
        rows = []
        for name, s in self.items():
            row: Dict[str, Any] = {}
            for k, v in s.items():
                if isinstance(v, list):
                    for i, x in enumerate(v):
                        row[f"{k}_{i + 1}"] = x
                else:
                    row[k] = v
            rows.append(row)
        df = pd.DataFrame(rows, index=pd.Index(list(self.keys()), name="configuration"))
        return df.drop(columns=["controller"], errors="ignore")

    def plot(self, key: str = "peak_abs_accel_mps2"):
        """Grouped bars of a per-floor summary key (default the peak absolute acceleration,
        m/s²) for every configuration. Returns ``(fig, ax)``. Needs matplotlib."""
        plt = _require_pyplot()
        names = list(self.keys())
        if not names:
            raise MreError("nothing to plot: the comparison is empty")
        values = np.array([self[n][key] for n in names], dtype=float)
        n_conf, n_floor = values.shape
        width = 0.8 / n_conf
        fig, ax = plt.subplots(figsize=(7, 4))
        x = np.arange(n_floor)
        for j, name in enumerate(names):
            ax.bar(x + (j - (n_conf - 1) / 2) * width, values[j], width, label=name)
        ax.set_xticks(x, [f"floor {i + 1}" for i in range(n_floor)])
        ax.set_ylabel(key)
        ax.legend(fontsize="small")
        fig.tight_layout()
        return fig, ax


def compare(
    record: RecordLike = None,
    controllers: Optional[Sequence[str]] = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    **settings: Any,
) -> Comparison:
    """Runs several configurations on one record; returns a :class:`Comparison`
    (name → summary dict; ``.to_pandas()`` gives the table).

    ``controllers`` defaults to the fixed base and every registered controller
    (``mre.controllers()``). Arguments as for :func:`simulate`; a controller setting applies to
    every listed controller that has it. The runs go in Rust with the GIL released.
    """
    names = list(controllers) if controllers is not None else None
    runs, table = _compare(names, record, scale, duration, config, settings or None)
    return Comparison(
        ((name, json.loads(text)) for name, text in runs),
        table=json.loads(table) if table is not None else None,
    )


class Identification(dict):
    """The result of :func:`identify`: the content of ``params.json`` as ``mre-sim identify``
    writes it: the eight parameters (SI) at the top level, ``std_error`` (same keys) and
    ``report`` (J, LM status, per-test errors, ...)."""

    PARAM_NAMES = ("k1", "k0", "sigma2", "sigma1", "sigma0", "alpha2", "alpha1", "alpha0")

    @property
    def params(self) -> Dict[str, float]:
        """The identified parameters (SI), the keyword arguments of :class:`Isolator`."""
        return {k: self[k] for k in self.PARAM_NAMES}

    def isolator(self, **limits: float) -> Isolator:
        """An :class:`Isolator` with the identified parameters (limits by keyword)."""
        return Isolator(**self.params, **limits)


def identify(
    data: Union[str, "PathLike[str]"],
    method: Optional[str] = None,
    seed: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    estimate_velocity: Optional[bool] = None,
    velocity_window: Optional[int] = None,
    bounds: Union[None, str, "PathLike[str]", Mapping[str, Sequence[float]]] = None,
) -> Identification:
    """Identifies the eight isolator parameters from bench tests (DESIGN §5.4), as
    ``mre-sim identify`` does. Options left ``None`` take the Rust defaults
    (:func:`identify_defaults`), the ones the command line uses.

    Args:
        data: a ``tests.csv`` file: columns ``test_id``, ``time_s`` (s), ``displacement_m``
            (m), optional ``velocity_mps`` (m/s), ``current_a`` (A), ``force_n`` (N).
        method: ``"linear"`` (the default: bounded linear least squares, exact) or ``"hga"``
            (the article's genetic algorithm over the box, refined by Levenberg–Marquardt).
        seed: GA seed (method ``hga``; same seed, same result).
        population, generations: GA size (method ``hga``; defaults 80 and 300).
        estimate_velocity: estimate the velocity from the displacement for every test.
        velocity_window: half-window (samples) of that estimate; default chosen per test.
        bounds: the box (the GA's search space, the linear fit's constraint): a TOML file or
            a dict ``{"k0": [lo, hi], ...}`` (SI).

    Runs in Rust with the GIL released. Returns an :class:`Identification`; its
    ``report["method"]`` says which method ran.
    """
    text = _identify(data, method, seed, population, generations, estimate_velocity,
                     velocity_window, bounds)
    return Identification(json.loads(text))


def identify_defaults() -> Dict[str, Any]:
    """The defaults of :func:`identify` (and of ``mre-sim identify``), read from Rust."""
    return dict(_identify_defaults())


def train_defaults() -> Dict[str, Any]:
    """The defaults of :func:`train_inverse` (and of ``mre-sim train``), read from Rust;
    ``train_rows`` ``None`` means the article's 66,060 rows when there are more, else 90 %."""
    return dict(_train_defaults())


class InverseTraining(dict):
    """The result of :func:`train_inverse`: the fit (``train_mse_a2``, ``train_r2``,
    ``val_mse_a2``, ``val_r2``, ``epochs``, ``best_epoch``, ``stop``, ``time_s``) and
    ``weights``, the weights file as a dict; :meth:`save` writes it as ``mre-sim train`` does."""

    def __init__(self, raw: Dict[str, Any]):
        text = raw.pop("weights_json")
        super().__init__(raw)
        self["weights"] = json.loads(text)
        self._text = text

    @property
    def weights_json(self) -> str:
        """The weights file's text (pretty JSON, final newline)."""
        return self._text

    def save(self, path: Union[str, "PathLike[str]"]) -> None:
        """Writes the weights file (the format ``mre-sim`` and the firmware load)."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self._text)


def train_inverse(
    data: Union[None, str, "PathLike[str]"] = None,
    *,
    inputs: Optional[np.ndarray] = None,
    current: Optional[np.ndarray] = None,
    seed: Optional[int] = None,
    max_epochs: Optional[int] = None,
    max_fail: Optional[int] = None,
    train_rows: Optional[int] = None,
    threads: Optional[int] = None,
    time_limit_s: Optional[float] = None,
    sample_period_s: Optional[float] = None,
) -> InverseTraining:
    """Trains the 4-50-1 neural-network inverse model (DESIGN §5.2: tanh hidden layer,
    Levenberg–Marquardt, early stopping on the validation rows), as ``mre-sim train`` does.
    Options left ``None`` take the Rust defaults (:func:`train_defaults`), the ones the
    command line uses.

    Args:
        data: an ``inverse.csv`` file with columns ``x_m``, ``x_prev_m`` (m), ``v_mps`` (m/s),
            ``force_n`` (N), ``current_a`` (A) — or, instead, ``inputs`` (n × 4:
            x, x(t − Ts), v, force) and ``current`` (n,) arrays.
        seed: seed of the weight initialisation (same seed, same weights; default 1).
        max_epochs, max_fail: epoch limit and early-stopping patience (defaults 1000, 6).
        train_rows: the first rows train, the rest validate; default 66,060 (the article's)
            when there are more rows, else 90 %.
        threads: worker threads (the result does not depend on them; default 2).
        time_limit_s: wall-clock limit (a run stopped by it is not reproducible).
        sample_period_s: Ts between ``x_prev`` and ``x`` (s), stored with the weights
            (default 5e-3).

    Runs in Rust with the GIL released.
    """
    arr = None if inputs is None else np.ascontiguousarray(inputs, dtype=np.float64)
    cur = None if current is None else np.asarray(current, dtype=np.float64).tolist()
    raw = _train_inverse(data, arr, cur, seed, max_epochs, max_fail, train_rows, threads,
                         time_limit_s, sample_period_s)
    return InverseTraining(raw)
