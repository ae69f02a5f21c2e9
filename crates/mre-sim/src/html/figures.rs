//! The report's figures drawn in memory: a window around the strongest ground motion (floor
//! accelerations, isolator stroke, current), the current over the whole record as an envelope
//! (a current that switches every control period is a solid block at 640 px over 40 s), and
//! the floor response spectra ([`crate::floor_spectrum`]).

use crate::compare::Entry;
use crate::error::Result;
use crate::floor_spectrum::FloorSpectra;
use crate::plots::{Panel, Series};
use crate::sim::Trace;

use super::Figure;

/// Seconds shown before the ground's peak in the strong-motion window.
pub const WINDOW_BEFORE_S: f64 = 2.0;
/// Seconds shown after the ground's peak in the strong-motion window.
pub const WINDOW_AFTER_S: f64 = 6.0;
/// Width (s) of the buckets of the current envelope.
pub const ENVELOPE_BUCKET_S: f64 = 0.25;

/// A variant's label as a reader writes it: `passive-2.00A` → `passive 2.00 A`,
/// `mpc-nn-band-first` → `mpc-nn (band first)`, `fixed-base` → `fixed base`.
pub fn display_label(label: &str) -> String {
    if let Some(rest) = label.strip_prefix("passive-") {
        if let Some(a) = rest.strip_suffix('A') {
            if a.parse::<f64>().is_ok() {
                return format!("passive {a} A");
            }
        }
    }
    if let Some((name, band)) = label.split_once("-band-") {
        return format!("{name} (band {band})");
    }
    if label == mre_control::registry::FIXED_BASE {
        return "fixed base".into();
    }
    label.into()
}

/// What a strong-motion-window figure of several entries starts from.
pub struct WindowOf {
    /// First sample of the window (index into the trace).
    pub i0: usize,
    /// One past its last sample.
    pub i1: usize,
    /// Times (s) of the window's first and last samples in the first entry's trace.
    pub t0: f64,
    /// See `t0`.
    pub t1: f64,
    /// Floors of the structure.
    pub n: usize,
    /// The entries' display labels, in order.
    pub labels: Vec<String>,
}

/// The strong-motion window of the first entry (the reference, usually the fixed base), the
/// floor count and the labels of `entries`; `None` without entries or for a window of fewer
/// than two samples (no figure then).
pub fn window_of(entries: &[&Entry]) -> Option<WindowOf> {
    let first = entries.first()?;
    let (i0, i1) = strong_motion_window(&first.output.trace);
    if i1 <= i0 + 1 {
        return None;
    }
    let tr = &first.output.trace;
    Some(WindowOf {
        i0,
        i1,
        t0: tr.t[i0],
        t1: tr.t[i1 - 1],
        n: tr.floors,
        labels: entries.iter().map(|e| display_label(&e.label)).collect(),
    })
}

/// The sample range `[i0, i1)` of the strong-motion window: [`WINDOW_BEFORE_S`] before to
/// [`WINDOW_AFTER_S`] after the largest |ground acceleration|, clipped to the run.
pub fn strong_motion_window(tr: &Trace) -> (usize, usize) {
    let n = tr.len();
    if n == 0 {
        return (0, 0);
    }
    let peak = tr
        .ag
        .iter()
        .enumerate()
        .filter(|(_, a)| a.is_finite())
        .fold((0, 0.0_f64), |(k, m), (i, a)| {
            if a.abs() > m {
                (i, a.abs())
            } else {
                (k, m)
            }
        })
        .0;
    let tp = tr.t[peak];
    let i0 = tr.t.partition_point(|t| *t < tp - WINDOW_BEFORE_S);
    let i1 =
        tr.t.partition_point(|t| *t <= tp + WINDOW_AFTER_S)
            .max(i0 + 1);
    (i0, i1.min(n))
}

/// Columns of an envelope: centre time (s), min, mean, max.
pub type Envelope = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Per bucket of `bucket_s` seconds: (centre time, min, mean, max) of the finite values.
pub fn envelope(t: &[f64], v: &[f64], bucket_s: f64) -> Envelope {
    let (mut tc, mut lo, mut mean, mut hi) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut k = 0;
    while k < t.len().min(v.len()) {
        let start = t[k];
        let (mut mn, mut mx, mut sum, mut cnt) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        let mut j = k;
        while j < t.len().min(v.len()) && t[j] < start + bucket_s {
            if v[j].is_finite() {
                mn = mn.min(v[j]);
                mx = mx.max(v[j]);
                sum += v[j];
                cnt += 1;
            }
            j += 1;
        }
        if cnt > 0 {
            tc.push(start + 0.5 * bucket_s);
            lo.push(mn);
            hi.push(mx);
            mean.push(sum / cnt as f64);
        }
        k = j.max(k + 1);
    }
    (tc, lo, mean, hi)
}

