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
        **settings: ``dt``, ``ts``, ``stop_stroke_m`` for the simulator, or settings of the
            controllers named in ``starts``.

    The bound starts from the best constant current, so its objective is never worse than
    that constant's. It needs the ideal loop (no sensor noise, coil dynamics or faults). The
    computation runs in Rust with the GIL released (threads can run several at once);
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
    )
    result = SimulationResult(summary=summary, schedule=schedule, **raw)
    _warn_if_diverged(result, summary)
    return result
