//! Controllers with two currents on the planar model (DESIGN §14, issue 24 item 3): the
//! per-pad and tied laws reduce to the unidirectional run without eccentricity under one
//! component, each pad's clamp holds in the time series for every law, and the CLI runs them.

use mre_model::planar::Plan;
use mre_model::Isolator;
use mre_sim::config::Config;
use mre_sim::planar_controllers::PlanarLaw;
use mre_sim::planar_report::PlanarScenario;
use mre_sim::scenario::Scenario;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Laws without a bang-bang switch a rounding difference could flip (the MPCs with memory).
const CONTINUOUS: [&str; 4] = ["sliding-mode", "lqr-inverse", "mpc-analytic", "mpc-nn"];

#[test]
fn per_pad_and_tied_laws_on_one_component_without_eccentricity_are_the_unidirectional_law() {
    // ELC180 along x only, e = 0: both pads see the 1-D isolator's motion itself (the view's
    // sense stays +x), so each per-pad instance and the tied one ask the 1-D law's current; the peaks agree to rounding (the planar mass inverse and the
    // projection round differently from the 1-D plant).
    let mut cfg = Config::default();
    cfg.record.duration = Some(20.0);
    let planar = PlanarScenario::new(cfg.clone(), Plan::with_eccentricity(0.0, 0.0)).unwrap();
    let one_d = Scenario::new(cfg).unwrap();
    for name in CONTINUOUS {
        let (one, one_out) = one_d.run(name).unwrap();
        let peak_i = one_out
            .trace
            .current
            .iter()
            .flatten()
            .fold(0.0f64, |m, i| m.max(*i));
        assert!(peak_i > 0.5, "{name}: the 1-D law must act ({peak_i} A)");
        for tied in [false, true] {
            let law = PlanarLaw::controller(name, tied).unwrap();
            let (s, out) = planar.run_law(&law).unwrap();
            assert!(s.diverged_at_s.is_none() && one.diverged_at_s.is_none());
            for i in 0..3 {
                let (a, b) = (
                    s.x.peak_abs_accel_per_floor_mps2[i],
                    one.peak_abs_accel_mps2[i],
                );
                assert!(
                    rel(a, b) < 1e-7,
                    "{name} tied={tied} floor {}: {a} vs {b}",
                    i + 1
                );
            }
            let stroke = one.peak_isolator_stroke_m.unwrap();
            assert!(rel(s.x.peak_stroke_m, stroke) < 1e-7, "{name} tied={tied}");
            assert_eq!(s.peak_theta_rad, 0.0, "{name} tied={tied}: no twist");
            // The currents themselves, row by row, on both pads.
            let mut worst = 0.0f64;
            for (k, c) in out.trace.current.iter().enumerate() {
                let i1 = one_out.trace.current[k].unwrap_or(0.0);
                worst = worst.max((c[0] - i1).abs()).max((c[1] - i1).abs());
            }
            // 1e-5 A: the MPCs' QP stops at its tolerance, which turns rounding differences of
            // the state into current differences of ~1e-6 A (the analytic laws agree closer).
            assert!(
                worst < 1e-5,
                "{name} tied={tied}: currents differ by {worst} A"
            );
        }
    }
}

#[test]
fn each_pads_clamp_holds_in_the_time_series_for_every_pad_law() {
    // El Centro pair at 0.4 g, the eccentric cabinet: every registry law per pad and tied.
    let mut cfg = Config::default();
    cfg.record.name = "elcentro-pair".into();
    cfg.record.pga_g = Some(0.4);
    cfg.record.duration = Some(8.0);
    let sc = PlanarScenario::new(cfg, Plan::default()).unwrap();
    let device = Isolator::<f64>::default();
    for name in mre_control::registry::NAMES
        .iter()
        .filter(|n| **n != mre_control::baselines::PASSIVE)
    {
        for tied in [false, true] {
            let law = PlanarLaw::controller(name, tied).unwrap();
            let (s, out) = sc.run_law(&law).unwrap();
            assert!(s.diverged_at_s.is_none(), "{name} tied={tied}");
            let tr = &out.trace;
            let mut on = 0usize;
            for k in (0..tr.len()).filter(|&k| tr.control[k]) {
                for p in 0..2 {
                    let (i, safe) = (tr.current[k][p], device.safe_current(tr.stroke[k][p]));
                    assert!(
                        (0.0..=safe + 1e-12).contains(&i),
                        "{name} tied={tied} row {k} pad {p}: {i} A, I_safe {safe} A"
                    );
                    on += usize::from(i > 0.0);
                }
            }
            assert!(on > 0, "{name} tied={tied}: never on");
        }
    }
}

