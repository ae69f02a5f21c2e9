//! The figures of `mre-sim robust`: box plots of J1 and J2 per configuration (box 25–75 %,
//! line at the median, whiskers 5–95 %, a mark at the worst run) and the distribution of the
//! peak floor acceleration (empirical CDF per configuration).

use std::path::Path;

use crate::error::Result;
use crate::plots::{save_figure, Panel, Series};
use crate::robust::{percentile, RobustResult};

fn slug(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// The outline of one box at abscissa `x` as one polyline (box, median, whiskers, worst).
fn box_path(x: f64, v: &[f64]) -> Vec<(f64, f64)> {
    let w = 0.3;
    let [p5, q1, med, q3, p95] = [5.0, 25.0, 50.0, 75.0, 95.0].map(|p| percentile(v, p));
    let worst = v
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NAN, f64::max);
    vec![
        (x, p5),
        (x, q1),
        (x - w, q1),
        (x - w, q3),
        (x, q3),
        (x, p95),
        (x, worst),
        (x, q3),
        (x + w, q3),
        (x + w, med),
        (x - w, med),
        (x + w, med),
        (x + w, q1),
        (x, q1),
    ]
}

/// Writes `box_<record>_<level>g.svg` and `peak_accel_<record>_<level>g.svg` per case into
/// `dir`; returns the files written.
pub fn write_plots(dir: &Path, res: &RobustResult) -> Result<Vec<String>> {
    let mut written = Vec::new();
    for case in &res.nominal {
        let names: Vec<String> = case.runs.iter().map(|r| r.0.clone()).collect();
        let column = |name: &str, f: &dyn Fn(&crate::robust::RobustRow) -> f64| -> Vec<f64> {
            res.rows
                .iter()
                .filter(|r| {
                    r.record == case.record
                        && r.level_g == case.level_g
                        && r.configuration == name
                        && !r.j.diverged
                })
                .map(f)
                .filter(|v| v.is_finite())
                .collect()
        };
        let tag = format!("{}_{}g", slug(&case.record), case.level_g);
        let runs_of = |name: &str| {
            res.rows
                .iter()
                .filter(|r| {
                    r.record == case.record && r.level_g == case.level_g && r.configuration == name
                })
                .count()
        };
        // Legend labels carry the divergences, which the boxes and curves leave out.
        let labels: Vec<String> = names
            .iter()
            .map(|n| {
                format!(
                    "{n} ({} of {} diverged)",
                    runs_of(n) - column(n, &|_| 0.0).len(),
                    runs_of(n)
                )
            })
            .collect();
        let mut boxes: Vec<[Vec<(f64, f64)>; 2]> = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let x = (k + 1) as f64;
            boxes.push([
                box_path(x, &column(name, &|r| r.j.peak_accel)),
                box_path(x, &column(name, &|r| r.j.rms_accel)),
            ]);
        }
        let xy: Vec<[(Vec<f64>, Vec<f64>); 2]> = boxes
            .iter()
            .map(|b| b.clone().map(|p| p.into_iter().unzip()))
            .collect();
        let panels: Vec<Panel> = [
            "J1 peak floor acceleration (m/s²)",
            "J2 RMS floor acceleration (m/s²)",
        ]
        .iter()
        .enumerate()
        .map(|(j, what)| Panel {
            title: format!("{what}: 5–25–50–75–95 % and worst"),
            x_label: "configuration (legend order)".into(),
            y_label: what.to_string(),
            series: names
                .iter()
                .zip(&xy)
                .map(|(n, p)| Series {
                    label: n,
                    x: &p[j].0,
                    y: &p[j].1,
                })
                .collect(),
            log_x: false,
            log_y: false,
        })
        .collect();
        let file = format!("box_{tag}.svg");
        save_figure(
            &dir.join(&file),
            &format!(
                "{} at {} g: {} perturbed runs",
                case.record,
                case.level_g,
                {
                    res.rows
                        .iter()
                        .filter(|r| r.configuration == names[0])
                        .count()
                }
            ),
            &panels,
            2,
        )?;
        written.push(file);
        let cdfs: Vec<(Vec<f64>, Vec<f64>)> = names
            .iter()
            .map(|n| {
                let mut v = column(n, &|r| r.j.peak_accel);
                v.sort_by(f64::total_cmp);
                // Over all runs: a curve ends below 1 by the fraction that diverged.
                let m = runs_of(n).max(1) as f64;
                let y = (1..=v.len()).map(|i| i as f64 / m).collect();
                (v, y)
            })
            .collect();
        let panel = Panel {
            title: "peak absolute floor acceleration J1: empirical distribution (diverged runs off the scale)".into(),
            x_label: "J1 (m/s²)".into(),
            y_label: "fraction of runs ≤ J1".into(),
            series: labels
                .iter()
                .zip(&cdfs)
                .map(|(n, (x, y))| Series { label: n, x, y })
                .collect(),
            log_x: false,
            log_y: false,
        };
        let file = format!("peak_accel_{tag}.svg");
        save_figure(
            &dir.join(&file),
            &format!("{} at {} g", case.record, case.level_g),
            &[panel],
            1,
        )?;
        written.push(file);
    }
    Ok(written)
}
