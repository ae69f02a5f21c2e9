//! The controller alone, as it would sit in a product's firmware: no record, no plant model.
//! It runs `nmpc` (f32, N = 20, its defaults) on a synthetic measurement (a 2.5 Hz sway of the cabinet at 4 mm)
//! for 2,000 control periods and reports, over semihosting, what the budgets check: the
//! instructions of construction and of each step, the painted-stack peak of each, and the
//! static RAM (`mcu_support::controller_only_main`). Built with `--features no-panic`, its
//! panic handler is an undefined symbol, so the binary links only if no panic is reachable
//! from construction or `step`.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]
#![allow(clippy::empty_loop)] // halting loops after the semihosting exit

#[cfg(target_os = "none")]
mod mcu {
    use core::mem::MaybeUninit;

    use cortex_m_rt::entry;
    use mre_fw_qemu::mcu_support::controller_only_main;
    use mre_fw_qemu::NmpcCtrl;

    /// The controller's storage: a static, built in place at start-up.
    static mut CTRL: MaybeUninit<NmpcCtrl> = MaybeUninit::uninit();

    #[entry]
    fn main() -> ! {
        // SAFETY: the only reference to CTRL, taken once, before any interrupt is enabled.
        controller_only_main(unsafe { &mut *core::ptr::addr_of_mut!(CTRL) }, init)
    }

    /// Builds the controller into its static; its own frame (the construction's temporaries)
    /// is released when it returns.
    #[inline(never)]
    fn init(slot: &'static mut MaybeUninit<NmpcCtrl>) -> Option<&'static mut NmpcCtrl> {
        mre_fw_qemu::nmpc_in(slot)
    }

    #[cfg(not(feature = "no-panic"))]
    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        use cortex_m_semihosting::debug;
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
    println!("nmpc-only: runs on the MCU only (cargo run --release --bin nmpc-only)");
}
