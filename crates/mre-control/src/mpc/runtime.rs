//! An MPC whose horizon and backend come from a configuration file at run time (`std`).
//!
//! The fixed-size solver needs the horizon as a const generic, so [`AnyMpc`] holds one of the
//! instances for [`SUPPORTED_HORIZONS`](super::SUPPORTED_HORIZONS) (5, 10, 20, 30, 50 steps),
//! each with either backend ([`AnySolver`]). Clarabel itself would take any horizon; it is
//! offered on the same set so both backends can be compared on every supported horizon.

use mre_model::{Btu, Isolator, ShearBuilding};

#[cfg(feature = "clarabel")]
use super::clarabel_backend::ClarabelQp;
use super::controller::Mpc;
use super::fixed::{FixedOptions, FixedQp};
use super::qp::{QpSolution, QpSolver, QpStep};
use super::settings::{MpcBackend, MpcError, MpcSettings};
use crate::controller::{Diagnostics, Measurement};
use crate::two_stage::PrimaryLaw;

/// Either backend, for a horizon `N`.
#[derive(Debug)]
pub enum AnySolver<const N: usize> {
    /// The fixed-size solver.
    Fixed(FixedQp<f64, N>),
    /// Clarabel (feature `clarabel`).
    #[cfg(feature = "clarabel")]
    Clarabel(Box<ClarabelQp<N>>),
}

impl<const N: usize> QpSolver<f64, N> for AnySolver<N> {
    fn name(&self) -> &'static str {
        match self {
            AnySolver::Fixed(s) => s.name(),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.name(),
        }
    }

    fn solve_step_data(&mut self, qp: &QpStep<f64, N>, out: &mut QpSolution<f64, N>) {
        match self {
            AnySolver::Fixed(s) => s.solve_step_data(qp, out),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => s.solve_step_data(qp, out),
        }
    }

    fn reset(&mut self) {
        match self {
            AnySolver::Fixed(s) => QpSolver::reset(s),
            #[cfg(feature = "clarabel")]
            AnySolver::Clarabel(s) => QpSolver::reset(s.as_mut()),
        }
    }
}

type Boxed<const F: usize, const S: usize, const N: usize> = Box<Mpc<f64, F, S, N, AnySolver<N>>>;

/// An MPC (f64) for a horizon chosen at run time, `F` floors, `S = 2F` states.
#[derive(Debug)]
pub enum AnyMpc<const F: usize, const S: usize> {
    /// N = 5.
    H5(Boxed<F, S, 5>),
    /// N = 10.
    H10(Boxed<F, S, 10>),
    /// N = 20.
    H20(Boxed<F, S, 20>),
    /// N = 30.
    H30(Boxed<F, S, 30>),
    /// N = 50.
    H50(Boxed<F, S, 50>),
}

macro_rules! each {
    ($self:expr, $m:ident => $e:expr) => {
        match $self {
            AnyMpc::H5($m) => $e,
            AnyMpc::H10($m) => $e,
            AnyMpc::H20($m) => $e,
            AnyMpc::H30($m) => $e,
            AnyMpc::H50($m) => $e,
        }
    };
}

fn build_n<const F: usize, const S: usize, const N: usize>(
    s: &MpcSettings,
    building: &ShearBuilding<f64, F>,
    isolator: Isolator<f64>,
    btu: Btu<f64>,
) -> Result<Boxed<F, S, N>, MpcError> {
    let m = Mpc::with_solver(s, building, isolator, btu, |h| match s.backend {
        MpcBackend::Fixed => {
            let tol = s.feas_tol.max(100.0 * f64::EPSILON) * s.u_max;
            FixedQp::new(
                h,
                FixedOptions {
                    max_iter: s.max_iter,
                    tol,
                },
            )
            .map(AnySolver::Fixed)
        }
        #[cfg(feature = "clarabel")]
        MpcBackend::Clarabel => {
            ClarabelQp::from_settings(h, s).map(|c| AnySolver::Clarabel(Box::new(c)))
        }
        #[cfg(not(feature = "clarabel"))]
        MpcBackend::Clarabel => Err(MpcError::BackendUnavailable),
    })?;
    Ok(Box::new(m))
}

impl<const F: usize, const S: usize> AnyMpc<F, S> {
    /// Builds the MPC the settings describe (horizon in 5, 10, 20, 30, 50; backend by
    /// `settings.backend`).
    pub fn new(
        settings: &MpcSettings,
        building: &ShearBuilding<f64, F>,
        isolator: Isolator<f64>,
        btu: Btu<f64>,
    ) -> Result<Self, MpcError> {
        settings.validate()?;
        settings.validate_supported_horizon()?;
        let (s, b) = (settings, building);
        Ok(match settings.horizon {
            5 => AnyMpc::H5(build_n(s, b, isolator, btu)?),
            10 => AnyMpc::H10(build_n(s, b, isolator, btu)?),
            20 => AnyMpc::H20(build_n(s, b, isolator, btu)?),
            30 => AnyMpc::H30(build_n(s, b, isolator, btu)?),
            _ => AnyMpc::H50(build_n(s, b, isolator, btu)?),
        })
    }

    /// The horizon N (steps).
    pub fn horizon(&self) -> usize {
        each!(self, m => m.last_step().g.len())
    }

    /// The backend's name.
    pub fn backend(&self) -> &'static str {
        each!(self, m => m.solver().name())
    }

    /// Steps whose QP was not solved.
    pub fn failures(&self) -> u64 {
        each!(self, m => m.failures())
    }

    /// Steps that used a fallback command.
    pub fn fallbacks(&self) -> u64 {
        each!(self, m => m.fallbacks())
    }

    /// The last good plan (N) and its age in periods.
    pub fn predicted_plan(&self) -> Option<(&[f64], usize)> {
        each!(self, m => m.predicted_plan().map(|(p, a)| (&p[..], a)))
    }

    /// The last step's QP and this backend's solution as plain data.
    pub fn last_qp_record(&self) -> super::qp::QpRecord {
        each!(self, m => {
            let mut r = super::qp::QpRecord::from_qp(&m.last_qp());
            r.push_solution(m.solver().name(), m.last_solution());
            r
        })
    }
}

impl<const F: usize, const S: usize> PrimaryLaw<f64, F> for AnyMpc<F, S> {
    fn desired_force(&mut self, m: &Measurement<f64, F>) -> (f64, Diagnostics) {
        each!(self, x => x.desired_force(m))
    }

    fn desired_force_within(&mut self, m: &Measurement<f64, F>, i_safe: f64) -> (f64, Diagnostics) {
        each!(self, x => x.desired_force_within(m, i_safe))
    }

    fn observe_applied(&mut self, force: f64) {
        each!(self, x => x.observe_applied(force))
    }

    fn reset(&mut self) {
        each!(self, x => PrimaryLaw::reset(x.as_mut()))
    }
}
