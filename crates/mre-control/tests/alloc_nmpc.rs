//! Heap allocations of the nonlinear MPC's control step, counted by a global allocator: none
//! over 400 steps of El Centro ×1.0 (measurements made before counting).

mod alloc_support;
mod mpc_support;

use mpc_support::*;
use mre_control::nmpc::{Nmpc, NmpcPreview, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{Actuation, Plant, State};

#[test]
fn nmpc_step_allocates_nothing() {
    // The defaults, and every option of the objective and the prediction on (the peak
    // surrogate, the substep accelerations, a second Gauss–Newton iteration, the coil lag,
    // the decaying preview, the terminal cost, the hardening term, move blocking, the force-rate
    // term, the intensity-scheduled current weights, the peak-memory term).
    let all_on = NmpcSettings {
        weight_peak: 20.0,
        accel_every_substep: true,
        sqp_iterations: 2,
        coil_tau_s: 0.02,
        preview: NmpcPreview::Decay,
        weight_terminal: 1.0,
        weight_hardening: 1.0,
        move_block: 2,
        weight_accel_rate: 1.0,
        intensity_power: 2.0,
        weight_exceed: 1.0,
        exceed_tau_s: 1.0,
        exceed_per_floor: true,
        ..NmpcSettings::default()
    };
    // The one-step sensitivities (an option of the prediction's cost, issue 26).
    let one_step = NmpcSettings {
        sensitivities_one_step: true,
        ..NmpcSettings::default()
    };
    // The causal forecasts of the ground motion (h32b).
    let slope = NmpcSettings {
        preview: NmpcPreview::Slope,
        ..NmpcSettings::default()
    };
    let oscillator = NmpcSettings {
        preview: NmpcPreview::Oscillator,
        ..NmpcSettings::default()
    };
    // Non-uniform move blocking (the plan mapped onto the new grid every step).
    let blocked = NmpcSettings {
        block_span: 40,
        block_ones: 5,
        ..NmpcSettings::default()
    };
    for s in [
        NmpcSettings::default(),
        all_on,
        one_step,
        slope,
        oscillator,
        blocked,
    ] {
        steps_allocate_nothing(&s, false);
    }
    // The preview oracle (the true future ground acceleration filled before every step).
    steps_allocate_nothing(&NmpcSettings::default(), true);
}

/// 400 steps of `settings`' nmpc allocate nothing; with `oracle`, each step is handed the
/// record's future through `Controller::preview_ground` first (counted with the step).
fn steps_allocate_nothing(settings: &NmpcSettings, oracle: bool) {
    let rec = elcentro();
    let p = plant();
    let mut ctl = Nmpc::<f64, 3, 20>::new(settings, p).unwrap();
    // The closed loop first, to collect the measurements it meets.
    let mut ms = Vec::with_capacity(400);
    let mut s = State::<f64, 3>::rest();
    for k in 0..400 {
        let t = k as f64 * PLANT_DT * SUBSTEPS as f64;
        let m = Measurement {
            t,
            state: s,
            ag: ag_at(&rec, t),
        };
        ms.push(m);
        if oracle {
            assert!(ctl.preview_ground(&|tau| ag_at(&rec, t + tau)));
        }
        let i = ctl.step(&m).current;
        for j in 0..SUBSTEPS {
            let t0 = t + j as f64 * PLANT_DT;
            let ag = [t0, t0 + PLANT_DT / 2.0, t0 + PLANT_DT].map(|tt| ag_at(&rec, tt));
            s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(i));
        }
    }
    ctl.reset();
    alloc_support::assert_counter_works();
    let (sum, n) = alloc_support::count(|| {
        ms.iter()
            .map(|m| {
                if oracle {
                    ctl.preview_ground(&|tau| ag_at(&rec, m.t + tau));
                }
                ctl.step(m).current
            })
            .sum::<f64>()
    });
    assert!(sum.is_finite());
    assert_eq!(n, 0, "allocations in 400 nmpc steps");
}
