//! `compare --planar` and `suite --planar` (DESIGN §9, §14): pad laws on record pairs
//! against the fixed base and the per-index best pair of constant currents.
//!
//! The constant-current reference of each index is the best of a sweep of pad-current
//! pairs: equal currents on both pads in the 1-D sweep's steps ([`sweep_currents`], 0.25 A)
//! and the full grid of both pads in 1 A steps ([`GRID_STEP_A`]; the 0.25 A grid would be
//! 625 runs a case). Each index's best is taken on its own, so the reference of one index
//! may be a different pair from another's.

use std::fmt::Write as _;

use mre_model::planar::{Plan, PADS};

use crate::config::Config;
use crate::error::Result;
use crate::indices::sweep_currents;
use crate::planar_controllers::PlanarLaw;
use crate::planar_report::{PlanarScenario, PlanarSummary};

/// Step of the full two-pad grid of constant currents (A).
pub const GRID_STEP_A: f64 = 1.0;

/// The pad laws compared by default: the MPC on the planar model, the literature baselines
/// and the two-stage MPCs, each per pad; the tied twin of each 1-D law is added by
/// [`default_laws`].
pub const DEFAULT_CONTROLLERS: [&str; 10] = [
    "planar-nmpc",
    "planar-mpc-nn",
    "planar-mpc-analytic",
    "mpc-nn",
    "mpc-analytic",
    "on-off",
    "lyapunov",
    "clipped-optimal",
    "lqr-inverse",
    "sliding-mode",
];

/// One column of a planar table: name, unit, and its value in a summary.
pub type Index = (&'static str, &'static str, fn(&PlanarSummary) -> f64);

/// The planar indices of a table, in column order.
pub const INDICES: [Index; 7] = [
    ("J1 corner", "m/s²", |s| s.peak_corner_accel_mps2),
    ("peak θ", "mrad", |s| s.peak_theta_rad * 1e3),
    ("peak θ̈", "rad/s²", |s| s.peak_theta_ddot_radps2),
    ("J1 x", "m/s²", |s| s.x.peak_abs_accel_mps2),
    ("J1 y", "m/s²", |s| s.y.peak_abs_accel_mps2),
    ("J2 x", "m/s²", |s| s.x.rms_abs_accel_mps2),
    ("J2 y", "m/s²", |s| s.y.rms_abs_accel_mps2),
];

/// Every controller of `names` per pad and tied, in that order (a planar MPC once: it
/// has no tied twin).
pub fn default_laws(names: &[String]) -> Result<Vec<PlanarLaw>> {
    let mut v = Vec::new();
    for n in names {
        v.push(PlanarLaw::controller(n, false)?);
        if mre_control::planar_registry::is_planar_mpc(n)
            && n != mre_control::planar_registry::PLANAR_NMPC
        {
            continue; // one QP for both pads' forces: nothing to tie
        }
        v.push(PlanarLaw::controller(n, true)?);
    }
    Ok(v)
}

/// The constant current pairs of the sweep (A): equal currents at 0.25 A, then the full
/// grid at 1 A without its diagonal (already swept).
pub fn current_pairs(i_max: f64) -> Vec<[f64; PADS]> {
    let mut v: Vec<[f64; PADS]> = sweep_currents(i_max).into_iter().map(|i| [i, i]).collect();
    let n = (i_max / GRID_STEP_A + 1e-9).floor() as usize;
    for a in 0..=n {
        for b in 0..=n {
            if a != b {
                v.push([a as f64 * GRID_STEP_A, b as f64 * GRID_STEP_A]);
            }
        }
    }
    v
}

/// The best constant pair of one index: its value and the pair (A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Best {
    /// The index's lowest value over the sweep.
    pub value: f64,
    /// The pad currents that gave it (A).
    pub currents: [f64; PADS],
}

/// One case (a pair at a level): the fixed base, the best constant pair per index, and each
/// law's summary.
#[derive(Debug, Clone)]
pub struct PlanarCase {
    /// Record pair name.
    pub record: String,
    /// Target PGA (g), or `None` for the record as scaled by the configuration.
    pub level_g: Option<f64>,
    /// The fixed base.
    pub fixed: PlanarSummary,
    /// Best constant pair per index of [`INDICES`] (non-diverged runs only).
    pub best: Vec<Best>,
    /// Each law's label and summary.
    pub laws: Vec<(String, PlanarSummary)>,
}

/// Runs one case: the scenario `cfg` (its record a pair name) at `level_g` (if any).
pub fn run_case(cfg: &Config, level_g: Option<f64>, laws: &[PlanarLaw]) -> Result<PlanarCase> {
    let mut cfg = cfg.clone();
    if let Some(g) = level_g {
        cfg.record.pga_g = Some(g);
    }
    let sc = PlanarScenario::new(cfg.clone(), Plan::default())?;
    let fixed = sc.run_law(&PlanarLaw::FixedBase)?.0;
    let mut best = vec![
        Best {
            value: f64::INFINITY,
            currents: [0.0; PADS],
        };
        INDICES.len()
    ];
    for c in current_pairs(cfg.limits.i_max) {
        let s = sc.run_law(&PlanarLaw::Passive(c))?.0;
        if s.diverged_at_s.is_some() {
            continue;
        }
        for (b, (_, _, f)) in best.iter_mut().zip(INDICES) {
            if f(&s) < b.value {
                *b = Best {
                    value: f(&s),
                    currents: c,
                };
            }
        }
    }
    let mut out = Vec::new();
    for law in laws {
        out.push((law.label(), sc.run_law(law)?.0));
    }
    Ok(PlanarCase {
        record: sc.ground.name.clone(),
        level_g,
        fixed,
        best,
        laws: out,
    })
}

impl PlanarCase {
    /// Each law's ratios to the best constant pair, per index of [`INDICES`].
    pub fn ratios(&self, s: &PlanarSummary) -> Vec<f64> {
        INDICES
            .iter()
            .zip(&self.best)
            .map(|((_, _, f), b)| f(s) / b.value)
            .collect()
    }

    /// The case's markdown table: values of the fixed base, the best constant pair and each
    /// law, and each law's ratio to the best constant pair.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let level = self
            .level_g
            .map_or_else(String::new, |g| format!(" at {g} g"));
        let _ = writeln!(t, "### {}{level}\n", self.record);
        let head: Vec<String> = INDICES
            .iter()
            .map(|(n, u, _)| format!("{n} ({u})"))
            .collect();
        let _ = writeln!(t, "| run | {} |", head.join(" | "));
        let _ = writeln!(t, "|---|{}", "---:|".repeat(INDICES.len()));
        let row = |s: &PlanarSummary| -> String {
            INDICES
                .iter()
                .map(|(_, _, f)| format!("{:.3}", f(s)))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let _ = writeln!(t, "| fixed-base | {} |", row(&self.fixed));
        let best: Vec<String> = self
            .best
            .iter()
            .map(|b| format!("{:.3} ({}, {} A)", b.value, b.currents[0], b.currents[1]))
            .collect();
        let _ = writeln!(t, "| best constant pair | {} |", best.join(" | "));
        for (label, s) in &self.laws {
            let r: Vec<String> = self
                .ratios(s)
                .iter()
                .zip(INDICES)
                .map(|(r, (_, _, f))| format!("{:.3} ({r:.2})", f(s)))
                .collect();
            let flag = if s.diverged_at_s.is_some() {
                " DIVERGED"
            } else {
                ""
            };
            let _ = writeln!(t, "| {label}{flag} | {} |", r.join(" | "));
        }
        t += "\nIn brackets: the law's ratio to the best constant pair of that index.\n";
        t
    }
}
