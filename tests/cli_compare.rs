//! `mre-sim compare` on a shortened record: every output exists and parses, every controller ran.

use std::path::PathBuf;

use clap::Parser;
use mre_sim::cli::{dispatch, Cli};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mre-tests-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn compare_writes_every_run_table_and_figure() {
    let dir = tmp("compare");
    let args = [
        "mre-sim",
        "compare",
        "--duration",
        "4",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ];
    dispatch(Cli::try_parse_from(args).unwrap()).unwrap();

    let mut rd = csv::Reader::from_path(dir.join("table.csv")).unwrap();
    let headers = rd.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    let names: Vec<String> = rows.iter().map(|r| r[0].to_string()).collect();
    // Fixed base, two passive currents and every registered controller but passive.
    let expected = 3 + mre_sim::controllers::NAMES
        .iter()
        .filter(|n| **n != "passive")
        .count();
    assert_eq!(rows.len(), expected, "{names:?}");
    assert_eq!(names[0], "fixed-base");
    for n in mre_sim::controllers::NAMES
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
