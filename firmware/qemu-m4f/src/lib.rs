//! The `mpc-nn` closed loop of the project, as firmware runs it: the cabinet plant (mre-model,
//! RK4 at 1 ms), the El Centro record in flash, and the controller (fixed-size MPC + neural
//! inverse, `f32`) every 5 ms. `no_std`, no allocator: the same code runs on the Cortex-M4F
//! under QEMU (`src/bin/demo.rs`) and on the host (`tests/host.rs`), and both print the same
//! hash of the current sequence. The platform facts it relies on are DESIGN §11 ("DESIGN §n"
//! means section n of the project's design document, `docs/design.md`).
#![no_std]
// Halting loops after the semihosting exit; index loops over fixed arrays.
#![allow(clippy::empty_loop, clippy::needless_range_loop)]

use mre_control::{Controller, Measurement};
use mre_model::{c, Actuation, IsolatedPlant, Isolator, Plant, Real, ShearBuilding, State};

mod record {
    include!(concat!(env!("OUT_DIR"), "/record.rs"));
}
pub use record::ELCENTRO;

/// Floors of the cabinet.
pub const FLOORS: usize = 3;
/// Plant step (s).
pub const DT: f32 = 1e-3;
/// Plant steps per control period (Ts = 5 ms).
pub const STEPS_PER_PERIOD: usize = 5;
/// Plant steps per record sample (record dt = 10 ms).
pub const STEPS_PER_SAMPLE: usize = 10;

/// The controller of the demo: `mpc-nn`, fixed-size backend, f32, N = 20, its MPC setup
/// borrowed from the host-generated constants in flash (`mre_control::embedded`).
pub type Ctrl = mre_control::embedded::MpcNnF32;

/// Builds the demo's controller (by value, for the host), or `None` if the setup fails (it
/// does not with the shipped constants).
pub fn controller() -> Option<Ctrl> {
    let mut slot = core::mem::MaybeUninit::uninit();
    controller_in(&mut slot).map(|c| c.clone())
}

/// Builds the controller into `slot` (a static on the MCU) and returns it, or `None`.
#[inline(always)]
pub fn controller_in(slot: &mut core::mem::MaybeUninit<Ctrl>) -> Option<&mut Ctrl> {
    mre_control::embedded::mpc_nn_f32_in(slot).ok()
}

/// The firmware's second controller: `nmpc` (current-input nonlinear MPC, f32, N = 20, its
/// documented defaults), behind the stroke fail-safe (`mre_control::embedded_nmpc`).
pub type NmpcCtrl = mre_control::embedded_nmpc::NmpcF32;

/// Builds the `nmpc` controller into `slot` (a static on the MCU) and returns it, or `None`.
#[inline(always)]
pub fn nmpc_in(slot: &mut core::mem::MaybeUninit<NmpcCtrl>) -> Option<&mut NmpcCtrl> {
    mre_control::embedded_nmpc::nmpc_in(slot).ok()
}

/// Builds the `nmpc` controller in float type `T` by value (the host and its `f64` reference).
pub fn nmpc_by_value<T: Real>() -> Option<mre_control::embedded_nmpc::NmpcEmbedded<T>> {
    let mut slot = core::mem::MaybeUninit::uninit();
    mre_control::embedded_nmpc::nmpc_in::<T>(&mut slot)
        .map(|c| c.clone())
        .ok()
}

/// The fast variant of `nmpc` (f32, N = 10 blocked over 100 ms, two RK4 substeps per period;
/// `mre_control::nmpc::fast`), behind the stroke fail-safe.
pub type NmpcFastCtrl = mre_control::embedded_nmpc::NmpcFastF32;

/// Builds the fast `nmpc` into `slot` (a static on the MCU) and returns it, or `None`.
#[inline(always)]
pub fn nmpc_fast_in(slot: &mut core::mem::MaybeUninit<NmpcFastCtrl>) -> Option<&mut NmpcFastCtrl> {
    mre_control::embedded_nmpc::nmpc_fast_in(slot).ok()
}

/// Builds the fast `nmpc` in float type `T` by value (the host twin).
pub fn nmpc_fast_by_value<T: Real>() -> Option<mre_control::embedded_nmpc::NmpcFastEmbedded<T>> {
    let mut slot = core::mem::MaybeUninit::uninit();
    mre_control::embedded_nmpc::nmpc_fast_in::<T>(&mut slot)
        .map(|c| c.clone())
        .ok()
}

