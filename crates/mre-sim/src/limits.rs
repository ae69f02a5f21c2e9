//! Bounds on every size derived from input, checked before anything is allocated.
//!
//! A header, a time step or a setting can ask for more memory than the machine has
//! (an AT2 header with NPTS = 10¹⁸, a record with DT = 10⁶ s, `--dt 1e-9`); each such size is
//! compared with a limit here first, and refused with an error that names the setting, the
//! size asked for and the limit (and how to raise it where a user may need more).

/// Most samples a ground-motion record may announce or hold (10⁷: 28 h at 100 Hz).
pub const MAX_RECORD_SAMPLES: usize = 10_000_000;

/// Default most plant steps of one run (`sim.max_steps`): 5·10⁶ steps, 5000 s at dt = 1 ms,
/// about 0.6 GB of time series for three floors. Raise `sim.max_steps` for longer runs.
pub const DEFAULT_MAX_STEPS: u64 = 5_000_000;

/// Hard ceiling of `sim.max_steps` (10⁹ steps, over 100 GB of time series).
pub const MAX_STEPS_CEILING: u64 = 1_000_000_000;

/// Shortest record time step accepted (s): 10 kHz. Strong-motion accelerographs sample at
/// 50 to 200 Hz (PEER NGA-West2 records: 0.005 to 0.02 s); a shorter step is a unit error
/// (a DT in ms read as s would be longer, not shorter) or a hostile header, and would make a
/// few samples last microseconds.
pub const MIN_RECORD_DT_S: f64 = 1e-4;

/// Most memory (bytes) the time series of one run may take (4 GiB). A run's time series
/// grow by [`trace_bytes_per_step`] per plant step; beyond this the run is refused before it
/// starts, with the memory it would need.
pub const MAX_TRACE_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Bytes of time series one plant step stores for a structure of `floors` floors: t and the
/// ground acceleration, x, v and a of every floor (f64), and three optional isolator
/// channels (current, desired force, isolator force; 16 bytes each).
pub fn trace_bytes_per_step(floors: usize) -> f64 {
    (8 * (2 + 3 * floors) + 3 * 16) as f64
}

/// Most perturbed runs of one `robust` study (cases × n × controllers): 10⁶ runs, about
/// 0.3 GB of per-run results and days of computing on two cores.
pub const MAX_ROBUST_RUNS: usize = 1_000_000;

/// Most worker threads a `--threads` may ask for. More threads than this gain nothing on any
/// machine this runs on and, asked by mistake (`--threads 100000`), exhaust the process.
pub const MAX_THREADS: usize = 256;

/// The number of plant steps `duration / dt` (rounded down), or `None` if it exceeds `max`
/// (or is not a finite number).
pub fn steps(duration_s: f64, dt_s: f64, max: u64) -> Option<usize> {
    let n = (duration_s / dt_s + 1e-9).floor();
    if !(n.is_finite() && n >= 0.0) || n > max as f64 || n > (usize::MAX / 2) as f64 {
        return None;
    }
    Some(n as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_bounded() {
        assert_eq!(steps(53.7, 1e-3, DEFAULT_MAX_STEPS), Some(53_700));
        assert_eq!(steps(53.7, 1e-9, DEFAULT_MAX_STEPS), None);
        assert_eq!(steps(4e6, 1e-3, DEFAULT_MAX_STEPS), None);
        assert_eq!(steps(f64::MAX, 1e-300, u64::MAX), None);
        assert_eq!(steps(1.0, 1e-3, 999), None);
        assert_eq!(steps(1.0, 1e-3, 1000), Some(1000));
    }
}
