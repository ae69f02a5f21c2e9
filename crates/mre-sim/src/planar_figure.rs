//! The figure of the planar model (issue 24, "Must show"): on a record pair, the yaw θ(t) of
//! the top floor, the worst plan-corner acceleration over time, the pad currents and the peak
//! corner acceleration per floor, for the best constant pair of pad currents (by J1 corner)
//! and a pad law, drawn with the project's plotting ([`crate::plots`]).

use std::path::Path;

use crate::bound_figure::check_window;
use crate::error::Result;
use crate::planar_sim::PlanarRunOutput;
use crate::plots::{save_figure, Panel, Series};

/// One planar run as the figure draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarFigureRun {
    /// Legend label (e.g. `sliding-mode (J1 corner 0.83×)`).
    pub label: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Yaw of the top floor (mrad).
    pub theta_top_mrad: Vec<f64>,
    /// Worst corner acceleration over every floor (m/s²).
    pub corner_mps2: Vec<f64>,
    /// Pad currents (A), pad 1 then pad 2.
    pub current_a: [Vec<f64>; 2],
    /// Peak corner acceleration of each floor (m/s²), floor 1 first.
    pub peak_corner_per_floor_mps2: Vec<f64>,
}

impl PlanarFigureRun {
    /// What the figure needs from a planar run's trace.
    pub fn of_output(label: impl Into<String>, out: &PlanarRunOutput) -> Self {
        let tr = &out.trace;
        let n = tr.floors.max(1);
        let rows = tr.len();
        let theta_top_mrad = tr.floor(&tr.q, n - 1).map(|q| q[2] * 1e3).collect();
        let corner_mps2 = (0..rows)
            .map(|k| {
                tr.corner[k * n..(k + 1) * n]
                    .iter()
                    .copied()
                    .fold(0.0, f64::max)
            })
            .collect();
        let peak_corner_per_floor_mps2 = (0..n)
            .map(|i| tr.floor(&tr.corner, i).fold(0.0, f64::max))
            .collect();
        Self {
            label: label.into(),
            t: tr.t.clone(),
            theta_top_mrad,
            corner_mps2,
            current_a: [0, 1].map(|p| tr.current.iter().map(|c| c[p]).collect()),
            peak_corner_per_floor_mps2,
        }
    }

    /// The part of the time histories with `t0 <= t <= t1` (the per-floor peaks are the
    /// whole run's).
    fn window(&self, t0: f64, t1: f64) -> Self {
        let keep: Vec<usize> = (0..self.t.len())
            .filter(|&k| self.t[k] >= t0 && self.t[k] <= t1)
            .collect();
        let pick = |v: &[f64]| keep.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        Self {
            label: self.label.clone(),
            t: pick(&self.t),
            theta_top_mrad: pick(&self.theta_top_mrad),
            corner_mps2: pick(&self.corner_mps2),
            current_a: [pick(&self.current_a[0]), pick(&self.current_a[1])],
            peak_corner_per_floor_mps2: self.peak_corner_per_floor_mps2.clone(),
        }
    }
}

