//! The clairvoyant bound (DESIGN §12): adjoint gradient against central finite differences
//! (with steps where the safety clamp binds), a three-period problem against a grid search,
//! the schedule replayed by the ordinary loop, and the stopping test at the answer.

use std::time::Duration;

mod bound_support;

use bound_support::{check_gradient, j2_objective, mix_rate_objective, scenario};
use mre_sim::bound::{self, BoundSettings, SolverSettings, StopReason, Target, Trajectory};
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;

#[test]
fn adjoint_matches_central_differences_j2() {
    // El Centro scaled up over its strong part: the stroke reaches the clamp at high current.
    check_gradient(&scenario(2.5, 4.0, 0.0), &j2_objective(), 1);
}

#[test]
fn adjoint_matches_central_differences_j1_mix_and_rate() {
    check_gradient(&scenario(3.0, 4.0, 0.0), &mix_rate_objective(), 2);
}

#[test]
fn three_period_optimum_matches_a_grid_search() {
    // ts = 0.4 s over 0.8 s: three periods (the third holds the last row only).
    let mut cfg = Config::default();
    cfg.record.duration = Some(0.8);
    cfg.record.scale = 4.0;
    cfg.sim.ts = 0.4;
    let sc = Scenario::new(cfg).unwrap();
    let plan = bound::plan_of::<3>(&sc).unwrap();
    assert_eq!(plan.periods(), 3);
    let obj = j2_objective();
    // Grid of 0.25 A, then 0.02 A around the best.
    let f = |u: &[f64]| plan.objective_value(&obj, u).unwrap();
    let grid = |c: [f64; 3], step: f64, half: i32| {
        let mut best = (f64::INFINITY, c);
        for a in -half..=half {
            for b in -half..=half {
                for d in -half..=half {
                    let u = [
                        c[0] + a as f64 * step,
                        c[1] + b as f64 * step,
                        c[2] + d as f64 * step,
                    ];
                    if u.iter().all(|x| (0.0..=6.0).contains(x)) {
                        let v = f(&u);
                        if v < best.0 {
                            best = (v, u);
                        }
                    }
                }
            }
        }
        best
    };
    let coarse = grid([3.0; 3], 0.25, 12);
    let fine = grid(coarse.1, 0.02, 12);
    let settings = SolverSettings {
        max_iter: 500,
        max_time: Duration::from_secs(60),
        pg_tol: 1e-9,
        lbfgs_memory: 5,
    };
    let sol = plan.minimise(&obj, &[3.0; 3], &settings, None, &mut |_| {});
    eprintln!(
        "grid {:?} -> {:e}; solver {:?} -> {:e} ({:?}, pg {:e})",
        fine.1, fine.0, sol.u, sol.objective, sol.stop, sol.pg_norm
    );
    assert!(
        sol.objective <= fine.0 + 1e-9 * fine.0,
        "solver {} above grid {}",
        sol.objective,
        fine.0
    );
    for j in 0..3 {
        assert!(
            (sol.u[j] - fine.1[j]).abs() < 0.02,
            "period {j}: solver {} grid {}",
            sol.u[j],
            fine.1[j]
        );
    }
    // The stopping test holds at the answer.
    assert_eq!(sol.stop, StopReason::Converged);
    assert!(sol.pg_norm <= 1e-9, "projected gradient {}", sol.pg_norm);
}

