//! Tests of the bound's shared solver flags ([`super::bound_solver`]): per-command defaults
//! and names, every flag reaching `bound`, `bound-figure`, `suite --bound` and `peak-figure`,
//! refusals naming
//! the command's flag, and the settings reaching the solver.

use clap::Parser as _;

use crate::bound::BEST_CONSTANT;
use crate::cli::{Cli, Command};

fn parse(args: &[&str]) -> Command {
    let mut all = vec!["mre-sim"];
    all.extend_from_slice(args);
    Cli::try_parse_from(all).unwrap().command
}

/// Each command keeps its own defaults (a default shared through one static would not).
#[test]
fn every_command_keeps_its_defaults() {
    let Command::Bound(b) = parse(&["bound"]) else {
        panic!("bound")
    };
    let s = crate::cli::bound::settings_of(&b).unwrap();
    assert_eq!(s.starts.len(), 4);
    assert_eq!(s.solver.max_time.as_secs_f64(), 20.0);
    let Command::BoundFigure(f) = parse(&["bound-figure"]) else {
        panic!("bound-figure")
    };
    let s = crate::cli::bound_figure::settings_of(&f, "j2").unwrap();
    assert_eq!(s.starts, [BEST_CONSTANT, "sliding-mode"]);
    assert_eq!(s.solver.max_time.as_secs_f64(), 20.0);
    let Command::Suite(su) = parse(&["suite", "--bound"]) else {
        panic!("suite")
    };
    let spec = crate::cli::suite_bound::spec_of(&su.bound, &su.out)
        .unwrap()
        .unwrap();
    assert_eq!(spec.settings.starts, [BEST_CONSTANT, "sliding-mode"]);
    assert_eq!(spec.settings.solver.max_time.as_secs_f64(), 5.0);
    let Command::PeakFigure(p) = parse(&["peak-figure"]) else {
        panic!("peak-figure")
    };
    let peak = crate::cli::peak_figure::bound_settings(&p).unwrap();
    assert_eq!(peak.target, crate::bound::Target::J1);
    assert_eq!(peak.starts, [BEST_CONSTANT, "sliding-mode"]);
    assert_eq!(peak.solver.max_time.as_secs_f64(), 20.0);
    // Not given: the library's defaults.
    let d = crate::bound::BoundSettings::default();
    for s in [&s, &spec.settings, &peak] {
        assert_eq!(s.coarse_blocks, d.coarse_blocks);
        assert_eq!(s.solver.lbfgs_memory, d.solver.lbfgs_memory);
        assert_eq!(s.solver.max_iter, d.solver.max_iter);
        assert_eq!(s.solver.pg_tol, d.solver.pg_tol);
    }
}

/// Every solver flag reaches the settings of all three commands (names per command).
#[test]
fn every_solver_flag_reaches_every_command() {
    let flags = |p: &str| {
        [
            format!("--{p}starts"),
            "lqr-inverse".to_string(),
            format!("--{p}max-iter"),
            "7".to_string(),
            format!("--{p}max-time"),
            "1.5".to_string(),
            format!("--{p}pg-tol"),
            "1e-5".to_string(),
            format!("--{p}coarse-blocks"),
            "8,2,1".to_string(),
            format!("--{p}lbfgs-memory"),
            "3".to_string(),
        ]
    };
    let check = |s: &crate::bound::BoundSettings| {
        assert_eq!(s.starts, ["lqr-inverse"]);
        assert_eq!(s.solver.max_iter, 7);
        assert_eq!(s.solver.max_time.as_secs_f64(), 1.5);
        assert_eq!(s.solver.pg_tol, 1e-5);
        assert_eq!(s.coarse_blocks, [8, 2, 1]);
        assert_eq!(s.solver.lbfgs_memory, 3);
    };
    let f = flags("");
    let mut a = vec!["bound"];
    a.extend(f.iter().map(String::as_str));
    let Command::Bound(b) = parse(&a) else {
        panic!("bound")
    };
    check(&crate::cli::bound::settings_of(&b).unwrap());
    a[0] = "bound-figure";
    let Command::BoundFigure(bf) = parse(&a) else {
        panic!("bound-figure")
    };
    check(&crate::cli::bound_figure::settings_of(&bf, "j1").unwrap());
    let f = flags("bound-");
    let mut a = vec!["suite", "--bound"];
    a.extend(f.iter().map(String::as_str));
    let Command::Suite(su) = parse(&a) else {
        panic!("suite")
    };
    let spec = crate::cli::suite_bound::spec_of(&su.bound, &su.out)
        .unwrap()
        .unwrap();
    check(&spec.settings);
    a[0] = "peak-figure";
    a.remove(1);
    let Command::PeakFigure(p) = parse(&a) else {
        panic!("peak-figure")
    };
    check(&crate::cli::peak_figure::bound_settings(&p).unwrap());
    // A schedule file excludes every solver flag of `peak-figure`.
    for pair in f.chunks(2) {
        let mut a = vec!["mre-sim", "peak-figure", "--bound-schedule", "s.csv"];
        a.extend(pair.iter().map(String::as_str));
        let e = Cli::try_parse_from(&a).unwrap_err();
        assert!(
            e.to_string().contains("cannot be used with"),
            "{pair:?}: {e}"
        );
    }
    // The suite's flags need `--bound`; the plain names are not the suite's.
    let mut a = vec!["mre-sim", "suite"];
    a.extend(f.iter().map(String::as_str));
    assert!(Cli::try_parse_from(&a).is_err());
    assert!(Cli::try_parse_from(["mre-sim", "suite", "--bound", "--coarse-blocks", "1"]).is_err());
}