fn opt(v: &[Option<f64>]) -> Vec<f64> {
    v.iter().map(|x| x.unwrap_or(f64::NAN)).collect()
}

/// The strong-motion window of the entries (the first is the reference, usually the fixed
/// base): top-floor and floor-1 acceleration, isolator stroke and current. `title` names the
/// record (e.g. `elcentro ×1.00`).
pub fn strong_motion_figure(entries: &[&Entry], title: &str) -> Result<Option<Figure>> {
    let Some(w) = window_of(entries) else {
        return Ok(None);
    };
    let (i0, i1, t0, t1, n) = (w.i0, w.i1, w.t0, w.t1, w.n);
    let labels = w.labels;
    // Window of each entry's columns (all runs share the time grid; a diverged run is shorter).
    struct Cols {
        t: Vec<f64>,
        top: Vec<f64>,
        bottom: Vec<f64>,
        stroke: Vec<f64>,
        current: Vec<f64>,
        isolated: bool,
    }
    let cols: Vec<Cols> = entries
        .iter()
        .map(|e| {
            let tr = &e.output.trace;
            let (a, b) = (i0.min(tr.len()), i1.min(tr.len()));
            let cur = opt(&tr.current[a..b]);
            Cols {
                t: tr.t[a..b].to_vec(),
                top: tr.a_floor(n - 1).skip(a).take(b - a).collect(),
                bottom: tr.a_floor(0).skip(a).take(b - a).collect(),
                stroke: tr.x_floor(0).skip(a).take(b - a).map(|x| x * 1e3).collect(),
                isolated: cur.iter().any(|c| c.is_finite()),
                current: cur,
            }
        })
        .collect();
    let series = |f: &dyn Fn(&Cols) -> &Vec<f64>, only_isolated: bool| -> Vec<Series<'_>> {
        cols.iter()
            .zip(&labels)
            .filter(|(c, _)| (!only_isolated || c.isolated) && !c.t.is_empty())
            .map(|(c, l)| Series {
                label: l.as_str(),
                x: &c.t,
                y: f(c),
            })
            .collect()
    };
    let mut panels = vec![Panel {
        title: format!("floor {n} (top): absolute acceleration"),
        x_label: "t (s)".into(),
        y_label: format!("a{n} (m/s²)"),
        series: series(&|c| &c.top, false),
        log_x: false,
        log_y: false,
    }];
    if n > 1 {
        panels.push(Panel {
            title: "floor 1 (on the isolator): absolute acceleration".into(),
            x_label: "t (s)".into(),
            y_label: "a1 (m/s²)".into(),
            series: series(&|c| &c.bottom, false),
            log_x: false,
            log_y: false,
        });
    }
    let iso = series(&|c| &c.stroke, true);
    if !iso.is_empty() {
        panels.push(Panel {
            title: "isolator stroke (floor 1 relative to the ground)".into(),
            x_label: "t (s)".into(),
            y_label: "x1r (mm)".into(),
            series: iso,
            log_x: false,
            log_y: false,
        });
        panels.push(Panel {
            title: "coil current".into(),
            x_label: "t (s)".into(),
            y_label: "I (A)".into(),
            series: series(&|c| &c.current, true),
            log_x: false,
            log_y: false,
        });
    }
    let fig = Figure::from_panels(
        "strong-motion",
        &format!("Strongest motion, t = {t0:.1}–{t1:.1} s: {title}"),
        &format!(
            "Window from {WINDOW_BEFORE_S} s before to {WINDOW_AFTER_S} s after the peak ground \
             acceleration; {}.",
            labels.join(", ")
        ),
        &panels,
        2,
    )?;
    Ok(Some(fig))
}

