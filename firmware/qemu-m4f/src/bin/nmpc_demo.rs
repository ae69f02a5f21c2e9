//! The closed-loop demo of the second controller: El Centro through the cabinet under `nmpc`
//! (the current-input nonlinear MPC, f32, N = 20, its defaults), every 5 ms.
//!
//! On the Cortex-M4F (QEMU mps2-an386, `cargo run --release`): prints over semihosting the
//! floor peaks, the RMS figures, the hash of the current sequence, the instructions per
//! control step (SysTick under `-icount shift=0`) and the painted-stack peak, then exits.
//! On the host (`cargo run --target <host>`): the same loop and the same lines, without the
//! MCU measurements. The body is `mre_fw_qemu::demo_bin!`
//! (`src/bins.rs`), shared with `demo.rs`.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

mre_fw_qemu::demo_bin!(
    mre_fw_qemu::NmpcCtrl,
    mre_fw_qemu::nmpc_in,
    mre_fw_qemu::nmpc_by_value::<f32>,
    "nmpc-f32"
);
