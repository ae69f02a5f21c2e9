//! Structures of 1 to 6 floors, chosen at run time, through every controller. (The run-time
//! dispatch against the analytic solution: `fixed_base_exact.rs`.)

use mre_control::registry::{FIXED_BASE, NAMES};
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;
use mre_tests::{run_cli, tmp};

fn structure(n: usize) -> Config {
    let mut c = Config::default();
    // A cabinet of n floors of 90/n kg each, the storeys as stiff and damped as the reference.
    c.structure.masses = vec![90.0 / n as f64; n];
    c.structure.stiffness = vec![2.15e5; n];
    c.structure.damping = vec![228.0; n];
    c.record.duration = Some(6.0);
    c.record.scale = 0.5;
    c
}

#[test]
fn one_and_five_floors_run_under_every_controller() {
    for n in [1usize, 5] {
        let sc = Scenario::new(structure(n)).unwrap();
        assert_eq!(sc.floors(), n);
        let i_max = sc.config().limits.i_max;
        for name in std::iter::once(FIXED_BASE).chain(NAMES) {
            let (s, out) = sc
                .run(name)
                .unwrap_or_else(|e| panic!("{n} floors, {name}: {e}"));
            assert_eq!(out.trace.floors, n);
            assert_eq!(out.trace.x.len(), n * out.trace.len(), "{name}");
            assert_eq!(s.peak_abs_accel_mps2.len(), n, "{name}");
            assert_eq!(s.peak_drift_m.len(), n, "{name}");
            assert!(
                s.peak_abs_accel_mps2
                    .iter()
                    .all(|a| a.is_finite() && *a > 0.0),
                "{n} floors, {name}: {:?}",
                s.peak_abs_accel_mps2
            );
            // Every current the loop applied lies in [0, i_max] (the safety clamp holds).
            for c in out.trace.current.iter().flatten() {
                assert!((0.0..=i_max).contains(c), "{n} floors, {name}: current {c}");
            }
            if name == FIXED_BASE {
                assert!(out.trace.current.iter().all(Option::is_none));
            } else {
                assert!(out.counters.control_steps > 1000, "{name}");
            }
        }
    }
}

#[test]
fn a_five_floor_toml_runs_from_the_command_line() {
    let dir = tmp("floors5");
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("five.toml");
    std::fs::write(
        &cfg,
        "[structure]\nmasses = [18.0, 18.0, 18.0, 18.0, 18.0]\n\
         stiffness = [2.15e5, 2.15e5, 2.15e5, 2.15e5, 2.15e5]\n\
         damping = [228.0, 228.0, 228.0, 228.0, 228.0]\n",
    )
    .unwrap();
    let out = dir.join("run");
    run_cli(&[
        "run",
        "--config",
        cfg.to_str().unwrap(),
        "--controller",
        "mpc-analytic",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
    ])
    .unwrap();
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    assert!(
        header.contains("x5_m") && header.contains("a5_mps2"),
        "{header}"
    );
    assert!(!header.contains("x6_m"), "{header}");
    let cmp = dir.join("cmp");
    run_cli(&[
        "compare",
        "--config",
        cfg.to_str().unwrap(),
        "--duration",
        "2",
        "--only",
        "fixed-base,passive-0A,mpc-nn",
        "--quiet",
        "--out",
        cmp.to_str().unwrap(),
    ])
    .unwrap();
    let md = std::fs::read_to_string(cmp.join("table.md")).unwrap();
    assert!(md.contains("peak a5") && md.contains("drift 5"), "{md}");
    let csv = std::fs::read_to_string(cmp.join("table.csv")).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .contains("x5_peak_reduction_pct"));
    assert_eq!(csv.lines().count(), 4);
}

#[test]
fn seven_floors_and_unequal_lengths_are_refused_naming_the_key() {
    let mut c = structure(3);
    c.structure.masses.push(30.0);
    let e = Scenario::new(c).unwrap_err();
    assert!(e.to_string().starts_with("structure.stiffness"), "{e}");
    let e = Scenario::new(structure(7)).unwrap_err();
    assert!(e.to_string().contains("1 to 6 floors"), "{e}");
}

/// A constant current given from outside, through the same loop as the built-in passive.
struct Constant(f64, usize);

impl mre_sim::scenario::ExternalController for Constant {
    fn current(&mut self, _t: f64, x: &[f64], v: &[f64], _ag: f64) -> f64 {
        assert_eq!(x.len(), v.len());
        self.1 = x.len();
        self.0
    }
}

#[test]
fn an_external_controller_runs_in_the_same_loop_as_the_built_in_ones() {
    for n in [3usize, 5] {
        let mut cfg = structure(n);
        cfg.controllers.passive.current_a = 1.5;
        let sc = Scenario::new(cfg).unwrap();
        let (s_in, builtin) = sc.run("passive").unwrap();
        let mut ext = Constant(1.5, 0);
        let (s_ext, external) = sc.run_external("my-passive", &mut ext).unwrap();
        assert_eq!(ext.1, n, "the controller sees every floor");
        assert_eq!(builtin.trace, external.trace, "{n} floors");
        assert_eq!(builtin.counters, external.counters);
        assert_eq!(s_ext.controller, "my-passive");
        assert_eq!(s_in.peak_abs_accel_mps2, s_ext.peak_abs_accel_mps2);
    }
    // A current above the safe one is clamped, a NaN one falls back to 0 A; both counted.
    let sc = Scenario::new(structure(3)).unwrap();
    let (_, out) = sc.run_external("too-much", &mut Constant(1e6, 0)).unwrap();
    let i_max = sc.config().limits.i_max;
    assert!(out.trace.current.iter().flatten().all(|c| *c <= i_max));
    assert_eq!(out.counters.clamped_steps, out.counters.control_steps);
    let (_, out) = sc.run_external("nan", &mut Constant(f64::NAN, 0)).unwrap();
    assert!(out.trace.current.iter().flatten().all(|c| *c == 0.0));
    assert_eq!(out.counters.fallbacks, out.counters.control_steps);
}
