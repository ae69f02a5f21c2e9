"""The physical limit of the device on a record (DESIGN §12): :func:`bound`, the clairvoyant
current schedule (one current per control period, chosen with the whole record known),
replayed by the closed loop and returned as a :class:`SimulationResult` with its
:class:`Schedule` (Harvey, Gavin, Scruggs & Rinker 2014)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from ._mre import Isolator, MreError, Structure, _bound
from .results import SimulationResult
from .runs import ConfigLike, RecordLike, _warn_if_diverged, _with_objects

#: The objectives :func:`bound` minimises.
OBJECTIVES = ("j2", "j1", "mix")


@dataclass(frozen=True, eq=False)
class Schedule:
    """The clairvoyant current schedule of a :func:`bound`.

    Attributes:
        t: start of each control period (s), ``(n_periods,)``.
        commanded: the optimised current of each period (A), ``(n_periods,)``, in
            ``[0, i_max]``.
        applied: what the safety clamp let through (A), ``(n_periods,)``; ``<= commanded``.
        ts: control period (s).
        objective: ``"j2"``, ``"j1"`` or ``"mix"``.
        best_constant: the constant currents best for each index, ``{"j1": {...}, "j2":
            {...}}``, each with ``current_a`` (A), ``j1`` and ``j2`` (m/s²): the per-index
            references the bound is judged against.
        starts: what each start reached (``start``, ``objective_start``, ``objective``,
            ``j1``, ``j2`` (m/s²), ``iterations``, ``simulations``, ``pg_norm`` (A), ``stop``,
            ``wall_time_s``), in order.
        best_start: the name of the start kept.
        wall_time_s: wall time of the whole bound (s).
        settings: every setting the bound ran with (``objective``, ``rate_penalty``,
            ``starts``, ``max_iter``, ``max_time_s``, ``pg_tol_a``, ``coarse_blocks``,
            ``lbfgs_memory``, ``j1_scales``, ``j2_sharpness``, and ``weights`` for a mix), as
            the CLI's ``bound.json`` records them.
        convergence: every start's solver history, in the order of ``starts``: dicts with
            ``start`` and the arrays ``iteration`` (gradient evaluation, numbered over the
            start's stages), ``objective`` (smoothed, as minimised) and ``pg_norm`` (A).

    In a notebook it shows as a table of the starts, the schedule (commanded and applied) and
    every start's convergence (``_repr_html_``).
    """

    t: np.ndarray
    commanded: np.ndarray
    applied: np.ndarray
    ts: float
    objective: str
    best_constant: Dict[str, Dict[str, float]] = field(default_factory=dict)
    starts: List[Dict[str, Any]] = field(default_factory=list)
    best_start: str = ""
    wall_time_s: float = float("nan")
    settings: Dict[str, Any] = field(default_factory=dict)
    convergence: List[Dict[str, Any]] = field(default_factory=list)

    def __repr__(self) -> str:
        kept = next((r for r in self.starts if r.get("start") == self.best_start), None)
        reached = ""
        if kept is not None:
            reached = (f", J1 {self.ratio('j1', kept['j1']):.3f}× / J2 "
                       f"{self.ratio('j2', kept['j2']):.3f}× the best constants")
        return (f"Schedule(clairvoyant-{self.objective}, {len(self.commanded)} periods of "
                f"{self.ts:g} s, {len(self.starts)} start(s), kept {self.best_start!r}"
                f"{reached}, {self.wall_time_s:.1f} s)")

    def _repr_html_(self) -> str:
        from ._views import _num, html_table, page, svg_lines

        header = ["start", "objective: start", "reached", "J1 (m/s²)", "J1 × J1-best",
                  "J2 (m/s²)", "J2 × J2-best", "evaluations", "stop", "pg (A)", "time (s)"]
        rows = []
        for r in self.starts:
            name = str(r.get("start"))
            rows.append([f"{name} (kept)" if name == self.best_start else name, _num(r.get("objective_start")), _num(r.get("objective")),
                         _num(r.get("j1")), _num(self.ratio("j1", r["j1"]), 3),
                         _num(r.get("j2")), _num(self.ratio("j2", r["j2"]), 3),
                         str(r.get("simulations")), str(r.get("stop")), _num(r.get("pg_norm"), 2),
                         _num(r.get("wall_time_s"), 3)])
        refs = ", ".join(f"{k.upper()}-best {_num(v.get('current_a'), 3)} A "
                         f"({k.upper()} {_num(v.get(k))} m/s²)"
                         for k, v in sorted(self.best_constant.items()))
        table = html_table(f"clairvoyant-{self.objective}: every start (kept: {self.best_start};"
                           f" {refs})", header, rows)
        sched = svg_lines(f"clairvoyant-{self.objective}: current schedule",
                          [("commanded", self.t, self.commanded),
                           ("applied", self.t, self.applied)], "t (s)", "current (A)")
        parts = [table, sched]
        conv = [(c["start"], c["iteration"], c["objective"]) for c in self.convergence
                if len(c["iteration"]) > 0]
        if conv:
            parts.append(svg_lines("every start: smoothed objective", conv,
                                   "gradient evaluation", "objective"))
        return page(*parts)

    def ratio(self, index: str, value: float) -> float:
        """``value`` over the constant best for ``index`` (``"j1"`` or ``"j2"``)."""
        if index not in ("j1", "j2"):
            raise MreError(f"index must be 'j1' or 'j2', got {index!r}")
        return float(value) / self.best_constant[index][index]


def bound(
    record: RecordLike = None,
    objective: str = "j2",
    scale: Optional[float] = None,
    duration: Optional[float] = None,
    config: ConfigLike = None,
    *,
    weights: Optional[Sequence[float]] = None,
    rate_penalty: float = 0.0,
    max_time_s: float = 5.0,
    max_iter: int = 200,
    starts: Optional[Sequence[str]] = None,
    coarse_blocks: Optional[Sequence[int]] = None,
    lbfgs_memory: Optional[int] = None,
    structure: Optional[Structure] = None,
    isolator: Optional[Isolator] = None,
    **settings: Any,
) -> SimulationResult:
    """The physical limit on a record: the clairvoyant current schedule for ``objective``,
    replayed by the same closed loop, plant and safety clamp as :func:`mre.simulate`, as a
    :class:`SimulationResult` (controller ``clairvoyant-<objective>``) whose ``schedule`` is
    a :class:`Schedule`.

    Args:
        record, scale, duration, config, structure, isolator: as for :func:`mre.simulate`.
        objective: ``"j2"`` (RMS floor acceleration), ``"j1"`` (peak), or ``"mix"``
            (``a·J2/J2_ref + b·J1/J1_ref``, each over the constant current best for it).
        weights: ``(a, b)`` for ``"mix"`` (default ``(1, 1)``).
        rate_penalty: weight of the mean squared period-to-period change of the schedule
            (objective units per A²; 0: none).
        max_time_s: most wall time (s) per start and stage of the solver (small by default;
            the CLI ``mre-sim bound`` uses 20 s).
        max_iter: most solver iterations per start and stage.
        starts: starting schedules: ``"best-constant"`` (the default, alone) and/or
            controller names (their applied schedules).
        coarse_blocks: the coarse-to-fine levels of the first stage: control periods per
            block, each dividing the one before, ending in 1 (default ``[16, 4, 1]``;
            ``[1]``: the fine problem only), as ``mre-sim bound --coarse-blocks``.
        lbfgs_memory: the solver's L-BFGS memory (pairs, default 30).
        **settings: ``dt``, ``ts``, ``stop_stroke_m`` for the simulator, or settings of the
            controllers named in ``starts``.

    The bound starts from the best constant current, so its objective is never worse than
    that constant's. It needs the ideal loop (no sensor noise, coil slew limit or faults);
    with ``[coil] tau_s`` the schedule is the command and the coil follows it through its
    lag. The computation runs in Rust with the GIL released (threads can run several at once);
    Ctrl-C stops it. Raises ``TypeError`` naming the argument for a value of the wrong type,
    :class:`MreError` for a bad value (an unknown objective is named).
    """
    if not isinstance(objective, str):
        raise TypeError(
            f"objective must be a str ('j2', 'j1' or 'mix'), got {type(objective).__name__} "
            f"{objective!r}"
        )
    config = _with_objects(config, structure, isolator)
    raw = _bound(
        record,
        objective,
        scale,
        duration,
        config,
        settings or None,
        weights,
        rate_penalty,
        max_time_s,
        max_iter,
        starts,
        coarse_blocks,
        lbfgs_memory,
    )
    summary = json.loads(raw.pop("summary_json"))
    schedule = Schedule(
        t=raw.pop("schedule_t"),
        commanded=raw.pop("commanded"),
        applied=raw.pop("applied"),
        ts=float(raw.pop("ts")),
        objective=str(raw.pop("objective")),
        best_constant={"j1": raw.pop("best_j1"), "j2": raw.pop("best_j2")},
        starts=json.loads(raw.pop("starts_json")),
        best_start=str(raw.pop("best_start")),
        wall_time_s=float(raw.pop("bound_wall_time_s")),
        settings=json.loads(raw.pop("settings_json")),
        convergence=list(raw.pop("convergence")),
    )
    result = SimulationResult(summary=summary, schedule=schedule, **raw)
    _warn_if_diverged(result, summary)
    return result
