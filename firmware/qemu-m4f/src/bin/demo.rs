//! The closed-loop demo: El Centro through the cabinet under `mpc-nn` (f32), every 5 ms.
//!
//! On the Cortex-M4F (QEMU mps2-an386, `cargo run --release`): prints over semihosting the
//! floor peaks, the RMS figures, the hash of the current sequence, the instructions per
//! control step (SysTick under `-icount shift=0`) and the painted-stack peak, then exits.
//! On the host (`cargo run --target <host>`): the same loop and the same lines, without the
//! MCU measurements.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![allow(clippy::empty_loop)] // halting loops after the semihosting exit

#[cfg(target_os = "none")]
mod mcu {
    use core::fmt::Write as _;

    use core::mem::MaybeUninit;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hio};

    use mre_fw_qemu::mcu_support::{calibrate, paint_stack, stack_peak, TickProbe, Ticks};
    use mre_fw_qemu::{controller_in, run, Ctrl, ELCENTRO};

    /// The controller's storage: a static, built in place at start-up.
    static mut CTRL: MaybeUninit<Ctrl> = MaybeUninit::uninit();

    #[inline(never)]
    fn init(slot: &'static mut MaybeUninit<Ctrl>) -> Option<&'static mut Ctrl> {
        controller_in(slot)
    }

    #[entry]
    fn main() -> ! {
        paint_stack();
        let mut out = hio::hstdout().ok();
        let mut ticks = Ticks::start();
        let per_tick = calibrate(&mut ticks);
        let t0 = ticks.now();
        // SAFETY: the only reference to CTRL, taken once, before any interrupt is enabled.
        let ctrl = init(unsafe { &mut *core::ptr::addr_of_mut!(CTRL) });
        let t_init = ticks.elapsed_since(t0);
        let init_stack = stack_peak();
        let Some(ctrl) = ctrl else {
            if let Some(o) = out.as_mut() {
                let _ = writeln!(o, "error: controller setup failed");
            }
            debug::exit(debug::EXIT_FAILURE);
            loop {}
        };
        let mut probe = TickProbe::new(ticks);
        let s = run(ctrl, &ELCENTRO, &mut probe);
        if let Some(o) = out.as_mut() {
            let _ = mre_fw_qemu::print_summary(o, &s);
            let _ = writeln!(o, "instructions_per_tick={per_tick}");
            let _ = writeln!(
                o,
                "init_instructions={}",
                u64::from(t_init) * u64::from(per_tick)
            );
            let _ = writeln!(
                o,
                "step_instructions_mean={}",
                probe.total * u64::from(per_tick) / u64::from(s.steps.max(1))
            );
            let _ = writeln!(
                o,
                "step_instructions_max={} at_step={}",
                u64::from(probe.max) * u64::from(per_tick),
                probe.max_at
            );
            let _ = writeln!(o, "stack_peak_init_bytes={init_stack}");
            let _ = writeln!(o, "stack_peak_bytes={}", stack_peak());
            let _ = writeln!(
                o,
                "static_ram_bytes={}",
                mre_fw_qemu::mcu_support::static_ram()
            );
        }
        debug::exit(debug::EXIT_SUCCESS);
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

    #[cfg(not(feature = "no-panic"))]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        // A real board drives the coil to 0 A here (the passive-off isolator is safe).
        if let Ok(mut o) = hio::hstdout() {
            let _ = writeln!(o, "panic: coil set to 0 A");
        }
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let Some(mut ctrl) = mre_fw_qemu::controller() else {
        eprintln!("error: controller setup failed");
        std::process::exit(1);
    };
    let s = mre_fw_qemu::run(&mut ctrl, &mre_fw_qemu::ELCENTRO, &mut mre_fw_qemu::NoProbe);
    let mut text = String::new();
    mre_fw_qemu::print_summary(&mut text, &s).expect("format");
    print!("{text}");
}