/// Ground acceleration (m/s²) at half-millisecond `j` (t = j · 0.5 ms), linear between the
/// record's samples, 0 after the last one.
#[inline]
pub fn ground_at_half_ms(record: &[f32], j: usize) -> f32 {
    ground_at_half_ms_in::<f32>(record, j)
}

/// [`ground_at_half_ms`] in float type `T` (the samples converted exactly, the interpolation
/// done in `T`; for `f32` the same operations).
#[inline]
pub fn ground_at_half_ms_in<T: Real>(record: &[f32], j: usize) -> T {
    let per = 2 * STEPS_PER_SAMPLE;
    let (i, r) = (j / per, j % per);
    let at = |v: f32| c::<T>(f64::from(v));
    match (record.get(i), record.get(i + 1)) {
        (Some(&a), Some(&b)) => at(a) + (c::<T>(r as f64) / c::<T>(per as f64)) * (at(b) - at(a)),
        (Some(&a), None) if r == 0 => at(a),
        _ => T::zero(),
    }
}

/// A value of float type `T` as `f64` (exact for `f32` and `f64`).
#[inline(always)]
fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}

/// 64-bit FNV-1a over bytes.
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Adds bytes.
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// What the closed loop reports.
#[derive(Debug, Clone, Copy, Default)]
pub struct Summary {
    /// Control steps run.
    pub steps: u32,
    /// Peak absolute acceleration per floor (m/s²).
    pub peak_accel: [f32; FLOORS],
    /// RMS absolute acceleration per floor (m/s²).
    pub rms_accel: [f32; FLOORS],
    /// Peak isolator stroke |x_1| (m).
    pub peak_stroke: f32,
    /// Peak and RMS coil current (A).
    pub peak_current: f32,
    /// RMS coil current (A).
    pub rms_current: f32,
    /// Control steps whose QP was not solved (fallbacks used).
    pub failures: u32,
    /// Most solver iterations (active-set changes) in one step, and at which step.
    pub max_iterations: (u32, u32),
    /// Control steps whose network input was outside the training range.
    pub nn_out_of_range: u32,
    /// FNV-1a of the little-endian bit patterns of every commanded current (f32), in order.
    pub hash: u64,
}

/// Called around each controller step (the firmware times it with SysTick).
pub trait Probe {
    /// Just before `Controller::step`.
    fn before(&mut self) {}
    /// Just after it, with the step index.
    fn after(&mut self, _k: u32) {}
}

/// A probe that does nothing.
pub struct NoProbe;
impl Probe for NoProbe {}

/// Runs the whole record (53.71 s) in closed loop under the demo's controller.
pub fn run(ctrl: &mut Ctrl, record: &[f32], probe: &mut impl Probe) -> Summary {
    run_with::<f32, _>(ctrl, record, probe)
}

