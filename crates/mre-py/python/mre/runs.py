"""Running the Rust loop: :func:`simulate` (one run), :func:`compare` and :func:`main_comparison` (several controllers on one record, :class:`Comparison`)."""

from __future__ import annotations

import json
import warnings
from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._mre import (
    Isolator,
    MreError,
    Record,
    Structure,
    _compare,
    _compare_main,
    _config_json,
    _simulate,
    _simulate_external,
)
from .plotting import _require_pandas, _require_pyplot, _KEY_NAMES, _unit_of
from .results import DivergedWarning, SimulationResult
from ._types import iterable_arg


RecordLike = Union[None, str, "PathLike[str]", Record]
ConfigLike = Union[None, str, "PathLike[str]", Mapping[str, Any]]

#: The controller `simulate` runs when none is named: MPC with the neural-network inverse
#: (the article's). Until it is registered in the Rust registry, name one of `controllers()`.
DEFAULT_CONTROLLER = "mpc-nn"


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
            it raises (or Ctrl-C) stops the run at that step and is raised here, with a note
            naming the time and control step; a result that is not a number is a
            ``TypeError``.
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
    (unknown controller or setting, bad numbers), ``TypeError`` naming the argument or setting
    for a value of the wrong type (``dt="fast"``), and :class:`MreFileError` for unreadable
    files.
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
    _warn_if_diverged(result, summary)
    return result


def _warn_if_diverged(result: Any, summary: Mapping[str, Any]) -> None:
    """Warns (:class:`DivergedWarning`, attributed to the caller of the public function that
    called this) when ``result`` (a :class:`SimulationResult` or a planar result) diverged:
    its figures stop at the divergence."""
    if result.diverged_at_s is not None:
        warnings.warn(
            f"{result.controller} on {summary['record']} diverged at "
            f"{result.diverged_at_s:.3f} s: its figures stop there",
            DivergedWarning,
            stacklevel=3,
        )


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

    def __repr__(self) -> str:
        """A few lines: the record, then J1 and J2 (m/s²) of each run (the summaries are
        the dict's values)."""
        from ._views import comparison_repr

        return comparison_repr(self)

    def _repr_html_(self) -> str:
        """The notebook view: a compact table and J1/J2 bars per configuration."""
        from ._views import comparison_html

        return comparison_html(self)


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
        for name in iterable_arg("controllers", controllers,
                                 "a list of names or a dict of labelled variants"):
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
