//! Move blocking of the nonlinear MPC: how many control periods each decision current of the
//! horizon is held for.
//!
//! Two rules (settings `move_block`, `block_span`, `block_ones`):
//! - uniform (`block_span = 0`): every decision lasts `move_block` periods; with `move_block`
//!   B > 1 the plan shifts by one decision every B periods (the earlier behaviour);
//! - non-uniform (`block_span > 0`): the first `block_ones` decisions last one control period,
//!   the other `N − block_ones` share the rest of the `block_span` periods as evenly as whole
//!   periods allow, the longer ones last (`N = 10`, span 20, 4 ones: `1 1 1 1 2 2 3 3 3 3`).
//!   The grid slides with the clock: every period the plan is mapped onto the new grid
//!   ([`shift_onto`]).
//!
//! How a decision of `B` periods is weighed (DESIGN §13's objective, per control period): the
//! prediction integrates it over its own `B·substeps` RK4 substeps of the unchanged `dt`; the
//! per-point terms at its end (least-squares floor accelerations, soft stroke bound,
//! hardening, current level) weigh `B` times, as if every period end inside it had the value
//! of the last one (the cost of the periods it stands for, without storing their
//! derivatives); the force-rate term costs the per-period rate `Δa/B` over the `B` periods,
//! `B·(Δa/B)² = Δa²/B`; the current-rate term and the rate limit `du_max` stay per decision
//! change (the current jumps once, at the decision's start). The peak surrogate counts each
//! end once (it is a maximum, not a sum).

use crate::mpc::MpcError;

/// The blocking keys of the settings (`move_block`, `block_span`, `block_ones`) and the
/// substeps per period (`NmpcSettings::schedule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Uniform blocking: periods per decision.
    pub move_block: usize,
    /// Non-uniform blocking: the periods the horizon spans (0: off).
    pub block_span: usize,
    /// Non-uniform blocking: the leading decisions of one period.
    pub block_ones: usize,
    /// RK4 substeps per control period.
    pub substeps: usize,
}

/// The most control periods the non-uniform horizon may span per decision on average
/// (`block_span ≤ MAX_SPAN_PER_DECISION · horizon`), as `move_block ≤ 10` bounds the uniform one.
pub const MAX_SPAN_PER_DECISION: usize = 10;

/// The length (control periods) of each of the `N` decisions the schedule describes. The
/// schedule must have passed [`check`].
pub fn lengths<const N: usize>(s: &Schedule) -> [usize; N] {
    if s.block_span == 0 || N == 0 {
        return [s.move_block; N];
    }
    let ones = s.block_ones.min(N);
    let mut out = [1usize; N];
    let rest = N - ones;
    if rest == 0 {
        return out;
    }
    let periods = s.block_span.saturating_sub(ones);
    let (each, extra) = (periods / rest, periods % rest);
    for (i, l) in out[ones..].iter_mut().enumerate() {
        // The `extra` longer decisions are the last ones.
        *l = each + usize::from(i >= rest - extra);
    }
    out
}

/// Checks the blocking keys against the horizon `horizon` (decisions) and the substeps:
/// `block_span` 0 or `horizon` to `10·horizon`, `block_ones ≤ horizon` (and equal to the span
/// when every decision is a one), `block_span > 0` only with `move_block = 1`, and every
/// decision's `length · substeps ≤ max_substeps`.
pub fn check(s: &Schedule, horizon: usize, max_substeps: usize) -> Result<(), MpcError> {
    if s.block_span == 0 {
        return Ok(());
    }
    if s.move_block != 1 {
        return Err(MpcError::OutOfRange {
            what: "nmpc block_span (a non-uniform schedule needs move_block = 1)",
            value: s.block_span as f64,
        });
    }
    if s.block_span < horizon || s.block_span > MAX_SPAN_PER_DECISION * horizon {
        return Err(MpcError::OutOfRange {
            what: "nmpc block_span (0, or horizon to 10 · horizon control periods)",
            value: s.block_span as f64,
        });
    }
    if s.block_ones > horizon || (s.block_ones == horizon && s.block_span != horizon) {
        return Err(MpcError::OutOfRange {
            what: "nmpc block_ones (at most horizon; equal to it only when block_span = horizon)",
            value: s.block_ones as f64,
        });
    }
    // The longest decision is the last one.
    let rest = horizon - s.block_ones;
    let longest = if rest == 0 {
        1
    } else {
        (s.block_span - s.block_ones).div_ceil(rest)
    };
    if longest * s.substeps > max_substeps {
        return Err(MpcError::OutOfRange {
            what: "nmpc block_span (its longest decision · substeps must be ≤ 50)",
            value: s.block_span as f64,
        });
    }
    Ok(())
}

