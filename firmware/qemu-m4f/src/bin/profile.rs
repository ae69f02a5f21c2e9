//! Where the instructions of a control step go, on the MCU: the MPC (desired force) and the
//! network inverse timed apart over the El Centro run (`cargo run --release --bin profile`).
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![allow(clippy::empty_loop)] // halting loops after the semihosting exit

#[cfg(target_os = "none")]
mod mcu {
    use core::fmt::Write as _;

    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use mre_control::{InverseModel, PrimaryLaw};
    use mre_fw_qemu::mcu_support::{calibrate, Ticks};
    use mre_fw_qemu::{controller, ground_at_half_ms, ELCENTRO, FLOORS};
    use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding, State};

    #[entry]
    fn main() -> ! {
        let mut out = hio::hstdout().ok();
        let mut ticks = Ticks::start();
        let per = u64::from(calibrate(&mut ticks));
        let Some(mut ctrl) = controller() else {
            loop {}
        };
        let iso = Isolator::<f32>::default();
        let Ok(plant) = IsolatedPlant::new(ShearBuilding::<f32, FLOORS>::cabinet(), iso) else {
            loop {}
        };
        let mut s = State::<f32, FLOORS>::rest();
        let (mut t_mpc, mut t_nn, mut max_mpc, mut max_nn, mut steps) =
            (0u64, 0u64, 0u32, 0u32, 0u64);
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
                let t0 = ticks.now();
                let (u, _) = ctrl.inner_mut().primary.desired_force(&m);
                let d1 = ticks.elapsed_since(t0);
                let (x, v) = (s.x[0], s.v[0]);
                let t1 = ticks.now();
                let o = ctrl
                    .inner_mut()
                    .inverse
                    .current(x, v, u - plant.btu.force(v));
                let d2 = ticks.elapsed_since(t1);
                current = iso.clamp_current(x, o.current);
                ctrl.inner_mut()
                    .primary
                    .observe_applied(iso.force(x, v, current) + plant.btu.force(v));
                t_mpc += u64::from(d1);
                t_nn += u64::from(d2);
                max_mpc = max_mpc.max(d1);
                max_nn = max_nn.max(d2);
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
            let _ = writeln!(
                o,
                "mpc mean={} max={}",
                t_mpc * per / steps,
                u64::from(max_mpc) * per
            );
            let _ = writeln!(
                o,
                "nn  mean={} max={}",
                t_nn * per / steps,
                u64::from(max_nn) * per
            );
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
    println!("profile: runs on the MCU only (cargo run --release --bin profile)");
}
