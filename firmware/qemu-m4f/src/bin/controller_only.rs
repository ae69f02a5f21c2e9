//! The controller alone, as it would sit in a product's firmware: no record, no plant model.
//! It runs `mpc-nn` (f32) on a synthetic measurement (a 2.5 Hz sway of the cabinet at 4 mm)
//! for 2,000 control periods and reports, over semihosting, what the budgets check: the
//! instructions of construction and of each step, the painted-stack peak of each, and the
//! static RAM (`mcu_support::controller_only_main`). Built with `--features no-panic`, its
//! panic handler is an undefined symbol, so the binary links only if no panic is reachable
//! from construction or `step`.
//! The body is `mre_fw_qemu::controller_only_bin!` (`src/bins.rs`), shared with `nmpc_only.rs`.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

mre_fw_qemu::controller_only_bin!(
    mre_fw_qemu::Ctrl,
    mre_fw_qemu::controller_in,
    "controller-only"
);
