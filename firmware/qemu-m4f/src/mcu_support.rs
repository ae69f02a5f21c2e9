//! What the firmware measures on the MCU: instructions (SysTick under QEMU `-icount shift=0`),
//! the painted-stack peak and the static RAM.
//!
//! QEMU's DWT cycle counter reads 0, so cycles cannot be counted; with `-icount shift=0` every
//! instruction advances virtual time by 1 ns, and SysTick (on the core clock) then ticks once
//! per a fixed number of instructions, which [`calibrate`] measures on a loop of known length.

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;

use core::fmt::Write as _;
use core::mem::MaybeUninit;

use cortex_m_semihosting::{debug, hio};
use mre_control::{Controller, Measurement};
use mre_model::State;

use crate::{Probe, FLOORS};

extern "C" {
    static mut __sheap: u32;
    static mut __sdata: u32;
    static _stack_start: u32;
}

const PAINT: u32 = 0xCCCC_CCCC;

/// SysTick as a free-running 24-bit down counter.
pub struct Ticks {
    syst: SYST,
}

impl Ticks {
    /// Takes SysTick and starts it on the core clock, reload 2²⁴ − 1.
    pub fn start() -> Self {
        // SAFETY-free: `steal` is avoided; the demo takes the peripherals once.
        let p = cortex_m::Peripherals::take();
        let mut syst = match p {
            Some(p) => p.SYST,
            None => loop {},
        };
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(0x00FF_FFFF);
        syst.clear_current();
        syst.enable_counter();
        Self { syst }
    }

    /// The counter now.
    #[inline(always)]
    pub fn now(&self) -> u32 {
        let _ = &self.syst;
        SYST::get_current()
    }

    /// Ticks since `t0` (one wrap at most).
    #[inline(always)]
    pub fn elapsed_since(&self, t0: u32) -> u32 {
        t0.wrapping_sub(self.now()) & 0x00FF_FFFF
    }
}

/// Instructions per SysTick tick, measured on a loop of 2 × 100 000 instructions.
pub fn calibrate(t: &mut Ticks) -> u32 {
    const LOOPS: u32 = 100_000;
    let t0 = t.now();
    // SAFETY: a register-only countdown loop.
    unsafe {
        core::arch::asm!(
            "2:",
            "subs {n}, {n}, #1",
            "bne 2b",
            n = inout(reg) LOOPS => _,
            options(nomem, nostack)
        );
    }
    let dt = t.elapsed_since(t0).max(1);
    (2 * LOOPS + dt / 2) / dt
}

/// Times each controller step.
pub struct TickProbe {
    ticks: Ticks,
    t0: u32,
    /// Sum of the ticks of all steps.
    pub total: u64,
    /// Ticks of the longest step.
    pub max: u32,
    /// Index of the longest step.
    pub max_at: u32,
}

impl TickProbe {
    /// A probe on these ticks.
    pub fn new(ticks: Ticks) -> Self {
        Self {
            ticks,
            t0: 0,
            total: 0,
            max: 0,
            max_at: 0,
        }
    }
}

impl Probe for TickProbe {
    #[inline(always)]
    fn before(&mut self) {
        self.t0 = self.ticks.now();
    }
    #[inline(always)]
    fn after(&mut self, k: u32) {
        let dt = self.ticks.elapsed_since(self.t0);
        self.total += u64::from(dt);
        if dt > self.max {
            self.max = dt;
            self.max_at = k;
        }
    }
}

fn stack_bottom() -> *mut u32 {
    core::ptr::addr_of_mut!(__sheap)
}

fn stack_top() -> usize {
    // SAFETY: only the address of the linker symbol is taken.
    core::ptr::addr_of!(_stack_start) as usize
}

/// Fills the free stack (from the end of the statics to 64 bytes below the current stack
/// pointer) with a pattern. Call first thing in `main`.
#[inline(never)]
pub fn paint_stack() {
    let sp = cortex_m::register::msp::read() as usize - 64;
    let mut p = stack_bottom();
    while (p as usize) < sp {
        // SAFETY: between the end of .bss/.uninit and below the live stack: unused RAM.
        unsafe {
            p.write_volatile(PAINT);
            p = p.add(1);
        }
    }
}

/// Deepest stack use so far (bytes below the initial stack pointer): the first word from the
/// bottom that no longer holds the pattern.
pub fn stack_peak() -> usize {
    let top = stack_top();
    let mut p = stack_bottom();
    while (p as usize) < top {
        // SAFETY: reads of RAM between the statics and the stack top.
        if unsafe { p.read_volatile() } != PAINT {
            break;
        }
        p = unsafe { p.add(1) };
    }
    top - p as usize
}

/// Bytes of RAM the statics take (`.data`, `.bss`, `.uninit`).
pub fn static_ram() -> usize {
    stack_bottom() as usize - core::ptr::addr_of_mut!(__sdata) as usize
}

/// Stops QEMU with a failure exit.
pub fn fail() -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

/// The closed-loop demo's `main` for any controller: paints the stack, builds the controller
/// into `slot` with `init` (its own frame: the construction's stack is measured apart), runs
/// El Centro under it (`crate::run_with`), and prints the summary under `label`, then the
/// instructions (construction, mean and worst step), the stack peaks and the static RAM.
pub fn demo_main<C: Controller<f32, FLOORS>>(
    slot: &'static mut MaybeUninit<C>,
    init: fn(&'static mut MaybeUninit<C>) -> Option<&'static mut C>,
    label: &str,
) -> ! {
    paint_stack();
    let mut out = hio::hstdout().ok();
    let mut ticks = Ticks::start();
    let per_tick = calibrate(&mut ticks);
    let t0 = ticks.now();
    let ctrl = init(slot);
    let t_init = ticks.elapsed_since(t0);
    let init_stack = stack_peak();
    let Some(ctrl) = ctrl else {
        if let Some(o) = out.as_mut() {
            let _ = writeln!(o, "error: controller setup failed");
        }
        fail()
    };
    let mut probe = TickProbe::new(ticks);
    let s = crate::run_with::<f32, C>(ctrl, &crate::ELCENTRO, &mut probe);
    if let Some(o) = out.as_mut() {
        let _ = crate::print_summary_as(o, label, &s);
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
        let _ = writeln!(o, "static_ram_bytes={}", static_ram());
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}

/// Control periods the controller-only binaries step through.
pub const CONTROLLER_ONLY_STEPS: u32 = 2_000;

/// The controller-only `main` for any controller: no record, no plant. Builds the controller
/// into `slot` with `init`, steps it on a synthetic measurement (a 2.5 Hz sway of the cabinet
/// at 4 mm, ground at 0.2 g) for [`CONTROLLER_ONLY_STEPS`] periods and prints what the budgets
/// check: instructions of construction and of each step, the stack peak of each, the static
/// RAM and the controller's size.
pub fn controller_only_main<C: Controller<f32, FLOORS>>(
    slot: &'static mut MaybeUninit<C>,
    init: fn(&'static mut MaybeUninit<C>) -> Option<&'static mut C>,
) -> ! {
    const STEPS: u32 = CONTROLLER_ONLY_STEPS;
    paint_stack();
    let mut ticks = Ticks::start();
    let per = u64::from(calibrate(&mut ticks));
    let t0 = ticks.now();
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
        let _ = writeln!(o, "ctrl_size_bytes={}", core::mem::size_of::<C>());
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
