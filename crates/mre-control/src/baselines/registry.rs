//! The baselines by name: one settings table for all of them (the `[baselines]` part of a
//! TOML config) and an enum that holds any one of them behind [`Controller`], so a caller
//! can build from a name without boxing (no heap).

use mre_model::{Btu, Isolator, Real, ShearBuilding};
use serde::{Deserialize, Serialize};

use super::clipped_optimal::{clipped_optimal, ClippedOptimal, ClippedOptimalSettings};
use super::error::BaselineError;
use super::lqr::{lqr_inverse, LqrLaw, LqrSettings};
use super::lyapunov::{lyapunov, Lyapunov, LyapunovSettings};
use super::on_off::{on_off, OnOff, OnOffSettings};
use super::passive::{passive, Passive, PassiveSettings};
use super::sliding_mode::{sliding_mode, SlidingModeLaw, SlidingModeSettings};
use super::{CLIPPED_OPTIMAL, LQR_INVERSE, LYAPUNOV, ON_OFF, PASSIVE, SLIDING_MODE};
use crate::controller::{Command, Controller, Measurement};
use crate::inverse::AnalyticInverse;
use crate::two_stage::TwoStage;

/// Every baseline name, as on the command line.
pub const NAMES: [&str; 6] = [
    PASSIVE,
    ON_OFF,
    LYAPUNOV,
    CLIPPED_OPTIMAL,
    LQR_INVERSE,
    SLIDING_MODE,
];

/// Settings of every baseline, one table each (TOML keys `passive`, `on_off`, `lyapunov`,
/// `clipped_optimal`, `lqr_inverse`, `sliding_mode`); missing tables take their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineConfig<T: Real> {
    /// `passive`.
    pub passive: PassiveSettings<T>,
    /// `on-off`.
    pub on_off: OnOffSettings<T>,
    /// `lyapunov`.
    pub lyapunov: LyapunovSettings<T>,
    /// `clipped-optimal`.
    pub clipped_optimal: ClippedOptimalSettings<T>,
    /// `lqr-inverse`.
    pub lqr_inverse: LqrSettings<T>,
    /// `sliding-mode`.
    pub sliding_mode: SlidingModeSettings<T>,
}

/// Any one baseline controller.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Baseline<T: Real, const N: usize, const S: usize> {
    /// `passive`.
    Passive(Passive<T>),
    /// `on-off`.
    OnOff(OnOff<T>),
    /// `lyapunov`.
    Lyapunov(Lyapunov<T, N, S>),
    /// `clipped-optimal`.
    ClippedOptimal(ClippedOptimal<T, N, S>),
    /// `lqr-inverse`.
    LqrInverse(TwoStage<LqrLaw<T, N, S>, AnalyticInverse<T>, T>),
    /// `sliding-mode`.
    SlidingMode(TwoStage<SlidingModeLaw<T, N>, AnalyticInverse<T>, T>),
}

/// Builds the baseline called `name` (one of [`NAMES`]) with its settings from `cfg`.
pub fn build<T: Real, const N: usize, const S: usize>(
    name: &str,
    isolator: Isolator<T>,
    btu: Btu<T>,
    building: ShearBuilding<T, N>,
    ts: T,
    cfg: &BaselineConfig<T>,
) -> Result<Baseline<T, N, S>, BaselineError> {
    Ok(match name {
        PASSIVE => Baseline::Passive(passive(isolator, btu, building, ts, &cfg.passive)?),
        ON_OFF => Baseline::OnOff(on_off(isolator, btu, building, ts, &cfg.on_off)?),
        LYAPUNOV => Baseline::Lyapunov(lyapunov(isolator, btu, building, ts, &cfg.lyapunov)?),
        CLIPPED_OPTIMAL => Baseline::ClippedOptimal(clipped_optimal(
            isolator,
            btu,
            building,
            ts,
            &cfg.clipped_optimal,
        )?),
        LQR_INVERSE => {
            Baseline::LqrInverse(lqr_inverse(isolator, btu, building, ts, &cfg.lqr_inverse)?)
        }
        SLIDING_MODE => Baseline::SlidingMode(sliding_mode(
            isolator,
            btu,
            building,
            ts,
            &cfg.sliding_mode,
        )?),
        _ => return Err(BaselineError::UnknownController),
    })
}

impl<T: Real, const N: usize, const S: usize> Controller<T, N> for Baseline<T, N, S> {
    fn name(&self) -> &'static str {
        match self {
            Baseline::Passive(c) => Controller::<T, N>::name(c),
            Baseline::OnOff(c) => Controller::<T, N>::name(c),
            Baseline::Lyapunov(c) => c.name(),
            Baseline::ClippedOptimal(c) => c.name(),
            Baseline::LqrInverse(c) => Controller::<T, N>::name(c),
            Baseline::SlidingMode(c) => Controller::<T, N>::name(c),
        }
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        match self {
            Baseline::Passive(c) => c.step(m),
            Baseline::OnOff(c) => c.step(m),
            Baseline::Lyapunov(c) => c.step(m),
            Baseline::ClippedOptimal(c) => c.step(m),
            Baseline::LqrInverse(c) => c.step(m),
            Baseline::SlidingMode(c) => c.step(m),
        }
    }

    fn reset(&mut self) {
        match self {
            Baseline::Passive(c) => Controller::<T, N>::reset(c),
            Baseline::OnOff(c) => Controller::<T, N>::reset(c),
            Baseline::Lyapunov(c) => c.reset(),
            Baseline::ClippedOptimal(c) => c.reset(),
            Baseline::LqrInverse(c) => Controller::<T, N>::reset(c),
            Baseline::SlidingMode(c) => Controller::<T, N>::reset(c),
        }
    }
}
