//! The figure of the physical limit (issue 22, "Must show"): on one record, the currents and
//! the floor accelerations of the constant current best for J2, of a causal controller and of
//! the clairvoyant schedules (DESIGN §12), over the whole record and over a window of it.
//!
//! [`FigureRun::of_trace`] takes what a figure needs from any run; [`write_figure`] draws
//! four panels (currents and accelerations, whole record and window) with the project's
//! plotting ([`crate::plots`]).

use std::path::Path;

use crate::error::{Error, Result};
use crate::plots::{save_figure, Panel, Series};
use crate::sim::Trace;

/// One run as the figure draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRun {
    /// Legend label (e.g. `clairvoyant-j2 (J2 0.74×)`).
    pub label: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Applied coil current (A).
    pub current_a: Vec<f64>,
    /// Absolute acceleration of the floor drawn (m/s²).
    pub accel_mps2: Vec<f64>,
}

impl FigureRun {
    /// The time, current and absolute acceleration of floor `floor` (0-based) of `trace`;
    /// an error if the trace has no current (a fixed base) or no such floor.
    pub fn of_trace(label: impl Into<String>, trace: &Trace, floor: usize) -> Result<Self> {
        let label = label.into();
        if floor >= trace.floors {
            return Err(Error::config(
                "bound-figure.floor",
                format!(
                    "floor {} of a {}-floor structure (floors are 1..={})",
                    floor + 1,
                    trace.floors,
                    trace.floors
                ),
            ));
        }
        let current_a = trace
            .current
            .iter()
            .map(|c| c.ok_or(()))
            .collect::<std::result::Result<Vec<f64>, ()>>()
            .map_err(|()| {
                Error::config(
                    "bound-figure",
                    format!("run `{label}` has no coil current (a fixed base?)"),
                )
            })?;
        Ok(Self {
            label,
            t: trace.t.clone(),
            current_a,
            accel_mps2: trace.a_floor(floor).collect(),
        })
    }

    /// The part of the run with `t0 <= t <= t1`.
    fn window(&self, t0: f64, t1: f64) -> Self {
        let keep: Vec<usize> = (0..self.t.len())
            .filter(|&k| self.t[k] >= t0 && self.t[k] <= t1)
            .collect();
        Self {
            label: self.label.clone(),
            t: keep.iter().map(|&k| self.t[k]).collect(),
            current_a: keep.iter().map(|&k| self.current_a[k]).collect(),
            accel_mps2: keep.iter().map(|&k| self.accel_mps2[k]).collect(),
        }
    }
}

/// The series of `runs`: their currents, or their accelerations.
fn series(runs: &[FigureRun], current: bool) -> Vec<Series<'_>> {
    runs.iter()
        .map(|r| Series {
            label: &r.label,
            x: &r.t,
            y: if current { &r.current_a } else { &r.accel_mps2 },
        })
        .collect()
}

/// Checks a window `[t0, t1]` (s): finite, `0 <= t0 < t1`.
pub fn check_window(window: (f64, f64)) -> Result<()> {
    check_window_of("bound-figure.window", window)
}

/// Checks a figure's window `[t0, t1]` (s): finite, `0 <= t0 < t1`; the error names `key`
/// (`bound-figure.window`, `peak-figure.window`).
pub fn check_window_of(key: &str, window: (f64, f64)) -> Result<()> {
    let (t0, t1) = window;
    if t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t0 < t1 {
        Ok(())
    } else {
        Err(Error::config(
            key,
            format!("`{t0},{t1}`: expected two times t0,t1 in s with 0 <= t0 < t1"),
        ))
    }
}

/// Writes the SVG at `path`: `title` on top; panels: currents (whole record), acceleration of
/// floor `floor_label` (whole record), and both again over `window` (s).
pub fn write_figure(
    path: &Path,
    title: &str,
    floor_label: &str,
    runs: &[FigureRun],
    window: (f64, f64),
) -> Result<()> {
    check_window(window)?;
    let zoomed: Vec<FigureRun> = runs.iter().map(|r| r.window(window.0, window.1)).collect();
    let accel_label = format!("{floor_label} absolute acceleration (m/s²)");
    let w = format!("{:.1}–{:.1} s", window.0, window.1);
    let panels = vec![
        Panel::over_time("applied current, whole record", "I (A)", series(runs, true)),
        Panel::over_time(
            format!("{floor_label} acceleration, whole record"),
            &accel_label,
            series(runs, false),
        ),
        Panel::over_time(
            format!("applied current, {w}"),
            "I (A)",
            series(&zoomed, true),
        ),
        Panel::over_time(
            format!("{floor_label} acceleration, {w}"),
            &accel_label,
            series(&zoomed, false),
        ),
    ];
    save_figure(path, title, &panels, 2)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str) -> FigureRun {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        FigureRun {
            label: label.into(),
            current_a: t.iter().map(|x| x.sin().abs()).collect(),
            accel_mps2: t.iter().map(|x| x.cos()).collect(),
            t,
        }
    }

    #[test]
    fn the_window_keeps_exactly_the_samples_inside_it() {
        let w = run("a").window(2.0, 3.0);
        assert!(w.t.iter().all(|&t| (2.0..=3.0).contains(&t)));
        // 2.0, 2.1, …, 3.0 up to rounding of k·0.1.
        assert!((10..=11).contains(&w.t.len()), "{}", w.t.len());
        assert_eq!(w.t.len(), w.current_a.len());
        assert_eq!(w.t.len(), w.accel_mps2.len());
    }

    #[test]
    fn bad_windows_are_refused_by_name() {
        for w in [(3.0, 2.0), (-1.0, 2.0), (0.0, f64::NAN), (1.0, 1.0)] {
            let e = check_window(w).unwrap_err().to_string();
            assert!(e.starts_with("bound-figure.window"), "{e}");
        }
        assert!(check_window((1.5, 6.0)).is_ok());
    }

    #[test]
    fn the_figure_names_every_run() {
        let dir = std::env::temp_dir().join(format!("mre-bound-figure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.svg");
        write_figure(
            &p,
            "test",
            "floor 3",
            &[run("alpha"), run("beta")],
            (1.0, 4.0),
        )
        .unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        for s in ["alpha", "beta", "floor 3 acceleration", "1.0–4.0 s"] {
            assert!(svg.contains(s), "{s}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
