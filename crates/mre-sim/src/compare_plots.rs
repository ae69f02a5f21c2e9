//! The figures of `compare` (the article's Figures 12 and 13): floor accelerations,
//! displacements and drifts (fixed base against one controller), acceleration
//! transmissibility per floor, desired against produced force, and the current.

use std::path::Path;

use crate::compare::Entry;
use crate::error::Result;
use crate::plots::{save_figure, Panel, Series};
use crate::spectrum::smoothed_transmissibility;

/// Bands per decade of the smoothed transmissibility curves.
const BANDS_PER_DECADE: usize = 24;
/// Frequency range plotted (Hz): the filtered PEER record has almost no energy outside it.
const F_RANGE_HZ: (f64, f64) = (0.1, 20.0);

fn scaled(v: &[f64], k: f64) -> Vec<f64> {
    v.iter().map(|x| x * k).collect()
}

/// Writes the figures comparing `chosen` with the fixed base (and the transmissibility of
/// every isolated variant in `others`) into `dir`. Returns the files written.
pub fn write_plots(
    dir: &Path,
    fixed: &Entry,
    chosen: &Entry,
    others: &[&Entry],
) -> Result<Vec<String>> {
    let mut written = Vec::new();
    let (tf, tc) = (&fixed.output.trace, &chosen.output.trace);
    // The settings as a reader writes them (`passive 2.00 A`), in titles and legends.
    let shown = crate::html::figures::display_label(&chosen.label);
    let name = shown.as_str();
    let n = tc.floors;

    // Floor accelerations, displacements and drifts.
    let acc: Vec<(Vec<f64>, Vec<f64>)> = (0..n)
        .map(|i| (tf.a_floor(i).collect(), tc.a_floor(i).collect()))
        .collect();
    let disp: Vec<(Vec<f64>, Vec<f64>)> = (0..n)
        .map(|i| {
            (
                scaled(&tf.x_floor(i).collect::<Vec<_>>(), 1e3),
                scaled(&tc.x_floor(i).collect::<Vec<_>>(), 1e3),
            )
        })
        .collect();
    let drift = |tr: &crate::sim::Trace, i: usize, j: usize| -> Vec<f64> {
        (0..tr.len())
            .map(|k| (tr.x_row(k)[i] - tr.x_row(k)[j]) * 1e3)
            .collect()
    };
    // The top floor against floor 1, then each storey above the isolator from the top down.
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    if n >= 3 {
        pairs.push((n - 1, 0));
    }
    pairs.extend((1..n).rev().map(|i| (i, i - 1)));
    let drifts: Vec<(Vec<f64>, Vec<f64>)> = pairs
        .iter()
        .map(|&(i, j)| (drift(tf, i, j), drift(tc, i, j)))
        .collect();
    for (file, title, ylab, data, what) in [
        (
            "acceleration.svg",
            "Absolute floor acceleration",
            "a (m/s²)",
            &acc,
            "floor",
        ),
        (
            "displacement.svg",
            "Floor displacement relative to the ground",
            "x_r (mm)",
            &disp,
            "floor",
        ),
        (
            "drift.svg",
            "Relative displacement between floors",
            "drift (mm)",
            &drifts,
            "pair",
        ),
    ] {
        if data.is_empty() {
            continue; // a one-floor structure has no storey above the isolator
        }
        let panels: Vec<Panel> = data
            .iter()
            .enumerate()
            .map(|(k, (f, c))| Panel {
                title: if what == "floor" {
                    format!("floor {}", k + 1)
                } else {
                    let (i, j) = pairs[k];
                    format!("x{}r − x{}r", i + 1, j + 1)
                },
                x_label: "t (s)".into(),
                y_label: ylab.into(),
                series: vec![
                    Series {
                        label: "fixed base",
                        x: &tf.t,
                        y: f,
                    },
                    Series {
                        label: name,
                        x: &tc.t,
                        y: c,
                    },
                ],
                log_x: false,
                log_y: false,
            })
            .collect();
        save_figure(
            &dir.join(file),
            &format!("{title}: fixed base vs {name}"),
            &panels,
            1,
        )?;
        written.push(file.to_string());
    }

    // Transmissibility per floor.
    let mut curves: Vec<(String, Vec<crate::spectrum::Spectrum>)> = Vec::new();
    for e in std::iter::once(fixed)
        .chain(std::iter::once(chosen))
        .chain(others.iter().copied())
    {
        if e.summary.diverged_at_s.is_some() {
            continue;
        }
        let tr = &e.output.trace;
        let dt = tr.t.get(1).copied().unwrap_or(1e-3) - tr.t[0];
        let mut per_floor = Vec::new();
        for i in 0..n {
            let a: Vec<f64> = tr.a_floor(i).collect();
            let s = smoothed_transmissibility(&tr.ag, &a, dt, BANDS_PER_DECADE)?;
            per_floor.push(s.band(F_RANGE_HZ.0, F_RANGE_HZ.1));
        }
        let label = if std::ptr::eq(e, fixed) {
            "fixed base".to_string()
        } else {
            crate::html::figures::display_label(&e.label)
        };
        if !curves.iter().any(|(l, _)| *l == label) {
            curves.push((label, per_floor));
        }
    }
    let panels: Vec<Panel> = (0..n)
        .map(|i| Panel {
            title: format!("floor {}", i + 1),
            x_label: "f (Hz)".into(),
            y_label: "|A_i(f)| / |A_g(f)|".into(),
            series: curves
                .iter()
                .map(|(l, s)| Series {
                    label: l.as_str(),
                    x: &s[i].freq_hz,
                    y: &s[i].ratio,
                })
                .collect(),
            log_x: true,
            log_y: true,
        })
        .collect();
    save_figure(
        &dir.join("transmissibility.svg"),
        "Acceleration transmissibility (log-band smoothed)",
        &panels,
        1,
    )?;
    written.push("transmissibility.svg".into());

    // Desired vs produced force, its error, and the current.
    let fd: Vec<f64> = tc.f_desired.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    let fp: Vec<f64> = tc
        .f_isolator
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    let err: Vec<f64> = fd.iter().zip(&fp).map(|(d, p)| d - p).collect();
    let cur: Vec<f64> = tc.current.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    let mut panels = Vec::new();
    if fd.iter().any(|v| v.is_finite()) {
        panels.push(Panel {
            title: "isolator force".into(),
            x_label: "t (s)".into(),
            y_label: "F (N)".into(),
            series: vec![
                Series {
                    label: "desired",
                    x: &tc.t,
                    y: &fd,
                },
                Series {
                    label: "produced",
                    x: &tc.t,
                    y: &fp,
                },
            ],
            log_x: false,
            log_y: false,
        });
        panels.push(Panel {
            title: "force error, desired − produced".into(),
            x_label: "t (s)".into(),
            y_label: "ΔF (N)".into(),
            series: vec![Series {
                label: "error",
                x: &tc.t,
                y: &err,
            }],
            log_x: false,
            log_y: false,
        });
    } else {
        panels.push(Panel {
            title: "isolator force".into(),
            x_label: "t (s)".into(),
            y_label: "F (N)".into(),
            series: vec![Series {
                label: "produced",
                x: &tc.t,
                y: &fp,
            }],
            log_x: false,
            log_y: false,
        });
    }
    panels.push(Panel {
        title: "coil current".into(),
        x_label: "t (s)".into(),
        y_label: "I (A)".into(),
        series: vec![Series {
            label: "current",
            x: &tc.t,
            y: &cur,
        }],
        log_x: false,
        log_y: false,
    });
    save_figure(
        &dir.join("force.svg"),
        &format!("Control input of {name}"),
        &panels,
        1,
    )?;
    written.push("force.svg".into());
    Ok(written)
}
