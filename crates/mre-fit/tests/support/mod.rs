//! Helpers shared by the identification and training tests of `mre-fit` (and, through a
//! `#[path]` module, by `crates/mre-sim/tests/train_cli.rs`): perturbed isolator parameters,
//! a small synthetic campaign, identification settings by method, the recovery check of
//! identified parameters, and harmonic inverse-model rows from the isolator model.
#![allow(dead_code)]

use mre_fit::campaign::{generate, Campaign, CampaignSettings};
use mre_fit::identify::{IdentifyMethod, IdentifySettings};
use mre_fit::train::InverseData;
use mre_model::isolator::PARAM_NAMES;
use mre_model::{Isolator, IsolatorParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The article's parameters, each multiplied by its factor in `f` (order of `PARAM_NAMES`).
pub fn perturbed(f: [f64; 8]) -> IsolatorParams<f64> {
    let mut a = IsolatorParams::<f64>::default().to_array();
    for (v, k) in a.iter_mut().zip(f) {
        *v *= k;
    }
    IsolatorParams::from_array(a)
}

/// A campaign of 40 tests (31,200 rows: 28,000 for training, 3,200 for validation) made with
/// `p`, relative force noise `noise`, seed `seed`: quick in a debug build.
pub fn campaign(p: &IsolatorParams<f64>, noise: f64, seed: u64) -> Campaign {
    let s = CampaignSettings {
        noise,
        tests: 40,
        train_rows: 28_000,
        validation_rows: 3_200,
        ..Default::default()
    };
    generate(&s, p, seed).unwrap()
}

/// Default identification settings with the given method.
pub fn with(method: IdentifyMethod) -> IdentifySettings {
    IdentifySettings {
        method,
        ..Default::default()
    }
}

/// Every identified parameter `got` lies within max(3 % of the truth, 3 standard errors
/// `se`) of the truth `want` (order of `PARAM_NAMES`); the message names the parameter.
pub fn assert_recovered(got: [f64; 8], se: [f64; 8], want: [f64; 8]) {
    for k in 0..8 {
        let tol = (0.03 * want[k].abs()).max(3.0 * se[k]);
        assert!(
            (got[k] - want[k]).abs() <= tol,
            "{}: got {:.5e}, truth {:.5e}, std error {:.3e}",
            PARAM_NAMES[k],
            got[k],
            want[k],
            se[k]
        );
    }
}

/// Sample period of [`isolator_rows`] (s).
pub const TS: f64 = 5e-3;

/// Harmonic tests at constant currents, sampled at [`TS`], forces from the isolator model
/// with 1 % noise: rows (x, x_prev, v, F) → I, `tests` tests of `per_test` rows each.
pub fn isolator_rows(tests: usize, per_test: usize, seed: u64) -> InverseData {
    let iso = Isolator::<f64>::default();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut d = InverseData::default();
    for _ in 0..tests {
        let amp: f64 = rng.random_range(1e-3..4e-3);
        let f_hz: f64 = rng.random_range(1.0..6.0);
        let w = std::f64::consts::TAU * f_hz;
        let current = rng.random_range(0.0..6.0f64).min(iso.safe_current(amp));
        for k in 1..=per_test {
            let t = k as f64 * TS;
            let (x, xp, v) = (
                amp * (w * t).sin(),
                amp * (w * (t - TS)).sin(),
                amp * w * (w * t).cos(),
            );
            let noise: f64 = rng.random_range(-1.0..1.0);
            let f = iso.force(x, v, current) * (1.0 + 0.01 * noise);
            d.push([x, xp, v, f], current);
        }
    }
    d
}