/// Maps the plan `old` (decisions of `len` periods, starting one control period ago) onto the
/// same grid starting now: decision `j` of the result is the value `old` had at its start,
/// `t_j + 1` periods after `old`'s start (`t_j` the sum of the lengths before `j`); past the
/// old plan's end, its last decision. With every length 1 this is the one-period shift.
pub fn shift_onto<T: Copy, const N: usize>(old: &[T; N], len: &[usize; N]) -> [T; N] {
    let mut out = *old;
    // Walk both grids once: `k` the old decision holding time `t` (periods since old's start).
    let (mut t, mut k, mut k_end) = (1usize, 0usize, len[0]);
    for j in 0..N {
        while t >= k_end && k + 1 < N {
            k += 1;
            k_end += len[k];
        }
        out[j] = old[k];
        t += len[j];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(span: usize, ones: usize) -> Schedule {
        Schedule {
            move_block: 1,
            block_span: span,
            block_ones: ones,
            substeps: 5,
        }
    }

    #[test]
    fn lengths_follow_the_rule() {
        assert_eq!(
            lengths::<10>(&settings(20, 4)),
            [1, 1, 1, 1, 2, 2, 3, 3, 3, 3]
        );
        assert_eq!(
            lengths::<10>(&settings(30, 3)),
            [1, 1, 1, 3, 4, 4, 4, 4, 4, 4]
        );
        assert_eq!(lengths::<10>(&settings(10, 10)), [1; 10]);
        assert_eq!(lengths::<4>(&settings(0, 0)), [1; 4]);
        for (span, ones) in [(20, 4), (30, 3), (40, 5), (15, 0), (10, 10)] {
            let l = lengths::<10>(&settings(span, ones));
            assert_eq!(l.iter().sum::<usize>(), span, "span {span}");
            assert!(l.windows(2).all(|w| w[0] <= w[1]), "nondecreasing: {l:?}");
            assert!(l.iter().all(|&x| x > 0));
        }
    }

    #[test]
    fn bad_schedules_are_refused_naming_the_key() {
        for (s, key) in [
            (settings(9, 0), "block_span"),   // shorter than the horizon
            (settings(101, 0), "block_span"), // beyond 10 · horizon
            (settings(20, 11), "block_ones"), // more ones than decisions
            (settings(20, 10), "block_ones"), // all ones but a longer span
            (settings(100, 0), "block_span"), // 10-period decisions · 5 substeps fits; …
        ] {
            let r = check(&s, 10, 50);
            if s.block_span == 100 {
                assert!(
                    r.is_ok(),
                    "100 periods over 10 decisions of 10 · 5 substeps fits"
                );
                assert!(check(&Schedule { substeps: 6, ..s }, 10, 50)
                    .unwrap_err()
                    .to_string()
                    .contains("block_span"));
                continue;
            }
            let e = r.unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        let both = Schedule {
            move_block: 2,
            ..settings(20, 4)
        };
        assert!(check(&both, 10, 50)
            .unwrap_err()
            .to_string()
            .contains("move_block"));
    }

    #[test]
    fn shift_maps_the_old_plan_onto_the_new_grid() {
        let old = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9];
        // Ones: the one-period shift, the last decision repeated.
        assert_eq!(shift_onto(&old, &[1; 10]), [1, 2, 3, 4, 5, 6, 7, 8, 9, 9]);
        // Old grid starts (periods): 0 1 2 3 4 6 8 11 14 17 (end 20); the new decision j starts
        // at t_j + 1 on it: 1 2 3 4 5 7 9 12 15 18 → old decisions 1 2 3 4 4 5 6 7 8 9.
        let len = [1, 1, 1, 1, 2, 2, 3, 3, 3, 3];
        assert_eq!(shift_onto(&old, &len), [1, 2, 3, 4, 4, 5, 6, 7, 8, 9]);
        // Uniform 2: starts 0 2 4 …; new starts + 1 = 1 3 5 … → the same decisions.
        assert_eq!(shift_onto(&old, &[2; 10]), old);
    }
}
