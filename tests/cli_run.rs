//! The `mre-sim run` command and its output contract (summary.json, timeseries.csv).

use std::path::Path;

use mre_tests::{run_cli, tmp};

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

const SUMMARY_KEYS: &[&str] = &[
    "controller",
    "record",
    "scale",
    "duration_s",
    "dt_s",
    "ts_s",
    "peak_abs_accel_mps2",
    "rms_abs_accel_mps2",
    "peak_rel_disp_m",
    "peak_drift_m",
    "peak_isolator_stroke_m",
    "left_envelope",
    "peak_current_a",
    "wall_time_s",
];

const COLUMNS: &str = "t_s,ag_mps2,x1_m,x2_m,x3_m,v1_mps,v2_mps,v3_mps,a1_mps2,a2_mps2,a3_mps2,current_a,f_desired_n,f_isolator_n";

#[test]
fn run_writes_the_output_contract() {
    for (ctl, extra) in [
        ("fixed-base", vec![]),
        ("passive", vec!["--current", "1.5"]),
    ] {
        let dir = tmp(ctl);
        let d = dir.to_str().unwrap();
        let mut args = vec!["run", "--controller", ctl, "--duration", "2", "--out", d];
        args.extend(extra.iter());
        run_cli(&args).unwrap();
        let s = summary(&dir);
        for k in SUMMARY_KEYS {
            assert!(s.get(k).is_some(), "{ctl}: summary.json lacks {k}");
        }
        assert_eq!(s["controller"], ctl);
        assert_eq!(s["peak_abs_accel_mps2"].as_array().unwrap().len(), 3);
        let isolated = ctl != "fixed-base";
        assert_eq!(s["peak_isolator_stroke_m"].is_null(), !isolated);
        assert_eq!(s["left_envelope"].is_null(), !isolated);
        let mut rd = csv::Reader::from_path(dir.join("timeseries.csv")).unwrap();
        let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header.join(","), COLUMNS);
        let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), 2001, "{ctl}: one row per 1 ms step over 2 s");
        for r in &rows {
            for (j, cell) in r.iter().enumerate().take(11) {
                let v: f64 = cell
                    .parse()
                    .unwrap_or_else(|_| panic!("{ctl}: cell {j} = {cell:?}"));
                assert!(v.is_finite());
            }
            assert_eq!(r[11].is_empty(), !isolated, "current column");
            if isolated {
                let i: f64 = r[11].parse().unwrap();
                assert!((0.0..=1.5).contains(&i));
            }
        }
        // The summary's peaks agree with the time series.
        let peak_a1 = rows
            .iter()
            .map(|r| r[8].parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max);
        let s_a1 = s["peak_abs_accel_mps2"][0].as_f64().unwrap();
        assert!(
            (peak_a1 - s_a1).abs() <= 1e-9 * s_a1.max(1.0),
            "{peak_a1} vs {s_a1}"
        );
    }
}

#[test]
fn bad_arguments_give_clear_errors() {
    let e = run_cli(&[
        "run",
        "--controller",
        "nonsense",
        "--duration",
        "1",
        "--out",
        tmp("x").to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(e.to_string().contains("unknown controller"), "{e}");
    let e = run_cli(&[
        "run",
        "--record",
        "/no/such/file.AT2",
        "--out",
        tmp("y").to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("/no/such/file.AT2"), "{e:#}");
    let e = run_cli(&["run", "--ts", "0.0045", "--out", tmp("z").to_str().unwrap()]).unwrap_err();
    assert!(e.to_string().contains("multiple"), "{e}");
    let cfg = tmp("cfg.toml");
    std::fs::write(&cfg, "[structure]\nmasses = [30.0, 0.0, 30.0]\n").unwrap();
    let e = run_cli(&[
        "run",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        tmp("w").to_str().unwrap(),
    ])
    .unwrap_err();
    // As the CLI prints it: the error and its causes.
    let msg = format!("{e:#}");
    assert!(
        msg.contains("structure") && msg.contains("floor mass") && msg.contains("[2]"),
        "{msg}"
    );
}

#[test]
fn results_are_deterministic() {
    let (a, b) = (tmp("det-a"), tmp("det-b"));
    for d in [&a, &b] {
        run_cli(&[
            "run",
            "--controller",
            "passive",
            "--duration",
            "3",
            "--out",
            d.to_str().unwrap(),
        ])
        .unwrap();
    }
    let ta = std::fs::read(a.join("timeseries.csv")).unwrap();
    let tb = std::fs::read(b.join("timeseries.csv")).unwrap();
    assert!(ta == tb, "same inputs must give byte-identical time series");
}

#[test]
fn pga_scaling_is_recorded_and_bad_intensities_are_refused() {
    let dir = tmp("pga");
    let d = dir.to_str().unwrap();
    run_cli(&[
        "run",
        "--record",
        "pacoima-164",
        "--pga",
        "0.2",
        "--duration",
        "3",
        "--out",
        d,
    ])
    .unwrap();
    let s = summary(&dir);
    assert!((s["pga_g"].as_f64().unwrap() - 0.2).abs() < 1e-12, "{s}");
    let scale = s["scale"].as_f64().unwrap();
    assert!((scale - 0.2 / 1.2190).abs() < 1e-3, "scale {scale}");
    assert_eq!(s["record"], "pacoima-164");
    for bad in ["0", "-0.2", "nan", "inf"] {
        let e = run_cli(&["run", "--pga", bad, "--duration", "1", "--out", d]).unwrap_err();
        assert!(format!("{e:#}").contains("positive finite"), "{bad}: {e:#}");
    }
    let e = run_cli(&["run", "--pga", "0.2", "--scale", "2", "--out", d]).unwrap_err();
    assert!(format!("{e:#}").contains("--scale"), "{e:#}");
    let e = run_cli(&["run", "--record", "elcentro-90", "--out", d]).unwrap_err();
    let msg = format!("{e:#}");
    assert!(
        msg.contains("elcentro-270") && msg.contains("sylmar-360"),
        "{msg}"
    );
}

#[test]
fn record_command_writes_the_spectrum() {
    let dir = tmp("record-cmd");
    run_cli(&["record", "sylmar-090", "--out", dir.to_str().unwrap()]).unwrap();
    let csv = std::fs::read_to_string(dir.join("spectrum.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "period_s,psa_mps2,psa_g");
    assert_eq!(csv.lines().count(), 201);
    // Every ordinate positive and finite; the short-period end near the PGA (0.0858 g).
    let first: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((first[2] / 0.0858 - 1.0).abs() < 0.1, "{first:?}");
    assert!(dir.join("spectrum.svg").exists());
    let e = run_cli(&[
        "record",
        "sylmar-090",
        "--damping",
        "0",
        "--out",
        dir.to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("--damping"), "{e:#}");
}
