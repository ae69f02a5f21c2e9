//! What a run reports (DESIGN §6): `summary.json`, `timeseries.csv` and the printed table.
//!
//! The file names and keys are an output contract other tools read: keep them.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::config::{Channel, FaultConfig};
use crate::error::Error;
use crate::sim::{Counters, RunOutput, Trace};

/// Identifies a run in its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// Controller name (`fixed-base` for the fixed-base plant).
    pub controller: String,
    /// Record name.
    pub record: String,
    /// Record scale factor (–).
    pub scale: f64,
    /// Duration simulated (s).
    pub duration_s: f64,
    /// Plant step (s).
    pub dt_s: f64,
    /// Control period (s).
    pub ts_s: f64,
    /// Identification envelope of the isolator (m); `None` on a fixed base.
    pub envelope_m: Option<f64>,
    /// Peak ground acceleration of the record as run, after scaling (g).
    pub pga_g: f64,
    /// Floor masses (kg), for the base shear.
    pub masses: Vec<f64>,
    /// Coil resistance (Ω), for the coil energy; `None` on a fixed base.
    pub coil_resistance_ohm: Option<f64>,
}

/// The contents of `summary.json`. Per-floor arrays start at floor 1; storey 1 is floor 1 − ground.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Summary {
    /// Controller name.
    pub controller: String,
    /// Record name.
    pub record: String,
    /// Record scale factor (the factor applied, also when a target PGA was given).
    pub scale: f64,
    /// Peak ground acceleration of the record as run (g).
    #[serde(default)]
    pub pga_g: f64,
    /// Duration simulated (s).
    pub duration_s: f64,
    /// Plant step (s).
    pub dt_s: f64,
    /// Control period (s).
    pub ts_s: f64,
    /// Peak absolute acceleration per floor (m/s²).
    pub peak_abs_accel_mps2: Vec<f64>,
    /// RMS absolute acceleration per floor (m/s²).
    pub rms_abs_accel_mps2: Vec<f64>,
    /// Peak displacement relative to the ground per floor (m).
    pub peak_rel_disp_m: Vec<f64>,
    /// Peak inter-storey drift per storey (m).
    pub peak_drift_m: Vec<f64>,
    /// Peak isolator stroke |x_r1| (m); null on a fixed base.
    pub peak_isolator_stroke_m: Option<f64>,
    /// Whether the stroke left the identification envelope; null on a fixed base.
    pub left_envelope: Option<bool>,
    /// Peak coil current (A); null on a fixed base.
    pub peak_current_a: Option<f64>,
    /// RMS coil current (A); null on a fixed base.
    pub rms_current_a: Option<f64>,
    /// Total variation of the current per second, Σ|ΔI| / duration (A/s): chattering.
    #[serde(default)]
    pub current_tv_a_per_s: Option<f64>,
    /// Energy dissipated in the coil, ∫R·I² dt (J), at the configured coil resistance.
    #[serde(default)]
    pub coil_energy_j: Option<f64>,
    /// Idle current (A): the mean current over the last [`IDLE_WINDOW_S`] of the run (the
    /// record's quiet tail), what the coil draws when nothing happens; null on a fixed base.
    #[serde(default)]
    pub idle_current_a: Option<f64>,
    /// Peak |ground acceleration| over that window (m/s²), to show it was quiet.
    #[serde(default)]
    pub idle_window_peak_ground_mps2: Option<f64>,
    /// Time the isolator stroke spent beyond the identification envelope (s).
    #[serde(default)]
    pub time_outside_envelope_s: Option<f64>,
    /// Peak base shear |Σ m_i·a_i| (N): the force the isolator (or storey 1) passes to the
    /// structure.
    #[serde(default)]
    pub peak_base_shear_n: f64,
    /// RMS of desired − produced isolator force (N) over the steps with a desired force.
    pub rms_force_error_n: Option<f64>,
    /// Peak |desired − produced| isolator force (N).
    pub peak_force_error_n: Option<f64>,
    /// The controller's counters ([`Counters`], the one schema), flattened: each is a
    /// top-level key of `summary.json`.
    #[serde(flatten)]
    pub counters: Counters,
    /// Fraction of control steps whose command was 0 A or at the safe ceiling `I_safe(x)`
    /// (–); null on a fixed base.
    #[serde(default)]
    pub current_at_limit_fraction: Option<f64>,
    /// Time (s) at which the run diverged; null if it did not.
    pub diverged_at_s: Option<f64>,
    /// Wall time of the simulation (s).
    pub wall_time_s: f64,
    /// The faults of the run and the response after each (absent when there are none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faults: Option<Vec<FaultReport>>,
    /// Warnings about legal but implausible settings or records (see
    /// [`plausibility`](crate::plausibility)); empty when all is plausible.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Length of the window (s) at the end of a run over which the idle current is averaged.
