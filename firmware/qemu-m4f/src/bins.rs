//! The firmware binaries' bodies, written once for every controller (`src/bin/*.rs` are one
//! macro call each): a binary differs from its twin only in the controller type, the
//! function that builds it in place and the summary's label.
//!
//! - [`demo_bin!`]: the closed-loop demo (El Centro through the cabinet, every 5 ms). On the
//!   MCU: the controller in a static, built in its own frame, run by
//!   [`mcu_support::demo_main`](crate::mcu_support) (summary, hash, instructions, stack); a
//!   panic prints "panic: coil set to 0 A" and exits with a failure. On the host: the same loop
//!   and summary lines, without the MCU measurements.
//! - [`controller_only_bin!`]: the controller alone on the synthetic sway
//!   (`mcu_support::controller_only_main`); on the host it only says it runs on the MCU.
//!
//! Both, built with `--features no-panic`, make the panic handler an undefined symbol, so the
//! binary links only if no panic is reachable from construction or `step`.

/// The closed-loop demo's binary for controller type `$ctrl` (a `Controller<f32, FLOORS>`),
/// built into its static by `$init` (`fn(&mut MaybeUninit<$ctrl>) -> Option<&mut $ctrl>`) on
/// the MCU and by value by `$by_value` (`fn() -> Option<$ctrl>`) on the host, its summary
/// under `$label`.
#[macro_export]
macro_rules! demo_bin {
    ($ctrl:ty, $init:path, $by_value:expr, $label:expr) => {
        #[cfg(target_os = "none")]
        mod mcu {
            use core::mem::MaybeUninit;

            /// The controller's storage: a static, built in place at start-up.
            static mut CTRL: MaybeUninit<$ctrl> = MaybeUninit::uninit();

            /// Builds the controller into its static; its own frame (the construction's
            /// temporaries) is released when it returns.
            #[inline(never)]
            fn init(slot: &'static mut MaybeUninit<$ctrl>) -> Option<&'static mut $ctrl> {
                $init(slot)
            }

            #[::cortex_m_rt::entry]
            fn main() -> ! {
                // SAFETY: the only reference to CTRL, taken once, before any interrupt is
                // enabled.
                $crate::mcu_support::demo_main(
                    unsafe { &mut *core::ptr::addr_of_mut!(CTRL) },
                    init,
                    $label,
                )
            }

            $crate::panic_handler!(report);
        }

        #[cfg(not(target_os = "none"))]
        fn main() {
            let Some(mut ctrl) = ($by_value)() else {
                eprintln!("error: controller setup failed");
                std::process::exit(1);
            };
            let s = $crate::run_with::<f32, _>(&mut ctrl, &$crate::ELCENTRO, &mut $crate::NoProbe);
            let mut text = String::new();
            $crate::print_summary_as(&mut text, $label, &s).expect("format");
            print!("{text}");
        }
    };
}

/// The controller-only binary for controller type `$ctrl`, built into its static by `$init`;
/// `$name` is the binary's name (the host build says to run it on the MCU).
#[macro_export]
macro_rules! controller_only_bin {
    ($ctrl:ty, $init:path, $name:literal) => {
        #[cfg(target_os = "none")]
        mod mcu {
            use core::mem::MaybeUninit;

            /// The controller's storage: a static, built in place at start-up.
            static mut CTRL: MaybeUninit<$ctrl> = MaybeUninit::uninit();

            #[::cortex_m_rt::entry]
            fn main() -> ! {
                // SAFETY: the only reference to CTRL, taken once, before any interrupt is
                // enabled.
                $crate::mcu_support::controller_only_main(
                    unsafe { &mut *core::ptr::addr_of_mut!(CTRL) },
                    init,
                )
            }

            /// Builds the controller into its static; its own frame (the construction's
            /// temporaries) is released when it returns.
            #[inline(never)]
            fn init(slot: &'static mut MaybeUninit<$ctrl>) -> Option<&'static mut $ctrl> {
                $init(slot)
            }

            $crate::panic_handler!(quiet);
        }

        #[cfg(not(target_os = "none"))]
        fn main() {
            println!(concat!(
                $name,
                ": runs on the MCU only (cargo run --release --bin ",
                $name,
                ")"
            ));
        }
    };
}

/// The binaries' panic handler: with `--features no-panic` an undefined symbol (the link
/// fails if a panic is reachable); otherwise it exits QEMU with a failure, after printing that
/// the coil is set to 0 A (`report`, the demos) or silently (`quiet`, the controller alone).
#[doc(hidden)]
#[macro_export]
macro_rules! panic_handler {
    ($mode:ident) => {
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
            $crate::panic_handler!(@say $mode);
            // A product drives the coil to 0 A here: the passive-off isolator is the safe
            // state.
            ::cortex_m_semihosting::debug::exit(::cortex_m_semihosting::debug::EXIT_FAILURE);
            #[allow(clippy::empty_loop)]
            loop {}
        }
    };
    (@say report) => {{
        use core::fmt::Write as _;
        if let Ok(mut o) = ::cortex_m_semihosting::hio::hstdout() {
            let _ = writeln!(o, "panic: coil set to 0 A");
        }
    }};
    (@say quiet) => {};
}
