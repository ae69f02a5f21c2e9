//! The figures of the suite: heat maps of J1 and J2, each against the constant current best
//! for it (controllers × records, one panel per level) and, per record, the floor-peak acceleration
//! against the PGA for every configuration.

use std::path::Path;

use crate::error::Result;
use crate::heatmap::{save_heatmaps, HeatMap};
use crate::plots::{save_figure, Panel, Series};
use crate::suite::{Role, Row, SuiteResult};

fn label(r: &Row) -> String {
    match r.role {
        Role::BestConstant => crate::suite::BEST_J1_LABEL.into(),
        _ => r.configuration.clone(),
    }
}

fn unique<T: PartialEq + Clone>(it: impl Iterator<Item = T>) -> Vec<T> {
    let mut v = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// Writes `heatmap_j1.svg`, `heatmap_j2.svg` and `pga_<record>.svg` into `dir`; returns the
/// files written.
pub fn write_plots(dir: &Path, res: &SuiteResult, levels: &[f64]) -> Result<Vec<String>> {
    let mut written = Vec::new();
    let records = unique(res.rows.iter().map(|r| r.record.clone()));
    let controllers = unique(
        res.rows
            .iter()
            .filter(|r| r.role == Role::Controller)
            .map(|r| r.configuration.clone()),
    );
    for (file, idx, what) in [
        ("heatmap_j1.svg", 0usize, "J1 (peak floor acceleration)"),
        ("heatmap_j2.svg", 1, "J2 (RMS floor acceleration)"),
    ] {
        let maps: Vec<HeatMap> = levels
            .iter()
            .map(|&level| HeatMap {
                title: format!("PGA {level} g: {what} / the best constant current's for it"),
                rows: &controllers,
                cols: &records,
                values: controllers
                    .iter()
                    .map(|c| {
                        records
                            .iter()
                            .map(|rec| {
                                res.rows
                                    .iter()
                                    .find(|r| {
                                        &r.configuration == c
                                            && &r.record == rec
                                            && r.level_g == level
                                    })
                                    .map_or(f64::NAN, |r| r.vs_best[idx])
                            })
                            .collect()
                    })
                    .collect(),
            })
            .collect();
        save_heatmaps(
            &dir.join(file),
            &format!("{what} against the constant current best for that index (green < 1 < red)"),
            &maps,
        )?;
        written.push(file.to_string());
    }
    for rec in &records {
        let rows: Vec<&Row> = res
            .rows
            .iter()
            .filter(|r| &r.record == rec && r.role != Role::Sweep)
            .collect();
        let names = unique(rows.iter().map(|r| label(r)));
        let curves: Vec<(String, Vec<f64>, Vec<f64>)> = names
            .iter()
            .map(|n| {
                let pts: Vec<&&Row> = rows.iter().filter(|r| &label(r) == n).collect();
                (
                    n.clone(),
                    pts.iter().map(|r| r.level_g).collect(),
                    pts.iter()
                        .map(|r| {
                            if r.j.diverged {
                                f64::NAN
                            } else {
                                r.j.peak_accel
                            }
                        })
                        .collect(),
                )
            })
            .collect();
        let panel = Panel {
            title: format!("{rec} (diverged runs left out)"),
            x_label: "PGA (g)".into(),
            y_label: "J1, peak floor acceleration (m/s²)".into(),
            series: curves
                .iter()
                .map(|(n, x, y)| Series { label: n, x, y })
                .collect(),
            log_x: false,
            log_y: false,
        };
        let safe: String = rec
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let file = format!("pga_{safe}.svg");
        save_figure(
            &dir.join(&file),
            &format!("Floor-peak acceleration against intensity: {rec}"),
            &[panel],
            1,
        )?;
        written.push(file);
    }
    Ok(written)
}
