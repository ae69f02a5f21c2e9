//! The closed-loop demo of the fast variant of `nmpc` (`mre_control::nmpc::fast`: f32, N = 10
//! decisions blocked over 100 ms, two RK4 substeps per control period): El Centro through the
//! cabinet every 5 ms, as `nmpc_demo.rs` does for the defaults (the same lines: peaks, RMS,
//! the hash of the current sequence, instructions per step, stack peak).
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

mre_fw_qemu::demo_bin!(
    mre_fw_qemu::NmpcFastCtrl,
    mre_fw_qemu::nmpc_fast_in,
    mre_fw_qemu::nmpc_fast_by_value::<f32>,
    "nmpc-fast-f32"
);
