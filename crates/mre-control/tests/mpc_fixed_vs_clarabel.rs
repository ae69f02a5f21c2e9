//! The fixed-size backend against Clarabel at every control step of a full El Centro run of
//! `mpc-nn` on the device (the network's current drives the MRE isolator), beyond the
//! identification envelope included: same first move to 1e-3·u_max, with the active
//! constraints counted from the fixed solution (there must be some, or the comparison
//! proves little), and every solve within the iteration cap 3·(2N − 1).

mod mpc_support;

use mre_control::mpc::{iteration_cap, ClarabelQp, FixedMpc, MpcSettings, QpSolution};
use mre_control::nn::NnInverse;
use mre_control::{Controller, Measurement, TwoStage};
use mre_model::{Actuation, Plant, State};

const N: usize = 20;

#[test]
fn fixed_and_clarabel_agree_on_the_first_move_at_every_step() {
    let rec = mpc_support::elcentro();
    let plant = mpc_support::plant();
    let s = MpcSettings::default();
    let mpc =
        FixedMpc::<f64, 3, 6, N>::fixed(&s, &plant.building, plant.isolator, plant.btu).unwrap();
    let h = mpc.prediction().h;
    let nn = NnInverse::<f64>::default_network_with(plant.isolator);
    let mut ctl = TwoStage::new("mpc-nn", mpc, nn, plant.btu);
    let mut clar = ClarabelQp::<N>::from_settings(&h, &s).unwrap();
    let mut sc = QpSolution::default();

    let (dt, sub) = (1e-3, 5);
    let periods = ((rec.len() - 1) as f64 * 0.01 / (dt * sub as f64)).floor() as usize + 1;
    let mut st = State::<f64, 3>::rest();
    let (mut steps, mut beyond, mut worst, mut worst_at) = (0usize, 0usize, 0.0f64, 0usize);
    let (mut active_total, mut steps_with_active, mut max_iter) = (0usize, 0usize, 0u32);
    for k in 0..periods {
        let t = k as f64 * dt * sub as f64;
        let m = Measurement {
            t,
            state: st,
            ag: mpc_support::ag_at(&rec, t),
        };
        let cmd = ctl.step(&m);
        let fixed = *ctl.primary.last_solution();
        assert!(
            fixed.status.is_ok(),
            "step {k}: fixed solver {:?}",
            fixed.status
        );
        max_iter = max_iter.max(fixed.iterations);
        let qp = ctl.primary.last_qp();
        clar.solve(&qp, &mut sc);
        assert!(sc.status.is_ok(), "step {k}: Clarabel {:?}", sc.status);
        let d = (fixed.u[0] - sc.u[0]).abs();
        if d > worst {
            (worst, worst_at) = (d, k);
        }
        let active = (0..2 * N - 1)
            .filter(|&i| fixed.row_multiplier(i) != 0.0)
            .count();
        active_total += active;
        steps_with_active += usize::from(active > 0);
        beyond += usize::from(st.x[0].abs() > plant.isolator.limits().envelope_m);
        steps += 1;
        for i in 0..sub {
            let t0 = t + i as f64 * dt;
            let ag = [t0, t0 + dt / 2.0, t0 + dt].map(|tt| mpc_support::ag_at(&rec, tt));
            st = plant.rk4_step(&st, dt, ag, Actuation::Current(cmd.current));
        }
    }
    println!(
        "{steps} steps ({beyond} beyond the envelope): largest |Δu₀| {worst:.3e} N at step {worst_at}; \
         {active_total} active constraints in all, {steps_with_active} steps with some; most iterations {max_iter} (cap {})",
        iteration_cap(N)
    );
    assert_eq!(steps, 10_743);
    assert!(beyond > 0, "the run never left the envelope");
    assert!(
        worst <= 1e-3 * s.u_max,
        "first moves differ by {worst} N at step {worst_at}"
    );
    assert!(
        active_total > 0 && steps_with_active > 1000,
        "{steps_with_active} steps with active constraints"
    );
    assert!(max_iter < iteration_cap(N), "a solve reached the cap");
}
