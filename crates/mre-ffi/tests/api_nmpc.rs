//! `nmpc` through the C API, from Rust: status codes, the safe command, and that a closed loop
//! through `mre_nmpc_step` (against the API's own test plant) is, bit for bit, the loop of the
//! controller it wraps (`mre_control::embedded_nmpc`) against the same plant.

use core::mem::MaybeUninit;

use mre_control::embedded_nmpc::nmpc_in;
use mre_control::{Controller, Measurement};
use mre_ffi::*;
use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding, State};

fn storage() -> Box<MreNmpcController> {
    // SAFETY: plain bytes; zeroed bytes are a valid (uninitialised) storage.
    unsafe { Box::new(MaybeUninit::<MreNmpcController>::zeroed().assume_init()) }
}

const M: MreMeasurement = MreMeasurement {
    t: 0.0,
    x: [1e-3, 2e-3, 3e-3],
    v: [0.01, 0.02, 0.03],
    ag: 0.5,
};

#[test]
fn nmpc_statuses_and_the_safe_command() {
    let mut s = storage();
    let p: *mut MreNmpcController = &mut *s;
    let mut c = MreCommand::default();
    unsafe {
        assert_eq!(mre_nmpc_step(p, &M, &mut c), MreStatus::MreNotInitialised);
        assert_eq!(c.current_a, 0.0);
        assert_eq!(mre_nmpc_reset(p), MreStatus::MreNotInitialised);
        assert_eq!(
            mre_nmpc_init(core::ptr::null_mut()),
            MreStatus::MreNullPointer
        );
        assert_eq!(
            mre_nmpc_init(p.cast::<u8>().add(4).cast()),
            MreStatus::MreMisaligned
        );
        assert_eq!(
            mre_nmpc_step(core::ptr::null_mut(), &M, &mut c),
            MreStatus::MreNullPointer
        );
        assert_eq!(mre_nmpc_init(p), MreStatus::MreOk);
        assert_eq!(
            mre_nmpc_step(p, core::ptr::null(), &mut c),
            MreStatus::MreNullPointer
        );
        assert_eq!(
            mre_nmpc_step(p, &M, core::ptr::null_mut()),
            MreStatus::MreNullPointer
        );
        assert_eq!(mre_nmpc_step(p, &M, &mut c), MreStatus::MreOk);
        assert!((0.0..=6.0).contains(&c.current_a));
        assert!(c.force_desired_n.is_nan(), "nmpc asks for no force");
        assert_eq!(c.inverse_out_of_range, 0);
        let bad = MreMeasurement {
            v: [0.01, f32::NAN, 0.03],
            ..M
        };
        assert_eq!(mre_nmpc_step(p, &bad, &mut c), MreStatus::MreInputNotFinite);
        assert_eq!(c.current_a, 0.0);
        assert_eq!(mre_nmpc_reset(p), MreStatus::MreOk);
        assert_eq!(mre_nmpc_controller_size(), MRE_NMPC_CONTROLLER_SIZE);
        assert_eq!(
            core::mem::size_of::<MreNmpcController>(),
            MRE_NMPC_CONTROLLER_SIZE
        );
    }
}

#[test]
fn a_closed_loop_through_the_api_is_the_controllers_loop() {
    let mut s = storage();
    let p: *mut MreNmpcController = &mut *s;
    let mut api_plant = Box::new(MaybeUninit::<MrePlant>::zeroed());
    let pp: *mut MrePlant = api_plant.as_mut_ptr();
    unsafe {
        assert_eq!(mre_nmpc_init(p), MreStatus::MreOk);
        assert_eq!(mre_plant_init(pp), MreStatus::MreOk);
    }
    let mut slot = MaybeUninit::uninit();
    let direct = nmpc_in::<f32>(&mut slot).unwrap();
    let plant = IsolatedPlant::new(
        ShearBuilding::<f32, 3>::cabinet(),
        Isolator::<f32>::default(),
    )
    .unwrap();
    let mut z = State::<f32, 3>::rest();
    let ground = |t: f32| 3.0 * (2.0 * core::f32::consts::PI * 1.5 * t).sin();
    let (mut i_api, mut i_direct, mut peak) = (0.0f32, 0.0f32, 0.0f32);
    // 2 s of a 1.5 Hz ground motion at 3 m/s², plant at 1 ms, controller every 5 ms.
    for k in 0..2000u32 {
        let t = k as f32 * 1e-3;
        let ag = ground(t);
        if k % 5 == 0 {
            let mut m = MreMeasurement {
                t,
                x: [0.0; 3],
                v: [0.0; 3],
                ag,
            };
            let mut c = MreCommand::default();
            let status = unsafe {
                assert_eq!(mre_plant_measure(pp, t, ag, &mut m), MreStatus::MreOk);
                mre_nmpc_step(p, &m, &mut c)
            };
            assert_eq!(status, MreStatus::MreOk, "step {k}");
            let d = direct.step(&Measurement { t, state: z, ag });
            assert_eq!(
                m.x,
                [z.x[0], z.x[1], z.x[2]],
                "the API's plant is the model's"
            );
            assert_eq!(c.current_a.to_bits(), d.current.to_bits(), "step {k}");
            assert_eq!(c.iterations, d.diag.iterations);
            (i_api, i_direct) = (c.current_a, d.current);
            peak = peak.max(i_api);
        }
        let g = [ag, ground(t + 0.5e-3), ground(t + 1e-3)];
        unsafe {
            assert_eq!(
                mre_plant_step(pp, 1e-3, i_api, g.as_ptr()),
                MreStatus::MreOk
            )
        };
        z = plant.rk4_step(&z, 1e-3, g, Actuation::Current(i_direct));
    }
    assert!(peak > 0.5, "the controller acts (peak {peak} A)");
}
