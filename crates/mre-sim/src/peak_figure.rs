//! The peak-window figure of issue 26 ("Must show"): on one record, over a window around its
//! worst floor-1 acceleration, the isolator stroke, the isolator force, the applied current and
//! the floor-1 absolute acceleration of several runs (mpc-nn before and after the current
//! floor, nmpc, the clairvoyant J1 schedule), four panels stacked over one time axis, and the
//! plotted samples as a CSV.
//!
//! [`WindowRun::of_trace`] cuts what the figure needs out of any run; [`write_figure`] draws it
//! with the project's plotting ([`crate::plots`]); [`write_csv`] writes the same samples with
//! the column names of `timeseries.csv`, so they can be checked against `run`'s files.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::plots::{save_figure, Panel, Series};
use crate::sim::Trace;

/// Half-width (s) of the default window around the peak.
pub const DEFAULT_HALF_WINDOW_S: f64 = 0.75;

/// The header of the CSV: the run's key, then `timeseries.csv`'s names of the columns drawn.
pub const CSV_HEADER: &str = "run,t_s,x1_m,f_isolator_n,current_a,a1_mps2";

/// One run over the window, as the figure draws it (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowRun {
    /// Short name, the `run` column of the CSV (e.g. `mpc-nn-before`).
    pub key: String,
    /// Legend label (e.g. `mpc-nn before (J1 1.72×, J2 0.94×)`).
    pub label: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Isolator stroke: floor 1 relative to the ground (m).
    pub stroke_m: Vec<f64>,
    /// Isolator force produced (N).
    pub force_n: Vec<f64>,
    /// Applied coil current (A).
    pub current_a: Vec<f64>,
    /// Floor-1 absolute acceleration (m/s²).
    pub accel_mps2: Vec<f64>,
}

/// Where a run's floor-1 acceleration peaks inside the window, and the state there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakAt {
    /// Time of the largest |a1| in the window (s).
    pub t_s: f64,
    /// a1 there (m/s², signed).
    pub accel_mps2: f64,
    /// Stroke there (m).
    pub stroke_m: f64,
    /// Isolator force there (N).
    pub force_n: f64,
    /// Applied current there (A).
    pub current_a: f64,
    /// Largest |stroke| in the window (m).
    pub max_stroke_m: f64,
}

/// The time (s) of the largest |absolute acceleration| of floor `floor` (0-based) of `trace`
/// (the first, on ties); `None` for an empty trace or no such floor.
pub fn peak_time(trace: &Trace, floor: usize) -> Option<f64> {
    if floor >= trace.floors {
        return None;
    }
    let mut best: Option<(f64, f64)> = None;
    for (t, a) in trace.t.iter().zip(trace.a_floor(floor)) {
        if a.is_finite() && best.is_none_or(|(_, b)| a.abs() > b) {
            best = Some((*t, a.abs()));
        }
    }
    best.map(|b| b.0)
}

/// Checks a window `[t0, t1]` (s): finite, `0 <= t0 < t1`.
pub fn check_window(window: (f64, f64)) -> Result<()> {
    crate::bound_figure::check_window_of("peak-figure.window", window)
}

/// The default window: `±half` (s) around `t_peak`, inside `[0, duration]` (s).
pub fn window_around(t_peak: f64, half: f64, duration: f64) -> (f64, f64) {
    ((t_peak - half).max(0.0), (t_peak + half).min(duration))
}

