//! The nonlinear MPC at each horizon the registry compiles (setting `horizon`,
//! [`NMPC_HORIZONS`]): one const-generic instance per horizon behind a small enum (no boxing,
//! so the same type serves `no_std` builds).

use mre_model::{IsolatedPlant, Real};

use super::controller::Nmpc;
use super::settings::{NmpcSettings, NMPC_HORIZONS};
use crate::controller::{Command, Controller, Measurement};
use crate::mpc::MpcError;

/// `nmpc` at the horizon its settings ask for.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum NmpcAtHorizon<T, const F: usize> {
    /// 10 decisions.
    N10(Nmpc<T, F, 10>),
    /// 15 decisions.
    N15(Nmpc<T, F, 15>),
    /// 20 decisions (the default).
    N20(Nmpc<T, F, 20>),
}

// The enum's variants are the compiled horizons.
const _: () = assert!(
    NMPC_HORIZONS.len() == 3
        && NMPC_HORIZONS[0] == 10
        && NMPC_HORIZONS[1] == 15
        && NMPC_HORIZONS[2] == 20
);

/// The refusal of a `horizon` the registry does not compile.
const ALLOWED: &str = "one of 10, 15, 20 (the horizons the registry compiles)";

impl<T: Real, const F: usize> NmpcAtHorizon<T, F> {
    /// Builds the instance for `s.horizon` (10, 15 or 20; otherwise
    /// [`MpcError::Horizon`] listing them). Other errors as [`Nmpc::new`].
    pub fn new(s: &NmpcSettings, plant: IsolatedPlant<T, F>) -> Result<Self, MpcError> {
        match s.horizon {
            10 => Nmpc::new(s, plant).map(Self::N10),
            15 => Nmpc::new(s, plant).map(Self::N15),
            20 => Nmpc::new(s, plant).map(Self::N20),
            got => Err(MpcError::Horizon {
                got,
                expected: ALLOWED,
            }),
        }
    }

    /// The horizon (decisions).
    pub fn horizon(&self) -> usize {
        match self {
            Self::N10(_) => 10,
            Self::N15(_) => 15,
            Self::N20(_) => 20,
        }
    }
}

/// The same call on whichever instance it is.
macro_rules! each {
    ($self:expr, $c:ident => $e:expr) => {
        match $self {
            NmpcAtHorizon::N10($c) => $e,
            NmpcAtHorizon::N15($c) => $e,
            NmpcAtHorizon::N20($c) => $e,
        }
    };
}

impl<T: Real, const F: usize> Controller<T, F> for NmpcAtHorizon<T, F> {
    fn name(&self) -> &'static str {
        each!(self, c => Controller::<T, F>::name(c))
    }

    fn step(&mut self, m: &Measurement<T, F>) -> Command<T> {
        each!(self, c => c.step(m))
    }

    fn reset(&mut self) {
        each!(self, c => Controller::<T, F>::reset(c))
    }

    fn halted(&self) -> bool {
        each!(self, c => Controller::<T, F>::halted(c))
    }

    #[cfg(feature = "std")]
    fn preview_ground(&mut self, ahead: &dyn Fn(T) -> T) -> bool {
        each!(self, c => Controller::<T, F>::preview_ground(c, ahead))
    }
}
