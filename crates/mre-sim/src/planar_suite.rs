//! `suite --planar` (DESIGN §9, §14): the pad laws over the four record pairs and the PGA
//! levels, each case against its own per-index best pair of constant currents, and the
//! held-out summary (the El Centro and Pacoima pairs; Corralitos and Sylmar are the tuning
//! pairs, as their single components are in §9).

use std::fmt::Write as _;

use crate::config::Config;
use crate::error::Result;
use crate::planar_compare::{run_case, PlanarCase, INDICES};
use crate::planar_controllers::PlanarLaw;

/// The held-out pairs (DESIGN §9: both El Centro components and Pacoima are held out).
pub const HELD_OUT: [&str; 2] = ["elcentro-pair", "pacoima-pair"];

/// Whether a pair is held out.
pub fn is_held_out(pair: &str) -> bool {
    HELD_OUT.contains(&pair)
}

/// Runs every case: `pairs` × `levels_g`, calling `progress` with each case's name.
pub fn run(
    cfg: &Config,
    pairs: &[String],
    levels_g: &[f64],
    laws: &[PlanarLaw],
    mut progress: impl FnMut(&str),
) -> Result<Vec<PlanarCase>> {
    let mut out = Vec::new();
    for &g in levels_g {
        for p in pairs {
            progress(&format!("{p} at {g} g"));
            let mut c = cfg.clone();
            c.record.name = p.clone();
            c.record.scale = 1.0;
            out.push(run_case(&c, Some(g), laws)?);
        }
    }
    Ok(out)
}

/// The held-out table per level: each law's mean ratio to the best constant pair over the
/// held-out cases of that level, per index (and the fixed base's), ranked by J1 corner.
pub fn held_out_table(cases: &[PlanarCase], levels_g: &[f64]) -> String {
    let mut t = String::new();
    for &g in levels_g {
        let here: Vec<&PlanarCase> = cases
            .iter()
            .filter(|c| c.level_g == Some(g) && is_held_out(&c.record))
            .collect();
        let Some(first) = here.first() else { continue };
        let _ = writeln!(
            t,
            "### held-out at {g} g ({}): mean ratio to the best constant pair\n",
            here.iter()
                .map(|c| c.record.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let head: Vec<&str> = INDICES.iter().map(|(n, _, _)| *n).collect();
        let _ = writeln!(t, "| run | {} |", head.join(" | "));
        let _ = writeln!(t, "|---|{}", "---:|".repeat(INDICES.len()));
        let mean = |f: &dyn Fn(&PlanarCase) -> Vec<f64>| -> Vec<f64> {
            let mut m = vec![0.0; INDICES.len()];
            for c in &here {
                for (a, r) in m.iter_mut().zip(f(c)) {
                    *a += r / here.len() as f64;
                }
            }
            m
        };
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|r| format!("{r:.3}"))
                .collect::<Vec<_>>()
                .join(" | ")
        };
        let fixed = mean(&|c| c.ratios(&c.fixed));
        let _ = writeln!(t, "| fixed-base | {} |", fmt(&fixed));
        let mut rows: Vec<(String, Vec<f64>, bool)> = first
            .laws
            .iter()
            .enumerate()
            .map(|(k, (label, _))| {
                let diverged = here.iter().any(|c| c.laws[k].1.diverged_at_s.is_some());
                (label.clone(), mean(&|c| c.ratios(&c.laws[k].1)), diverged)
            })
            .collect();
        rows.sort_by(|a, b| a.1[0].total_cmp(&b.1[0]));
        for (label, r, diverged) in rows {
            let flag = if diverged {
                " (diverged somewhere)"
            } else {
                ""
            };
            let _ = writeln!(t, "| {label}{flag} | {} |", fmt(&r));
        }
        t += "\n";
    }
    t
}

/// Every case's table, then the held-out summary.
pub fn report(cases: &[PlanarCase], levels_g: &[f64]) -> String {
    let mut t = String::from("# suite --planar\n\n## Held-out\n\n");
    t += &held_out_table(cases, levels_g);
    t += "## Every case\n\n";
    for c in cases {
        t += &c.table();
        t += "\n";
    }
    t
}
