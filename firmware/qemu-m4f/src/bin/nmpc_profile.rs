//! Where the instructions of an `nmpc` step go, on the MCU (`cargo run --release --bin
//! nmpc-profile`): over the El Centro closed loop, before each step the two parts of the
//! real-time iteration are timed apart on the controller's own data, through nmpc's public
//! functions: the prediction with its sensitivities (`Nmpc::predict_into` along the shifted
//! plan) and the Gauss–Newton QP's assembly (`Nmpc::build_qp`); then the whole step. The
//! step repeats both, so "solve and the rest" is the step minus the two (the QP's
//! factorisation of the new Hessian, the active-set solve, the clamp, the fail-safe); the
//! factorisation (`FixedQp::set_hessian` on the same Hessian, a solver of its own) is timed
//! apart as well.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![allow(clippy::empty_loop)] // halting loops after the semihosting exit

#[cfg(target_os = "none")]
mod mcu {
    use core::fmt::Write as _;

    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use mre_control::mpc::{FixedOptions, FixedQp};
    use mre_control::nmpc::{Linearisation, NMPC_HORIZON};
    use mre_control::Controller;
    use mre_fw_qemu::mcu_support::{calibrate, Ticks};
    use mre_fw_qemu::{ground_at_half_ms, nmpc_in, NmpcCtrl, ELCENTRO, FLOORS};
    use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding, State};

    /// Mean and worst of one part (ticks).
    #[derive(Default)]
    struct Part {
        total: u64,
        max: u32,
    }

    impl Part {
        fn add(&mut self, d: u32) {
            self.total += u64::from(d);
            self.max = self.max.max(d);
        }
    }

    static mut CTRL: core::mem::MaybeUninit<NmpcCtrl> = core::mem::MaybeUninit::uninit();
    static mut LIN: Option<Linearisation<f32, FLOORS, NMPC_HORIZON>> = None;

    #[entry]
    fn main() -> ! {
        let mut out = hio::hstdout().ok();
        let mut ticks = Ticks::start();
        let per = u64::from(calibrate(&mut ticks));
        // SAFETY: the only reference to CTRL, taken once (a static: the controller's 13 KB
        // stay off the stack, as in the demo).
        let slot = unsafe { &mut *core::ptr::addr_of_mut!(CTRL) };
        let Some(ctrl) = nmpc_in(slot) else { loop {} };
        let Ok(plant) = IsolatedPlant::new(
            ShearBuilding::<f32, FLOORS>::cabinet(),
            Isolator::<f32>::default(),
        ) else {
            loop {}
        };
        // SAFETY: the only reference to LIN (a static: 6 KB off the stack).
        let lin = unsafe { &mut *core::ptr::addr_of_mut!(LIN) }.insert(Linearisation::default());
        let mut s = State::<f32, FLOORS>::rest();
        let (mut p_lin, mut p_qp, mut p_step, mut p_rest, mut p_fact) = (
            Part::default(),
            Part::default(),
            Part::default(),
            Part::default(),
            Part::default(),
        );
        // A solver of the same size, to time the new Hessian's factorisation apart.
        let Ok(mut fq) = FixedQp::<f32, NMPC_HORIZON>::new(
            &nalgebra::SMatrix::identity(),
            FixedOptions {
                max_iter: 100,
                tol: 1e-9,
            },
        ) else {
            loop {}
        };
        let mut steps = 0u64;
        let mut current = 0.0f32;
        let n = (ELCENTRO.len() - 1) * 10;
        for k in 0..=n {
            let ag = ground_at_half_ms(&ELCENTRO, 2 * k);
            if k % 5 == 0 {
                let m = mre_control::Measurement {
                    t: k as f32 * 1e-3,
                    state: s,
                    ag,
                };
                let nmpc = ctrl.inner();
                let base = nmpc.shifted_plan();
                let t0 = ticks.now();
                // The controller's own prediction (its costed points and peak term too).
                let cost = nmpc.predict_into(&s, ag, &base, lin);
                let d_lin = ticks.elapsed_since(t0);
                let t1 = ticks.now();
                let qp = nmpc.build_qp(lin, &cost, &base, current);
                let d_qp = ticks.elapsed_since(t1);
                core::hint::black_box(&qp);
                let t3 = ticks.now();
                let fact = fq.set_hessian(&qp.h);
                let d_fact = ticks.elapsed_since(t3);
                core::hint::black_box(&fact);
                let t2 = ticks.now();
                let cmd = ctrl.step(&m);
                let d_step = ticks.elapsed_since(t2);
                current = cmd.current;
                p_lin.add(d_lin);
                p_qp.add(d_qp);
                p_step.add(d_step);
                p_rest.add(d_step.saturating_sub(d_lin + d_qp));
                p_fact.add(d_fact);
                steps += 1;
            }
            if k < n {
                let g = [
                    ag,
                    ground_at_half_ms(&ELCENTRO, 2 * k + 1),
                    ground_at_half_ms(&ELCENTRO, 2 * k + 2),
                ];
                s = plant.rk4_step(&s, 1e-3, g, Actuation::Current(current));
            }
        }
        if let Some(o) = out.as_mut() {
            for (name, p) in [
                ("sensitivities (linearise)", &p_lin),
                ("qp assembly (build_qp)", &p_qp),
                ("qp solve and the rest", &p_rest),
                ("  of which the factorisation (set_hessian)", &p_fact),
                ("whole step", &p_step),
            ] {
                let _ = writeln!(
                    o,
                    "{name}: mean={} max={}",
                    p.total * per / steps.max(1),
                    u64::from(p.max) * per
                );
            }
        }
        debug::exit(debug::EXIT_SUCCESS);
        loop {}
    }

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    println!("nmpc-profile: runs on the MCU only (cargo run --release --bin nmpc-profile)");
}
