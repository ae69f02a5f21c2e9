//! SVG figures: a grid of panels, each a set of labelled line series (plotters, SVG backend).
//!
//! Text is written as SVG `<text>` elements and laid out by the viewer, so no font files are
//! needed (plotters' `ttf` feature stays off; its built-in width estimate places the labels).
//! Very long series are reduced to a share of [`MAX_POINTS_PER_PANEL`] points (at least
//! [`MIN_POINTS_PER_SERIES`]) by keeping the minimum and maximum of each bucket, so peaks survive. Non-finite points are skipped, and on
//! a log axis so are points ≤ 0.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Budget of points drawn per panel, shared by its series (min/max per bucket beyond it);
/// a panel is 640 px wide, so this is still several points per pixel column.
pub const MAX_POINTS_PER_PANEL: usize = 6000;
/// Each series keeps at least this many points however many share the panel.
pub const MIN_POINTS_PER_SERIES: usize = 1000;
/// Size of one panel (px).
pub const PANEL_SIZE: (u32, u32) = (640, 400);
/// Height of the figure title strip (px).
const TITLE_HEIGHT: u32 = 44;

/// One line: `y` against `x`, same length.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Abscissae.
    pub x: &'a [f64],
    /// Ordinates.
    pub y: &'a [f64],
}

/// One panel of a figure.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// Panel title.
    pub title: String,
    /// x-axis label, with its unit (e.g. `time (s)`).
    pub x_label: String,
    /// y-axis label, with its unit (e.g. `a1 (m/s²)`).
    pub y_label: String,
    /// The lines; a legend is drawn when there are two or more.
    pub series: Vec<Series<'a>>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
}

impl<'a> Panel<'a> {
    /// A panel over time: x axis `t (s)`, both axes linear.
    pub fn over_time(title: impl Into<String>, y_label: &str, series: Vec<Series<'a>>) -> Self {
        Self {
            title: title.into(),
            x_label: "t (s)".into(),
            y_label: y_label.into(),
            series,
            log_x: false,
            log_y: false,
        }
    }
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// No panels given.
    #[error("figure `{title}` has no panels")]
    NoPanels {
        /// Figure title.
        title: String,
    },
    /// Zero columns asked for.
    #[error("figure `{title}`: columns must be at least 1")]
    ZeroColumns {
        /// Figure title.
        title: String,
    },
    /// A panel without series.
    #[error("panel `{panel}` has no series")]
    NoSeries {
        /// Panel title.
        panel: String,
    },
    /// A series without points.
    #[error("panel `{panel}`, series `{series}`: no points")]
    EmptySeries {
        /// Panel title.
        panel: String,
        /// Series label.
        series: String,
    },
    /// x and y of different lengths.
    #[error("panel `{panel}`, series `{series}`: {x} x values but {y} y values")]
    LengthMismatch {
        /// Panel title.
        panel: String,
        /// Series label.
        series: String,
        /// Length of x.
        x: usize,
        /// Length of y.
        y: usize,
    },
    /// Every point was skipped (non-finite, or ≤ 0 on a log axis).
    #[error("panel `{panel}`: no drawable point (all non-finite, or ≤ 0 on a log axis)")]
    NothingToDraw {
        /// Panel title.
        panel: String,
    },
    /// plotters failed (e.g. the file could not be written).
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// Output path.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Line opacity: where series overlap, the one below still shows through.
const LINE_OPACITY: f64 = 0.85;

/// A corner of a panel for the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

impl Corner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
        }
    }
}

