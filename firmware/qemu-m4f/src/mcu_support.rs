//! What the firmware measures on the MCU: instructions (SysTick under QEMU `-icount shift=0`),
//! the painted-stack peak and the static RAM.
//!
//! QEMU's DWT cycle counter reads 0, so cycles cannot be counted; with `-icount shift=0` every
//! instruction advances virtual time by 1 ns, and SysTick (on the core clock) then ticks once
//! per a fixed number of instructions, which [`calibrate`] measures on a loop of known length.

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;

use crate::Probe;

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