#[test]
fn bound_schedule_replayed_by_run_gives_the_same_indices() {
    // CI-sized bound: 2 s of El Centro ×2, J2 then mix, two starts.
    let sc = scenario(2.0, 2.0, 0.0);
    for target in [Target::J2, Target::Mix { a: 1.0, b: 1.0 }] {
        let settings = BoundSettings {
            target,
            starts: vec![bound::BEST_CONSTANT.into(), "sliding-mode".into()],
            solver: SolverSettings {
                max_iter: 40,
                max_time: Duration::from_secs(30),
                ..Default::default()
            },
            j1_scales: vec![0.03, 0.01],
            ..Default::default()
        };
        let res = bound::bound(&sc, &settings, None, &mut |_, _| {}).unwrap();
        let plan = bound::plan_of::<3>(&sc).unwrap();
        let mut tr = Trajectory::default();
        plan.simulate(&res.commanded, &mut tr);
        let (j1, j2) = bound::true_indices(&tr.accel, 3);
        // The replay through the ordinary loop reproduces the bound's indices bit for bit.
        assert_eq!(res.j1(), j1);
        assert_eq!(res.j2(), j2);
        let kept = &res.starts[res.best_start];
        assert_eq!((kept.j1, kept.j2), (j1, j2));
        // The applied currents are those of the run's trace at the period starts.
        for (j, a) in res.applied.iter().enumerate() {
            assert_eq!(res.run.trace.current[j * 5], Some(*a));
        }
        // Feasible, and no worse than the best constant on its own index.
        assert!(res.commanded.iter().all(|u| (0.0..=6.0).contains(u)));
        match target {
            Target::J2 => assert!(j2 < res.best_j2.j2, "{j2} vs {}", res.best_j2.j2),
            _ => {
                let mix = j2 / res.best_j2.j2 + j1 / res.best_j1.j1;
                let best = res
                    .starts
                    .iter()
                    .map(|s| s.objective_start)
                    .fold(f64::INFINITY, f64::min);
                assert!(mix <= best, "{mix} vs start {best}");
            }
        }
    }
}

#[test]
fn coarse_to_fine_levels_start_where_the_last_ended() {
    // 2 s of El Centro ×2 (401 periods): blocks of 8 periods, then 2, then the fine problem.
    let sc = scenario(2.0, 2.0, 0.0);
    let plan = bound::plan_of::<3>(&sc).unwrap();
    let k = plan.periods();
    let obj = j2_objective();
    let settings = SolverSettings {
        max_iter: 15,
        max_time: Duration::from_secs(60),
        ..Default::default()
    };
    let mut u = vec![3.0; k];
    let mut last = f64::INFINITY;
    for block in [8, 2, 1] {
        let mut first = None;
        let sol = plan.minimise_blocked(&obj, &u, block, &settings, None, &mut |r| {
            first.get_or_insert(r.objective);
        });
        if last.is_finite() {
            // The prolongation is exact: the refined problem's first evaluation is the
            // coarse answer, with the same objective bit for bit.
            assert_eq!(first, Some(last), "block {block}");
        }
        assert_eq!(sol.u.len(), k);
        // One current per block, and no worse than where the level began.
        for c in sol.u.chunks(block) {
            assert!(c.iter().all(|&x| x == c[0]), "block {block} not held");
        }
        assert!(sol.objective <= first.unwrap(), "block {block} went up");
        assert_eq!(plan.objective_value(&obj, &sol.u), Some(sol.objective));
        last = sol.objective;
        u = sol.u;
    }
    // The start's objective at block 8 is the constant's, the finest answer below it.
    assert!(last < plan.objective_value(&obj, &vec![3.0; k]).unwrap());
}

#[test]
fn prolongation_of_a_restricted_blockwise_schedule_is_exact() {
    use mre_sim::bound::coarse::{blocks, prolong, restrict, restrict_gradient};
    let v = [0.1, 2.7, 3.3, 5.9];
    let mut u = vec![0.0; 11];
    prolong(&v, 3, &mut u);
    assert_eq!(u, [0.1, 0.1, 0.1, 2.7, 2.7, 2.7, 3.3, 3.3, 3.3, 5.9, 5.9]);
    assert_eq!(restrict(&u, 3), v);
    assert_eq!(blocks(11, 3), 4);
    let mut g = [0.0; 4];
    restrict_gradient(&[1.0; 11], 3, &mut g);
    assert_eq!(g, [3.0, 3.0, 3.0, 2.0]);
    // Not constant on a block: the mean.
    assert_eq!(restrict(&[1.0, 3.0, 5.0], 2), [2.0, 5.0]);
}