/// The legend corner covering the fewest points: each corner is a box of 35 % × 30 % of the
/// plot (in axis coordinates, log where the axis is), ties going to the upper right.
fn legend_corner(
    data: &[Vec<(f64, f64)>],
    x: (f64, f64),
    y: (f64, f64),
    log: (bool, bool),
) -> Corner {
    let unit = |v: f64, (lo, hi): (f64, f64), log: bool| {
        if log {
            (v / lo).ln() / (hi / lo).ln()
        } else {
            (v - lo) / (hi - lo)
        }
    };
    let mut count = [0usize; 4];
    for &(px, py) in data.iter().flatten() {
        let (u, w) = (unit(px, x, log.0), unit(py, y, log.1));
        let (right, left, top, bottom) = (u > 0.65, u < 0.35, w > 0.7, w < 0.3);
        count[0] += usize::from(right && top);
        count[1] += usize::from(left && top);
        count[2] += usize::from(right && bottom);
        count[3] += usize::from(left && bottom);
    }
    let corners = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ];
    let best = (0..4).min_by_key(|&i| count[i]).unwrap_or(0);
    corners[best]
}

/// Distinct line colours (Tableau 10).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of series `i` (cycles after ten).
pub fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

/// Reduces `pts` to at most about `max` points: the first and last point, and in between the
/// minimum and maximum y of each of `max / 2` buckets, in their original order.
pub fn downsample(pts: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let max = max.max(4);
    if pts.len() <= max {
        return pts.to_vec();
    }
    let buckets = (max - 2) / 2;
    let inner = &pts[1..pts.len() - 1];
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(pts[0]);
    for b in 0..buckets {
        let lo = b * inner.len() / buckets;
        let hi = ((b + 1) * inner.len() / buckets).max(lo + 1);
        let chunk = &inner[lo..hi.min(inner.len())];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let (a, b) = (imin.min(imax), imin.max(imax));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out.push(pts[pts.len() - 1]);
    out
}

/// The drawable points of each series of a panel, validated and downsampled.
fn prepare(panel: &Panel) -> Result<Vec<Vec<(f64, f64)>>, PlotError> {
    if panel.series.is_empty() {
        return Err(PlotError::NoSeries {
            panel: panel.title.clone(),
        });
    }
    let budget = (MAX_POINTS_PER_PANEL / panel.series.len()).max(MIN_POINTS_PER_SERIES);
    let mut all = Vec::with_capacity(panel.series.len());
    for s in &panel.series {
        if s.x.len() != s.y.len() {
            return Err(PlotError::LengthMismatch {
                panel: panel.title.clone(),
                series: s.label.into(),
                x: s.x.len(),
                y: s.y.len(),
            });
        }
        if s.x.is_empty() {
            return Err(PlotError::EmptySeries {
                panel: panel.title.clone(),
                series: s.label.into(),
            });
        }
        let ok = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(s.y)
                .filter(|(x, y)| ok(**x, panel.log_x) && ok(**y, panel.log_y))
                .map(|(x, y)| (*x, *y))
                .collect();
        all.push(downsample(&pts, budget));
    }
    if all.iter().all(Vec::is_empty) {
        return Err(PlotError::NothingToDraw {
            panel: panel.title.clone(),
        });
    }
    Ok(all)
}

/// An axis range covering `values`: linear ranges get `pad` of the span on each side, a
/// constant series a band of ±10 % of its value (±1 at zero); log ranges are widened by the
/// same fraction of their decades, and a constant one by a factor 2 each way.
fn axis_range(values: impl Iterator<Item = f64>, log: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if log {
        if hi <= lo * (1.0 + 1e-12) {
            return (lo / 2.0, hi * 2.0);
        }
        let f = (hi / lo).powf(pad);
        return (lo / f, hi * f);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()) || span == 0.0 {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    lo -= pad * span;
    hi += pad * span;
    (lo, hi)
}

/// Axis tick labels: short, in plain or scientific notation as the magnitude asks.
fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.into()
        }
    }
}

fn draw_err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.to_path_buf(),
        message: format!("{e:?}"),
    }
}

