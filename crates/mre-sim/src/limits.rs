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
