//! What a Monte Carlo reports: `robust.csv` (one row per run), the statistics of each
//! configuration and `summary.md`.

use std::fmt::Write as _;
use std::path::Path;

use super::{Nominal, RobustResult, RobustRow, RobustSpec};
use crate::config::{Config, RobustConfig};
use crate::error::{Error, Result};
use crate::indices::{csv_num, md_num, ratio};
use crate::suite;

/// `robust.csv` text: one row per run, the sampled parameters and the indices.
pub fn csv_text(res: &RobustResult) -> String {
    let n = res.floors;
    let mut h: Vec<String> = ["record", "level_g", "run", "configuration"]
        .map(String::from)
        .to_vec();
    for what in ["mass", "stiffness", "damping"] {
        h.extend((1..=n).map(|i| format!("f_{what}_{i}")));
    }
    h.extend(
        mre_model::isolator::PARAM_NAMES
            .iter()
            .map(|p| format!("f_{p}")),
    );
    h.extend(
        [
            "f_btu_mu",
            "delay_periods",
            "noise_x_m",
            "noise_v_mps",
            "noise_ag_mps2",
            "diverged_at_s",
        ]
        .map(String::from),
    );
    h.extend(
        suite::csv_header()
            .into_iter()
            .filter(|c| c.starts_with('J') && !c.contains("_vs_") && !c.ends_with("_gap_closed")),
    );
    h.extend(
        [
            "J1_vs_best_constant_for_J1",
            "J2_vs_best_constant_for_J2",
            "J2_vs_J1_best_constant",
            "J2_vs_nominal",
            "best_constant_for_J1_a",
            "best_constant_for_J2_a",
        ]
        .map(String::from),
    );
    let mut s = h.join(",");
    s.push('\n');
    for r in &res.rows {
        let mut cells = vec![
            r.record.clone(),
            format!("{}", r.level_g),
            r.run.to_string(),
            r.configuration.clone(),
        ];
        let smp = &r.sample;
        for v in smp.mass.iter().chain(&smp.stiffness).chain(&smp.damping) {
            cells.push(csv_num(*v));
        }
        cells.extend(smp.isolator.iter().map(|v| csv_num(*v)));
        cells.push(csv_num(smp.btu_mu));
        cells.push(smp.delay_periods.to_string());
        cells.extend(r.noise.iter().map(|v| csv_num(*v)));
        cells.push(r.diverged_at_s.map_or(String::new(), csv_num));
        cells.extend(r.j.values().iter().map(|v| csv_num(*v)));
        cells.extend(
            r.vs_best
                .iter()
                .chain([&r.j2_vs_j1_best, &r.j2_vs_nominal])
                .map(|v| csv_num(*v)),
        );
        let currents = res
            .nominal
            .iter()
            .find(|c| c.record == r.record && c.level_g == r.level_g)
            .map_or([f64::NAN; 2], |c| c.best_current_a);
        cells.extend(currents.map(csv_num));
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Percentile `p` (0–100) of the finite values, linear between order statistics; NaN if none.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = (p / 100.0).clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Statistics of one configuration in one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Runs.
    pub runs: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// J1 and J2: [nominal, median, p5, p95, worst].
    pub j1: [f64; 5],
    /// J2: [nominal, median, p5, p95, worst].
    pub j2: [f64; 5],
    /// J1 / the J1-best constant's J1 (same plant): [median, p95, worst].
    pub j1_vs_best: [f64; 3],
    /// J2 / the J2-best constant's J2 (same plant): [median, p95, worst].
    pub j2_vs_best: [f64; 3],
    /// Median of J2 / the J1-best constant's J2 (same plant): the reference before the
    /// per-index one.
    pub j2_vs_j1_best_median: f64,
    /// J2 over the runs that did not diverge: [median, p95].
    pub j2_stable: [f64; 2],
    /// Fraction of the runs whose J2 beats the J2-best constant current's on the same plant.
    pub j2_beats_best: f64,
}

/// The statistics of every configuration of a case (nominal order).
pub fn stats(res: &RobustResult, case: &Nominal) -> Vec<(String, Stats)> {
    case.runs
        .iter()
        .map(|(name, nom)| {
            let rows: Vec<&RobustRow> = res
                .rows
                .iter()
                .filter(|r| {
                    r.record == case.record && r.level_g == case.level_g && &r.configuration == name
                })
                .collect();
            let col = |f: &dyn Fn(&RobustRow) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<_>>();
            let five = |v: Vec<f64>, nominal: f64| {
                [
                    nominal,
                    percentile(&v, 50.0),
                    percentile(&v, 5.0),
                    percentile(&v, 95.0),
                    v.iter().copied().fold(f64::NAN, f64::max),
                ]
            };
            let three = |v: Vec<f64>| {
                [
                    percentile(&v, 50.0),
                    percentile(&v, 95.0),
                    v.iter().copied().fold(f64::NAN, f64::max),
                ]
            };
            let beats = rows.iter().filter(|r| r.vs_best[1] < 1.0).count();
            (
                name.clone(),
                Stats {
                    runs: rows.len(),
                    diverged: rows.iter().filter(|r| r.j.diverged).count(),
                    j1: five(col(&|r| r.j.peak_accel), nom.peak_accel),
                    j2: five(col(&|r| r.j.rms_accel), nom.rms_accel),
                    j1_vs_best: three(col(&|r| r.vs_best[0])),
                    j2_vs_best: three(col(&|r| r.vs_best[1])),
                    j2_vs_j1_best_median: percentile(&col(&|r| r.j2_vs_j1_best), 50.0),
                    j2_beats_best: ratio(beats as f64, rows.len() as f64),
                    j2_stable: {
                        let v: Vec<f64> = rows
                            .iter()
                            .filter(|r| !r.j.diverged)
                            .map(|r| r.j.rms_accel)
                            .collect();
                        [percentile(&v, 50.0), percentile(&v, 95.0)]
                    },
                },
            )
        })
        .collect()
}

/// `summary.md`: per case, each configuration's distribution against its nominal run and the
/// nominal plant's best constant currents (each index against the one best for it).
pub fn summary_markdown(res: &RobustResult, spec: &RobustSpec, rc: &RobustConfig) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Robustness: Monte Carlo over plant–model mismatch\n");
    let _ = writeln!(
        s,
        "{} runs per configuration, seed {}; {:?} factors, half-widths: masses ±{:.0} %, storey \
         stiffness ±{:.0} %, storey damping ±{:.0} %, every isolator parameter ±{:.0} %, BTU μ \
         ±{:.0} %; sensor noise {:.1} % of each channel's RMS in the controller's nominal run; \
         delay 0–{} control periods. The controllers keep the nominal model. \
         **best-constant-j1** and **best-constant-j2** are the passive currents that are best \
         for J1 (lowest J1) and for J2 (lowest J2) on the nominal plant, each run on the same \
         perturbed plant (settings chosen without knowing the perturbation). Each index is \
         judged against the constant best for it: the J1/best columns divide by \
         best-constant-j1's J1 on the same plant, the J2/best columns and \"J2 beats best\" by \
         best-constant-j2's J2; \"J2/J1-best median\" is J2 over best-constant-j1's J2 (the \
         reference before). J1 = peak, J2 = RMS absolute floor acceleration, max over floors (m/s²). Percentiles \
         and worst are over every run, diverged ones included (a run stops at the 50 mm stroke \
         stop or a non-finite state); the last two columns leave the diverged runs out.\n",
        spec.n,
        spec.seed,
        rc.distribution,
        rc.mass * 100.0,
        rc.stiffness * 100.0,
        rc.damping * 100.0,
        rc.isolator * 100.0,
        rc.btu_mu * 100.0,
        rc.noise_fraction * 100.0,
        rc.delay_max_periods
    );
    for case in &res.nominal {
        let _ = writeln!(
            s,
            "\n## {} at PGA {} g (nominal best constant currents: {:.2} A for J1, {:.2} A for J2)\n",
            case.record, case.level_g, case.best_current_a[0], case.best_current_a[1]
        );
        let _ = writeln!(
            s,
            "| configuration | runs | diverged | J2 nominal | J2 median | J2 p5 | J2 p95 | J2 worst | J2 median/nominal | J1 nominal | J1 median | J1 p5 | J1 p95 | J1 worst | J2/best median | J2/best p95 | J2/best worst | J1/best median | J1/best p95 | J2/J1-best median | J2 beats best | J2 median, stable runs | J2 p95, stable runs |"
        );
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for (name, st) in stats(res, case) {
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} % | {} | {} |",
                st.runs,
                st.diverged,
                md_num(st.j2[0], 3),
                md_num(st.j2[1], 3),
                md_num(st.j2[2], 3),
                md_num(st.j2[3], 3),
                md_num(st.j2[4], 3),
                md_num(ratio(st.j2[1], st.j2[0]), 3),
                md_num(st.j1[0], 2),
                md_num(st.j1[1], 2),
                md_num(st.j1[2], 2),
                md_num(st.j1[3], 2),
                md_num(st.j1[4], 2),
                md_num(st.j2_vs_best[0], 3),
                md_num(st.j2_vs_best[1], 3),
                md_num(st.j2_vs_best[2], 3),
                md_num(st.j1_vs_best[0], 3),
                md_num(st.j1_vs_best[1], 3),
                md_num(st.j2_vs_j1_best_median, 3),
                st.j2_beats_best * 100.0,
                md_num(st.j2_stable[0], 3),
                md_num(st.j2_stable[1], 3)
            );
        }
    }
    s
}

/// Writes `robust.csv` and `summary.md` (which ends with what shaped the runs, from `cfg`)
/// into `dir`.
pub fn write_outputs(
    dir: &Path,
    res: &RobustResult,
    spec: &RobustSpec,
    cfg: &Config,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    // Whole files or none (issue 21, class 11).
    crate::atomic::write_text(&dir.join("robust.csv"), &csv_text(res))?;
    let md = summary_markdown(res, spec, &cfg.robust) + &crate::provenance::shaped_by_markdown(cfg);
    crate::atomic::write_text(&dir.join("summary.md"), &md)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 25.0), 2.0);
        assert!((percentile(&v, 95.0) - 4.8).abs() < 1e-12);
        assert!(percentile(&[], 50.0).is_nan());
    }
}
