//! The controller alone, as it would sit in a product's firmware: no record, no plant model.
//! It runs `mpc-nn` (f32) on a synthetic measurement (a 2.5 Hz sway of the cabinet at 4 mm)
//! for 2,000 control periods and reports, over semihosting, what the budgets check: the
//! instructions of construction and of each step, the painted-stack peak of each, and the
//! static RAM. Built with `--features no-panic`, its panic handler is an undefined symbol, so
//! the binary links only if no panic is reachable from construction or `step`.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![allow(clippy::empty_loop)] // halting loops after the semihosting exit

#[cfg(target_os = "none")]
mod mcu {
    use core::fmt::Write as _;
    use core::mem::MaybeUninit;

    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};
    use mre_control::{Controller, Measurement};
    use mre_fw_qemu::mcu_support::{calibrate, paint_stack, stack_peak, static_ram, Ticks};
    use mre_fw_qemu::{Ctrl, FLOORS};
    use mre_model::State;

    /// The controller's storage: a static, built in place at start-up.
    static mut CTRL: MaybeUninit<Ctrl> = MaybeUninit::uninit();

    const STEPS: u32 = 2_000;

    #[entry]
    fn main() -> ! {
        paint_stack();
        let mut ticks = Ticks::start();
        let per = u64::from(calibrate(&mut ticks));
        let t0 = ticks.now();
        // SAFETY: the only reference to CTRL, taken once, before any interrupt is enabled.
        let slot = unsafe { &mut *core::ptr::addr_of_mut!(CTRL) };
        let Some(ctrl) = init(slot) else { fail() };
        let init = u64::from(ticks.elapsed_since(t0)) * per;
        let init_stack = stack_peak();
        // Paint again: the peak below is that of the steps alone.
        paint_stack();
        let (mut total, mut worst, mut sum_i) = (0u64, 0u32, 0.0f32);
        let (w, amp) = (2.0 * core::f32::consts::PI * 2.5, 4e-3f32);
        // A sway: x_i = amp·(1 + 0.4 i)·sin(w t), v by its derivative, ground at 0.2 g.
        let (mut s, mut c) = (0.0f32, 1.0f32);
        let (ds, dc) = (w * 5e-3, 1.0 - 0.5 * (w * 5e-3) * (w * 5e-3));
        for k in 0..STEPS {
            let mut st = State::<f32, FLOORS>::rest();
            for i in 0..FLOORS {
                let g = 1.0 + 0.4 * i as f32;
                st.x[i] = amp * g * s;
                st.v[i] = amp * g * w * c;
            }
            let m = Measurement {
                t: k as f32 * 5e-3,
                state: st,
                ag: -2.0 * s,
            };
            let t1 = ticks.now();
            let cmd = ctrl.step(&m);
            let dt = ticks.elapsed_since(t1);
            total += u64::from(dt);
            worst = worst.max(dt);
            sum_i += cmd.current;
            // Rotate (s, c) by w·Ts (second-order, renormalised).
            let (ns, nc) = (s * dc + c * ds, c * dc - s * ds);
            let r = 1.5 - 0.5 * (ns * ns + nc * nc);
            s = ns * r;
            c = nc * r;
        }
        if let Ok(mut o) = hio::hstdout() {
            let _ = writeln!(
                o,
                "controller_only steps={STEPS} mean_current_ma={}",
                (sum_i / STEPS as f32 * 1e3) as i32
            );
            let _ = writeln!(o, "ctrl_size_bytes={}", core::mem::size_of::<Ctrl>());
            let _ = writeln!(o, "init_instructions={init}");
            let _ = writeln!(o, "stack_peak_init_bytes={init_stack}");
            let _ = writeln!(
                o,
                "step_instructions_mean={}",
                total * per / u64::from(STEPS)
            );
            let _ = writeln!(o, "step_instructions_max={}", u64::from(worst) * per);
            let _ = writeln!(o, "stack_peak_step_bytes={}", stack_peak());
            let _ = writeln!(o, "static_ram_bytes={}", static_ram());
        }
        debug::exit(debug::EXIT_SUCCESS);
        loop {}
    }

    /// Builds the controller into its static; its own frame (the construction's temporaries)
    /// is released when it returns.
    #[inline(never)]
    fn init(slot: &'static mut MaybeUninit<Ctrl>) -> Option<&'static mut Ctrl> {
        mre_fw_qemu::controller_in(slot)
    }

    fn fail() -> ! {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    }

    #[cfg(not(feature = "no-panic"))]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        // A product drives the coil to 0 A here: the passive-off isolator is the safe state.
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    }

    #[cfg(feature = "no-panic")]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        extern "C" {
            /// Deliberately undefined: referenced only if a panic is reachable.
            fn mre_panic_is_reachable() -> !;
        }
        // SAFETY: never runs; the link fails if this call survives optimisation.
        unsafe { mre_panic_is_reachable() }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    println!("controller-only: runs on the MCU only (cargo run --release --bin controller-only)");
}
