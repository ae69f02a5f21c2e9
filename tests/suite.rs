//! The evaluation suite: independent of the thread count byte for byte, the best constant
//! current is the sweep's minimum, and the CLI writes its files.

use std::sync::OnceLock;

use mre_sim::config::Config;
use mre_sim::suite::{csv_text, run_suite, Role, Row, SuiteResult, SuiteSpec};
use mre_tests::{run_cli, tmp};

fn small() -> (Config, SuiteSpec) {
    let mut cfg = Config::default();
    cfg.record.duration = Some(4.0);
    let spec = SuiteSpec {
        records: vec!["sylmar-090".into(), "elcentro".into()],
        controllers: vec!["mpc-nn".into(), "lqr-inverse".into()],
        levels_g: vec![0.2, 0.3],
    };
    (cfg, spec)
}

/// The small suite, run once for every test that reads its rows.
fn small_result() -> &'static SuiteResult {
    static RESULT: OnceLock<SuiteResult> = OnceLock::new();
    RESULT.get_or_init(|| {
        let (cfg, spec) = small();
        run_suite(&cfg, &spec, &|_| {}).unwrap()
    })
}

/// The rows of the small suite, case by case: (record, level (g), its rows).
fn small_cases() -> Vec<(String, f64, Vec<&'static Row>)> {
    let (_, spec) = small();
    let res = small_result();
    let mut out = Vec::new();
    for rec in &spec.records {
        for &level in &spec.levels_g {
            let case = res
                .rows
                .iter()
                .filter(|r| &r.record == rec && r.level_g == level)
                .collect();
            out.push((rec.clone(), level, case));
        }
    }
    out
}

fn with_threads(n: usize) -> String {
    let (cfg, spec) = small();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap();
    let res = pool.install(|| run_suite(&cfg, &spec, &|_| {})).unwrap();
    csv_text(&res)
}

#[test]
fn one_and_two_threads_give_identical_suite_csv() {
    let one = with_threads(1);
    let two = with_threads(2);
    assert_eq!(one, two);
    // 2 records × 2 levels × (fixed base + 25 currents + 2 controllers), plus the header.
    assert_eq!(one.lines().count(), 1 + 2 * 2 * 28);
}

#[test]
fn best_constant_is_the_sweep_minimum_and_the_reference_of_ratios() {
    for (rec, level, case) in small_cases() {
        let best: Vec<_> = case
            .iter()
            .filter(|r| r.role == Role::BestConstant)
            .collect();
        assert_eq!(best.len(), 1, "{rec} {level}");
        let b = best[0];
        for r in case
            .iter()
            .filter(|r| r.role == Role::Sweep && !r.j.diverged)
        {
            assert!(
                b.j.peak_accel <= r.j.peak_accel,
                "{rec} {level}: {}",
                r.configuration
            );
        }
        assert!((b.vs_passive[0] - 1.0).abs() < 1e-12);
        let fixed = case.iter().find(|r| r.role == Role::FixedBase).unwrap();
        assert!((fixed.vs_fixed[1] - 1.0).abs() < 1e-12);
        // The record was scaled to the level.
        assert!(case.iter().all(|r| r.scale > 0.0));
    }
}

#[test]
fn cli_suite_writes_its_files_and_refuses_bad_levels() {
    let dir = tmp("suite-cli");
    run_cli(&[
        "suite",
        "--records",
        "sylmar-360",
        "--controllers",
        "sliding-mode",
        "--levels",
        "0.1",
        "--duration",
        "3",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ])
    .unwrap();
    for f in [
        "suite.csv",
        "summary.md",
        "heatmap_j1.svg",
        "heatmap_j2.svg",
        "pga_sylmar-360.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("sliding-mode") && md.contains("best-constant"),
        "{md}"
    );
    let e = run_cli(&[
        "suite",
        "--levels",
        "-0.1",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ])
    .unwrap_err();
    assert!(format!("{e:#}").contains("positive"), "{e:#}");
}

/// Each index is judged against the constant current best for THAT index: on a case where the
/// J1-best and the J2-best constants differ, the ratios equal the controller's index over the
/// per-index minimum of the sweep, computed here from the sweep rows, and the J1-chosen
/// columns keep the old reference.
#[test]
fn each_index_is_judged_against_the_constant_best_for_it() {
    let res = small_result();
    let mut differing = 0;
    for (rec, level, case) in small_cases() {
        let sweep: Vec<_> = case
            .iter()
            .filter(|r| matches!(r.role, Role::Sweep | Role::BestConstant) && !r.j.diverged)
            .collect();
        // The per-index minima and the currents that reach them (first = lower current).
        let argmin = |f: &dyn Fn(&mre_sim::indices::Indices) -> f64| {
            let mut best = (f64::INFINITY, f64::NAN);
            for r in &sweep {
                if f(&r.j) < best.0 {
                    best = (f(&r.j), r.current_a.unwrap());
                }
            }
            best
        };
        let (j1_min, j1_at) = argmin(&|j| j.peak_accel);
        let (j2_min, j2_at) = argmin(&|j| j.rms_accel);
        let (j6_min, _) = argmin(&|j| j.peak_base_shear);
        let j1_best_row = case.iter().find(|r| r.role == Role::BestConstant).unwrap();
        assert_eq!(j1_best_row.current_a, Some(j1_at));
        if j1_at != j2_at {
            differing += 1;
        }
        for r in &case {
            assert_eq!(r.best_current_a, [j1_at, j2_at], "{rec} {level}");
            assert!((r.vs_best[0] - r.j.peak_accel / j1_min).abs() < 1e-12);
            assert!((r.vs_best[1] - r.j.rms_accel / j2_min).abs() < 1e-12);
            assert!((r.vs_best[5] - r.j.peak_base_shear / j6_min).abs() < 1e-12);
            // The J1-chosen reference, as before.
            assert!((r.vs_passive[1] - r.j.rms_accel / j1_best_row.j.rms_accel).abs() < 1e-12);
        }
    }
    assert!(
        differing > 0,
        "the small suite must have a case where the J1- and J2-best constants differ"
    );
    // suite.csv carries both references under names that cannot be confused.
    let csv = csv_text(res);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for h in [
        "J2_vs_best_constant_for_J2",
        "J2_vs_J1_best_constant",
        "best_constant_for_J2_a",
    ] {
        assert!(header.contains(&h), "{h}");
    }
    assert!(!header.contains(&"J2_vs_best_constant"));
}
