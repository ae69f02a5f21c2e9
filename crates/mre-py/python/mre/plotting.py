"""Optional pandas and matplotlib, and the labels of the figures (units by key suffix, floor colours and styles)."""

from __future__ import annotations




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