/// Writes the SVG at `path`: `title` on top; panels over `window` (s): θ of the top floor,
/// the worst corner acceleration, both pads' currents; and the peak corner acceleration per
/// floor over the whole run.
pub fn write_figure(
    path: &Path,
    title: &str,
    runs: &[PlanarFigureRun],
    window: (f64, f64),
) -> Result<()> {
    check_window(window)?;
    let zoomed: Vec<PlanarFigureRun> = runs.iter().map(|r| r.window(window.0, window.1)).collect();
    let w = format!("{:.1}–{:.1} s", window.0, window.1);
    let top = runs
        .first()
        .map_or(0, |r| r.peak_corner_per_floor_mps2.len());
    let theta = zoomed
        .iter()
        .map(|r| Series {
            label: &r.label,
            x: &r.t,
            y: &r.theta_top_mrad,
        })
        .collect();
    let corner = zoomed
        .iter()
        .map(|r| Series {
            label: &r.label,
            x: &r.t,
            y: &r.corner_mps2,
        })
        .collect();
    let pad_labels: Vec<[String; 2]> = zoomed
        .iter()
        .map(|r| [1, 2].map(|p| format!("{}, pad {p}", r.label)))
        .collect();
    let mut currents = Vec::new();
    for (r, l) in zoomed.iter().zip(&pad_labels) {
        for (label, y) in l.iter().zip(&r.current_a) {
            currents.push(Series { label, x: &r.t, y });
        }
    }
    let floors: Vec<f64> = (1..=top).map(|i| i as f64).collect();
    let per_floor = runs
        .iter()
        .map(|r| Series {
            label: &r.label,
            x: &floors,
            y: &r.peak_corner_per_floor_mps2,
        })
        .collect();
    let panels = vec![
        Panel::over_time(format!("yaw θ of floor {top}, {w}"), "θ (mrad)", theta),
        Panel::over_time(
            format!("worst plan-corner acceleration of any floor, {w}"),
            "corner acceleration (m/s²)",
            corner,
        ),
        Panel::over_time(format!("pad currents, {w}"), "I (A)", currents),
        Panel {
            title: "peak corner acceleration per floor, whole record".into(),
            x_label: "floor".into(),
            y_label: "peak corner acceleration (m/s²)".into(),
            series: per_floor,
            log_x: false,
            log_y: false,
        },
    ];
    save_figure(path, title, &panels, 2)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar_sim::PlanarTrace;

    fn output() -> PlanarRunOutput {
        // Two floors, three rows; floor 2's θ and the corners chosen by hand.
        let trace = PlanarTrace {
            floors: 2,
            t: vec![0.0, 0.5, 1.0],
            ag: vec![[0.0; 2]; 3],
            q: vec![
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.001],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, -0.002],
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.003],
            ],
            v: vec![[0.0; 3]; 6],
            a: vec![[0.0; 3]; 6],
            corner: vec![1.0, 2.0, 4.0, 3.0, 0.5, 0.25],
            current: vec![[1.0, 2.0]; 3],
            stroke: vec![[0.0; 2]; 3],
            control: vec![true; 3],
        };
        PlanarRunOutput {
            trace,
            clamped_steps: [0; 2],
            control_steps: 3,
            diverged_at_s: None,
            wall_time_s: 0.0,
        }
    }

    #[test]
    fn the_run_takes_the_top_floor_the_worst_corner_and_each_floors_peak() {
        let r = PlanarFigureRun::of_output("a", &output());
        assert_eq!(r.theta_top_mrad, vec![1.0, -2.0, 3.0]);
        assert_eq!(r.corner_mps2, vec![2.0, 4.0, 0.5]);
        assert_eq!(r.peak_corner_per_floor_mps2, vec![4.0, 3.0]);
        assert_eq!(r.current_a, [vec![1.0; 3], vec![2.0; 3]]);
        let w = r.window(0.4, 1.0);
        assert_eq!(w.t, vec![0.5, 1.0]);
        assert_eq!(w.theta_top_mrad, vec![-2.0, 3.0]);
        assert_eq!(w.peak_corner_per_floor_mps2, vec![4.0, 3.0]);
    }

    #[test]
    fn the_figure_names_every_run_and_panel() {
        let dir = std::env::temp_dir().join(format!("mre-planar-figure-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("f.svg");
        let runs = [
            PlanarFigureRun::of_output("alpha", &output()),
            PlanarFigureRun::of_output("beta", &output()),
        ];
        write_figure(&p, "test", &runs, (0.0, 1.0)).unwrap();
        let svg = std::fs::read_to_string(&p).unwrap();
        for s in [
            "alpha",
            "beta, pad 2",
            "yaw θ of floor 2",
            "per floor",
            "0.0–1.0 s",
        ] {
            assert!(svg.contains(s), "{s}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
