//! Shared by the benches: measurements recorded from an El Centro closed loop (so that the
//! timed steps see the states the loop sees, not one easy state).
#![allow(dead_code)]

use mre_control::mpc::{BandMode, FixedMpc, MpcSettings};
use mre_control::{Controller, Measurement, NnInverse, TwoStage};
use mre_model::{IsolatedPlant, Isolator, Plant, ShearBuilding, State};
use mre_sim::record::GroundMotion;

/// A measurement in `f32` (the firmware's arithmetic), rounded from `f64`.
pub fn to_f32(m: &Measurement<f64, 3>) -> Measurement<f32, 3> {
    let mut s = State::<f32, 3>::rest();
    for i in 0..3 {
        s.x[i] = m.state.x[i] as f32;
        s.v[i] = m.state.v[i] as f32;
    }
    Measurement {
        t: m.t as f32,
        state: s,
        ag: m.ag as f32,
    }
}

/// Per-step wall times (criterion reports batch means): `step` is called on each of
/// `laps` passes over `ms`, each call timed alone (the clock adds some 20-40 ns). Returns
/// the median and p99 (ns) and the number of steps whose solve failed (`step` returns
/// whether it did). Prints them after `label`.
pub fn per_step_times<M>(
    label: &str,
    ms: &[M],
    laps: usize,
    mut step: impl FnMut(&M) -> bool,
) -> (f64, f64, u64) {
    let mut failed = 0u64;
    let mut t_ns: Vec<f64> = ms
        .iter()
        .cycle()
        .take(laps * ms.len())
        .map(|m| {
            let t0 = std::time::Instant::now();
            let ok = std::hint::black_box(step(std::hint::black_box(m)));
            let dt = t0.elapsed().as_secs_f64() * 1e9;
            failed += u64::from(!ok);
            dt
        })
        .collect();
    t_ns.sort_by(f64::total_cmp);
    let (median, p99) = (t_ns[t_ns.len() / 2], t_ns[t_ns.len() * 99 / 100]);
    println!(
        "{label} per step over {} steps: median {median:.0} ns, p99 {p99:.0} ns; failed solves {failed}",
        t_ns.len()
    );
    (median, p99, failed)
}

/// The bundled El Centro record (PEER NGA RSN 6, N-S), m/s².
pub fn elcentro() -> GroundMotion {
    mre_sim::record::resolve("elcentro").expect("bundled El Centro record")
}

/// MPC settings of the benches: horizon `n`, first-move band, the defaults otherwise.
pub fn settings(n: usize) -> MpcSettings {
    MpcSettings {
        horizon: n,
        band: BandMode::First,
        ..Default::default()
    }
}

/// The measurements of `mpc-nn` (fixed-size MPC, N = 20, NN inverse) on the device between
/// `from` and `to` seconds of El Centro, one per 5 ms control period.
pub fn measurements(from: f64, to: f64) -> Vec<Measurement<f64, 3>> {
    let rec = elcentro();
    let iso = Isolator::default();
    let plant = IsolatedPlant::new(ShearBuilding::cabinet(), iso).expect("cabinet plant");
    let mpc = FixedMpc::<f64, 3, 6, 20>::fixed(&settings(20), &plant.building, iso, plant.btu)
        .expect("MPC");
    let mut ctl = TwoStage::new(
        "mpc-nn",
        mpc,
        NnInverse::<f64>::default_network_with(iso),
        plant.btu,
    );
    let (dt, ratio) = (1e-3, 5);
    let mut s = State::<f64, 3>::rest();
    let mut out = Vec::new();
    let mut current = 0.0;
    let steps = (to / dt).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        if k % ratio == 0 {
            let m = Measurement {
                t,
                state: s,
                ag: rec.accel_at(t),
            };
            current = Controller::<f64, 3>::step(&mut ctl, &m).current;
            if t >= from {
                out.push(m);
            }
        }
        let ag = [t, t + 0.5 * dt, t + dt].map(|tt| rec.accel_at(tt));
        s = plant.rk4_step(&s, dt, ag, mre_model::Actuation::Current(current));
    }
    out
}
