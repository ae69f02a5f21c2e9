//! The closed-loop demo of the second controller: El Centro through the cabinet under `nmpc`
//! (the current-input nonlinear MPC, f32, N = 20, its defaults), every 5 ms.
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
    use core::mem::MaybeUninit;

    use cortex_m_rt::entry;

    use mre_fw_qemu::mcu_support::demo_main;
    use mre_fw_qemu::{nmpc_in, NmpcCtrl};

    /// The controller's storage: a static, built in place at start-up.
    static mut CTRL: MaybeUninit<NmpcCtrl> = MaybeUninit::uninit();

    #[inline(never)]
    fn init(slot: &'static mut MaybeUninit<NmpcCtrl>) -> Option<&'static mut NmpcCtrl> {
        nmpc_in(slot)
    }

    #[entry]
    fn main() -> ! {
        // SAFETY: the only reference to CTRL, taken once, before any interrupt is enabled.
        demo_main(
            unsafe { &mut *core::ptr::addr_of_mut!(CTRL) },
            init,
            "nmpc-f32",
        )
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
        use core::fmt::Write as _;
        use cortex_m_semihosting::{debug, hio};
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
    let Some(mut ctrl) = mre_fw_qemu::nmpc_by_value::<f32>() else {
        eprintln!("error: controller setup failed");
        std::process::exit(1);
    };
    let s = mre_fw_qemu::run_with(&mut ctrl, &mre_fw_qemu::ELCENTRO, &mut mre_fw_qemu::NoProbe);
    let mut text = String::new();
    mre_fw_qemu::print_summary_as(&mut text, "nmpc-f32", &s).expect("format");
    print!("{text}");
}
