//! Helpers shared by the planar controllers' tests (`planar_mpc.rs`, `planar_nmpc.rs`,
//! `alloc_planar_*.rs`): the cabinet's BTU and its isolated plant on a plan, a two-component
//! ground motion, and the closed loop of a planar law on the planar plant.
#![allow(dead_code)]

use mre_control::planar::{PlanarController, PlanarMeasurement};
use mre_model::planar::{Plan, PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{c, Btu, Isolator, Real, ShearBuilding};

/// Control period of the loops (s).
pub const TS: f64 = 5e-3;

/// The BTU sized for the reference cabinet's mass.
pub fn btu() -> Btu<f64> {
    Btu::for_mass(ShearBuilding::<f64, 3>::cabinet().total_mass()).unwrap()
}

/// The reference cabinet on `plan`, standing on its two pads (default isolators).
pub fn plant_with(plan: Plan<f64>) -> PlanarPlant<f64, 3> {
    let b = PlanarBuilding::new(ShearBuilding::cabinet(), plan).unwrap();
    PlanarPlant::isolated(b, &Isolator::default(), &btu()).unwrap()
}

/// A decaying two-component ground motion (m/s²) at `t` (s): x a 1.3 Hz sine of peak
/// `pga_g` (g), y at 0.8 of it with the frequency `0.9 + chirp·t` Hz.
pub fn two_component(pga_g: f64, chirp: f64, t: f64) -> [f64; 2] {
    let g = 9.81 * pga_g;
    [
        g * (2.0 * std::f64::consts::PI * 1.3 * t).sin() * (-0.3 * t).exp(),
        0.8 * g
            * (2.0 * std::f64::consts::PI * (0.9 + chirp * t) * t + 0.5).sin()
            * (-0.3 * t).exp(),
    ]
}

/// Two steady sines (m/s²; x 3 m/s² at 7 rad/s, y 2.5 m/s² at 5.3 rad/s): the allocation
/// tests' ground motion.
pub fn steady_sines(t: f64) -> [f64; 2] {
    [3.0 * (7.0 * t).sin(), 2.5 * (5.3 * t + 0.4).sin()]
}

/// Runs `ctl` on `plant` from rest for `steps` control periods of [`TS`] under `ground`
/// (m/s², x and y, in `T`): each period the law gets the measurement at its start; `visit`
/// sees the law, the period's start time (s), the state there and the returned currents (A);
/// then the period is integrated in `substeps` RK4 steps, the ground at each step's start,
/// middle and end. Returns the final state. Allocates nothing itself.
pub fn closed_loop<T: Real, C: PlanarController<T, 3> + ?Sized>(
    ctl: &mut C,
    plant: &PlanarPlant<T, 3>,
    ground: impl Fn(f64) -> [T; 2],
    steps: usize,
    substeps: usize,
    mut visit: impl FnMut(&C, f64, &PlanarState<T, 3>, [T; PADS]),
) -> PlanarState<T, 3> {
    let dt = TS / substeps as f64;
    let mut s = PlanarState::<T, 3>::rest();
    for step in 0..steps {
        let t = step as f64 * TS;
        let i = ctl.step(&PlanarMeasurement {
            t: c(t),
            state: s,
            ag: ground(t),
        });
        visit(ctl, t, &s, i);
        for sub in 0..substeps {
            let ts = t + sub as f64 * dt;
            s = plant.rk4_step(
                &s,
                c(dt),
                [ground(ts), ground(ts + 0.5 * dt), ground(ts + dt)],
                i,
            );
        }
    }
    s
}
