//! Shared by the benches: measurements recorded from an El Centro closed loop (so that the
//! timed steps see the states the loop sees, not one easy state).
#![allow(dead_code)]

use mre_control::mpc::{BandMode, FixedMpc, MpcSettings};
use mre_control::{Controller, Measurement, NnInverse, TwoStage};
use mre_model::{IsolatedPlant, Isolator, Plant, ShearBuilding, State};
use mre_sim::record::GroundMotion;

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
        iso,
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