/// Runs the whole record (53.71 s) in closed loop in float type `T`: the cabinet plant (RK4 at
/// 1 ms, default isolator) and any controller every 5 ms. For `T = f32` this is the firmware's
/// loop; `T = f64` is its host reference. The summary's figures are rounded to `f32`; the hash
/// is over the commanded currents rounded to `f32`.
pub fn run_with<T: Real, C: Controller<T, FLOORS>>(
    ctrl: &mut C,
    record: &[f32],
    probe: &mut impl Probe,
) -> Summary {
    let iso = Isolator::<T>::default();
    let plant = match IsolatedPlant::new(ShearBuilding::<T, FLOORS>::cabinet(), iso) {
        Ok(p) => p,
        Err(_) => return Summary::default(),
    };
    let dt = c::<T>(f64::from(DT));
    let n = (record.len().saturating_sub(1)) * STEPS_PER_SAMPLE;
    let mut s = State::<T, FLOORS>::rest();
    let mut sum = Summary::default();
    let mut sq = [0.0f64; FLOORS];
    let mut sq_i = 0.0f64;
    let mut hash = Fnv1a::default();
    let mut current = T::zero();
    ctrl.reset();
    for k in 0..=n {
        let t = c::<T>(k as f64) * dt;
        let ag = ground_at_half_ms_in::<T>(record, 2 * k);
        if k % STEPS_PER_PERIOD == 0 {
            probe.before();
            let cmd = ctrl.step(&Measurement { t, state: s, ag });
            probe.after(sum.steps);
            current = cmd.current;
            let cur = to_f64(current);
            hash.write(&(cur as f32).to_bits().to_le_bytes());
            sum.steps += 1;
            sum.failures += u32::from(!cmd.diag.status.is_ok());
            if cmd.diag.iterations > sum.max_iterations.0 {
                sum.max_iterations = (cmd.diag.iterations, sum.steps - 1);
            }
            sum.nn_out_of_range += u32::from(cmd.diag.inverse_out_of_range);
            sum.peak_current = sum.peak_current.max(cur as f32);
            sq_i += cur * cur;
        }
        let act = Actuation::Current(current);
        let a = plant.absolute_accel(&s, ag, act);
        for i in 0..FLOORS {
            let ai = to_f64(a[i]);
            sum.peak_accel[i] = sum.peak_accel[i].max(ai.abs() as f32);
            sq[i] += ai * ai;
        }
        sum.peak_stroke = sum.peak_stroke.max(to_f64(s.x[0]).abs() as f32);
        if k < n {
            let g = [
                ag,
                ground_at_half_ms_in::<T>(record, 2 * k + 1),
                ground_at_half_ms_in::<T>(record, 2 * k + 2),
            ];
            s = plant.rk4_step(&s, dt, g, act);
        }
    }
    for i in 0..FLOORS {
        sum.rms_accel[i] = libm_sqrt(sq[i] / (n + 1) as f64) as f32;
    }
    sum.rms_current = libm_sqrt(sq_i / f64::from(sum.steps.max(1))) as f32;
    sum.hash = hash.0;
    sum
}

fn libm_sqrt(x: f64) -> f64 {
    // libm without std, the platform's with it (nalgebra's ComplexField).
    nalgebra::ComplexField::sqrt(x)
}

/// Writes the summary as `key=value` lines (fixed-point decimals from integers, so the text is
/// identical on every target).
pub fn print_summary(o: &mut impl core::fmt::Write, s: &Summary) -> core::fmt::Result {
    print_summary_as(o, "mpc-nn-fixed-f32", s)
}

/// [`print_summary`] under another controller label (`nmpc-f32`, `nmpc-f64`).
pub fn print_summary_as(
    o: &mut impl core::fmt::Write,
    label: &str,
    s: &Summary,
) -> core::fmt::Result {
    writeln!(
        o,
        "record=elcentro-elc180 controller={label} steps={}",
        s.steps
    )?;
    for i in 0..FLOORS {
        write!(o, "floor{}_peak_accel_mps2=", i + 1)?;
        fixed(o, s.peak_accel[i], 4)?;
        write!(o, " floor{}_rms_accel_mps2=", i + 1)?;
        fixed(o, s.rms_accel[i], 4)?;
        writeln!(o)?;
    }
    write!(o, "peak_stroke_mm=")?;
    fixed(o, s.peak_stroke * 1e3, 4)?;
    write!(o, " peak_current_a=")?;
    fixed(o, s.peak_current, 4)?;
    write!(o, " rms_current_a=")?;
    fixed(o, s.rms_current, 4)?;
    writeln!(o)?;
    writeln!(
        o,
        "failures={} nn_out_of_range={} max_iterations={} at_step={}",
        s.failures, s.nn_out_of_range, s.max_iterations.0, s.max_iterations.1
    )?;
    writeln!(o, "hash={:016x}", s.hash)
}

/// `v` with `d` decimals, rounded, from integers only.
fn fixed(o: &mut impl core::fmt::Write, v: f32, d: u32) -> core::fmt::Result {
    if !v.is_finite() {
        return write!(o, "nan");
    }
    let scale = 10u64.pow(d);
    let neg = v < 0.0;
    let m = (f64::from(v.abs()) * scale as f64 + 0.5) as u64;
    let sign = if neg { "-" } else { "" };
    write!(o, "{sign}{}.{:0w$}", m / scale, m % scale, w = d as usize)
}

#[cfg(target_os = "none")]
pub mod mcu_support;

mod bins;