/// The refusals name the command's own flag.
#[test]
fn refusals_name_the_flag_of_the_command() {
    let Command::Suite(su) = parse(&["suite", "--bound", "--bound-lbfgs-memory", "0"]) else {
        panic!("suite")
    };
    let e = crate::cli::suite_bound::spec_of(&su.bound, &su.out).unwrap_err();
    assert!(e.to_string().contains("--bound-lbfgs-memory 0"), "{e}");
    let Command::BoundFigure(f) = parse(&["bound-figure", "--pg-tol=-1"]) else {
        panic!("bound-figure")
    };
    let e = crate::cli::bound_figure::settings_of(&f, "j2").unwrap_err();
    assert!(e.to_string().contains("--pg-tol -1"), "{e}");
    let Command::Bound(b) = parse(&["bound", "--coarse-blocks", "16,5,1"]) else {
        panic!("bound")
    };
    let e = crate::cli::bound::settings_of(&b).unwrap_err();
    assert!(e.to_string().contains("bound.coarse_blocks"), "{e}");
    let Command::PeakFigure(p) = parse(&["peak-figure", "--bound-pg-tol", "0"]) else {
        panic!("peak-figure")
    };
    let e = crate::cli::peak_figure::bound_settings(&p).unwrap_err();
    assert!(e.to_string().contains("--bound-pg-tol 0"), "{e}");
}

/// `bound --coarse-blocks` reaches the solver: the recorded settings and the number of
/// evaluations change with it (an iteration limit per level, so each level adds its
/// evaluations); `convergence.csv` holds every start's history.
#[test]
fn coarse_blocks_reach_the_solver_and_every_start_is_recorded() {
    let base = std::env::temp_dir().join(format!("mre-bound-solver-cli-{}", std::process::id()));
    let run = |blocks: &str, memory: &str| -> serde_json::Value {
        let out = base.join(format!("b{}-m{memory}", blocks.replace(',', "_")));
        let cli = Cli::try_parse_from([
            "mre-sim",
            "bound",
            "--duration",
            "1.0",
            "--starts",
            "best-constant,sliding-mode",
            "--max-iter",
            "4",
            "--max-time",
            "600",
            "--coarse-blocks",
            blocks,
            "--lbfgs-memory",
            memory,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .unwrap();
        crate::cli::dispatch(cli).unwrap();
        let conv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
        let mut lines = conv.lines();
        assert_eq!(
            lines.next(),
            Some("start,iteration,objective,projected_gradient_norm")
        );
        let starts: std::collections::BTreeSet<&str> =
            lines.map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(
            starts.into_iter().collect::<Vec<_>>(),
            [BEST_CONSTANT, "sliding-mode"]
        );
        let text = std::fs::read_to_string(out.join("bound.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let fine = run("1", "30");
    let coarse = run("4,1", "30");
    let other_memory = run("1", "2");
    let _ = std::fs::remove_dir_all(&base);
    assert_eq!(fine["settings"]["coarse_blocks"], serde_json::json!([1]));
    assert_eq!(
        coarse["settings"]["coarse_blocks"],
        serde_json::json!([4, 1])
    );
    assert_eq!(
        other_memory["settings"]["lbfgs_memory"],
        serde_json::json!(2)
    );
    for key in [
        "max_iter",
        "max_time_s",
        "pg_tol_a",
        "rate_penalty",
        "starts",
    ] {
        assert!(fine["settings"].get(key).is_some(), "{key}");
    }
    let evals = |v: &serde_json::Value| v["starts"][0]["simulations"].as_u64().unwrap();
    assert!(
        evals(&coarse) > evals(&fine),
        "{} vs {}",
        evals(&coarse),
        evals(&fine)
    );
    // The L-BFGS memory changes the directions after the second iteration.
    let reached = |v: &serde_json::Value| v["starts"][0]["objective"].as_f64().unwrap();
    assert_ne!(reached(&fine).to_bits(), reached(&other_memory).to_bits());
}