/// The current of each isolated entry over the whole record, as the min, mean and max over
/// buckets of [`ENVELOPE_BUCKET_S`] (one panel per entry). `None` when no entry has a current.
pub fn current_envelope_figure(entries: &[&Entry]) -> Result<Option<Figure>> {
    let data: Vec<(String, Envelope)> = entries
        .iter()
        .filter_map(|e| {
            let tr = &e.output.trace;
            let cur = opt(&tr.current);
            cur.iter().any(|c| c.is_finite()).then(|| {
                (
                    display_label(&e.label),
                    envelope(&tr.t, &cur, ENVELOPE_BUCKET_S),
                )
            })
        })
        .filter(|(_, env)| !env.0.is_empty())
        .collect();
    if data.is_empty() {
        return Ok(None);
    }
    let panels: Vec<Panel> = data
        .iter()
        .map(|(l, (t, lo, mean, hi))| Panel {
            title: format!("{l}: coil current, {ENVELOPE_BUCKET_S} s envelope"),
            x_label: "t (s)".into(),
            y_label: "I (A)".into(),
            series: vec![
                Series {
                    label: "max",
                    x: t,
                    y: hi,
                },
                Series {
                    label: "mean",
                    x: t,
                    y: mean,
                },
                Series {
                    label: "min",
                    x: t,
                    y: lo,
                },
            ],
            log_x: false,
            log_y: false,
        })
        .collect();
    let fig = Figure::from_panels(
        "current-envelope",
        "Coil current over the whole record (min, mean, max per bucket)",
        &format!(
            "The current switches every control period; drawn sample by sample over a long \
             record it fills the panel. Each line is the min, mean or max over {ENVELOPE_BUCKET_S} s."
        ),
        &panels,
        2.min(panels.len()),
    )?;
    Ok(Some(fig))
}

/// The floor response spectra of several runs (`(label, spectra)`), one panel per floor, the
/// ground's spectrum (of the first) as reference.
pub fn floor_spectra_figure(
    runs: &[(String, FloorSpectra)],
    title: &str,
) -> Result<Option<Figure>> {
    let Some((_, first)) = runs.first() else {
        return Ok(None);
    };
    let n = first.floors_mps2.len();
    let labels: Vec<String> = runs.iter().map(|(l, _)| display_label(l)).collect();
    let panels: Vec<Panel> = (0..n)
        .map(|i| {
            let mut series = vec![Series {
                label: "ground",
                x: &first.periods_s,
                y: &first.ground_mps2,
            }];
            series.extend(runs.iter().zip(&labels).map(|((_, s), l)| Series {
                label: l.as_str(),
                x: &s.periods_s,
                y: &s.floors_mps2[i],
            }));
            Panel {
                title: format!("floor {}", i + 1),
                x_label: "equipment period T (s)".into(),
                y_label: "pseudo-acceleration (m/s²)".into(),
                series,
                log_x: true,
                log_y: false,
            }
        })
        .collect();
    let fig = Figure::from_panels(
        "floor-spectra",
        &format!(
            "Floor response spectra, {:.0} % damping: {title}",
            first.zeta * 100.0
        ),
        "What a light piece of equipment of period T on each floor feels: the pseudo-acceleration \
         spectrum of the floor's absolute acceleration (the ground's, in the first line, for \
         reference). floor_spectra.csv in each run folder holds the numbers.",
        &panels,
        2.min(n),
    )?;
    Ok(Some(fig))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_read_as_settings() {
        assert_eq!(display_label("passive-2.00A"), "passive 2.00 A");
        assert_eq!(display_label("passive-0A"), "passive 0 A");
        assert_eq!(display_label("mpc-nn-band-first"), "mpc-nn (band first)");
        assert_eq!(display_label("fixed-base"), "fixed base");
        assert_eq!(display_label("lyapunov"), "lyapunov");
    }

    #[test]
    fn envelope_brackets_a_switching_signal() {
        // 0/2 A switching every sample: min 0, max 2, mean 1 in every bucket.
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.005).collect();
        let v: Vec<f64> = (0..1000)
            .map(|k| if k % 2 == 0 { 0.0 } else { 2.0 })
            .collect();
        let (tc, lo, mean, hi) = envelope(&t, &v, 0.25);
        assert_eq!(tc.len(), 20);
        assert!(lo.iter().all(|x| *x == 0.0) && hi.iter().all(|x| *x == 2.0));
        assert!(mean.iter().all(|m| (m - 1.0).abs() < 1e-12), "{mean:?}");
    }
}
