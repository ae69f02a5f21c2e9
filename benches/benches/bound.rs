//! The bound's inner cost (issue 22, DESIGN §12): one objective + exact gradient
//! evaluation (forward RK4 loop with the clamp, smoothed J2, adjoint sweep) on El Centro ×1.0
//! at the default steps (10,743 control periods, 53,715 RK4 steps of the 3-floor plant), and
//! its parts: the forward simulation alone, the objective's acceleration part, the adjoint
//! sweep alone.
//!
//! `cargo bench -p mre-benches --bench bound` (criterion); `... --bench bound -- --once`
//! runs each part once (for `valgrind --tool=callgrind`, whose instruction counts do not
//! depend on the machine's load).

use std::hint::black_box;
use std::time::Duration;

use criterion::Criterion;
use mre_sim::bound::{self, Objective, Plan, Trajectory};
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;

fn plan() -> Plan<3> {
    let sc = Scenario::new(Config::default()).expect("El Centro x1.0 scenario");
    bound::plan_of::<3>(&sc).expect("plan")
}

fn j2() -> Objective {
    Objective {
        w_j2: 1.0,
        w_j1: 0.0,
        j2_beta: 200.0 / (1.4384 * 1.4384),
        j1_scale: 1.0,
        rate_penalty: 0.0,
    }
}

/// A varied schedule in [0, i_max]: constant 3 A plus a deterministic ripple.
fn schedule(plan: &Plan<3>) -> Vec<f64> {
    let hi = plan.i_max();
    (0..plan.periods())
        .map(|j| (3.0 + 2.5 * ((j as f64) * 0.013).sin()).clamp(0.0, hi))
        .collect()
}

fn main() {
    let plan = plan();
    let obj = j2();
    let u = schedule(&plan);
    let mut tr = Trajectory::default();
    let mut ga = Vec::new();
    let mut gu = vec![0.0; u.len()];
    if std::env::args().any(|a| a == "--once") {
        let f = plan.objective_and_gradient(&obj, &u).expect("run").0;
        println!(
            "periods {}, steps {}, J2s {f:.6}",
            plan.periods(),
            plan.steps
        );
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("bound El Centro x1.0");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(6));
    g.bench_function("forward simulate", |b| {
        b.iter(|| {
            plan.simulate(black_box(&u), &mut tr);
            black_box(tr.accel.len())
        })
    });
    plan.simulate(&u, &mut tr);
    ga.resize(tr.accel.len(), 0.0);
    g.bench_function("objective accel part (J2)", |b| {
        b.iter(|| black_box(obj.accel_part(black_box(&tr.accel), 3, &mut ga)))
    });
    g.bench_function("adjoint sweep", |b| {
        b.iter(|| {
            plan.gradient(&tr, &ga, &mut gu);
            black_box(gu[0])
        })
    });
    g.bench_function("objective + gradient", |b| {
        b.iter(|| {
            black_box(
                plan.objective_and_gradient(&obj, black_box(&u))
                    .map(|r| r.0),
            )
        })
    });
    g.finish();
    c.final_summary();
}
