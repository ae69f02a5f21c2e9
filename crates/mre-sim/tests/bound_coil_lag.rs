//! The clairvoyant bound through the coil's first-order lag (`[coil] tau_s`): the bound's
//! forward equals the ordinary closed loop (its own coil) replaying the same commands, the
//! adjoint through the lag matches central differences (with clamp-binding periods), and a
//! vanishing time constant gives the lag-free bound.

use std::time::Duration;

mod bound_support;

use bound_support::{check_gradient, j2_objective, mix_rate_objective, rel, scenario};
use mre_sim::bound::{self, BoundSettings, Objective, SolverSettings, Target, Trajectory};
use mre_sim::config::Config;
use mre_sim::scenario::{ExternalController, Scenario};
use rand::SeedableRng;

/// The random schedule of seed `seed`.
fn random_schedule(k: usize, seed: u64) -> Vec<f64> {
    bound_support::random_schedule(k, &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed))
}

/// Returns one current of a schedule per control instant: the closed loop clamps it and
/// passes it through its coil.
struct Schedule {
    u: Vec<f64>,
    next: usize,
}

impl ExternalController for Schedule {
    fn current(&mut self, _t: f64, _x: &[f64], _v: &[f64], _ag: f64) -> f64 {
        let c = self.u[self.next.min(self.u.len() - 1)];
        self.next += 1;
        c
    }
    fn reset(&mut self) {
        self.next = 0;
    }
}

#[test]
fn lagged_forward_equals_the_closed_loop_replaying_the_commands() {
    // El Centro ×2.5 over its strong part: the clamp binds on some periods.
    let sc = scenario(2.5, 4.0, 0.02);
    let plan = bound::plan_of::<3>(&sc).unwrap();
    assert!(plan.coil_lag.is_some());
    let u = random_schedule(plan.periods(), 7);
    let mut tr = Trajectory::default();
    plan.simulate(&u, &mut tr);
    assert!(tr.diverged_at_s.is_none());
    let binding = tr.clamp_slope.iter().filter(|s| s.is_some()).count();
    assert!(binding > 10, "needs clamp-binding periods, got {binding}");
    let (_, run) = sc
        .run_external("schedule", &mut Schedule { u, next: 0 })
        .unwrap();
    assert_eq!(run.trace.t.len(), tr.rows());
    let (mut worst_a, mut worst_i) = (0.0f64, 0.0f64);
    let amax = tr.accel.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    for (a, b) in run.trace.a.iter().zip(&tr.accel) {
        worst_a = worst_a.max((a - b).abs() / amax);
    }
    for (c, i) in run.trace.current.iter().zip(&tr.coil) {
        worst_i = worst_i.max((c.unwrap() - i).abs() / 6.0);
    }
    eprintln!("worst relative difference: accel {worst_a:e}, coil current {worst_i:e}");
    assert!(
        worst_a <= 1e-9 && worst_i <= 1e-9,
        "{worst_a:e} {worst_i:e}"
    );
    // The coil lags: its current differs from the period's command.
    let lagging = (0..plan.periods())
        .filter(|&j| (tr.coil[j * plan.ratio] - tr.applied[j]).abs() > 0.1)
        .count();
    assert!(lagging > plan.periods() / 4, "{lagging}");
    let (j1, j2) = bound::true_indices(&tr.accel, 3);
    let (j1r, j2r) = bound::true_indices(&run.trace.a, 3);
    assert!(rel(j1, j1r) <= 1e-9 && rel(j2, j2r) <= 1e-9);
}

#[test]
fn lagged_adjoint_matches_central_differences_j2() {
    // El Centro ×2.5 over its strong part: the clamp binds on some periods.
    check_gradient(&scenario(2.5, 4.0, 0.02), &j2_objective(), 3);
}

#[test]
fn lagged_adjoint_matches_central_differences_mix_and_rate() {
    check_gradient(&scenario(2.5, 4.0, 0.02), &mix_rate_objective(), 4);
}