/// Draws one panel into `area` with the given coordinate specs.
fn draw_panel<DB, X, Y>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
    data: &[Vec<(f64, f64)>],
    x_spec: X,
    y_spec: Y,
    corner: Corner,
    path: &Path,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let err = draw_err(path);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x_spec, y_spec)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(244, 244, 244))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(&err)?;
    for (i, (s, pts)) in panel.series.iter().zip(data).enumerate() {
        let c = colour(i);
        let drawn = chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                c.mix(LINE_OPACITY).stroke_width(2),
            ))
            .map_err(&err)?;
        if panel.series.len() > 1 {
            drawn
                .label(s.label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        }
    }
    if panel.series.len() > 1 {
        chart
            .configure_series_labels()
            .position(corner.position())
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .map_err(&err)?;
    }
    Ok(())
}

/// Writes an SVG figure at `path`: `title` on top, then `panels` in a grid of `columns`
/// columns (row by row), each [`PANEL_SIZE`] pixels (the text of [`render_svg`]).
pub fn save_figure(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: usize,
) -> Result<(), PlotError> {
    let svg = render_figure(title, panels, columns, path)?;
    // Under a temporary name, renamed once whole (issue 21, class 11).
    // (The name of `atomic::temp_name`, not called: `atomic` depends on the error type,
    // which depends on this module.)
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{}.tmp", name.unwrap_or_default()));
    let written = std::fs::write(&tmp, svg).and_then(|()| std::fs::rename(&tmp, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        PlotError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    })
}

/// The SVG text of a figure (as [`save_figure`] writes it), for inlining into an HTML page.
pub fn render_svg(title: &str, panels: &[Panel], columns: usize) -> Result<String, PlotError> {
    render_figure(title, panels, columns, Path::new("<inline figure>"))
}

