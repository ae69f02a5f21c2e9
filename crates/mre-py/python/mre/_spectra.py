"""Floor response spectra of a run (:meth:`SimulationResult.floor_spectra`): the
pseudo-acceleration spectrum of each floor's absolute acceleration, computed in Rust by the
code behind ``floor_spectra.csv`` (``mre_sim::floor_spectrum``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, List, Optional, Sequence

import numpy as np

from ._mre import _floor_spectra
from .plotting import _require_pandas


@dataclass(frozen=True, eq=False)
class FloorSpectra:
    """Floor response spectra of one run.

    Attributes:
        periods_s: equipment periods T (s), ``(n_periods,)``.
        zeta: damping ratio of the equipment oscillator (–).
        ground_psa_mps2: pseudo-acceleration of the ground as run (m/s²), ``(n_periods,)``.
        floor_psa_mps2: pseudo-acceleration per floor (m/s²), ``(n_periods, n_floors)``,
            column ``i`` is floor ``i + 1``.
    """

    periods_s: np.ndarray
    zeta: float
    ground_psa_mps2: np.ndarray
    floor_psa_mps2: np.ndarray

    @property
    def columns(self) -> List[str]:
        """The column names of ``floor_spectra.csv``."""
        n = self.floor_psa_mps2.shape[1]
        return ["period_s", "ground_psa_mps2"] + [f"floor{i + 1}_psa_mps2" for i in range(n)]

    def to_array(self) -> np.ndarray:
        """The table of ``floor_spectra.csv`` as one array, ``(n_periods, 2 + n_floors)``."""
        return np.column_stack([self.periods_s, self.ground_psa_mps2, self.floor_psa_mps2])

    def to_pandas(self):
        """The table as a ``pandas.DataFrame`` indexed by ``period_s``. Needs pandas."""
        pd = _require_pandas()
        df = pd.DataFrame(self.to_array(), columns=self.columns)
        return df.set_index("period_s")

    def peak(self, floor: int) -> tuple:
        """``(psa, period)``: the largest pseudo-acceleration (m/s²) of floor ``floor``
        (1-based) and the period (s) where it occurs."""
        col = self.floor_psa_mps2[:, floor - 1]
        k = int(np.nanargmax(col))
        return float(col[k]), float(self.periods_s[k])

    def __repr__(self) -> str:
        n = self.floor_psa_mps2.shape[1]
        peaks = ", ".join("floor {} {:.3g} m/s² at {:.3g} s".format(i + 1, *self.peak(i + 1))
                          for i in range(n))
        return (f"FloorSpectra({len(self.periods_s)} periods {self.periods_s[0]:.3g}–"
                f"{self.periods_s[-1]:.3g} s, zeta={self.zeta}; peaks: {peaks})")

    def _repr_html_(self) -> str:
        from ._views import page, svg_lines

        lines: List[Any] = [("ground", self.periods_s, self.ground_psa_mps2)]
        lines += [(f"floor {i + 1}", self.periods_s, self.floor_psa_mps2[:, i])
                  for i in range(self.floor_psa_mps2.shape[1])]
        return page(svg_lines(f"Floor response spectra, {self.zeta * 100:.0f} % damping", lines,
                              "equipment period T (s, log)", "PSA (m/s²)", log_x=True))


def floor_spectra(result: Any, periods: Optional[Sequence[float]] = None,
                  zeta: Optional[float] = None) -> FloorSpectra:
    """The floor response spectra of ``result`` (a :class:`mre.SimulationResult`; see its
    ``floor_spectra``)."""
    raw = _floor_spectra(result.time, result.ground_accel, result.acceleration,
                         None if periods is None else list(periods), zeta)
    return FloorSpectra(periods_s=raw["periods_s"], zeta=float(raw["zeta"]),
                        ground_psa_mps2=raw["ground_psa_mps2"],
                        floor_psa_mps2=raw["floor_psa_mps2"])
