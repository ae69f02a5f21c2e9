//! Issue 21, class 1: ONE closed loop for the built-in and the external controllers. The
//! same law — on-off, `I = 6 A` while `x·ẋ > 0`, else 0 A, then the safety clamp — written
//! once as the built-in `on-off` and once as an [`ExternalController`], must give the same
//! arrays under `[sensors]`, `[coil]`, `[[faults]]` and `[plant]`, and each setting must
//! change the result (so it is applied, not validated and ignored).

use mre_sim::config::Config;
use mre_sim::scenario::{ExternalController, Scenario};

/// The on-off law of `mre_control::baselines::on_off`, from outside; it records the
/// displacements it was given.
struct OnOffOutside {
    seen_x: Vec<f64>,
}

impl ExternalController for OnOffOutside {
    fn current(&mut self, _t: f64, x: &[f64], v: &[f64], _ag: f64) -> f64 {
        self.seen_x.push(x[0]);
        if x[0] * v[0] > 0.0 {
            6.0
        } else {
            0.0
        }
    }
}

fn scenario(toml: &str) -> Scenario {
    let mut cfg = Config::from_toml_named(toml, "test.toml").unwrap();
    cfg.record.duration = Some(8.0);
    // A moderate intensity: on-off pumps energy at large strokes (see its module) and would
    // reach the stop; the comparison wants runs that end.
    cfg.record.scale = 0.4;
    Scenario::new(cfg).unwrap()
}

#[test]
fn a_law_written_as_built_in_and_as_external_gives_the_same_run_under_every_setting() {
    let nominal = scenario("");
    let (_, reference) = nominal.run("on-off").unwrap();
    let settings = [
        (
            "sensors",
            "[sensors]\nnoise_x_m = 2e-4\nnoise_v_mps = 5e-3\ndelay_periods = 2\nseed = 7\n",
        ),
        ("coil", "[coil]\ntau_s = 0.03\nslew_a_per_s = 200.0\n"),
        (
            "faults",
            "[[faults]]\nkind = \"coil-open\"\nt_s = 5.0\n\n[[faults]]\nkind = \"sensor-lost\"\nt_s = 2.0\nduration_s = 0.5\nchannel = \"v\"\n",
        ),
        (
            "plant",
            "[plant.structure]\nmasses = [45.0, 45.0, 45.0]\n[plant.isolator]\nk0 = 40000.0\n",
        ),
        (
            "all four",
            "[sensors]\nnoise_x_m = 2e-4\nseed = 3\n[coil]\ntau_s = 0.03\n[[faults]]\nkind = \"coil-open\"\nt_s = 5.0\n[plant.structure]\nmasses = [45.0, 45.0, 45.0]\n",
        ),
    ];
    for (what, toml) in settings {
        let sc = scenario(toml);
        let (s_in, builtin) = sc.run("on-off").unwrap();
        let mut ext = OnOffOutside { seen_x: Vec::new() };
        let (s_ext, external) = sc.run_external("on-off-outside", &mut ext).unwrap();
        assert_eq!(builtin.trace, external.trace, "{what}: the arrays differ");
        assert_eq!(builtin.counters, external.counters, "{what}");
        assert_eq!(
            s_in.peak_abs_accel_mps2, s_ext.peak_abs_accel_mps2,
            "{what}"
        );
        assert_eq!(s_in.faults.is_some(), s_ext.faults.is_some(), "{what}");
        assert_ne!(
            builtin.trace.x, reference.trace.x,
            "{what}: the setting changed nothing"
        );
        if what == "sensors" {
            // The controller was given measured, not true, displacements.
            let true_x: Vec<f64> = external.trace.x_floor(0).collect();
            let ratio = (sc.config().sim.ts / sc.config().sim.dt).round() as usize;
            let differs = ext
                .seen_x
                .iter()
                .enumerate()
                .filter(|(k, x)| (**x - true_x[k * ratio]).abs() > 1e-12)
                .count();
            assert!(
                differs > ext.seen_x.len() / 2,
                "{differs} of {}",
                ext.seen_x.len()
            );
        }
        if what == "faults" {
            assert!(
                s_ext.counters.input_not_finite_steps > 0,
                "the lost sensor is counted"
            );
            // After the coil opened at 5 s, no current flows.
            let after: Vec<f64> = external
                .trace
                .t
                .iter()
                .zip(&external.trace.current)
                .filter(|(t, _)| **t > 5.0 + 1e-9)
                .filter_map(|(_, i)| *i)
                .collect();
            assert!(
                !after.is_empty() && after.iter().all(|i| *i == 0.0),
                "{:?} {} {:?}",
                external.diverged_at_s,
                after.len(),
                after.iter().copied().fold(0.0, f64::max)
            );
        }
    }
}

/// Issue 21, class 3: the fixed base is the cabinet as built. A `[plant]` mass override gives
/// the same fixed-base run as a nominal structure of those masses, and differs from the
/// nominal fixed base; the isolated runs see the same plant, so the reductions compare one
/// cabinet.
#[test]
fn the_fixed_base_runs_the_plant_as_built() {
    let plant = scenario("[plant.structure]\nmasses = [40.0, 40.0, 40.0]\n");
    let same = scenario("[structure]\nmasses = [40.0, 40.0, 40.0]\n");
    let nominal = scenario("");
    let (s_plant, fb_plant) = plant.run("fixed-base").unwrap();
    let (_, fb_same) = same.run("fixed-base").unwrap();
    let (_, fb_nominal) = nominal.run("fixed-base").unwrap();
    assert_eq!(fb_plant.trace, fb_same.trace);
    assert_ne!(fb_plant.trace.x, fb_nominal.trace.x);
    // The base shear Σ m·a uses the plant's masses.
    let (s_same, _) = same.run("fixed-base").unwrap();
    assert_eq!(s_plant.peak_base_shear_n, s_same.peak_base_shear_n);
}

/// Issue 21, class 5: `robust` applies the configured `[sensors]` noise to the controller
/// rows (not only to the reference sweep) and reports the noise each run had.
#[test]
fn robust_controller_rows_see_the_configured_sensor_noise() {
    use mre_sim::robust::{run_robust, RobustSpec};
    let spec = RobustSpec {
        n: 2,
        seed: 1,
        controllers: vec!["lyapunov".into()],
        records: vec!["sylmar-090".into()],
        levels_g: vec![0.1],
    };
    let run = |toml: &str| {
        let mut cfg = Config::from_toml_named(toml, "t.toml").unwrap();
        cfg.record.duration = Some(4.0);
        run_robust(&cfg, &spec, &|_| {}).unwrap()
    };
    let quiet = run("");
    let noisy = run("[sensors]\nnoise_x_m = 3e-4\nseed = 5\n");
    let rows = |r: &mre_sim::robust::RobustResult| {
        r.rows
            .iter()
            .filter(|row| row.configuration == "lyapunov")
            .map(|row| (row.noise, row.j))
            .collect::<Vec<_>>()
    };
    let (q, n) = (rows(&quiet), rows(&noisy));
    assert_eq!(q.len(), 2);
    for ((qn, qj), (nn, nj)) in q.iter().zip(&n) {
        assert!(
            nn[0] >= 3e-4 && nn[0] > qn[0],
            "noise reported {nn:?} vs {qn:?}"
        );
        assert_ne!(qj, nj, "the controller rows must differ with noise");
    }
}
