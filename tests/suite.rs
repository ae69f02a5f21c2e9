//! The evaluation suite: independent of the thread count byte for byte, the best constant
//! current is the sweep's minimum, and the CLI writes its files.

use mre_sim::config::Config;
use mre_sim::suite::{csv_text, run_suite, Role, SuiteSpec};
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
    let (cfg, spec) = small();
    let res = run_suite(&cfg, &spec, &|_| {}).unwrap();
    for rec in &spec.records {
        for &level in &spec.levels_g {
            let case: Vec<_> = res
                .rows
                .iter()
                .filter(|r| &r.record == rec && r.level_g == level)
                .collect();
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
