"""Notebook views (issue 23): compact text reprs and ``_repr_html_`` pages (a small table and
an inline SVG figure, no script, no network) for comparisons, sweeps, records and
identifications. Plain Python and numpy: no matplotlib needed to display a result.
"""

from __future__ import annotations

import html
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

#: Width and height (px) of the inline figures.
FIG_W, FIG_H = 420, 150
#: Most points drawn per line of an inline figure (a min/max envelope beyond that).
MAX_POINTS = 800
_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b")


def _esc(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _num(x: Any, digits: int = 4) -> str:
    """A number for a table cell (``–`` for None / NaN)."""
    if x is None:
        return "–"
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(v):
        return "–"
    return f"{v:.{digits}g}"


def html_table(caption: str, header: Sequence[str], rows: Sequence[Sequence[Any]],
               flagged: Optional[Sequence[bool]] = None) -> str:
    """A plain HTML table (escaped); ``flagged`` rows are tinted red."""
    out = [f"<table class='mre'><caption style='text-align:left;font-weight:600'>"
           f"{_esc(caption)}</caption><thead><tr>"]
    out += [f"<th>{_esc(h)}</th>" for h in header]
    out.append("</tr></thead><tbody>")
    for k, row in enumerate(rows):
        bad = bool(flagged[k]) if flagged is not None else False
        out.append("<tr style='background:#fde2e0'>" if bad else "<tr>")
        for j, c in enumerate(row):
            tag = "th" if j == 0 else "td"
            out.append(f"<{tag} style='text-align:{'left' if j == 0 else 'right'}'>"
                       f"{_esc(c)}</{tag}>")
        out.append("</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _svg_open(title: str, w: int = FIG_W, h: int = FIG_H) -> List[str]:
    return [f"<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' "
            f"viewBox='0 0 {w} {h}' role='img' class='mre-fig'><title>{_esc(title)}</title>"
            f"<rect width='{w}' height='{h}' fill='white' stroke='#ddd'/>"
            f"<text x='{w / 2:.0f}' y='13' font-size='11' text-anchor='middle' "
            f"font-family='sans-serif'>{_esc(title)}</text>"]


def svg_bars(title: str, labels: Sequence[str], series: Sequence[Tuple[str, Sequence[float]]],
             unit: str) -> str:
    """Horizontal grouped bars: one group per label, one bar per series; the value axis in
    ``unit``. Non-finite values are left out (a gap)."""
    n, m = len(labels), max(1, len(series))
    h = max(FIG_H, 34 + n * (6 + 9 * m) + 26)
    left, right, top, bottom = 120, 16, 22, 30
    vals = [float(v) for _, vs in series for v in vs if v is not None and math.isfinite(float(v))]
    vmax = max(vals) if vals else 1.0
    vmax = vmax if vmax > 0 else 1.0
    width = FIG_W - left - right
    group = (h - top - bottom) / max(1, n)
    out = _svg_open(title, FIG_W, h)
    for k, lab in enumerate(labels):
        y0 = top + k * group
        out.append(f"<text x='{left - 4}' y='{y0 + group / 2 + 4:.1f}' font-size='10' "
                   f"text-anchor='end' font-family='sans-serif'>{_esc(lab)}</text>")
        for j, (_, vs) in enumerate(series):
            v = vs[k]
            if v is None or not math.isfinite(float(v)):
                continue
            bh = (group - 4) / m
            out.append(f"<rect x='{left}' y='{y0 + 2 + j * bh:.1f}' "
                       f"width='{max(0.5, width * float(v) / vmax):.1f}' height='{bh:.1f}' "
                       f"fill='{_COLOURS[j % len(_COLOURS)]}'><title>{_esc(lab)}: "
                       f"{_num(v)} {_esc(unit)}</title></rect>")
    yb = h - bottom
    out.append(f"<line x1='{left}' y1='{yb}' x2='{left + width}' y2='{yb}' stroke='#333'/>")
    for f in (0.0, 0.5, 1.0):
        x = left + f * width
        out.append(f"<text x='{x:.1f}' y='{yb + 12}' font-size='9' text-anchor='middle' "
                   f"font-family='sans-serif'>{_num(f * vmax, 3)}</text>")
    x = left
    for j, (name, _) in enumerate(series):
        out.append(f"<rect x='{x}' y='{h - 12}' width='8' height='8' "
                   f"fill='{_COLOURS[j % len(_COLOURS)]}'/><text x='{x + 11}' y='{h - 4}' "
                   f"font-size='10' font-family='sans-serif'>{_esc(name)}</text>")
        x += 14 + 7 * len(name)
    out.append(f"<text x='{left + width}' y='{h - 4}' font-size='10' text-anchor='end' "
               f"font-family='sans-serif'>{_esc(unit)}</text>")
    out.append("</svg>")
    return "".join(out)


def _envelope(x: np.ndarray, y: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """At most :data:`MAX_POINTS` points: the min and max of each bucket, in time order."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size <= MAX_POINTS:
        return x, y
    buckets = np.array_split(np.arange(x.size), MAX_POINTS // 2)
    xs, ys = [], []
    for b in buckets:
        i, j = b[np.argmin(y[b])], b[np.argmax(y[b])]
        for k in sorted((i, j)):
            xs.append(x[k])
            ys.append(y[k])
    return np.asarray(xs), np.asarray(ys)


def svg_lines(title: str, lines: Sequence[Tuple[str, np.ndarray, np.ndarray]],
              x_label: str, y_label: str, log_x: bool = False) -> str:
    """Lines ``(label, x, y)`` on one pair of axes, with the axis labels (units in them)."""
    left, right, top, bottom = 46, 10, 20, 30
    w, h = FIG_W - left - right, FIG_H - top - bottom
    pts = []
    for name, x, y in lines:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if log_x:
            keep = x > 0
            x, y = np.log10(x[keep]), y[keep]
        pts.append((name,) + _envelope(x, y))
    allx = np.concatenate([p[1] for p in pts]) if pts else np.zeros(0)
    ally = np.concatenate([p[2] for p in pts]) if pts else np.zeros(0)
    out = _svg_open(title)
    if allx.size == 0:
        out.append("</svg>")
        return "".join(out)
    x0, x1 = float(allx.min()), float(allx.max())
    y0, y1 = float(min(ally.min(), 0.0)), float(max(ally.max(), 0.0))
    x1 = x1 if x1 > x0 else x0 + 1.0
    y1 = y1 if y1 > y0 else y0 + 1.0

    def px(v: float) -> float:
        return left + (v - x0) / (x1 - x0) * w

    def py(v: float) -> float:
        return top + h - (v - y0) / (y1 - y0) * h

    out.append(f"<rect x='{left}' y='{top}' width='{w}' height='{h}' fill='none' "
               f"stroke='#999'/>")
    if y0 < 0 < y1:
        out.append(f"<line x1='{left}' y1='{py(0):.1f}' x2='{left + w}' y2='{py(0):.1f}' "
                   f"stroke='#ccc'/>")
    for j, (name, x, y) in enumerate(pts):
        if x.size == 0:
            continue
        coords = " ".join(f"{px(a):.1f},{py(b):.1f}" for a, b in zip(x, y))
        out.append(f"<polyline fill='none' stroke-width='1' stroke='{_COLOURS[j % len(_COLOURS)]}'"
                   f" points='{coords}'><title>{_esc(name)}</title></polyline>")
    fmt = (lambda v: _num(10 ** v, 2)) if log_x else (lambda v: _num(v, 3))
    for v in (x0, 0.5 * (x0 + x1), x1):
        out.append(f"<text x='{px(v):.1f}' y='{top + h + 11}' font-size='9' "
                   f"text-anchor='middle' font-family='sans-serif'>{fmt(v)}</text>")
    for v in (y0, y1):
        out.append(f"<text x='{left - 3}' y='{py(v) + 3:.1f}' font-size='9' text-anchor='end' "
                   f"font-family='sans-serif'>{_num(v, 3)}</text>")
    out.append(f"<text x='{left + w / 2:.1f}' y='{FIG_H - 4}' font-size='10' "
               f"text-anchor='middle' font-family='sans-serif'>{_esc(x_label)}</text>")
    out.append(f"<text x='10' y='{top + h / 2:.1f}' font-size='10' text-anchor='middle' "
               f"font-family='sans-serif' transform='rotate(-90 10 {top + h / 2:.1f})'>"
               f"{_esc(y_label)}</text>")
    if len(pts) > 1:
        leg = "  ".join(f"{p[0]}" for p in pts)
        out.append(f"<text x='{left + 4}' y='{top + 10}' font-size='9' "
                   f"font-family='sans-serif'>{_esc(leg)}</text>")
    out.append("</svg>")
    return "".join(out)


def page(*parts: str) -> str:
    """The parts side by side where there is room (a notebook cell's HTML)."""
    return ("<div style='display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start'>"
            + "".join(f"<div>{p}</div>" for p in parts) + "</div>")


# ---- comparisons ------------------------------------------------------------------------


def _peak(s: Dict[str, Any], key: str) -> float:
    v = s.get(key)
    if isinstance(v, list) and v:
        return float(max(v))
    return float("nan") if v is None else float(v)


def comparison_rows(cmp: Dict[str, Dict[str, Any]]) -> List[List[str]]:
    """One row per configuration: J1 (peak floor acceleration, max over floors, m/s²), J2
    (RMS, max over floors, m/s²), peak stroke (mm), peak current (A), diverged at (s)."""
    rows = []
    for name, s in cmp.items():
        stroke = s.get("peak_isolator_stroke_m")
        rows.append([name, _num(_peak(s, "peak_abs_accel_mps2")),
                     _num(_peak(s, "rms_abs_accel_mps2")),
                     _num(None if stroke is None else 1e3 * stroke),
                     _num(s.get("peak_current_a")), _num(s.get("diverged_at_s"))])
    return rows


COMPARISON_HEADER = ["configuration", "J1 peak a (m/s²)", "J2 RMS a (m/s²)",
                     "peak stroke (mm)", "peak current (A)", "diverged at (s)"]


def _record_of(cmp: Dict[str, Dict[str, Any]]) -> str:
    first = next(iter(cmp.values()), {})
    return f"{first.get('record', '?')} ×{_num(first.get('scale'), 3)}"


def comparison_html(cmp: Dict[str, Dict[str, Any]]) -> str:
    """A comparison in a notebook: the table and J1/J2 bars per configuration."""
    names = list(cmp)
    rows = comparison_rows(cmp)
    flagged = [cmp[n].get("diverged_at_s") is not None for n in names]
    table = html_table(f"Comparison: {len(names)} runs on {_record_of(cmp)}",
                       COMPARISON_HEADER, rows, flagged)
    fig = svg_bars("J1 and J2 per configuration", names,
                   [("J1 peak", [_peak(cmp[n], "peak_abs_accel_mps2") for n in names]),
                    ("J2 RMS", [_peak(cmp[n], "rms_abs_accel_mps2") for n in names])],
                   "m/s²")
    return page(table, fig)


def comparison_repr(cmp: Dict[str, Dict[str, Any]]) -> str:
    """A few lines: the record, then one line per run with J1 and J2 (m/s²)."""
    lines = [f"Comparison({len(cmp)} runs on {_record_of(cmp)}; J1 peak / J2 RMS floor accel. "
             f"m/s²)"]
    for name, s in cmp.items():
        d = s.get("diverged_at_s")
        lines.append(f"  {name:<22} J1 {_num(_peak(s, 'peak_abs_accel_mps2'))}  "
                     f"J2 {_num(_peak(s, 'rms_abs_accel_mps2'))}"
                     + (f"  DIVERGED at {d:.3f} s" if d is not None else ""))
    return "\n".join(lines)


# ---- identification ---------------------------------------------------------------------


def identification_repr(ident: Dict[str, Any], names: Sequence[str]) -> str:
    """The eight parameters with their standard errors and the fit's headline numbers."""
    se = ident.get("std_error") or {}
    parts = []
    for k in names:
        if k in ident:
            e = se.get(k) if isinstance(se, dict) else None
            parts.append(f"{k}={_num(ident[k])}" + (f"±{_num(e, 2)}" if e is not None else ""))
    rep = ident.get("report") or {}
    head = []
    if isinstance(rep, dict):
        for k, v in rep.items():
            if isinstance(v, (int, float, str)) and len(head) < 5:
                head.append(f"{k}={_num(v) if isinstance(v, float) else v}")
    lines = ["Identification(" + ", ".join(parts[:4]) + ","]
    lines.append("  " + ", ".join(parts[4:]) + ("," if head else ")"))
    if head:
        lines.append("  report: " + ", ".join(head) + ")")
    return "\n".join(lines)


# ---- records ----------------------------------------------------------------------------


def record_html(rec: Any) -> str:
    """A record in a notebook: name, source, dt, duration, PGA and its acceleration."""
    rows = [["name", rec.name], ["source", rec.source], ["dt (s)", _num(rec.dt)],
            ["samples", str(len(rec))], ["duration (s)", _num(rec.duration)],
            ["PGA (g)", _num(rec.pga_g)], ["PGA (m/s²)", _num(rec.pga)]]
    table = html_table(f"Record: {rec.name}", ["", ""], rows)
    fig = svg_lines(f"{rec.name}: ground acceleration", [("ground", rec.time, rec.accel)],
                    "t (s)", "a_g (m/s²)")
    return page(table, fig)


# ---- sweeps -----------------------------------------------------------------------------


def _index_column(df: Any, prefix: str) -> Optional[str]:
    return next((c for c in df.columns if str(c).startswith(prefix)), None)


def sweep_summary(df: Any) -> Tuple[List[str], List[List[str]], List[bool]]:
    """Per configuration: runs, median and worst J1 and J2 (m/s²), diverged runs."""
    j1, j2 = _index_column(df, "J1_"), _index_column(df, "J2_")
    header = ["configuration", "runs", "median J1 (m/s²)", "worst J1 (m/s²)",
              "median J2 (m/s²)", "worst J2 (m/s²)", "diverged"]
    rows, flagged = [], []
    for conf in dict.fromkeys(df["configuration"]):
        sub = df[df["configuration"] == conf]
        div = int(np.isfinite(sub["diverged_at_s"].to_numpy(dtype=float)).sum())
        cells = [str(conf), str(len(sub))]
        for c in (j1, j2):
            v = sub[c].to_numpy(dtype=float) if c is not None else np.array([np.nan])
            cells += [_num(np.nanmedian(v) if np.isfinite(v).any() else np.nan),
                      _num(np.nanmax(v) if np.isfinite(v).any() else np.nan)]
        cells.append(str(div))
        rows.append(cells)
        flagged.append(div > 0)
    return header, rows, flagged


def sweep_html(df: Any) -> str:
    """A sweep in a notebook: the per-configuration summary, median J1/J2 bars, and the
    first rows of the table (pandas' own view)."""
    header, rows, flagged = sweep_summary(df)
    records = list(dict.fromkeys(df["record"])) if "record" in df else []
    table = html_table(f"Sweep: {len(df)} runs, {len(records)} record(s)", header, rows,
                       flagged)

    def med(k: int) -> List[float]:
        return [float(r[k]) if r[k] != "–" else float("nan") for r in rows]

    fig = svg_bars("median J1 and J2 per configuration", [r[0] for r in rows],
                   [("J1", med(2)), ("J2", med(4))], "m/s²")
    import pandas as pd

    head = pd.DataFrame(df.drop(columns=["result"], errors="ignore")).head(10).to_html(
        max_cols=12, float_format=lambda v: f"{v:.4g}")
    return page(table, fig) + f"<details><summary>first rows</summary>{head}</details>"


def sweep_frame_class() -> type:
    """``SweepFrame``: a ``pandas.DataFrame`` (what :func:`mre.sweep` returns) whose notebook
    view leads with the per-configuration summary and a figure; derived frames (a
    selection, a groupby result) are plain DataFrames. Created on first use (pandas is an
    optional dependency)."""
    global _SWEEP_FRAME
    if _SWEEP_FRAME is None:
        import pandas as pd

        class SweepFrame(pd.DataFrame):
            """The table of :func:`mre.sweep`: one row per run (a pandas DataFrame)."""

            @property
            def _constructor(self):  # type: ignore[override]
                return pd.DataFrame

            def _repr_html_(self) -> str:  # type: ignore[override]
                return sweep_html(self)

            def __reduce__(self):
                # Pickled (Dask, multiprocessing) as the plain DataFrame it is.
                return pd.DataFrame(self).__reduce__()

        SweepFrame.__module__ = "mre._sweep"
        _SWEEP_FRAME = SweepFrame
    return _SWEEP_FRAME


_SWEEP_FRAME: Optional[type] = None