#[test]
fn a_vanishing_time_constant_gives_the_lag_free_bound() {
    // τ = 1e-6 s at dt = 1 ms: the gain 1 − e^{−1000} is 1 in f64, so the coil is the command
    // up to the rounding of `i + (c − i)`.
    let free = scenario(2.0, 2.0, 0.0);
    let tiny = scenario(2.0, 2.0, 1e-6);
    let pf = bound::plan_of::<3>(&free).unwrap();
    let pt = bound::plan_of::<3>(&tiny).unwrap();
    assert!(pf.coil_lag.is_none() && pt.coil_lag.is_some());
    let u = random_schedule(pf.periods(), 11);
    let obj = Objective {
        w_j2: 1.0,
        w_j1: 0.2,
        j2_beta: 50.0,
        j1_scale: 0.3,
        rate_penalty: 0.0,
    };
    let (ff, gf) = pf.objective_and_gradient(&obj, &u).unwrap();
    let (ft, gt) = pt.objective_and_gradient(&obj, &u).unwrap();
    assert!(rel(ft, ff) <= 1e-12, "{ft} vs {ff}");
    let gmax = gf.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in gt.iter().zip(&gf) {
        assert!((a - b).abs() <= 1e-9 * gmax, "{a} vs {b}");
    }
    // The whole bound (iteration-limited, so deterministic): the same answer. (A few
    // iterations only: L-BFGS on a nonconvex problem amplifies the 1e-16 rounding
    // differences of the two coils over many.)
    let settings = BoundSettings {
        target: Target::J2,
        starts: vec![bound::BEST_CONSTANT.into(), "sliding-mode".into()],
        solver: SolverSettings {
            max_iter: 4,
            max_time: Duration::from_secs(600),
            ..Default::default()
        },
        ..Default::default()
    };
    let rf = bound::bound(&free, &settings, None, &mut |_, _| {}).unwrap();
    let rt = bound::bound(&tiny, &settings, None, &mut |_, _| {}).unwrap();
    assert_eq!(rf.best_j2.current_a, rt.best_j2.current_a);
    assert!(rel(rt.j2(), rf.j2()) <= 1e-6, "{} vs {}", rt.j2(), rf.j2());
    assert!(rel(rt.j1(), rf.j1()) <= 1e-6, "{} vs {}", rt.j1(), rf.j1());
    eprintln!("J2 {} vs {}", rt.j2(), rf.j2());
    for (a, b) in rt.commanded.iter().zip(&rf.commanded) {
        assert!((a - b).abs() <= 1e-6, "{a} vs {b}");
    }
}

#[test]
fn the_lagged_bound_replays_bit_for_bit_and_beats_its_constant() {
    let sc = scenario(2.0, 2.0, 0.02);
    let settings = BoundSettings {
        target: Target::J2,
        starts: vec![bound::BEST_CONSTANT.into(), "sliding-mode".into()],
        solver: SolverSettings {
            max_iter: 40,
            max_time: Duration::from_secs(600),
            ..Default::default()
        },
        ..Default::default()
    };
    let res = bound::bound(&sc, &settings, None, &mut |_, _| {}).unwrap();
    let plan = bound::plan_of::<3>(&sc).unwrap();
    let mut tr = Trajectory::default();
    plan.simulate(&res.commanded, &mut tr);
    let (j1, j2) = bound::true_indices(&tr.accel, 3);
    // The replay through the loop's own coil gives the bound's indices exactly.
    assert_eq!((res.j1(), res.j2()), (j1, j2));
    // The trace's current is the lagged coil's.
    for (c, i) in res.run.trace.current.iter().zip(&tr.coil) {
        assert_eq!(*c, Some(*i));
    }
    assert!(j2 < res.best_j2.j2, "{j2} vs {}", res.best_j2.j2);
    // The best constant is swept on the lagged loop: the suite's passive run through the
    // coil gives its J2.
    let (s, _) = sc
        .with_passive_current(res.best_j2.current_a)
        .run("passive")
        .unwrap();
    let j2p = s.rms_abs_accel_mps2.iter().copied().fold(0.0, f64::max);
    assert!(
        rel(j2p, res.best_j2.j2) <= 1e-9,
        "{j2p} vs {}",
        res.best_j2.j2
    );
}

#[test]
fn the_bound_still_refuses_other_imperfections() {
    let mut cfg = Config::default();
    cfg.record.duration = Some(0.5);
    cfg.coil.tau_s = 0.02;
    cfg.coil.slew_a_per_s = 100.0;
    let sc = Scenario::new(cfg).unwrap();
    let e = bound::bound(&sc, &BoundSettings::default(), None, &mut |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("coil.slew_a_per_s") && e.contains("tau_s"),
        "{e}"
    );
    let mut cfg = Config::default();
    cfg.record.duration = Some(0.5);
    cfg.sensors.noise_x_m = 1e-4;
    let sc = Scenario::new(cfg).unwrap();
    let e = bound::bound(&sc, &BoundSettings::default(), None, &mut |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("sensor"), "{e}");
}
