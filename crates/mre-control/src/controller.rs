//! The interface every controller implements: one step takes a measurement and returns a command.
//!
//! Contract of [`Controller::step`]: no heap allocation after construction, bounded time, no
//! panic on finite input; a non-finite measurement gives a safe command (0 A, the passive-off
//! isolator) with [`Diagnostics::input_not_finite`] set.

use mre_model::{Real, State};

/// What the controller sees each control period (full-state feedback, as in the article).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<T, const N: usize> {
    /// Time (s).
    pub t: T,
    /// Floor displacements (m) and velocities (m/s) relative to the ground; floor 1 = isolator.
    pub state: State<T, N>,
    /// Measured ground acceleration (m/s²).
    pub ag: T,
}

impl<T: Real, const N: usize> Measurement<T, N> {
    /// Whether every number in the measurement is finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.ag.is_finite() && self.state.is_finite()
    }
}

/// How an optimisation-based step ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
#[non_exhaustive]
pub enum SolveStatus {
    /// The controller solves no optimisation problem.
    #[default]
    NotApplicable,
    /// Solved to the requested tolerance.
    Solved,
    /// Solved to a reduced tolerance.
    AlmostSolved,
    /// Iteration limit reached before convergence.
    MaxIterations,
    /// The constraints cannot all hold (e.g. an empty semi-active band).
    Infeasible,
    /// The solver met numerical trouble (non-finite data, breakdown).
    NumericalError,
}

impl SolveStatus {
    /// Whether the solution can be used as is.
    pub fn is_ok(self) -> bool {
        matches!(
            self,
            SolveStatus::NotApplicable | SolveStatus::Solved | SolveStatus::AlmostSolved
        )
    }
}

/// Which fallback a step took when its primary law failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize))]
#[non_exhaustive]
pub enum Fallback {
    /// No fallback: the primary law's result was used.
    #[default]
    None,
    /// The previous good plan's next move was used.
    PreviousPlan,
    /// The passive command was used.
    Passive,
}

/// Per-step diagnostics carried with the command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Diagnostics {
    /// How the optimisation ended (if any).
    pub status: SolveStatus,
    /// Solver iterations this step.
    pub iterations: u32,
    /// The fallback used, if the primary law failed.
    pub fallback: Fallback,
    /// The measurement had NaN or infinite entries; the command is the safe one.
    pub input_not_finite: bool,
    /// The inverse model was asked outside the range it was trained on.
    pub inverse_out_of_range: bool,
    /// The safety clamp lowered the current.
    pub clamped: bool,
    /// The inverse handed the step to its fallback (a network's guard to the analytic inverse).
    pub inverse_handed_off: bool,
    /// The inverse's own output was not finite (0 A given).
    pub inverse_not_finite: bool,
    /// The energy rule lowered the current (a lower one makes the wanted force as well).
    pub current_lowered: bool,
    /// The wanted force lies below the band the device can make at (x, v), by more than the
    /// tolerance (two-stage controllers; judged alike whatever the inverse).
    pub saturated_low: bool,
    /// The wanted force lies above the band, by more than the tolerance.
    pub saturated_high: bool,
    /// The stroke guard lowered the current (a growing stroke beyond the guard).
    pub stroke_guard: bool,
    /// The primary law let a physical constraint (the semi-active band) override a design
    /// bound (`|u| ≤ u_max`, `|Δu| ≤ Δu_max`) this step; see `MpcSettings::relax_rate_to_band`.
    pub bounds_relaxed: bool,
    /// The stroke fail-safe was engaged: the current is 0 A whatever the law asked
    /// (`limits.fail_safe_on_m`, issue 25).
    pub fail_safe: bool,
}

/// What the controller asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<T> {
    /// Coil current (A), already within `[0, I_safe(x)]`.
    pub current: T,
    /// Desired isolator force (N), for two-stage controllers.
    pub force_desired: Option<T>,
    /// How the step went.
    pub diag: Diagnostics,
}

impl<T: Real> Command<T> {
    /// The safe command for a bad measurement: 0 A, flagged.
    pub fn safe() -> Self {
        Self {
            current: T::zero(),
            force_desired: None,
            diag: Diagnostics {
                input_not_finite: true,
                ..Diagnostics::default()
            },
        }
    }
}

/// A controller of the isolator current, stepped once per control period.
pub trait Controller<T: Real, const N: usize> {
    /// Short name, as used on the command line (e.g. `"mpc-nn"`).
    fn name(&self) -> &'static str;

    /// One control step: measurement in, command out. Allocation-free, never panics.
    fn step(&mut self, m: &Measurement<T, N>) -> Command<T>;

    /// Forgets all internal state (previous plan, previous deflection, …).
    fn reset(&mut self);

    /// Whether the controller asks the loop to stop after its last step (an external
    /// controller that failed: its caller reports why). The built-in ones never do.
    fn halted(&self) -> bool {
        false
    }

    /// Host studies only (`mre-sim run|suite --preview-oracle`): hands the coming step the
    /// TRUE ground acceleration ahead, `ahead(τ)` (m/s²) τ s after its measurement, which no
    /// deployed controller has. Returns whether the controller uses it (only `nmpc` does;
    /// the others ignore it). Allocation-free.
    #[cfg(feature = "std")]
    fn preview_ground(&mut self, _ahead: &dyn Fn(T) -> T) -> bool {
        false
    }
}
