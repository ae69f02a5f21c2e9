//! `mre-sim compare` on a shortened record: every output exists and parses, every controller ran.

use mre_control::mpc::MpcSettings;
use mre_tests::{run_cli, tmp};

/// Control steps of a run whose desired force breaks |u| ≤ u_max or |u − u_prev| ≤ Δu_max,
/// with u_prev the force the isolator produced at the previous control instant (what the MPC
/// is told it applied). Returns (violations, summary).
fn mpc_violations(run_dir: &std::path::Path, ratio: usize) -> (usize, serde_json::Value) {
    let d = MpcSettings::default();
    // Interior-point solutions (Clarabel) sit inside their bounds only to the solver tolerance.
    let tol = 1e-4 * d.u_max;
    let mut rd = csv::Reader::from_path(run_dir.join("timeseries.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    let mut bad = 0;
    let mut prev_produced: Option<f64> = None;
    for r in rows.iter().step_by(ratio) {
        let u: f64 = r[12]
            .parse()
            .expect("an MPC run fills f_desired_n at every step");
        let produced: f64 = r[13].parse().unwrap();
        let over = u.abs() > d.u_max + tol;
        let jump = prev_produced.is_some_and(|p| (u - p).abs() > d.du_max + tol);
        bad += usize::from(over || jump);
        prev_produced = Some(produced);
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    (bad, s)
}

#[test]
fn compare_writes_every_run_table_and_figure() {
    let dir = tmp("compare");
    let args = [
        "compare",
        "--duration",
        "4",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ];
    run_cli(&args).unwrap();

    let mut rd = csv::Reader::from_path(dir.join("table.csv")).unwrap();
    let headers = rd.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    let names: Vec<String> = rows.iter().map(|r| r[0].to_string()).collect();
    // Fixed base, two passive currents, every registered controller but passive, and the two
    // extra band options of mpc-nn.
    let expected = 5 + mre_control::registry::NAMES
        .iter()
        .filter(|n| **n != "passive")
        .count();
    assert_eq!(rows.len(), expected, "{names:?}");
    assert_eq!(names[0], "fixed-base");
    for n in mre_control::registry::NAMES
        .iter()
        .filter(|n| **n != "passive")
    {
        assert!(
            names.iter().any(|x| x == n),
            "controller {n} missing from the table: {names:?}"
        );
    }
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    for r in &rows {
        let a1: f64 = r[col("a1_peak_mps2")].parse().unwrap();
        assert!(a1.is_finite() && a1 > 0.0, "{:?}", r);
        let red: f64 = r[col("a1_peak_reduction_pct")].parse().unwrap();
        assert!(red.is_finite());
    }
    // The fixed base is the reference: 0 % reduction against itself.
    let red0: f64 = rows[0][col("a3_peak_reduction_pct")].parse().unwrap();
    assert!(red0.abs() < 1e-12);

    for n in &names {
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(n).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(s["controller"], n.as_str());
        assert!((s["duration_s"].as_f64().unwrap() - 4.0).abs() < 1e-12);
        let ts = csv::Reader::from_path(dir.join(n).join("timeseries.csv"))
            .unwrap()
            .records()
            .count();
        let diverged = !s["diverged_at_s"].is_null();
        assert!(ts == 4001 || diverged, "{n}: {ts} rows");
    }
    // MPC variants: every |u| or |Δu| bound holds except where the band overrode it or a
    // fallback command was used (both counted in the summary).
    for n in names.iter().filter(|n| n.starts_with("mpc")) {
        let (bad, s) = mpc_violations(&dir.join(n), 5);
        let allowed =
            s["bounds_relaxed_steps"].as_u64().unwrap() + s["fallbacks"].as_u64().unwrap();
        assert!(
            bad as u64 <= allowed,
            "{n}: {bad} steps break a bound, only {allowed} relaxed or fallback"
        );
    }
    let md = std::fs::read_to_string(dir.join("table.md")).unwrap();
    assert!(md.contains("| fixed-base |") && md.contains("Reductions against the fixed base"));
    for f in [
        "acceleration.svg",
        "displacement.svg",
        "drift.svg",
        "transmissibility.svg",
        "force.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(svg.starts_with("<svg") || svg.contains("<svg"), "{f}");
        assert!(svg.trim_end().ends_with("</svg>"), "{f}");
    }
}

#[test]
fn strict_mpc_never_breaks_its_bounds_without_a_fallback() {
    let dir = tmp("strict");
    let cfg = dir.with_extension("toml");
    std::fs::write(&cfg, "[controllers.mpc]\nrelax_rate_to_band = false\n").unwrap();
    for ctl in ["mpc-analytic", "mpc-nn"] {
        let out = dir.join(ctl);
        let args = [
            "run",
            "--controller",
            ctl,
            "--duration",
            "6",
            "--scale",
            "0.5",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        run_cli(&args).unwrap();
        let (bad, s) = mpc_violations(&out, 5);
        assert_eq!(s["bounds_relaxed_steps"].as_u64().unwrap(), 0, "{ctl}");
        let fallbacks = s["fallbacks"].as_u64().unwrap();
        assert!(
            bad as u64 <= fallbacks,
            "{ctl}: {bad} violations, {fallbacks} fallbacks"
        );
        // The MPC did solve its QPs (the check is not vacuous).
        assert!(s["solver_iterations"].as_u64().unwrap() > 0);
    }
}
