//! `suite --bound` smoke (short record, one level): the clairvoyant rows are there, the gap
//! closed is what its definition gives from the rows, and a second run reads every bound
//! from the cache and gives identical rows.

use std::time::Duration;

use mre_sim::bound::{BoundSettings, SolverSettings};
use mre_sim::config::Config;
use mre_sim::suite::{csv_text, run_suite, Role, SuiteSpec};
use mre_sim::suite_bound::{add_bounds, BoundSuiteSpec, CacheCounts};
use mre_tests::{run_cli, tmp};

fn small() -> (Config, SuiteSpec, BoundSettings) {
    let mut cfg = Config::default();
    cfg.record.duration = Some(2.0);
    let spec = SuiteSpec {
        records: vec!["elcentro".into()],
        controllers: vec!["sliding-mode".into()],
        levels_g: vec![0.3],
    };
    // An iteration budget, not a time budget: the result must not depend on the machine.
    let settings = BoundSettings {
        solver: SolverSettings {
            max_iter: 15,
            max_time: Duration::from_secs(3600),
            ..Default::default()
        },
        starts: vec!["best-constant".into()],
        ..Default::default()
    };
    (cfg, spec, settings)
}

#[test]
fn suite_bound_adds_clairvoyant_rows_gap_closed_and_reads_its_cache() {
    let (cfg, spec, settings) = small();
    let dir = tmp("suite-bound-cache");
    let _ = std::fs::remove_dir_all(&dir);
    let bspec = BoundSuiteSpec {
        settings,
        cache_dir: dir.clone(),
    };
    let mut first = run_suite(&cfg, &spec, &|_| {}).unwrap();
    let c1 = add_bounds(&cfg, &spec, &bspec, &mut first, &|_| {}).unwrap();
    assert_eq!(
        c1,
        CacheCounts {
            hits: 0,
            computed: 3
        }
    );
    let mut second = run_suite(&cfg, &spec, &|_| {}).unwrap();
    let c2 = add_bounds(&cfg, &spec, &bspec, &mut second, &|_| {}).unwrap();
    assert_eq!(
        c2,
        CacheCounts {
            hits: 3,
            computed: 0
        }
    );
    assert_eq!(csv_text(&first), csv_text(&second));

    let clair: Vec<_> = first
        .rows
        .iter()
        .filter(|r| r.role == Role::Clairvoyant)
        .collect();
    let names: Vec<&str> = clair.iter().map(|r| r.configuration.as_str()).collect();
    assert_eq!(
        names,
        ["clairvoyant-j1", "clairvoyant-j2", "clairvoyant-mix"]
    );
    // The gap closed from its definition, with the references taken from the rows.
    let sweep: Vec<_> = first
        .rows
        .iter()
        .filter(|r| matches!(r.role, Role::Sweep | Role::BestConstant) && !r.j.diverged)
        .collect();
    let best_j1 = sweep
        .iter()
        .map(|r| r.j.peak_accel)
        .fold(f64::INFINITY, f64::min);
    let best_j2 = sweep
        .iter()
        .map(|r| r.j.rms_accel)
        .fold(f64::INFINITY, f64::min);
    let bound_j1 = clair
        .iter()
        .map(|r| r.j.peak_accel)
        .fold(f64::INFINITY, f64::min);
    let bound_j2 = clair
        .iter()
        .map(|r| r.j.rms_accel)
        .fold(f64::INFINITY, f64::min);
    // The bound starts at the best constant current and only keeps improvements.
    assert!(bound_j1 < best_j1 && bound_j2 < best_j2);
    for r in &first.rows {
        let g1 = (best_j1 - r.j.peak_accel) / (best_j1 - bound_j1);
        let g2 = (best_j2 - r.j.rms_accel) / (best_j2 - bound_j2);
        assert!((r.gap_closed[0] - g1).abs() < 1e-12, "{}", r.configuration);
        assert!((r.gap_closed[1] - g2).abs() < 1e-12, "{}", r.configuration);
    }
    let csv = csv_text(&first);
    assert!(csv.lines().next().unwrap().contains("J2_gap_closed"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cli_suite_bound_smoke_writes_the_gap_table_and_refuses_a_bad_budget() {
    let dir = tmp("suite-bound-cli");
    let args = |t: &str| {
        vec![
            "suite".to_string(),
            "--records".into(),
            "sylmar-360".into(),
            "--controllers".into(),
            "sliding-mode".into(),
            "--levels".into(),
            "0.2".into(),
            "--duration".into(),
            "1.5".into(),
            "--bound".into(),
            "--bound-starts".into(),
            "best-constant".into(),
            "--bound-max-iter".into(),
            "5".into(),
            "--bound-max-time".into(),
            t.into(),
            "--no-plots".into(),
            "--quiet".into(),
            "--out".into(),
            dir.to_str().unwrap().into(),
        ]
    };
    let a = args("60");
    run_cli(&a.iter().map(String::as_str).collect::<Vec<_>>()).unwrap();
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("gap closed") && md.contains("clairvoyant-mix"),
        "{md}"
    );
    assert_eq!(
        std::fs::read_dir(dir.join("bound-cache")).unwrap().count(),
        3
    );
    let a = args("0");
    let e = run_cli(&a.iter().map(String::as_str).collect::<Vec<_>>()).unwrap_err();
    assert!(format!("{e:#}").contains("--bound-max-time"), "{e:#}");
}