pub const IDLE_WINDOW_S: f64 = 5.0;

/// Peak absolute value (0 for no values).
pub(crate) fn peak(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(0.0, |m, v| m.max(v.abs()))
}

/// Root mean square (0 for no values).
pub fn rms(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 {
        0.0
    } else {
        (s / n as f64).sqrt()
    }
}

impl Summary {
    /// Computes the summary of a run.
    pub fn new(info: &RunInfo, out: &RunOutput) -> Self {
        let tr = &out.trace;
        let per_floor = |f: &dyn Fn(usize) -> f64| (0..tr.floors).map(f).collect::<Vec<_>>();
        let peak_abs_accel_mps2 = per_floor(&|i| peak(tr.a_floor(i)));
        let rms_abs_accel_mps2 = per_floor(&|i| rms(tr.a_floor(i)));
        let peak_rel_disp_m = per_floor(&|i| peak(tr.x_floor(i)));
        let peak_drift_m = per_floor(&|i| peak(tr.drift(i)));
        let isolated = info.envelope_m.is_some();
        let stroke = isolated.then(|| peak_rel_disp_m.first().copied().unwrap_or(0.0));
        let currents: Vec<f64> = tr.current.iter().flatten().copied().collect();
        let errors: Vec<f64> = tr
            .f_desired
            .iter()
            .zip(&tr.f_isolator)
            .filter_map(|(d, p)| Some(d.as_ref()? - p.as_ref()?))
            .collect();
        let has_current = isolated && !currents.is_empty();
        let dt = info.dt_s;
        let duration = (tr.len().saturating_sub(1)) as f64 * dt;
        let tv = currents
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .sum::<f64>();
        let energy = info.coil_resistance_ohm.map(|r| {
            // The current is held over each plant step: the rectangle rule is exact.
            currents
                .iter()
                .take(currents.len().saturating_sub(1))
                .map(|i| r * i * i * dt)
                .sum::<f64>()
        });
        let outside = info
            .envelope_m
            .map(|e| tr.x_floor(0).filter(|x| x.abs() > e).count() as f64 * dt);
        let base_shear = peak((0..tr.len()).map(|k| {
            tr.a_row(k)
                .iter()
                .zip(&info.masses)
                .map(|(a, m)| a * m)
                .sum::<f64>()
        }));
        let Counters {
            control_steps,
            zero_current_steps,
            ceiling_current_steps,
            ..
        } = out.counters;
        // The idle window: the rows of the last IDLE_WINDOW_S seconds (all of a shorter run).
        let t_end = tr.t.last().copied().unwrap_or(0.0);
        let idle_from = tr.t.partition_point(|t| *t < t_end - IDLE_WINDOW_S);
        let idle: Vec<f64> = tr.current[idle_from..].iter().flatten().copied().collect();
        let idle_current =
            (has_current && !idle.is_empty()).then(|| idle.iter().sum::<f64>() / idle.len() as f64);
        let idle_ground =
            (has_current && !idle.is_empty()).then(|| peak(tr.ag[idle_from..].iter().copied()));
        let at_limit = (has_current && control_steps > 0).then(|| {
            // A step at 0 A where the ceiling is 0 counts once.
            let both = zero_current_steps + ceiling_current_steps;
            both.min(control_steps) as f64 / control_steps as f64
        });
        Summary {
            controller: info.controller.clone(),
            record: info.record.clone(),
            scale: info.scale,
            pga_g: info.pga_g,
            duration_s: info.duration_s,
            dt_s: info.dt_s,
            ts_s: info.ts_s,
            peak_abs_accel_mps2,
            rms_abs_accel_mps2,
            peak_rel_disp_m,
            peak_drift_m,
            peak_isolator_stroke_m: stroke,
            left_envelope: stroke.zip(info.envelope_m).map(|(s, e)| s > e),
            peak_current_a: has_current.then(|| peak(currents.iter().copied())),
            rms_current_a: has_current.then(|| rms(currents.iter().copied())),
            current_tv_a_per_s: (has_current && duration > 0.0).then(|| tv / duration),
            coil_energy_j: energy.filter(|_| has_current),
            idle_current_a: idle_current,
            idle_window_peak_ground_mps2: idle_ground,
            time_outside_envelope_s: outside,
            peak_base_shear_n: base_shear,
            rms_force_error_n: (!errors.is_empty()).then(|| rms(errors.iter().copied())),
            peak_force_error_n: (!errors.is_empty()).then(|| peak(errors.iter().copied())),
            counters: out.counters,
            current_at_limit_fraction: at_limit,
            diverged_at_s: out.diverged_at_s,
            wall_time_s: out.wall_time_s,
            faults: None,
            warnings: Vec::new(),
        }
    }

