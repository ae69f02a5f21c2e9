"""The cabinet in plan on two separately driven pads (DESIGN §14): :func:`simulate_planar`
runs the Rust loop of ``mre-sim run --planar`` and returns a :class:`PlanarResult` (x, y and
θ per floor, corner accelerations, both pads' currents and strokes, the ``summary.json``).

Why a function of its own rather than ``simulate(..., planar=True)``: a planar run takes
other arguments (a record *pair*, ``tie_pads``, one current per pad, ``swap``) and gives
another result (three motions per floor, two currents), so a flag would make
:func:`simulate`'s return type and half its arguments depend on a boolean.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._mre import Isolator, MreError, Record, Structure, _simulate_planar
from ._history import _RunShape, _finish_plot, _floor_style, _plot_frame
from .plotting import _require_pandas
from .runs import ConfigLike, _warn_if_diverged, _with_objects

#: Pads in plots: pad 1 (y = +0.35 m) and pad 2 (y = -0.35 m).
_PAD_COLOURS = ("tab:red", "tab:blue")
_PAD_STYLES = ("-", "--")

PairLike = Union[None, str, Tuple[Record, Record]]


@dataclass(frozen=True, eq=False)
class PlanarResult(_RunShape):
    """One planar run. Time runs down axis 0: ``time`` is ``(n_steps,)``, per-floor signals
    ``(n_steps, n_floors)`` (column ``i`` is floor ``i + 1``), per-pad signals
    ``(n_steps, 2)`` (column 0 is pad 1 at y = +0.35 m, column 1 pad 2 at y = -0.35 m).
    Motions are those of each floor's geometric centre, relative to the ground; the
    accelerations are absolute (θ̈ is the floor's angular acceleration).

    Attributes:
        controller: ``fixed-base``, ``passive``, a controller's name (one instance per pad)
            or ``NAME tied`` (one instance, both pads at its current).
        time: time (s).
        ground_accel: ground acceleration ``(a_gx, a_gy)`` (m/s²), ``(n_steps, 2)``.
        displacement: ``(x, y, θ)`` per floor (m, m, rad), ``(n_steps, n_floors, 3)``.
        velocity: ``(ẋ, ẏ, θ̇)`` per floor (m/s, m/s, rad/s), ``(n_steps, n_floors, 3)``.
        acceleration: absolute ``(a_x, a_y)`` at the centre and ``θ̈`` per floor (m/s²,
            m/s², rad/s²), ``(n_steps, n_floors, 3)``.
        corner_accel: the worst of the four plan corners' absolute acceleration magnitudes
            per floor (m/s²), ``(n_steps, n_floors)``.
        current: pad currents held over each step (A), ``(n_steps, 2)``; 0 on a fixed base.
        stroke: pad deflection magnitudes ``|u_k|`` (m), ``(n_steps, 2)``; 0 on a fixed base.
        control: whether a row is a control instant, ``(n_steps,)`` bool.
        clamped_steps: per pad, control steps where a safety clamp lowered its current.
        control_steps: control steps.
        summary: the run's ``summary.json`` as a dict (the CLI's keys and values).
        diverged_at_s: time (s) the run was stopped for divergence, or None.
    """

    controller: str
    time: np.ndarray
    ground_accel: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    corner_accel: np.ndarray
    current: np.ndarray
    stroke: np.ndarray
    control: np.ndarray
    summary: Dict[str, Any]
    clamped_steps: List[int] = field(default_factory=list)
    control_steps: int = 0
    diverged_at_s: Optional[float] = None

    @property
    def x(self) -> np.ndarray:
        """Displacement along x per floor (m), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.displacement[:, :, 0])

    @property
    def y(self) -> np.ndarray:
        """Displacement along y per floor (m), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.displacement[:, :, 1])

    @property
    def theta(self) -> np.ndarray:
        """Rotation (yaw) θ per floor (rad), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.displacement[:, :, 2])

    @property
    def accel_x(self) -> np.ndarray:
        """Absolute acceleration along x at each floor's centre (m/s²), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.acceleration[:, :, 0])

    @property
    def accel_y(self) -> np.ndarray:
        """Absolute acceleration along y at each floor's centre (m/s²), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.acceleration[:, :, 1])

    @property
    def theta_ddot(self) -> np.ndarray:
        """Angular acceleration θ̈ per floor (rad/s²), ``(n_steps, n_floors)``."""
        return np.ascontiguousarray(self.acceleration[:, :, 2])

    @property
    def labels(self) -> List[str]:
        """The column names of :meth:`to_pandas` (those of the CLI's ``timeseries.csv``
        after ``t_s``), units in the suffix."""
        cols = ["agx_mps2", "agy_mps2"]
        for i in range(1, self.n_floors + 1):
            cols += [f"x{i}_m", f"y{i}_m", f"theta{i}_rad", f"ax{i}_mps2", f"ay{i}_mps2",
                     f"thetaddot{i}_radps2", f"corner{i}_mps2"]
        for p in (1, 2):
            cols += [f"current{p}_a", f"stroke{p}_m"]
        return cols

    def signal(self, label: str) -> np.ndarray:
        """One signal by its label (``t_s`` or any of :attr:`labels`), ``(n_steps,)``."""
        if label == "t_s":
            return self.time
        if label in ("agx_mps2", "agy_mps2"):
            return self.ground_accel[:, 0 if label == "agx_mps2" else 1]
        for i in range(self.n_floors):
            n = i + 1
            table = {f"x{n}_m": self.displacement[:, i, 0], f"y{n}_m": self.displacement[:, i, 1],
                     f"theta{n}_rad": self.displacement[:, i, 2],
                     f"ax{n}_mps2": self.acceleration[:, i, 0],
                     f"ay{n}_mps2": self.acceleration[:, i, 1],
                     f"thetaddot{n}_radps2": self.acceleration[:, i, 2],
                     f"corner{n}_mps2": self.corner_accel[:, i]}
            if label in table:
                return np.ascontiguousarray(table[label])
        for p in (0, 1):
            if label == f"current{p + 1}_a":
                return np.ascontiguousarray(self.current[:, p])
            if label == f"stroke{p + 1}_m":
                return np.ascontiguousarray(self.stroke[:, p])
        raise MreError(f"unknown signal {label!r}; known: t_s, {', '.join(self.labels)}")

    def to_pandas(self):
        """The time histories as a ``pandas.DataFrame`` indexed by ``t_s``, with the columns
        of the CLI's planar ``timeseries.csv`` (:attr:`labels`). Needs pandas."""
        pd = _require_pandas()
        cols = {name: self.signal(name) for name in self.labels}
        return pd.DataFrame(cols, index=pd.Index(self.time, name="t_s"))

    def plot(self, floors: Optional[Sequence[int]] = None,
             tlim: Optional[Tuple[float, float]] = None):
        """Time histories on five panels: both ground components (m/s²), the worst corner
        acceleration per floor (m/s²), the yaw θ per floor (mrad), and on the pads the pad
        currents (A) and strokes ``|u|`` (mm). Floors differ by colour and line style, pads
        by colour and style; a diverged run is marked. ``floors`` are 1-based (default all);
        ``tlim=(t0, t1)`` (s) shows only that window. Returns ``(fig, axes)``. Needs
        matplotlib; works headless (``MPLBACKEND=Agg``)."""
        isolated = bool(self.summary.get("pads"))
        fig, axes, floors, window = _plot_frame(self.n_floors, floors, tlim,
                                                5 if isolated else 3)
        t = self.time
        axes[0].plot(t, self.ground_accel[:, 0], color="0.2", lw=0.8, label="ground x")
        axes[0].plot(t, self.ground_accel[:, 1], color="0.6", lw=0.8, ls="--", label="ground y")
        axes[0].set_ylabel("ground accel.\n(m/s²)")
        for f in floors:
            style = _floor_style(f)
            axes[1].plot(t, self.corner_accel[:, f - 1], **style)
            axes[2].plot(t, 1e3 * self.displacement[:, f - 1, 2], **style)
        axes[1].set_ylabel("worst corner\naccel. (m/s²)")
        axes[2].set_ylabel("yaw θ\n(mrad)")
        if isolated:
            for p in (0, 1):
                style = dict(lw=0.8, color=_PAD_COLOURS[p], ls=_PAD_STYLES[p],
                             label=f"pad {p + 1}")
                axes[3].plot(t, self.current[:, p], **style)
                axes[4].plot(t, 1e3 * self.stroke[:, p], **style)
            axes[3].set_ylabel("pad current\n(A)")
            axes[4].set_ylabel("pad stroke |u|\n(mm)")
        title = f"{self.controller} — {self.summary.get('record', '')} (planar)"
        _finish_plot(fig, axes, title, self.diverged_at_s, window)
        return fig, axes

    def _rows(self) -> List[Tuple[str, str]]:
        s = self.summary
        rows = [("record", f"{s.get('record', '')} ({', '.join(s.get('components', []))})"),
                ("PGA (g)", f"{s.get('pga_g', float('nan')):.3f}"),
                ("duration (s)", f"{s.get('duration_s', float('nan')):.2f}"),
                ("peak corner accel. (m/s²)", f"{s.get('peak_corner_accel_mps2', 0.0):.3f}"),
                ("peak θ (mrad)", f"{1e3 * s.get('peak_theta_rad', 0.0):.4f}"),
                ("peak θ̈ (rad/s²)", f"{s.get('peak_theta_ddot_radps2', 0.0):.3f}")]
        for d in ("x", "y"):
            j = s.get(d, {})
            rows.append((f"{d}: peak / RMS accel. (m/s²)",
                         f"{j.get('peak_abs_accel_mps2', 0.0):.3f} / "
                         f"{j.get('rms_abs_accel_mps2', 0.0):.3f}"))
        for k, p in enumerate(s.get("pads", []) or []):
            rows.append((f"pad {k + 1}: peak |u| (mm), peak current (A), clamped steps",
                         f"{1e3 * p['peak_stroke_m']:.3f}, {p['peak_current_a']:.3f}, "
                         f"{p['clamped_steps']}"))
        if self.diverged_at_s is not None:
            rows.append(("DIVERGED at (s)", f"{self.diverged_at_s:.3f}"))
        return rows

    def _repr_html_(self) -> str:
        """A table of the planar indices and an inline figure of θ (top floor) for
        notebooks (plain HTML and SVG, escaped; no matplotlib needed)."""
        from ._views import html_table, page, svg_lines

        table = html_table(f"PlanarResult: {self.controller}", ["quantity", "value"],
                           self._rows())
        top = self.n_floors
        fig = svg_lines(f"yaw of floor {top}", [(f"θ{top}", self.time,
                                                 1e3 * self.displacement[:, top - 1, 2])],
                        "time (s)", "θ (mrad)")
        return page(table, fig)

    def __repr__(self) -> str:
        s = self.summary
        diverged = self._diverged_suffix()
        return (f"PlanarResult(controller={self.controller!r}, record={s.get('record')!r}, "
                f"pga_g={s.get('pga_g', 0.0):.4f}, n_steps={self.n_steps}, "
                f"n_floors={self.n_floors}, "
                f"peak_corner_accel_mps2={s.get('peak_corner_accel_mps2', 0.0):.4g}, "
                f"peak_theta_rad={s.get('peak_theta_rad', 0.0):.4g}{diverged})")


