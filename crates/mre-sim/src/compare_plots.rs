//! The figures of `compare` (the article's Figures 12 and 13): floor accelerations,
//! displacements and drifts (fixed base against one controller), acceleration
//! transmissibility per floor, desired against produced force, and the current.
//!
//! [`write_plots`] writes them in that order; each figure has its own function below.

use std::path::Path;

use crate::compare::Entry;
use crate::error::Result;
use crate::plots::{save_figure, Panel, Series};
use crate::sim::Trace;
use crate::spectrum::{smoothed_transmissibility, Spectrum};

/// Bands per decade of the smoothed transmissibility curves.
const BANDS_PER_DECADE: usize = 24;
/// Frequency range plotted (Hz): the filtered PEER record has almost no energy outside it.
const F_RANGE_HZ: (f64, f64) = (0.1, 20.0);

/// Writes the figures comparing `chosen` with the fixed base (and the transmissibility of
/// every isolated variant in `others`) into `dir`. Returns the files written.
pub fn write_plots(
    dir: &Path,
    fixed: &Entry,
    chosen: &Entry,
    others: &[&Entry],
) -> Result<Vec<String>> {
    // The settings as a reader writes them (`passive 2.00 A`), in titles and legends.
    let name = crate::html::figures::display_label(&chosen.label);
    let (tf, tc) = (&fixed.output.trace, &chosen.output.trace);
    let mut written = response_figures(dir, tf, tc, &name)?;
    written.push(transmissibility_figure(dir, fixed, chosen, others)?);
    written.push(force_figure(dir, tc, &name)?);
    Ok(written)
}

/// One floor response of both runs: fixed base, then the chosen variant.
type Pair = (Vec<f64>, Vec<f64>);

/// A figure of [`response_figures`]: file, title, y label, the data of each panel and the
/// panel titles.
type ResponseFigure<'a> = (
    &'a str,
    &'a str,
    &'a str,
    &'a [Pair],
    &'a dyn Fn(usize) -> String,
);

/// The drifts plotted: the top floor against floor 1 (three floors or more), then each storey
/// above the isolator from the top down, as (upper, lower) floor indices.
fn drift_pairs(floors: usize) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    if floors >= 3 {
        pairs.push((floors - 1, 0));
    }
    pairs.extend((1..floors).rev().map(|i| (i, i - 1)));
    pairs
}

/// Displacement of floor `i` relative to floor `j` over the run (mm).
fn drift_mm(tr: &Trace, i: usize, j: usize) -> Vec<f64> {
    (0..tr.len())
        .map(|k| (tr.x_row(k)[i] - tr.x_row(k)[j]) * 1e3)
        .collect()
}

