//! Set-up shared by the clairvoyant bound's integration tests (`bound.rs`, `bound_coil_lag.rs`):
//! El Centro scenarios, random schedules, two objectives, and the check of the adjoint gradient
//! against central differences.

#![allow(dead_code)] // each test file uses a part

use mre_sim::bound::{self, Objective, Plan, Trajectory};
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;
use rand::{Rng, SeedableRng};

/// El Centro scaled by `scale` over its first `duration` s, the default 5 ms control period,
/// with the coil lag `tau_s` (s; 0: none).
pub fn scenario(scale: f64, duration: f64, tau_s: f64) -> Scenario {
    let mut cfg = Config::default();
    cfg.record.scale = scale;
    cfg.record.duration = Some(duration);
    cfg.coil.tau_s = tau_s;
    Scenario::new(cfg).unwrap()
}

/// The smoothed J2 objective alone.
pub fn j2_objective() -> Objective {
    Objective {
        w_j2: 1.0,
        w_j1: 0.0,
        j2_beta: 50.0,
        j1_scale: 1.0,
        rate_penalty: 0.0,
    }
}

/// A mix of J2, J1 and the current-rate penalty.
pub fn mix_rate_objective() -> Objective {
    Objective {
        w_j2: 0.4,
        w_j1: 0.1,
        j2_beta: 50.0,
        j1_scale: 0.3,
        rate_penalty: 0.2,
    }
}

/// `k` commands drawn uniformly in 0.05–5.95 A.
pub fn random_schedule(k: usize, rng: &mut impl Rng) -> Vec<f64> {
    (0..k).map(|_| rng.random_range(0.05..5.95)).collect()
}

/// `|a − b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Central differences of `obj` at `u` along period `j`, step `h` (A).
pub fn central(plan: &Plan<3>, obj: &Objective, u: &[f64], j: usize, h: f64) -> f64 {
    let mut up = u.to_vec();
    up[j] += h;
    let mut dn = u.to_vec();
    dn[j] -= h;
    (plan.objective_value(obj, &up).unwrap() - plan.objective_value(obj, &dn).unwrap()) / (2.0 * h)
}

/// Checks the adjoint gradient of `obj` on `sc` at a random schedule (seed `seed`) against
/// central differences (relative to the largest entry, < 1e-6) at 12 random periods and at
/// periods before, at and after the first clamp-binding one, which the scenario must have
/// (> 10). With no rate penalty a clamped period's gradient must be exactly 0. Returns the
/// worst relative error.
pub fn check_gradient(sc: &Scenario, obj: &Objective, seed: u64) -> f64 {
    let plan = bound::plan_of::<3>(sc).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let k = plan.periods();
    let u = random_schedule(k, &mut rng);
    let mut tr = Trajectory::default();
    plan.simulate(&u, &mut tr);
    let binding = tr.clamp_slope.iter().filter(|s| s.is_some()).count();
    assert!(
        binding > 10,
        "the test needs clamp-binding periods, got {binding}"
    );
    let (_, g) = plan.objective_and_gradient(obj, &u).unwrap();
    let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let first_bind = tr.clamp_slope.iter().position(|s| s.is_some()).unwrap();
    let mut picks: Vec<usize> = (0..12).map(|_| rng.random_range(0..k)).collect();
    picks.extend([
        0,
        first_bind,
        first_bind.saturating_sub(1),
        first_bind.saturating_sub(3),
        k - 2,
        k - 1,
    ]);
    let mut worst = 0.0f64;
    for j in picks {
        let fd = central(&plan, obj, &u, j, 1e-5);
        let err = (fd - g[j]).abs() / gmax;
        worst = worst.max(err);
        assert!(
            err < 1e-6,
            "period {j}: adjoint {} vs central difference {fd} (rel {err:e})",
            g[j]
        );
        if tr.clamp_slope[j].is_some() && obj.rate_penalty == 0.0 {
            assert_eq!(
                g[j], 0.0,
                "a clamped period has no effect through its command"
            );
        }
    }
    eprintln!("worst relative error {worst:e}, {binding} clamp-binding periods of {k}");
    worst
}