    /// Writes `summary.json` (pretty-printed).
    pub fn write_json(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(path, text + "\n")
    }

    /// Reads a `summary.json`.
    pub fn read_json(path: &Path) -> crate::error::Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
        serde_json::from_str(&text).map_err(|e| Error::Json {
            path: path.to_path_buf(),
            line: Some(e.line()),
            column: Some(e.column()),
            message: e.to_string(),
        })
    }

    /// The peak-response table as fixed-width text.
    pub fn table(&self) -> String {
        let mut s = String::new();
        let n = self.peak_abs_accel_mps2.len();
        s.push_str(&format!(
            "controller {}  record {} x{} (PGA {:.3} g)  {:.2} s  (dt {} s, ts {} s)\n",
            self.controller,
            self.record,
            self.scale,
            self.pga_g,
            self.duration_s,
            self.dt_s,
            self.ts_s
        ));
        s.push_str("floor  peak |a| (m/s2)  rms a (m/s2)  peak |x_r| (mm)  peak drift (mm)\n");
        for i in 0..n {
            s.push_str(&format!(
                "{:>5}  {:>15.4}  {:>12.4}  {:>15.3}  {:>15.3}\n",
                i + 1,
                self.peak_abs_accel_mps2[i],
                self.rms_abs_accel_mps2[i],
                self.peak_rel_disp_m[i] * 1e3,
                self.peak_drift_m[i] * 1e3
            ));
        }
        if let Some(st) = self.peak_isolator_stroke_m {
            s.push_str(&format!(
                "isolator stroke {:.3} mm{}",
                st * 1e3,
                if self.left_envelope == Some(true) {
                    " (LEFT the identification envelope)"
                } else {
                    ""
                }
            ));
            if let (Some(p), Some(r)) = (self.peak_current_a, self.rms_current_a) {
                s.push_str(&format!(", current peak {p:.3} A rms {r:.3} A"));
            }
            s.push('\n');
        }
        if let (Some(r), Some(p)) = (self.rms_force_error_n, self.peak_force_error_n) {
            s.push_str(&format!(
                "force error (desired - produced): rms {r:.2} N, peak {p:.2} N\n"
            ));
        }
        let c = &self.counters;
        if c.solver_failures + c.fallbacks + c.inverse_out_of_range_steps > 0 {
            s.push_str(&format!(
                "solver failures {}, fallbacks {}, network out-of-range steps {}\n",
                c.solver_failures, c.fallbacks, c.inverse_out_of_range_steps
            ));
        }
        if let Some(t) = self.diverged_at_s {
            s.push_str(&format!(
                "DIVERGED at t = {t:.3} s: the run was stopped there\n"
            ));
        }
        s.push_str(&format!("wall time {:.3} s\n", self.wall_time_s));
        s
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// Writes `timeseries.csv`: `t_s, ag_mps2, x1_m.., v1_mps.., a1_mps2.., current_a, f_desired_n,
/// f_isolator_n` ([`crate::timeseries::header`]), one row per plant step (empty cells where a
/// value does not apply); [`crate::timeseries::read_timeseries`] reads it back.
pub fn write_timeseries(path: &Path, out: &RunOutput) -> std::io::Result<()> {
    let n = out.trace.floors;
    let f = std::fs::File::create(path)?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", crate::timeseries::header(n).join(","))?;
    let tr = &out.trace;
    let mut line = String::with_capacity(256);
    for k in 0..tr.len() {
        line.clear();
        use std::fmt::Write as _;
        let _ = write!(line, "{},{:e}", fmt_time(tr.t[k]), tr.ag[k]);
        for arr in [tr.x_row(k), tr.v_row(k), tr.a_row(k)] {
            for v in arr.iter() {
                let _ = write!(line, ",{v:e}");
            }
        }
        let _ = write!(
            line,
            ",{},{},{}",
            opt(tr.current[k]),
            opt(tr.f_desired[k]),
            opt(tr.f_isolator[k])
        );
        writeln!(w, "{line}")?;
    }
    w.flush()
}

fn fmt_time(t: f64) -> String {
    // Times are multiples of dt: print them short and exact enough.
    let s = format!("{t:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Seconds after a fault over which its response is reported (s).
pub const FAULT_WINDOW_S: f64 = 5.0;

/// A fault and the response after it, in `summary.json` (`faults`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultReport {
    /// What failed (`coil-open`, …).
    pub kind: String,
    /// When (s).
    pub t_s: f64,
    /// Until when (s), for a windowed sensor fault.
    pub until_s: Option<f64>,
    /// The channel of a sensor fault (`x`, `v`, `ag`, with the floor, e.g. `v1`).
    pub channel: Option<String>,
    /// Peak absolute floor acceleration, max over floors, in the 5 s after the fault (m/s²).
    pub peak_accel_after_mps2: f64,
    /// RMS absolute floor acceleration, max over floors, in the 5 s after the fault (m/s²).
    pub rms_accel_after_mps2: f64,
    /// Peak coil current in the 5 s after the fault (A).
    pub peak_current_after_a: f64,
}

/// The fault reports of a run.
pub fn fault_reports(faults: &[FaultConfig], trace: &Trace) -> Vec<FaultReport> {
    faults
        .iter()
        .map(|f| {
            let rows: Vec<usize> = (0..trace.len())
                .filter(|&k| trace.t[k] >= f.t_s && trace.t[k] <= f.t_s + FAULT_WINDOW_S)
                .collect();
            let mut peak = 0.0_f64;
            let mut rms = 0.0_f64;
            for i in 0..trace.floors {
                let (mut p, mut s2) = (0.0_f64, 0.0);
                for &k in &rows {
                    let a = trace.a_row(k)[i];
                    p = p.max(a.abs());
                    s2 += a * a;
                }
                peak = peak.max(p);
                if !rows.is_empty() {
                    rms = rms.max((s2 / rows.len() as f64).sqrt());
                }
            }
            let peak_current = rows
                .iter()
                .filter_map(|&k| trace.current[k])
                .fold(0.0_f64, |m, i| m.max(i.abs()));
            let channel = f.channel.map(|c| {
                let base = match c {
                    Channel::X => "x",
                    Channel::V => "v",
                    Channel::Ag => "ag",
                };
                match f.floor {
                    Some(n) => format!("{base}{n}"),
                    None => base.to_string(),
                }
            });
            FaultReport {
                kind: f.kind.label().into(),
                t_s: f.t_s,
                until_s: f.duration_s.map(|d| f.t_s + d),
                channel,
                peak_accel_after_mps2: peak,
                rms_accel_after_mps2: rms,
                peak_current_after_a: peak_current,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    // The writer here, its one reader in `timeseries` (the dependency runs report -> timeseries).
    #[test]
    fn what_the_writer_writes_reads_back() {
        let n = 2;
        let steps = 7;
        let v = |k: usize, s: f64| (k as f64 + 1.0) * s / 3.0;
        let trace = crate::sim::Trace {
            floors: n,
            t: (0..steps).map(|k| k as f64 * 1e-3).collect(),
            ag: (0..steps).map(|k| v(k, -9.81)).collect(),
            x: (0..steps * n).map(|k| v(k, 1e-3)).collect(),
            v: (0..steps * n).map(|k| v(k, -0.2)).collect(),
            a: (0..steps * n).map(|k| v(k, 1e-300)).collect(),
            current: (0..steps)
                .map(|k| (k % 3 != 0).then(|| v(k, 6.0)))
                .collect(),
            f_desired: (0..steps)
                .map(|k| (k % 2 == 0).then(|| v(k, -400.0)))
                .collect(),
            f_isolator: (0..steps).map(|k| Some(v(k, 123.456))).collect(),
        };
        let out = crate::sim::RunOutput {
            trace: trace.clone(),
            counters: Default::default(),
            diverged_at_s: None,
            wall_time_s: 0.0,
        };
        let dir = std::env::temp_dir().join(format!("mre-timeseries-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("timeseries.csv");
        write_timeseries(&path, &out).unwrap();
        let back = crate::timeseries::read_timeseries(&path, n).unwrap();
        let other = crate::timeseries::read_timeseries(&path, 1)
            .unwrap_err()
            .to_string();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            other.contains("line 1: header") && other.contains("1-floor layout"),
            "{other}"
        );
        // Times are written with 6 decimals (multiples of dt); everything else exactly.
        for (a, b) in trace.t.iter().zip(&back.t) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        let rest = |t: &crate::sim::Trace| {
            (
                t.floors,
                t.ag.clone(),
                t.x.clone(),
                t.v.clone(),
                t.a.clone(),
            )
        };
        assert_eq!(rest(&back), rest(&trace));
        assert_eq!(
            (&back.current, &back.f_desired, &back.f_isolator),
            (&trace.current, &trace.f_desired, &trace.f_isolator)
        );
    }
}