/// Draws the figure into a string; `path` only names it in errors.
fn render_figure(
    title: &str,
    panels: &[Panel],
    columns: usize,
    path: &Path,
) -> Result<String, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::NoPanels {
            title: title.into(),
        });
    }
    if columns == 0 {
        return Err(PlotError::ZeroColumns {
            title: title.into(),
        });
    }
    let data: Vec<Vec<Vec<(f64, f64)>>> = panels.iter().map(prepare).collect::<Result<_, _>>()?;
    let columns = columns.min(panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (
        PANEL_SIZE.0 * columns as u32,
        PANEL_SIZE.1 * rows as u32 + TITLE_HEIGHT,
    );
    let err = draw_err(path);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let body = root
            .titled(title, ("sans-serif", 26).into_font().style(FontStyle::Bold))
            .map_err(&err)?;
        let areas = body.split_evenly((rows, columns));
        for ((panel, pts), area) in panels.iter().zip(&data).zip(&areas) {
            let xs = || pts.iter().flatten().map(|p| p.0);
            let ys = || pts.iter().flatten().map(|p| p.1);
            let (x0, x1) = axis_range(xs(), panel.log_x, 0.0);
            let (y0, y1) = axis_range(ys(), panel.log_y, 0.05);
            let corner = legend_corner(pts, (x0, x1), (y0, y1), (panel.log_x, panel.log_y));
            match (panel.log_x, panel.log_y) {
                (false, false) => draw_panel::<_, RangedCoordf64, RangedCoordf64>(
                    area,
                    panel,
                    pts,
                    (x0..x1).into(),
                    (y0..y1).into(),
                    corner,
                    path,
                )?,
                (true, false) => draw_panel(
                    area,
                    panel,
                    pts,
                    (x0..x1).log_scale(),
                    RangedCoordf64::from(y0..y1),
                    corner,
                    path,
                )?,
                (false, true) => draw_panel(
                    area,
                    panel,
                    pts,
                    RangedCoordf64::from(x0..x1),
                    (y0..y1).log_scale(),
                    corner,
                    path,
                )?,
                (true, true) => draw_panel(
                    area,
                    panel,
                    pts,
                    (x0..x1).log_scale(),
                    (y0..y1).log_scale(),
                    corner,
                    path,
                )?,
            }
        }
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::resolve;
    use crate::spectrum::{smoothed_transmissibility, transmissibility};

    /// A scratch path for a test figure, in a directory of this test process and figure (so
    /// parallel runs from several worktrees do not collide, and one test removing its
    /// directory cannot pull it from under another). Set `MRE_KEEP_PLOTS=1` to keep the files
    /// for viewing; otherwise [`done`] removes them.
    fn out_path(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("mre-sim-plot-tests-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn done(path: &Path) {
        if std::env::var_os("MRE_KEEP_PLOTS").is_none() {
            let _ = std::fs::remove_file(path);
            if let Some(dir) = path.parent() {
                let _ = std::fs::remove_dir(dir); // only succeeds once empty
            }
        }
    }

    /// Checks that every tag of `svg` is closed in order (a small well-formedness check) and
    /// returns the tag names seen.
    fn check_tags(svg: &str) -> Vec<String> {
        let mut stack: Vec<String> = Vec::new();
        let mut seen = Vec::new();
        let mut rest = svg;
        while let Some(start) = rest.find('<') {
            let end = rest[start..].find('>').expect("unclosed '<'") + start;
            let tag = &rest[start + 1..end];
            rest = &rest[end + 1..];
            if tag.starts_with('?') || tag.starts_with('!') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().expect("closing tag without opening");
                assert_eq!(open, name.trim(), "mismatched tags");
            } else {
                let name: String = tag
                    .chars()
                    .take_while(|c| !c.is_whitespace() && *c != '/')
                    .collect();
                seen.push(name.clone());
                if !tag.ends_with('/') {
                    stack.push(name);
                }
            }
        }
        assert!(stack.is_empty(), "unclosed tags: {stack:?}");
        seen
    }

    /// Absolute acceleration of a linear SDOF (f_n, ζ) under `ag`, semi-implicit (test helper).
    fn sdof(ag: &[f64], dt: f64, f_n: f64, zeta: f64) -> Vec<f64> {
        let w = 2.0 * std::f64::consts::PI * f_n;
        let n_sub = 10;
        let h = dt / n_sub as f64;
        let (mut x, mut v) = (0.0, 0.0);
        let mut out = Vec::with_capacity(ag.len());
        for i in 0..ag.len() {
            out.push(-2.0 * zeta * w * v - w * w * x);
            let g0 = ag[i];
            let g1 = *ag.get(i + 1).unwrap_or(&0.0);
            for j in 0..n_sub {
                let g = g0 + (g1 - g0) * (j as f64 + 0.5) / n_sub as f64;
                v += h * (-2.0 * zeta * w * v - w * w * x - g);
                x += h * v;
            }
        }
        out
    }

    #[test]
    fn writes_a_readable_el_centro_figure() {
        let gm = resolve("elcentro").unwrap();
        let t: Vec<f64> = (0..gm.len()).map(|i| gm.time(i)).collect();
        let a = sdof(&gm.accel, gm.dt, 4.0, 0.05);
        let raw = transmissibility(&gm.accel, &a, gm.dt).unwrap();
        let smooth = smoothed_transmissibility(&gm.accel, &a, gm.dt, 24).unwrap();
        let current = vec![0.0; gm.len()];
        let panels = [
            Panel {
                title: "Floor 1 absolute acceleration".into(),
                x_label: "time (s)".into(),
                y_label: "acceleration (m/s²)".into(),
                series: vec![
                    Series {
                        label: "ground a_g",
                        x: &t,
                        y: &gm.accel,
                    },
                    Series {
                        label: "SDOF 4 Hz, ζ = 5 %",
                        x: &t,
                        y: &a,
                    },
                ],
                log_x: false,
                log_y: false,
            },
            Panel {
                title: "Transmissibility |A1| / |Ag|".into(),
                x_label: "frequency (Hz)".into(),
                y_label: "ratio (-)".into(),
                series: vec![
                    Series {
                        label: "raw",
                        x: &raw.freq_hz,
                        y: &raw.ratio,
                    },
                    Series {
                        label: "1/24-decade bands",
                        x: &smooth.freq_hz,
                        y: &smooth.ratio,
                    },
                ],
                log_x: true,
                log_y: true,
            },
            Panel {
                title: "Current (constant)".into(),
                x_label: "time (s)".into(),
                y_label: "current (A)".into(),
                series: vec![Series {
                    label: "I",
                    x: &t,
                    y: &current,
                }],
                log_x: false,
                log_y: false,
            },
        ];
        let path = out_path("elcentro_demo.svg");
        save_figure(&path, "El Centro 1940 N-S & <demo>", &panels, 2).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
        assert!(svg.trim_end().ends_with("</svg>"));
        let tags = check_tags(&svg);
        assert!(tags.iter().any(|t| t == "text") && tags.iter().any(|t| t == "polyline"));
        for text in [
            "El Centro 1940 N-S &amp; &lt;demo&gt;",
            "Floor 1 absolute acceleration",
            "Transmissibility |A1| / |Ag|",
            "time (s)",
            "acceleration (m/s²)",
            "frequency (Hz)",
            "ground a_g",
            "SDOF 4 Hz, ζ = 5 %",
            "1/24-decade bands",
        ] {
            assert!(svg.contains(text), "missing `{text}`");
        }
        // A single series has no legend.
        assert!(!svg.contains(">\nI\n<"), "legend drawn for a single series");
        done(&path);
    }

    #[test]
    fn long_series_are_downsampled_keeping_peaks() {
        let n = 53_720;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (7.0 * t).sin()).collect();
        y[12_345] = 9.0;
        y[40_001] = -7.5;
        let pts: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
        let d = downsample(&pts, 4000);
        assert!(d.len() <= 4000 && d.len() > 2000);
        assert!(d.contains(&pts[12_345]) && d.contains(&pts[40_001]));
        assert_eq!((d[0], d[d.len() - 1]), (pts[0], pts[n - 1]));
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "order kept");
        // In the SVG, the polyline holds the reduced point count.
        let panel = Panel {
            title: "long".into(),
            x_label: "t (s)".into(),
            y_label: "y (-)".into(),
            series: vec![Series {
                label: "y",
                x: &x,
                y: &y,
            }],
            log_x: false,
            log_y: false,
        };
        let path = out_path("long.svg");
        save_figure(&path, "long", &[panel], 1).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        // The longest polyline is the series (the axes are short polylines too).
        let count = svg
            .split("points=\"")
            .skip(1)
            .map(|p| p.split('"').next().unwrap_or("").split_whitespace().count())
            .max()
            .unwrap();
        assert!(
            count > MAX_POINTS_PER_PANEL / 2 && count <= MAX_POINTS_PER_PANEL,
            "{count} points"
        );
        done(&path);
    }

    #[test]
    fn legend_goes_to_the_emptiest_corner() {
        // A rising line fills the lower left and upper right corners.
        let rising: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, i as f64)).collect();
        let c = legend_corner(&[rising], (0.0, 99.0), (0.0, 99.0), (false, false));
        assert!(matches!(c, Corner::UpperLeft | Corner::LowerRight), "{c:?}");
        // A decaying spectrum on log axes leaves the upper right free.
        let decay: Vec<(f64, f64)> = (1..100).map(|i| (i as f64, 100.0 / i as f64)).collect();
        let c = legend_corner(&[decay], (1.0, 99.0), (1.0, 100.0), (true, true));
        assert_eq!(c, Corner::UpperRight);
        // A falling line leaves the upper right and lower left free.
        let fall: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, 99.0 - i as f64)).collect();
        let c = legend_corner(&[fall], (0.0, 99.0), (0.0, 99.0), (false, false));
        assert!(matches!(c, Corner::UpperRight | Corner::LowerLeft), "{c:?}");
    }

    #[test]
    fn log_axes_skip_non_positive_points() {
        let x = [0.0, 1.0, 2.0, 5.0, 10.0];
        let y = [1.0, -2.0, 0.5, 0.0, 3.0];
        let panel = Panel {
            title: "log".into(),
            x_label: "f (Hz)".into(),
            y_label: "r (-)".into(),
            series: vec![Series {
                label: "r",
                x: &x,
                y: &y,
            }],
            log_x: true,
            log_y: true,
        };
        let path = out_path("log.svg");
        save_figure(&path, "log axes", std::slice::from_ref(&panel), 1).unwrap();
        check_tags(&std::fs::read_to_string(&path).unwrap());
        // Only non-positive values: an error, not a panic.
        let neg = [-1.0, -2.0, 0.0, -0.5, -3.0];
        let panel = Panel {
            series: vec![Series {
                label: "r",
                x: &x,
                y: &neg,
            }],
            ..panel
        };
        let e = save_figure(&path, "log axes", &[panel], 1).unwrap_err();
        assert!(matches!(e, PlotError::NothingToDraw { .. }), "{e:?}");
        done(&path);
    }

    #[test]
    fn constant_and_non_finite_series_are_handled() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let c = [2.5; 4];
        let z = [0.0; 4];
        let nan = [1.0, f64::NAN, f64::INFINITY, 2.0];
        let panel = Panel {
            title: "const".into(),
            x_label: "t (s)".into(),
            y_label: "y (-)".into(),
            series: vec![
                Series {
                    label: "c",
                    x: &x,
                    y: &c,
                },
                Series {
                    label: "z",
                    x: &x,
                    y: &z,
                },
                Series {
                    label: "nan",
                    x: &x,
                    y: &nan,
                },
            ],
            log_x: false,
            log_y: false,
        };
        let path = out_path("const.svg");
        save_figure(&path, "constant", &[panel], 1).unwrap();
        check_tags(&std::fs::read_to_string(&path).unwrap());
        done(&path);
        assert_eq!(
            axis_range([2.5, 2.5].into_iter(), false, 0.05),
            (2.25, 2.75)
        );
        assert_eq!(axis_range([0.0, 0.0].into_iter(), false, 0.05), (-1.0, 1.0));
        assert_eq!(axis_range([3.0].into_iter(), true, 0.05), (1.5, 6.0));
    }

    #[test]
    fn bad_figures_are_errors() {
        let path = out_path("bad.svg");
        let panel = |series: Vec<Series<'static>>| Panel {
            title: "p".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            series,
            log_x: false,
            log_y: false,
        };
        let empty: &'static [f64] = &[];
        let e = save_figure(
            &path,
            "t",
            &[panel(vec![Series {
                label: "e",
                x: empty,
                y: empty,
            }])],
            1,
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::EmptySeries { .. }), "{e:?}");
        assert!(e.to_string().contains("series `e`"));
        let e = save_figure(&path, "t", &[panel(vec![])], 1).unwrap_err();
        assert!(matches!(e, PlotError::NoSeries { .. }));
        let e = save_figure(&path, "t", &[], 1).unwrap_err();
        assert!(matches!(e, PlotError::NoPanels { .. }));
        let short: &'static [f64] = &[1.0];
        let e = save_figure(
            &path,
            "t",
            &[panel(vec![Series {
                label: "m",
                x: &[0.0, 1.0],
                y: short,
            }])],
            1,
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::LengthMismatch { x: 2, y: 1, .. }));
        let ok = panel(vec![Series {
            label: "m",
            x: &[0.0, 1.0],
            y: &[0.0, 1.0],
        }]);
        assert!(matches!(
            save_figure(&path, "t", std::slice::from_ref(&ok), 0),
            Err(PlotError::ZeroColumns { .. })
        ));
        let e = save_figure(Path::new("/nonexistent-dir/x/fig.svg"), "t", &[ok], 1).unwrap_err();
        assert!(matches!(e, PlotError::Draw { .. }), "{e:?}");
        assert!(e.to_string().contains("/nonexistent-dir/x/fig.svg"));
    }
}
