//! `nmpc` through the C API: the current-input nonlinear MPC (DESIGN §13) in `f32`, N = 20, at
//! its documented defaults, behind the stroke fail-safe ([`mre_control::embedded_nmpc`]).
//! Same contract as the `mpc-nn` functions: caller-owned storage ([`MreNmpcController`],
//! [`MRE_NMPC_CONTROLLER_SIZE`] bytes aligned to `MRE_CONTROLLER_ALIGN`), the same
//! `MreMeasurement`, `MreCommand` and `MreStatus`, no allocation, no reachable panic.
//!
//! ```c
//! static MreNmpcController ctl;                 /* .bss, 15 KiB */
//! if (mre_nmpc_init(&ctl) != MRE_OK) { ... }    /* ~2.5M instructions, ~29 KB of stack */
//! every 5 ms:
//!   MreStatus s = mre_nmpc_step(&ctl, &m, &c);  /* ~270k instructions, ~11 KB of stack */
//! ```
//! In the command, `force_desired_n` is NaN (nmpc asks for a current, not a force) and
//! `inverse_out_of_range` is 0 (no inverse).

use core::mem::{align_of, size_of, MaybeUninit};

use mre_control::embedded_nmpc::{nmpc_in, NmpcF32};
use mre_control::Controller;

use crate::{
    initialised, step_into, MreCommand, MreMeasurement, MreStatus, MAGIC, MRE_CONTROLLER_ALIGN,
    MRE_FLOORS,
};

/// Bytes of storage an `nmpc` controller needs (covers 32- and 64-bit targets; checked at
/// compile time).
pub const MRE_NMPC_CONTROLLER_SIZE: usize = 15360;

/// Opaque, caller-owned storage for one `nmpc` controller.
#[repr(C, align(8))]
pub struct MreNmpcController {
    opaque: [u8; MRE_NMPC_CONTROLLER_SIZE],
}

#[repr(C)]
struct NmpcInner {
    magic: u32,
    ctrl: NmpcF32,
}

const _: () = assert!(size_of::<NmpcInner>() <= MRE_NMPC_CONTROLLER_SIZE);
const _: () = assert!(align_of::<NmpcInner>() <= MRE_CONTROLLER_ALIGN);

fn nmpc_inner<'a>(storage: *mut MreNmpcController) -> Result<&'a mut NmpcF32, MreStatus> {
    // SAFETY: `NmpcInner` is `repr(C)` with the magic first, and fits the storage (above).
    unsafe { initialised::<MreNmpcController, NmpcF32>(storage) }
}

/// Builds the `nmpc` controller in `storage` (which the caller owns:
/// `MRE_NMPC_CONTROLLER_SIZE` bytes aligned to `MRE_CONTROLLER_ALIGN`). No allocation.
/// Calling it again re-initialises.
///
/// # Safety
/// `storage` is null or points to a writable `MreNmpcController` not used by another call at
/// the same time.
#[no_mangle]
pub unsafe extern "C" fn mre_nmpc_init(storage: *mut MreNmpcController) -> MreStatus {
    if storage.is_null() {
        return MreStatus::MreNullPointer;
    }
    if !(storage as usize).is_multiple_of(MRE_CONTROLLER_ALIGN) {
        return MreStatus::MreMisaligned;
    }
    let p = storage.cast::<NmpcInner>();
    // SAFETY: as documented: `storage` is valid, writable, aligned (checked above) and not
    // used elsewhere during the call; `NmpcInner` fits it (compile-time assert), so the magic
    // and the controller's slot are inside it. The magic is 0 until the controller is built.
    unsafe {
        core::ptr::addr_of_mut!((*p).magic).write(0);
        let slot = &mut *core::ptr::addr_of_mut!((*p).ctrl).cast::<MaybeUninit<NmpcF32>>();
        if !build_in(slot) {
            return MreStatus::MreSetupFailed;
        }
        core::ptr::addr_of_mut!((*p).magic).write(MAGIC);
    }
    MreStatus::MreOk
}

/// Builds the controller into `slot`, as the Rust firmware does (`firmware/qemu-m4f`, its
/// `init`): in a frame of its own, released on return, and through a `&mut` argument (which
/// the compiler knows aliases nothing), so that the controller is assembled once on the
/// stack and copied straight into the caller's storage, not through a second temporary
/// (before: a 29 KB frame in `mre_nmpc_init`, two copies of the 14 KB controller).
#[inline(never)]
fn build_in(slot: &mut MaybeUninit<NmpcF32>) -> bool {
    nmpc_in(slot).is_ok()
}

/// One `nmpc` control step: the command for measurement `m`, written to `out`. On any status
/// the command in `out` is safe to apply (on an error before the step, 0 A). `MRE_FALLBACK`:
/// the QP was not solved (or the prediction not finite); the current is the previous plan's
/// next move, or 0 A after N failed steps in a row.
///
/// # Safety
/// `storage` was initialised by `mre_nmpc_init`; `m` and `out` are null or valid.
#[no_mangle]
pub unsafe extern "C" fn mre_nmpc_step(
    storage: *mut MreNmpcController,
    m: *const MreMeasurement,
    out: *mut MreCommand,
) -> MreStatus {
    // SAFETY: as documented.
    unsafe { step_into(|| nmpc_inner(storage), m, out) }
}

/// Forgets the `nmpc` controller's history (plan, warm start, last current), as at start.
///
/// # Safety
/// `storage` is null or was initialised by `mre_nmpc_init`.
#[no_mangle]
pub unsafe extern "C" fn mre_nmpc_reset(storage: *mut MreNmpcController) -> MreStatus {
    match nmpc_inner(storage) {
        Ok(c) => {
            Controller::<f32, MRE_FLOORS>::reset(c);
            MreStatus::MreOk
        }
        Err(s) => s,
    }
}

/// `MRE_NMPC_CONTROLLER_SIZE`, for a C program to check the header against the library.
#[no_mangle]
pub extern "C" fn mre_nmpc_controller_size() -> usize {
    MRE_NMPC_CONTROLLER_SIZE
}
