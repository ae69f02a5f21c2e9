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
    _campaign,
    _compare,
    _compare_main,
    _config_json,
    _identify,
    _identify_defaults,
    _simulate,
    _save_run,
    _simulate_external,
    _train_defaults,
    _train_inverse,
    controllers,
    el_centro,
    load_record,
)

__all__ = [
    "Comparison",
    "campaign",
    "load_result",
    "main",
    "sweep",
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


#: Floors in plots: colour and line style both differ (readable in grey print).
_FLOOR_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:cyan")
_FLOOR_STYLES = ("-", "--", "-.", ":", (0, (5, 1)), (0, (3, 1, 1, 1, 1, 1)))

#: Units of summary keys by suffix, for axis labels.
_UNIT_SUFFIXES = (("_mps2", "m/s²"), ("_mps", "m/s"), ("_m", "m"), ("_a", "A"), ("_n", "N"),
                  ("_s", "s"), ("_j", "J"), ("_pct", "%"))


#: Readable names of the per-floor summary keys, for axis labels.
_KEY_NAMES = {
    "peak_abs_accel_mps2": "peak absolute accel.",
    "rms_abs_accel_mps2": "RMS absolute accel.",
    "peak_rel_disp_m": "peak displacement rel. ground",
    "peak_drift_m": "peak inter-storey drift",
}


def _unit_of(key: str) -> str:
    for suffix, unit in _UNIT_SUFFIXES:
        if key.endswith(suffix):
            return unit
    return "–"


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

    # ---- named signals (python-control style) -----------------------------------------
    # Orientation: time runs down axis 0 everywhere in this class, ``(n_steps, n_signals)``
    # (python-control's arrays are ``(n_signals, n_steps)``: use ``.T`` to get that layout).
    # The labels are the ``timeseries.csv`` column names, units in the suffix.

    @property
    def state_labels(self) -> List[str]:
        """Labels of :attr:`states`: ``x1_m``… then ``v1_mps``… (relative to the ground)."""
        n = self.n_floors
        return [f"x{i + 1}_m" for i in range(n)] + [f"v{i + 1}_mps" for i in range(n)]

    @property
    def states(self) -> np.ndarray:
        """The state ``[x1..xn, v1..vn]`` (m, m/s) per step, ``(n_steps, 2·n_floors)``;
        columns named by :attr:`state_labels`."""
        return np.ascontiguousarray(np.hstack([self.displacement, self.velocity]))

    @property
    def input_labels(self) -> List[str]:
        """Labels of :attr:`inputs`: ``ag_mps2`` (the disturbance), ``current_a`` (the
        control input)."""
        return ["ag_mps2", "current_a"]

    @property
    def inputs(self) -> np.ndarray:
        """Ground acceleration (m/s²) and coil current (A, NaN on the fixed base) per step,
        ``(n_steps, 2)``; columns named by :attr:`input_labels`."""
        return np.ascontiguousarray(np.column_stack([self.ground_accel, self.current]))

    @property
    def output_labels(self) -> List[str]:
        """Labels of :attr:`outputs`: ``a1_mps2``… (absolute floor accelerations), then
        ``f_desired_n`` and ``f_isolator_n``."""
        return [f"a{i + 1}_mps2" for i in range(self.n_floors)] + ["f_desired_n", "f_isolator_n"]

    @property
    def outputs(self) -> np.ndarray:
        """Absolute floor accelerations (m/s²), desired and produced isolator force (N, NaN
        where absent) per step, ``(n_steps, n_floors + 2)``; columns named by
        :attr:`output_labels`."""
        return np.ascontiguousarray(
            np.column_stack([self.acceleration, self.force_desired, self.force_isolator])
        )

    def signal(self, label: str) -> np.ndarray:
        """One signal by its label (any of :attr:`state_labels`, :attr:`input_labels`,
        :attr:`output_labels`, or ``t_s``), ``(n_steps,)``."""
        if label == "t_s":
            return self.time
        for labels, arr in (
            (self.state_labels, self.states),
            (self.input_labels, self.inputs),
            (self.output_labels, self.outputs),
        ):
            if label in labels:
                return arr[:, labels.index(label)]
        known = ["t_s"] + self.state_labels + self.input_labels + self.output_labels
        raise MreError(f"unknown signal {label!r}; known: {', '.join(known)}")

    def save(self, directory: Union[str, "PathLike[str]"]) -> None:
        """Writes the run folder as ``mre-sim run --out`` does: ``summary.json`` and
        ``timeseries.csv`` (written by the same Rust code, so the files have the CLI's
        format); the folder is created if needed. :func:`load_result` reads it back."""
        _save_run(
            directory,
            json.dumps(self.summary),
            self.time,
            self.ground_accel,
            self.displacement,
            self.velocity,
            self.acceleration,
            self.current,
            self.force_desired,
            self.force_isolator,
        )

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
        """Report-ready time histories: ground acceleration (m/s²), floor displacements
        relative to the ground (mm), absolute floor accelerations (m/s²) and, on the
        isolator, the coil current (A) and the isolator forces (N) on panels of their own.
        Floors differ by colour and line style and every panel has a legend; a diverged run
        is marked (a red line at ``diverged_at_s`` and the title). ``floors`` are 1-based
        (default all). Returns ``(fig, axes)``. Needs matplotlib; works headless
        (``MPLBACKEND=Agg``)."""
        plt = _require_pyplot()
        floors = list(floors) if floors is not None else list(range(1, self.n_floors + 1))
        for f in floors:
            if not 1 <= f <= self.n_floors:
                raise MreError(f"floor {f} out of range 1..{self.n_floors}")
        isolated = bool(np.isfinite(self.current).any())
        n = 5 if isolated else 3
        fig, axes = plt.subplots(n, 1, sharex=True, figsize=(9, 1.9 * n + 0.6), squeeze=False)
        axes = axes[:, 0]
        t = self.time
        axes[0].plot(t, self.ground_accel, color="0.3", lw=0.8, label="ground")
        axes[0].set_ylabel("ground accel.\n(m/s²)")
        for f in floors:
            style = dict(lw=0.9, color=_FLOOR_COLOURS[(f - 1) % len(_FLOOR_COLOURS)],
                         ls=_FLOOR_STYLES[(f - 1) % len(_FLOOR_STYLES)], label=f"floor {f}")
            axes[1].plot(t, 1e3 * self.displacement[:, f - 1], **style)
            axes[2].plot(t, self.acceleration[:, f - 1], **style)
        axes[1].set_ylabel("displacement\nrel. ground (mm)")
        axes[2].set_ylabel("absolute accel.\n(m/s²)")
        if isolated:
            axes[3].plot(t, self.current, lw=0.8, color="tab:red", label="coil current")
            axes[3].set_ylabel("current (A)")
            axes[4].plot(t, self.force_isolator, lw=0.8, color="tab:blue", label="produced")
            if np.isfinite(self.force_desired).any():
                axes[4].plot(t, self.force_desired, lw=0.8, ls="--", color="tab:green",
                             label="desired")
            axes[4].set_ylabel("isolator force\n(N)")
        title = (f"{self.controller} — {self.summary.get('record', '')} "
                 f"×{self.summary.get('scale', '')}")
        if self.diverged_at_s is not None:
            title += f" — DIVERGED at {self.diverged_at_s:.3f} s"
            for ax in axes:
                ax.axvline(self.diverged_at_s, color="red", lw=1.2, ls=":", label="diverged")
        for ax in axes:
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.legend(loc="upper right", fontsize="small", ncol=4)
        axes[-1].set_xlabel("time (s)")
        fig.suptitle(title, color="red" if self.diverged_at_s is not None else "black")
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


def _with_objects(config: ConfigLike, structure: Optional[Structure],
                  isolator: Optional[Isolator]) -> ConfigLike:
    """The configuration with a :class:`Structure` and/or an :class:`Isolator` object in
    place of its ``[structure]`` / ``[isolator]`` and ``[limits]`` tables."""
    if structure is None and isolator is None:
        return config
    if structure is not None and not isinstance(structure, Structure):
        raise TypeError(f"structure must be an mre.Structure, got {type(structure).__name__}")
    if isolator is not None and not isinstance(isolator, Isolator):
        raise TypeError(f"isolator must be an mre.Isolator, got {type(isolator).__name__}")
    merged = json.loads(_config_json(config))
    if structure is not None:
        merged["structure"] = {
            "masses": structure.masses.tolist(),
            "stiffness": structure.stiffness.tolist(),
            "damping": structure.damping.tolist(),
        }
    if isolator is not None:
        merged["isolator"] = dict(isolator.params)
        merged["limits"] = dict(isolator.limits)
    return merged


def simulate(
    record: RecordLike = None,
    controller: Any = DEFAULT_CONTROLLER,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    *,
    structure: Optional[Structure] = None,
    isolator: Optional[Isolator] = None,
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
        structure: a :class:`Structure` (1–6 floors) in place of the configuration's.
        isolator: an :class:`Isolator` (parameters and limits) in place of the
            configuration's (e.g. ``mre.identify("tests.csv").isolator()``).
        **settings: ``dt``, ``ts``, ``stop_stroke_m`` (s, s, m) for the simulator; any other key
            goes to the controller's settings table (e.g. ``current_a=1.0`` A for ``passive``).

    The integration runs in Rust with the GIL released. Raises :class:`MreError` for bad input
    (unknown controller or setting, bad numbers) and :class:`MreFileError` for unreadable files.
    """
    config = _with_objects(config, structure, isolator)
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
        #: The table as ``mre-sim compare`` prints it (Markdown), when the fixed base ran.
        self.table_markdown: Optional[str] = None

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

    def plot(self, keys: Union[str, Sequence[str]] = ("peak_abs_accel_mps2", "rms_abs_accel_mps2",
                                                      "peak_rel_disp_m"),
             log: Optional[bool] = None):
        """Grouped bars of per-floor summary keys (default peak and RMS absolute acceleration,
        m/s², and peak displacement relative to the ground, shown in mm), one panel per key,
        one bar per configuration and floor, units on every axis and a legend. A diverged
        run is hatched and labelled "(diverged)": its figures stop at the divergence.
        ``log``: logarithmic value axes (default: when a panel's bars span more than a factor
        of 50, as they do next to a diverged run). Returns ``(fig, axes)``. Needs matplotlib."""
        plt = _require_pyplot()
        names = list(self.keys())
        if not names:
            raise MreError("nothing to plot: the comparison is empty")
        keys = [keys] if isinstance(keys, str) else list(keys)
        for key in keys:
            bad = [n for n in names if not isinstance(self[n].get(key), list)]
            if bad:
                raise MreError(f"{key!r} is not a per-floor summary key of {bad[0]!r}")
        fig, axes = plt.subplots(len(keys), 1, figsize=(8, 2.6 * len(keys) + 0.6),
                                 squeeze=False)
        axes = axes[:, 0]
        width = 0.8 / len(names)
        for ax, key in zip(axes, keys):
            scale, unit = (1e3, "mm") if key.endswith("_m") else (1.0, _unit_of(key))
            values = np.array([self[n][key] for n in names], dtype=float) * scale
            x = np.arange(values.shape[1])
            for j, name in enumerate(names):
                diverged = self[name].get("diverged_at_s") is not None
                ax.bar(x + (j - (len(names) - 1) / 2) * width, values[j], width,
                       label=name + (" (diverged)" if diverged else ""),
                       hatch="//" if diverged else None,
                       edgecolor="red" if diverged else None)
            ax.set_xticks(x, [f"floor {i + 1}" for i in range(values.shape[1])])
            ax.set_ylabel(f"{_KEY_NAMES.get(key, key)}\n({unit})", fontsize="small")
            positive = values[values > 0]
            if log or (log is None and positive.size and positive.max() > 50 * positive.min()):
                ax.set_yscale("log")
            ax.grid(True, axis="y", lw=0.3, alpha=0.5)
            ax.legend(fontsize="x-small", ncol=min(len(names), 4))
        fig.tight_layout()
        return fig, axes


VariantsLike = Union[None, Sequence[str], Mapping[str, Mapping[str, Any]]]


def _variants(controllers: VariantsLike) -> Optional[List[Tuple[str, str, Optional[dict]]]]:
    """``(label, controller, settings)`` triples from a list of names or a dict of labelled
    variants; a bare string, a duplicate label or a variant without a controller is refused."""
    if controllers is None:
        return None
    if isinstance(controllers, (str, bytes)):
        raise TypeError(
            f"controllers must be a list of names or a dict of labelled variants, not a bare "
            f"string: write controllers=[{controllers!r}]"
        )
    out: List[Tuple[str, str, Optional[dict]]] = []
    if isinstance(controllers, Mapping):
        for label, spec in controllers.items():
            if not isinstance(label, str):
                raise TypeError(f"compare: variant labels must be str, got {label!r}")
            if isinstance(spec, str):
                spec = {"controller": spec}
            if not isinstance(spec, Mapping) or "controller" not in spec:
                raise MreError(
                    f"compare: variant {label!r} must be a dict with a \"controller\" key "
                    f"(and settings), e.g. {{'controller': 'passive', 'current_a': 3.0}}; "
                    f"got {spec!r}"
                )
            rest = {k: v for k, v in spec.items() if k != "controller"}
            out.append((label, spec["controller"], rest or None))
    else:
        for name in controllers:
            if not isinstance(name, str):
                raise TypeError(f"compare: controller names must be str, got {name!r}")
            out.append((name, name, None))
    return out


def compare(
    record: RecordLike = None,
    controllers: VariantsLike = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    *,
    structure: Optional[Structure] = None,
    isolator: Optional[Isolator] = None,
    **settings: Any,
) -> Comparison:
    """Runs several configurations on one record; returns a :class:`Comparison`
    (label → summary dict; ``.to_pandas()`` gives the table, ``.table_markdown`` the table
    as ``mre-sim compare`` prints it).

    ``controllers``: a list of names (default: the fixed base and every registered
    controller, ``mre.controllers()``), or labelled variants, each a controller and its own
    settings: ``{"fixed-base": {"controller": "fixed-base"}, "passive-3A": {"controller":
    "passive", "current_a": 3.0}}``. Labels must be unique; a bare string is refused (write a
    list). Other arguments as for :func:`simulate`; a keyword setting applies to every listed
    controller that has it, a variant's own settings go on top. The runs go in Rust with the
    GIL released; Ctrl-C stops the call between runs (``KeyboardInterrupt``).
    """
    variants = _variants(controllers)
    config = _with_objects(config, structure, isolator)
    runs, table = _compare(variants, record, scale, duration, config, settings or None)
    return _comparison(runs, table)


def _comparison(runs, table) -> Comparison:
    rows, markdown = table if table is not None else (None, None)
    cmp = Comparison(
        ((name, json.loads(text)) for name, text in runs),
        table=json.loads(rows) if rows is not None else None,
    )
    cmp.table_markdown = markdown
    return cmp


def main_comparison(
    record: RecordLike = None,
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
) -> Comparison:
    """The main job, as ``mre-sim compare`` runs it (and ``python -m mre``): the fixed base,
    the passive isolator at 0 A and at the highest safe constant current, every controller
    and the MPC's band options, on El Centro by default. Returns a :class:`Comparison`."""
    runs, table = _compare_main(record, scale, duration, config)
    return _comparison(runs, table)


def load_result(directory: Union[str, "PathLike[str]"]) -> SimulationResult:
    """Reads a run folder (``summary.json`` and ``timeseries.csv``) written by
    :meth:`SimulationResult.save` or by ``mre-sim run --out`` / ``compare --out``. Empty
    cells (quantities that do not apply, e.g. the current on the fixed base) become NaN.
    Raises :class:`MreFileError` for a missing file and :class:`MreError` naming the file and
    line for a malformed one."""
    import csv
    import os

    d = os.fspath(directory)
    paths = {name: os.path.join(d, name) for name in ("summary.json", "timeseries.csv")}
    for p in paths.values():
        if not os.path.isfile(p):
            raise MreFileError(2, f"cannot read {p}: no such file", p)
    with open(paths["summary.json"], encoding="utf-8") as f:
        try:
            summary = json.load(f)
        except json.JSONDecodeError as e:
            raise MreError(f"{paths['summary.json']}, line {e.lineno}: {e.msg}") from None
    if not isinstance(summary, dict) or "peak_abs_accel_mps2" not in summary:
        raise MreError(f"{paths['summary.json']}: not a run summary (no peak_abs_accel_mps2)")
    n = len(summary["peak_abs_accel_mps2"])
    expected = (["t_s", "ag_mps2"] + [f"x{i + 1}_m" for i in range(n)]
                + [f"v{i + 1}_mps" for i in range(n)] + [f"a{i + 1}_mps2" for i in range(n)]
                + ["current_a", "f_desired_n", "f_isolator_n"])
    rows = []
    ts = paths["timeseries.csv"]
    with open(ts, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != expected:
            raise MreError(f"{ts}, line 1: header {header} is not the {n}-floor layout {expected}")
        for line, cells in enumerate(reader, 2):
            if len(cells) != len(expected):
                raise MreError(f"{ts}, line {line}: {len(cells)} cells, expected {len(expected)}")
            try:
                rows.append([float(c) if c else np.nan for c in cells])
            except ValueError as e:
                raise MreError(f"{ts}, line {line}: {e}") from None
    data = np.array(rows, dtype=np.float64).reshape(len(rows), len(expected))
    col = 2

    def take(k: int) -> np.ndarray:
        nonlocal col
        out = np.ascontiguousarray(data[:, col:col + k])
        col += k
        return out

    time, ag = np.ascontiguousarray(data[:, 0]), np.ascontiguousarray(data[:, 1])
    x, v, a = take(n), take(n), take(n)
    current, f_des, f_iso = (np.ascontiguousarray(take(1)[:, 0]) for _ in range(3))
    counters = {
        "solver_failures": summary.get("solver_failures", 0),
        "fallbacks": summary.get("fallbacks", 0),
        "inverse_out_of_range_steps": summary.get("nn_out_of_range_steps", 0),
        "iterations": summary.get("solver_iterations", 0),
    }
    return SimulationResult(
        controller=summary.get("controller", ""), time=time, ground_accel=ag,
        displacement=x, velocity=v, acceleration=a, current=current, force_desired=f_des,
        force_isolator=f_iso, summary=summary, counters=counters,
        diverged_at_s=summary.get("diverged_at_s"),
    )


def campaign(
    directory: Union[str, "PathLike[str]"],
    seed: int = 1,
    isolator: Optional[Isolator] = None,
    noise: Optional[float] = None,
    preset: str = "wide",
) -> Dict[str, Any]:
    """Synthesises bench-test data as ``mre-sim campaign`` does: writes ``tests.csv`` (for
    :func:`identify`), ``inverse.csv`` (for :func:`train_inverse`) and ``campaign.json`` into
    ``directory``. ``seed``: same seed, same files; ``isolator``: the device measured (default
    the article's parameters); ``noise``: force noise relative to each test's amplitude
    (default 0.015); ``preset``: ``"wide"`` (strokes to 15 mm, the default, as on the command
    line) or ``"article"`` (94 tests, 73,600 rows). Returns the counts and the paths."""
    import os

    n_tests, n_samples, n_rows = _campaign(directory, seed, isolator, noise, preset)
    d = os.fspath(directory)
    return {
        "tests": n_tests, "samples": n_samples, "inverse_rows": n_rows,
        "tests_csv": os.path.join(d, "tests.csv"), "inverse_csv": os.path.join(d, "inverse.csv"),
    }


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


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m mre [--record NAME] [--scale F] [--duration S] [--config FILE]
    [--out DIR]``: the main job, the comparison ``mre-sim compare`` runs (fixed base, passive
    currents, every controller on El Centro), computed by the Rust library through this
    extension; prints its table and, with ``--out``, writes it to ``table.md`` there.
    Returns the exit status."""
    import argparse
    import os
    import sys
    import time

    p = argparse.ArgumentParser(
        prog="python -m mre",
        description="The main job: the El Centro comparison of mre-sim compare, printed.")
    p.add_argument("--record", default=None, help="bundled record name or file (default elcentro)")
    p.add_argument("--scale", type=float, default=None, help="factor on the record (–)")
    p.add_argument("--duration", type=float, default=None, help="seconds to simulate")
    p.add_argument("--config", default=None, help="TOML configuration file")
    p.add_argument("--out", default=None, help="folder for table.md (created if needed)")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    try:
        cmp = main_comparison(args.record, args.scale, args.duration, args.config)
    except MreError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    print(cmp.table_markdown, end="")
    if args.out is not None:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "table.md"), "w", encoding="utf-8") as f:
            f.write(cmp.table_markdown or "")
    print(f"{len(cmp)} runs in {time.perf_counter() - t0:.2f} s")
    return 0


from ._sweep import index_definitions, sweep  # noqa: E402  (needs the names above)

__all__ += ["index_definitions", "main_comparison"]


def __dir__() -> List[str]:
    """``dir(mre)``: the public API only."""
    return sorted(__all__)