impl WindowRun {
    /// The samples of `trace` with `t0 <= t <= t1`; an error if the run has no current or
    /// isolator force (a fixed base) or nothing in the window.
    pub fn of_trace(
        key: impl Into<String>,
        label: impl Into<String>,
        trace: &Trace,
        window: (f64, f64),
    ) -> Result<Self> {
        let (key, label) = (key.into(), label.into());
        check_window(window)?;
        let keep: Vec<usize> = (0..trace.len())
            .filter(|&k| trace.t[k] >= window.0 && trace.t[k] <= window.1)
            .collect();
        if keep.is_empty() {
            return Err(Error::config(
                "peak-figure.window",
                format!(
                    "`{},{}` holds no sample of run `{key}` (it ends at {} s)",
                    window.0,
                    window.1,
                    trace.t.last().copied().unwrap_or(0.0)
                ),
            ));
        }
        let device = |what: &str| {
            Error::config(
                "peak-figure",
                format!("run `{key}` has no {what} (a fixed base?)"),
            )
        };
        let mut run = Self {
            key: key.clone(),
            label,
            t: Vec::with_capacity(keep.len()),
            stroke_m: Vec::with_capacity(keep.len()),
            force_n: Vec::with_capacity(keep.len()),
            current_a: Vec::with_capacity(keep.len()),
            accel_mps2: Vec::with_capacity(keep.len()),
        };
        for k in keep {
            run.t.push(trace.t[k]);
            run.stroke_m.push(trace.x_row(k)[0]);
            run.force_n
                .push(trace.f_isolator[k].ok_or_else(|| device("isolator force"))?);
            run.current_a
                .push(trace.current[k].ok_or_else(|| device("coil current"))?);
            run.accel_mps2.push(trace.a_row(k)[0]);
        }
        Ok(run)
    }

    /// Where |a1| is largest in the window (the first sample, on ties).
    pub fn peak(&self) -> PeakAt {
        let k = (0..self.t.len()).fold(0, |b, k| {
            if self.accel_mps2[k].abs() > self.accel_mps2[b].abs() {
                k
            } else {
                b
            }
        });
        PeakAt {
            t_s: self.t[k],
            accel_mps2: self.accel_mps2[k],
            stroke_m: self.stroke_m[k],
            force_n: self.force_n[k],
            current_a: self.current_a[k],
            max_stroke_m: self.stroke_m.iter().fold(0.0, |m, x| m.max(x.abs())),
        }
    }
}

/// The CSV text of `runs`: [`CSV_HEADER`], then every sample of every run in order (numbers
/// as `{:e}`, which reads back to the same `f64`).
pub fn csv_text(runs: &[WindowRun]) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in runs {
        for k in 0..r.t.len() {
            let _ = writeln!(
                s,
                "{},{:e},{:e},{:e},{:e},{:e}",
                r.key, r.t[k], r.stroke_m[k], r.force_n[k], r.current_a[k], r.accel_mps2[k]
            );
        }
    }
    s
}

/// Writes [`csv_text`] of `runs` at `path`.
pub fn write_csv(path: &Path, runs: &[WindowRun]) -> Result<()> {
    crate::atomic::write_with(path, |tmp| std::fs::write(tmp, csv_text(runs)))
}