#[test]
fn cli_runs_a_per_pad_and_a_tied_controller_and_refuses_what_it_would_ignore() {
    let dir = std::env::temp_dir().join(format!("mre-planar-ctl-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_mre-sim"))
            .args(args)
            .output()
            .unwrap()
    };
    for (tie, label) in [
        (None, "\"lyapunov\""),
        (Some("--tie-pads"), "\"lyapunov tied\""),
    ] {
        let out = dir.join(label.trim_matches('"').replace(' ', "-"));
        let mut args = vec![
            "run",
            "--planar",
            "--controller",
            "lyapunov",
            "--record",
            "elcentro-pair",
        ];
        args.extend(["--duration", "2", "--out", out.to_str().unwrap()]);
        args.extend(tie);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
        assert!(text.contains(&format!("\"controller\": {label}")), "{text}");
        assert!(text.contains("\"peak_corner_accel_mps2\""));
    }
    for (args, needle) in [
        (
            vec!["--controller", "lyapunov", "--current", "2"],
            "would be ignored",
        ),
        (
            vec!["--controller", "passive", "--tie-pads"],
            "has none to tie",
        ),
        (vec!["--controller", "nonesuch"], "nonesuch"),
    ] {
        let mut all = vec!["run", "--planar", "--duration", "0.2"];
        all.extend(args);
        let o = run(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(needle),
            "{all:?}: {err}"
        );
    }
    let o = run(&["run", "--tie-pads", "--duration", "0.2"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("needs --planar"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn clamped_steps_count_the_clamping_inside_per_pad_and_tied_laws() {
    // Issue 24: the tied law clamps each pad inside itself, so the loop's own clamp never
    // lowers its currents and its counters read 0. El Centro pair at 0.4 g, eccentric cabinet.
    let mut cfg = Config::default();
    cfg.record.name = "elcentro-pair".into();
    cfg.record.pga_g = Some(0.4);
    cfg.record.duration = Some(8.0);
    let sc = PlanarScenario::new(cfg, Plan::default()).unwrap();
    let device = Isolator::<f64>::default();
    for tied in [false, true] {
        let law = PlanarLaw::controller("sliding-mode", tied).unwrap();
        let (s, out) = sc.run_law(&law).unwrap();
        let tr = &out.trace;
        for p in 0..2 {
            let counted = s.pads[p].clamped_steps;
            // Rows at the pad's ceiling below the other pad's current: only the pad's own
            // clamp makes a tied pair differ, so these rows were clamped (a lower bound).
            let below_other = (0..tr.len())
                .filter(|&k| tr.control[k])
                .filter(|&k| {
                    let (i, j) = (tr.current[k][p], tr.current[k][1 - p]);
                    i < j && i >= device.safe_current(tr.stroke[k][p]) - 1e-12
                })
                .count() as u64;
            assert!(counted > 0, "tied={tied} pad {p}: no clamped step counted");
            assert!(counted <= out.control_steps, "tied={tied} pad {p}");
            if tied {
                assert!(below_other > 0, "pad {p}: the pads never differ");
                assert!(
                    counted >= below_other,
                    "pad {p}: {counted} counted < {below_other} rows below the other pad"
                );
            }
        }
    }
}
