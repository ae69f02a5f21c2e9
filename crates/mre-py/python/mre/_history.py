"""What the two run results share (:class:`mre.SimulationResult` of a 1-D run,
:class:`mre.PlanarResult` of a planar one): the row and floor counts, the repr's
divergence suffix, and the frame of ``plot()`` (the checks of ``floors`` and
``tlim``, the stacked panels, the floors' line styles, the divergence mark, grid, legends
and title)."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._mre import MreError
from .plotting import _FLOOR_COLOURS, _FLOOR_STYLES, _require_pyplot


class _RunShape:
    """The counts of a run result whose ``time`` has one row per plant step and whose
    ``displacement`` has the floors along axis 1."""

    time: np.ndarray
    displacement: np.ndarray
    diverged_at_s: Optional[float]

    @property
    def n_steps(self) -> int:
        """Number of rows (plant steps, including t = 0)."""
        return int(self.time.shape[0])

    @property
    def n_floors(self) -> int:
        """Number of floors."""
        return int(self.displacement.shape[1])

    def _diverged_suffix(self) -> str:
        """``", DIVERGED at … s"`` for a diverged run's repr, else empty."""
        if self.diverged_at_s is None:
            return ""
        return f", DIVERGED at {self.diverged_at_s:.3f} s"


def _floor_style(f: int) -> Dict[str, Any]:
    """The line style of floor ``f`` (1-based) in every plot of a run."""
    return dict(lw=0.9, color=_FLOOR_COLOURS[(f - 1) % len(_FLOOR_COLOURS)],
                ls=_FLOOR_STYLES[(f - 1) % len(_FLOOR_STYLES)], label=f"floor {f}")


def _plot_frame(n_floors: int, floors: Optional[Sequence[int]],
                tlim: Optional[Tuple[float, float]], panels: int):
    """Checks ``floors`` (1-based, default all of ``n_floors``) and ``tlim`` (``(t0, t1)``
    in s, t0 < t1), then makes ``panels`` stacked axes sharing the time axis. Returns
    ``(fig, axes, floors, window)`` (``window``: ``(t0, t1)`` or None). Needs matplotlib."""
    plt = _require_pyplot()
    window = None
    if tlim is not None:
        t0, t1 = (float(v) for v in tlim)
        if not (np.isfinite(t0) and np.isfinite(t1) and t0 < t1):
            raise MreError(f"tlim {tlim!r}: expected (t0, t1) with t0 < t1, in seconds")
        window = (t0, t1)
    chosen: List[int] = list(floors) if floors is not None else list(range(1, n_floors + 1))
    for f in chosen:
        if not 1 <= f <= n_floors:
            raise MreError(f"floor {f} out of range 1..{n_floors}")
    fig, axes = plt.subplots(panels, 1, sharex=True, figsize=(9, 1.9 * panels + 0.6),
                             squeeze=False)
    return fig, axes[:, 0], chosen, window


def _finish_plot(fig, axes, title: str, diverged_at_s: Optional[float],
                 window: Optional[Tuple[float, float]]) -> None:
    """Marks a divergence (a red line on every panel and in the title, shown in red), puts
    grids, legends and the time label on, limits the time axis to ``window``."""
    if diverged_at_s is not None:
        title += f" — DIVERGED at {diverged_at_s:.3f} s"
        for ax in axes:
            ax.axvline(diverged_at_s, color="red", lw=1.2, ls=":", label="diverged")
    for ax in axes:
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.legend(loc="upper right", fontsize="small", ncol=4)
    axes[-1].set_xlabel("time (s)")
    if window is not None:
        axes[-1].set_xlim(*window)
    fig.suptitle(title, color="red" if diverged_at_s is not None else "black")
    fig.tight_layout()