/// Writes the SVG at `path`: `title` on top, then four panels stacked (stroke in mm, force,
/// current, floor-1 acceleration), each with every run, over the window `w` (text, s).
pub fn write_figure(path: &Path, title: &str, runs: &[WindowRun], w: &str) -> Result<()> {
    let mm: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| r.stroke_m.iter().map(|x| x * 1e3).collect())
        .collect();
    // One series per run, its label and times with the ordinates `ys` (one slice per run).
    fn of<'b>(runs: &'b [WindowRun], ys: Vec<&'b [f64]>) -> Vec<Series<'b>> {
        runs.iter()
            .zip(ys)
            .map(|(r, y)| Series {
                label: &r.label,
                x: &r.t,
                y,
            })
            .collect()
    }
    let panels = vec![
        Panel::over_time(
            format!("isolator stroke x1, {w}"),
            "x1 (mm)",
            of(runs, mm.iter().map(Vec::as_slice).collect()),
        ),
        Panel::over_time(
            format!("isolator force, {w}"),
            "F (N)",
            of(runs, runs.iter().map(|r| r.force_n.as_slice()).collect()),
        ),
        Panel::over_time(
            format!("applied current, {w}"),
            "I (A)",
            of(runs, runs.iter().map(|r| r.current_a.as_slice()).collect()),
        ),
        Panel::over_time(
            format!("floor 1 absolute acceleration, {w}"),
            "a1 (m/s²)",
            of(runs, runs.iter().map(|r| r.accel_mps2.as_slice()).collect()),
        ),
    ];
    save_figure(path, title, &panels, 1)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1-floor trace with t = k·0.01, stroke sin t, force −100 x, current 2 + cos t and a
    /// single spike in a1 at k = 57.
    fn trace() -> Trace {
        let n = 200;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        Trace {
            floors: 1,
            ag: vec![0.0; n],
            x: t.iter().map(|s| s.sin()).collect(),
            v: vec![0.0; n],
            a: (0..n)
                .map(|k| {
                    if k == 57 {
                        -9.0
                    } else {
                        0.1 * k as f64 / n as f64
                    }
                })
                .collect(),
            current: t.iter().map(|s| Some(2.0 + s.cos())).collect(),
            f_desired: vec![None; n],
            f_isolator: t.iter().map(|s| Some(-100.0 * s.sin())).collect(),
            t,
        }
    }

    #[test]
    fn the_peak_and_its_window_are_found() {
        let tr = trace();
        let tp = peak_time(&tr, 0).unwrap();
        assert!((tp - 0.57).abs() < 1e-12, "{tp}");
        assert_eq!(peak_time(&tr, 1), None);
        let (w0, w1) = window_around(0.57, 0.75, 1.99);
        assert_eq!(w0, 0.0);
        assert!((w1 - 1.32).abs() < 1e-12, "{w1}");
        assert_eq!(window_around(1.5, 0.75, 1.99), (0.75, 1.99));
        let r = WindowRun::of_trace("a", "a", &tr, (0.5, 0.7)).unwrap();
        assert!(r.t.iter().all(|&t| (0.5..=0.7).contains(&t)));
        let p = r.peak();
        assert_eq!(p.accel_mps2, -9.0);
        assert_eq!(p.t_s, tr.t[57]);
        assert_eq!(p.stroke_m, tr.x[57]);
        assert_eq!(p.force_n, tr.f_isolator[57].unwrap());
        assert_eq!(p.current_a, tr.current[57].unwrap());
        assert_eq!(p.max_stroke_m, r.stroke_m.last().unwrap().abs());
    }

    #[test]
    fn a_fixed_base_or_an_empty_window_is_refused_by_name() {
        let mut tr = trace();
        let e = WindowRun::of_trace("x", "x", &tr, (5.0, 6.0))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("peak-figure.window") && e.contains("run `x`"),
            "{e}"
        );
        tr.current[60] = None;
        let e = WindowRun::of_trace("fb", "fb", &tr, (0.5, 0.7))
            .unwrap_err()
            .to_string();
        assert!(e.contains("run `fb` has no coil current"), "{e}");
    }

    #[test]
    fn the_csv_reads_back_to_the_same_numbers() {
        let r = WindowRun::of_trace("k", "label", &trace(), (0.3, 0.4)).unwrap();
        let text = csv_text(std::slice::from_ref(&r));
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        for (k, line) in lines.enumerate() {
            let c: Vec<&str> = line.split(',').collect();
            assert_eq!(c[0], "k");
            let v: Vec<f64> = c[1..].iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(
                v,
                [
                    r.t[k],
                    r.stroke_m[k],
                    r.force_n[k],
                    r.current_a[k],
                    r.accel_mps2[k]
                ]
            );
        }
    }

    #[test]
    fn the_figure_names_every_run_and_panel() {
        let dir = std::env::temp_dir().join(format!("mre-peak-figure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.svg");
        let tr = trace();
        let runs = [
            WindowRun::of_trace("a", "alpha", &tr, (0.2, 0.9)).unwrap(),
            WindowRun::of_trace("b", "beta", &tr, (0.2, 0.9)).unwrap(),
        ];
        write_figure(&p, "test", &runs, "0.2–0.9 s").unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        for s in [
            "alpha",
            "beta",
            "isolator stroke x1, 0.2–0.9 s",
            "isolator force",
            "applied current",
            "floor 1 absolute acceleration",
        ] {
            assert!(svg.contains(s), "{s}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
