//! Heap allocations of a control step, counted by a global allocator: none for the fixed-size
//! backend over 10,000 steps; for Clarabel, the count is measured and printed, and shown to be
//! Clarabel's own (the wrapper adds none).

mod alloc_support;
mod mpc_support;

use alloc_support::count;
use mpc_support::*;
use mre_control::mpc::{BandMode, ClarabelMpc, FixedMpc, MpcSettings, QpSolver};
use mre_control::{AnalyticInverse, Controller, Measurement, PrimaryLaw, TwoStage};
use mre_model::{Actuation, Isolator, Plant, ShearBuilding, State};

/// Measurements of an El Centro closed loop (ideal actuator, no band), made before counting.
fn measurements(steps: usize) -> Vec<Measurement<f64, 3>> {
    let rec = elcentro();
    let mut law = FixedMpc::<f64, 3, 6, 20>::fixed(
        &MpcSettings {
            band: BandMode::None,
            ..Default::default()
        },
        &ShearBuilding::cabinet(),
        Isolator::default(),
        btu(),
    )
    .unwrap();
    let mut out = Vec::with_capacity(steps);
    let secs = steps as f64 * 5e-3;
    run_ideal(&mut law, &rec, secs, |_, st| out.push(st.m));
    out
}

#[test]
fn allocations_per_step() {
    let ms = measurements(10_000);
    assert_eq!(ms.len(), 10_000);
    let iso = Isolator::default();
    let settings = MpcSettings::default();
    // Fixed-size backend inside the whole two-stage controller, with the plant stepping.
    let mpc =
        FixedMpc::<f64, 3, 6, 20>::fixed(&settings, &ShearBuilding::cabinet(), iso, btu()).unwrap();
    let mut ctl = TwoStage::new("mpc-analytic", mpc, AnalyticInverse::new(iso), btu());
    let plant = plant();
    let (acc, fixed_allocs) = count(|| {
        let mut acc = 0.0;
        let mut s = State::<f64, 3>::rest();
        for m in &ms {
            let cmd = Controller::<f64, 3>::step(&mut ctl, m);
            acc += cmd.current;
            s = plant.rk4_step(&s, 1e-3, [m.ag; 3], Actuation::Current(cmd.current));
        }
        acc + s.x[0]
    });
    assert!(acc.is_finite());
    println!(
        "fixed backend: {fixed_allocs} allocations over {} steps",
        ms.len()
    );
    assert_eq!(fixed_allocs, 0);

    // Clarabel: count per step, and Clarabel's own solve() alone on the same data.
    let mut mpc =
        ClarabelMpc::<3, 6, 20>::clarabel(&settings, &ShearBuilding::cabinet(), iso, btu())
            .unwrap();
    let steps = 500;
    // One step first: Clarabel's first solve makes one more, lasting, allocation.
    let (u, _) = mpc.desired_force(&ms[0]);
    mpc.observe_applied(u);
    let (_, clar_allocs) = count(|| {
        for m in &ms[1..=steps] {
            let (u, _) = mpc.desired_force(m);
            mpc.observe_applied(u);
        }
    });
    let per_step = clar_allocs as f64 / steps as f64;
    println!(
        "clarabel backend: {clar_allocs} allocations over {steps} steps ({per_step} per step)"
    );
    let qp = mpc.last_qp().clone();
    let mut sol = mre_control::mpc::QpSolution::default();
    let mut bare = mre_control::mpc::ClarabelQp::<20>::from_settings(&qp.h, &settings).unwrap();
    bare.solve_step(&qp, &mut sol);
    let (_, inner) = count(|| {
        for _ in 0..steps {
            clarabel::solver::IPSolver::solve(bare.inner_mut());
        }
    });
    println!("clarabel solve() alone: {inner} allocations over {steps} calls");
    assert!(clar_allocs > 0, "Clarabel 0.11 allocates in solve()");
    assert_eq!(
        clar_allocs, inner,
        "the wrapper must add no allocation of its own"
    );
}
