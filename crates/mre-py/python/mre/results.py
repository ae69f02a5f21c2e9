"""One closed-loop run as numpy arrays (:class:`SimulationResult`), saved and read back in the format of ``mre-sim run --out`` (:func:`load_result`)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from os import PathLike
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._mre import MreError, MreFileError, _counter_names, _read_timeseries, _save_run
from ._history import _RunShape, _finish_plot, _floor_style, _plot_frame
from .plotting import _require_pandas
from ._types import path_arg

if TYPE_CHECKING:
    from ._spectra import FloorSpectra


class DivergedWarning(RuntimeWarning):
    """A run was stopped because it diverged (non-finite state or stroke past the stop):
    its figures end at ``diverged_at_s`` and are no result."""


@dataclass(frozen=True, eq=False)
class SimulationResult(_RunShape):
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
        schedule: for :func:`mre.bound`, the clairvoyant current schedule
            (:class:`mre.Schedule`: ``t``, ``commanded``, ``applied``, …); None otherwise.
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
    schedule: Optional[Any] = None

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
            path_arg("directory", directory),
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

    def plot(self, floors: Optional[Sequence[int]] = None,
             tlim: Optional[Tuple[float, float]] = None):
        """Report-ready time histories: ground acceleration (m/s²), floor displacements
        relative to the ground (mm), absolute floor accelerations (m/s²) and, on the
        isolator, the coil current (A) and the isolator forces (N) on panels of their own.
        Floors differ by colour and line style and every panel has a legend; a diverged run
        is marked (a red line at ``diverged_at_s`` and the title). ``floors`` are 1-based
        (default all). ``tlim=(t0, t1)`` (s) shows only that window, e.g. around the
        strongest motion. Returns ``(fig, axes)``. Needs matplotlib; works headless
        (``MPLBACKEND=Agg``)."""
        isolated = bool(np.isfinite(self.current).any())
        fig, axes, floors, window = _plot_frame(self.n_floors, floors, tlim,
                                                5 if isolated else 3)
        t = self.time
        axes[0].plot(t, self.ground_accel, color="0.3", lw=0.8, label="ground")
        axes[0].set_ylabel("ground accel.\n(m/s²)")
        for f in floors:
            style = _floor_style(f)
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
        _finish_plot(fig, axes, title, self.diverged_at_s, window)
        return fig, axes

    def floor_spectra(self, periods: Optional[Sequence[float]] = None,
                      zeta: Optional[float] = None) -> "FloorSpectra":
        """The floor response spectra of the run: the pseudo-acceleration spectrum (m/s²) of
        each floor's absolute acceleration and of the ground, what a light piece of
        equipment of period T on that floor feels. Computed by the Rust code that writes
        ``floor_spectra.csv`` for ``mre-sim run`` / ``compare`` (the same numbers): default
        60 periods log-spaced from 0.02 to 5 s, ``zeta`` 0.05. A diverged run is cut at its
        first non-finite sample."""
        from ._spectra import floor_spectra

        return floor_spectra(self, periods, zeta)

    def _repr_html_(self) -> str:
        """A compact table of the peaks for notebooks (plain HTML, escaped)."""
        import html

        s = self.summary
        rows = [("record", f"{s.get('record', '')} ×{s.get('scale', '')}"),
                ("PGA (g)", f"{s.get('pga_g', float('nan')):.3f}"),
                ("duration (s)", f"{s.get('duration_s', float('nan')):.2f}")]
        for i, a in enumerate(s.get("peak_abs_accel_mps2", [])):
            rows.append((f"peak a{i + 1} (m/s²)", f"{a:.3f}"))
        for key, label, k in (("peak_isolator_stroke_m", "peak stroke (mm)", 1e3),
                              ("peak_current_a", "peak current (A)", 1.0),
                              ("rms_current_a", "RMS current (A)", 1.0)):
            if s.get(key) is not None:
                rows.append((label, f"{s[key] * k:.3f}"))
        if self.diverged_at_s is not None:
            rows.append(("DIVERGED at (s)", f"{self.diverged_at_s:.3f}"))
        for w in s.get("warnings", []) or []:
            rows.append(("warning", str(w)))
        body = "".join(f"<tr><th style='text-align:left'>{html.escape(k)}</th>"
                       f"<td>{html.escape(v)}</td></tr>" for k, v in rows)
        return (f"<table><caption>SimulationResult: {html.escape(self.controller)}</caption>"
                f"{body}</table>")

    def __repr__(self) -> str:
        diverged = self._diverged_suffix()
        return (
            f"SimulationResult(controller={self.controller!r}, "
            f"record={self.summary.get('record')!r}, pga_g={self.summary.get('pga_g', 0.0):.4f}, "
            f"n_steps={self.n_steps}, n_floors={self.n_floors}, "
            f"peak_abs_accel_mps2={self.summary['peak_abs_accel_mps2']}{diverged})"
        )


def load_result(directory: Union[str, "PathLike[str]"]) -> SimulationResult:
    """Reads a run folder (``summary.json`` and ``timeseries.csv``) written by
    :meth:`SimulationResult.save` or by ``mre-sim run --out`` / ``compare --out``, with the
    Rust reader of ``timeseries.csv``. Empty cells of ``current_a``, ``f_desired_n`` and
    ``f_isolator_n`` (quantities that do not apply, e.g. the current on the fixed base) become
    NaN; an empty cell in another column is refused.
    Raises :class:`MreFileError` for a missing file and :class:`MreError` naming the file and
    line for a malformed one."""
    import os

    d = path_arg("directory", directory)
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
    # The Rust reader of timeseries.csv (mre_sim::timeseries), so Python accepts and refuses a
    # file as Rust does: header of the n-floor layout, numbers, only the last three optional.
    data = _read_timeseries(paths["timeseries.csv"], n)
    col = 2

    def take(k: int) -> np.ndarray:
        nonlocal col
        out = np.ascontiguousarray(data[:, col:col + k])
        col += k
        return out

    time, ag = np.ascontiguousarray(data[:, 0]), np.ascontiguousarray(data[:, 1])
    x, v, a = take(n), take(n), take(n)
    current, f_des, f_iso = (np.ascontiguousarray(take(1)[:, 0]) for _ in range(3))
    # Every counter of the run, under the names of summary.json (one schema, in Rust).
    counters = {k: int(summary.get(k, 0)) for k in _counter_names()}
    return SimulationResult(
        controller=summary.get("controller", ""), time=time, ground_accel=ag,
        displacement=x, velocity=v, acceleration=a, current=current, force_desired=f_des,
        force_isolator=f_iso, summary=summary, counters=counters,
        diverged_at_s=summary.get("diverged_at_s"),
    )