/// `acceleration.svg`, `displacement.svg` and `drift.svg` (not on one floor: no storey above
/// the isolator): the fixed base's trace `tf` against the chosen variant's `tc`, one panel per
/// floor or pair. Returns the files written.
fn response_figures(dir: &Path, tf: &Trace, tc: &Trace, name: &str) -> Result<Vec<String>> {
    let n = tc.floors;
    let mm = |it: &mut dyn Iterator<Item = f64>| it.map(|x| x * 1e3).collect::<Vec<f64>>();
    let acc: Vec<Pair> = (0..n)
        .map(|i| (tf.a_floor(i).collect(), tc.a_floor(i).collect()))
        .collect();
    let disp: Vec<Pair> = (0..n)
        .map(|i| (mm(&mut tf.x_floor(i)), mm(&mut tc.x_floor(i))))
        .collect();
    let pairs = drift_pairs(n);
    let drifts: Vec<Pair> = pairs
        .iter()
        .map(|&(i, j)| (drift_mm(tf, i, j), drift_mm(tc, i, j)))
        .collect();
    let floor_title = |k: usize| format!("floor {}", k + 1);
    let pair_title = |k: usize| {
        let (i, j) = pairs[k];
        format!("x{}r − x{}r", i + 1, j + 1)
    };
    let figures: [ResponseFigure; 3] = [
        (
            "acceleration.svg",
            "Absolute floor acceleration",
            "a (m/s²)",
            &acc,
            &floor_title,
        ),
        (
            "displacement.svg",
            "Floor displacement relative to the ground",
            "x_r (mm)",
            &disp,
            &floor_title,
        ),
        (
            "drift.svg",
            "Relative displacement between floors",
            "drift (mm)",
            &drifts,
            &pair_title,
        ),
    ];
    let mut written = Vec::new();
    for (file, title, ylab, data, panel_title) in figures {
        if data.is_empty() {
            continue; // a one-floor structure has no storey above the isolator
        }
        let panels: Vec<Panel> = data
            .iter()
            .enumerate()
            .map(|(k, (f, c))| {
                Panel::over_time(
                    panel_title(k),
                    ylab,
                    vec![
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
                )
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
    Ok(written)
}

/// The smoothed transmissibility of each floor of a run, over [`F_RANGE_HZ`].
fn floor_transmissibility(tr: &Trace) -> Result<Vec<Spectrum>> {
    let dt = tr.t.get(1).copied().unwrap_or(1e-3) - tr.t[0];
    (0..tr.floors)
        .map(|i| {
            let a: Vec<f64> = tr.a_floor(i).collect();
            let s = smoothed_transmissibility(&tr.ag, &a, dt, BANDS_PER_DECADE)?;
            Ok(s.band(F_RANGE_HZ.0, F_RANGE_HZ.1))
        })
        .collect()
}

/// `transmissibility.svg`: one panel per floor, a curve per run that did not diverge (fixed
/// base, chosen, then `others`; a label already drawn is not drawn again). Returns the file.
fn transmissibility_figure(
    dir: &Path,
    fixed: &Entry,
    chosen: &Entry,
    others: &[&Entry],
) -> Result<String> {
    let n = chosen.output.trace.floors;
    let mut curves: Vec<(String, Vec<Spectrum>)> = Vec::new();
    for e in std::iter::once(fixed)
        .chain(std::iter::once(chosen))
        .chain(others.iter().copied())
    {
        if e.summary.diverged_at_s.is_some() {
            continue;
        }
        let per_floor = floor_transmissibility(&e.output.trace)?;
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
    let file = "transmissibility.svg";
    save_figure(
        &dir.join(file),
        "Acceleration transmissibility (log-band smoothed)",
        &panels,
        1,
    )?;
    Ok(file.into())
}

/// The values of an optional channel, NaN where absent.
fn or_nan(v: &[Option<f64>]) -> Vec<f64> {
    v.iter().map(|x| x.unwrap_or(f64::NAN)).collect()
}

/// `force.svg`: the isolator force (desired and produced, and their difference, when the
/// controller has a desired force; else the produced one) and the coil current of `tc`.
/// Returns the file.
fn force_figure(dir: &Path, tc: &Trace, name: &str) -> Result<String> {
    let fd = or_nan(&tc.f_desired);
    let fp = or_nan(&tc.f_isolator);
    let err: Vec<f64> = fd.iter().zip(&fp).map(|(d, p)| d - p).collect();
    let cur = or_nan(&tc.current);
    let series = |label, y| Series { label, x: &tc.t, y };
    let produced = series("produced", &fp);
    let mut panels = Vec::new();
    if fd.iter().any(|v| v.is_finite()) {
        panels.push(Panel::over_time(
            "isolator force",
            "F (N)",
            vec![series("desired", &fd), produced],
        ));
        panels.push(Panel::over_time(
            "force error, desired − produced",
            "ΔF (N)",
            vec![series("error", &err)],
        ));
    } else {
        panels.push(Panel::over_time("isolator force", "F (N)", vec![produced]));
    }
    panels.push(Panel::over_time(
        "coil current",
        "I (A)",
        vec![series("current", &cur)],
    ));
    let file = "force.svg";
    save_figure(
        &dir.join(file),
        &format!("Control input of {name}"),
        &panels,
        1,
    )?;
    Ok(file.into())
}