def simulate_planar(
    record: PairLike = None,
    controller: str = "passive",
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    *,
    pga_g: Optional[float] = None,
    tie_pads: bool = False,
    currents: Union[None, float, Sequence[float]] = None,
    swap: bool = False,
    eccentricity: Optional[Tuple[float, float]] = None,
    structure: Optional[Structure] = None,
    isolator: Optional[Isolator] = None,
    **settings: Any,
) -> PlanarResult:
    """Runs the cabinet in plan on its two pads under both ground components (DESIGN §14),
    through the Rust loop of ``mre-sim run --planar`` (same controllers, clamps, refusals,
    summary), and returns a :class:`PlanarResult`.

    Args:
        record: a record pair by station name (``"elcentro-pair"``, the default,
            ``"corralitos-pair"``, ``"sylmar-pair"``, ``"pacoima-pair"``), a single record's
            name or path (along x, the ground at rest along y), or a tuple
            ``(Record along x, Record along y)`` with the same time step.
        controller: ``"fixed-base"``, ``"passive"`` (constant ``currents``) or any name of
            :func:`controllers`: one instance per pad, each on its own pad's view of the
            motion, or with ``tie_pads=True`` one instance for both pads (at their midpoint).
        scale: factor on both components (–); or ``pga_g``: the PGA (g) of the larger
            component to scale to (not both).
        duration: seconds to simulate; default the whole pair.
        config: a TOML path or a dict of the same layout (the planar loop refuses what it
            would not apply: sensors, coil lag, faults, ``[plant]``).
        pga_g: target PGA of the larger component (g).
        tie_pads: one law for both pads (what one current for the device buys).
        currents: ``passive``'s pad currents (A): one number for both pads or two, pad 1
            (y = +0.35 m) first; default 0 A.
        swap: put the pair's second component along x.
        eccentricity: the centre of mass ``(e_x, e_y)`` (m) from the plan's geometric
            centre; default ``(0, 0.10)`` (DESIGN §14).
        structure, isolator: objects in place of the configuration's tables (the isolator is
            the whole device; each pad is half of it).
        **settings: ``dt``, ``ts``, ``stop_stroke_m`` (s, s, m) for the simulator; any other
            key goes to the controller's settings table.

    Raises :class:`MreError` for bad input (the message names the argument), ``TypeError``
    for a value of the wrong type, :class:`MreFileError` for an unreadable file. Warns
    (:class:`DivergedWarning`) when the run diverged.
    """
    config = _with_objects(config, structure, isolator)
    raw = _simulate_planar(controller, record, scale, pga_g, duration, config,
                           settings or None, tie_pads, currents, swap, eccentricity)
    summary = json.loads(raw.pop("summary_json"))
    raw["clamped_steps"] = list(raw["clamped_steps"])
    result = PlanarResult(controller=summary["controller"], summary=summary, **raw)
    _warn_if_diverged(result, summary)
    return result
