//! Real-coded genetic algorithm in a box: the global stage of the hybrid identification.
//!
//! Genes live in the unit box (each parameter mapped linearly onto its bounds). Each
//! generation keeps the `elite` best unchanged and fills the rest with children of parents
//! picked by tournament; pairs are recombined by simulated binary crossover (SBX, index
//! `sbx_eta`) and each gene is mutated with probability `mutation_rate` by a Gaussian step
//! whose width shrinks linearly from `mutation_sigma` to a tenth of it over the run; genes
//! are clipped to the box. Deterministic for a seed (ChaCha8).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::SettingError;

/// GA settings; all have defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaSettings {
    /// Individuals per generation (80).
    pub population: usize,
    /// Generations (300).
    pub generations: usize,
    /// Tournament size (3).
    pub tournament: usize,
    /// Probability that a pair is recombined (0.9).
    pub crossover_rate: f64,
    /// SBX distribution index (15): larger keeps children nearer their parents.
    pub sbx_eta: f64,
    /// Probability that a gene mutates (1/8: one gene per child on average).
    pub mutation_rate: f64,
    /// Initial mutation step, fraction of the box width (0.1).
    pub mutation_sigma: f64,
    /// Best individuals copied unchanged (2).
    pub elite: usize,
}

impl Default for GaSettings {
    fn default() -> Self {
        Self {
            population: 80,
            generations: 300,
            tournament: 3,
            crossover_rate: 0.9,
            sbx_eta: 15.0,
            mutation_rate: 0.125,
            mutation_sigma: 0.1,
            elite: 2,
        }
    }
}

impl GaSettings {
    /// Checks the settings; returns what is wrong.
    pub fn validate(&self) -> Result<(), SettingError> {
        let bad = |name, value: f64, why| Err(SettingError { name, value, why });
        if self.population < 4 {
            return bad("ga.population", self.population as f64, "at least 4");
        }
        if self.elite >= self.population {
            return bad(
                "ga.elite",
                self.elite as f64,
                "must be below the population",
            );
        }
        if self.tournament == 0 {
            return bad("ga.tournament", 0.0, "at least 1");
        }
        for (name, v) in [
            ("ga.crossover_rate", self.crossover_rate),
            ("ga.mutation_rate", self.mutation_rate),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(name, v, "must lie in [0, 1]");
            }
        }
        if !(self.sbx_eta.is_finite() && self.sbx_eta >= 0.0) {
            return bad("ga.sbx_eta", self.sbx_eta, "must be ≥ 0");
        }
        if !(self.mutation_sigma.is_finite() && self.mutation_sigma > 0.0) {
            return bad("ga.mutation_sigma", self.mutation_sigma, "must be > 0");
        }
        Ok(())
    }
}

/// Why the GA cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GaError {
    /// A setting is out of range.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// A bound is not finite or not `lo < hi`.
    #[error("GA bound {index}: need finite lo < hi, got [{lo}, {hi}]")]
    Bound {
        /// Parameter index.
        index: usize,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// Outcome of a GA run.
#[derive(Debug, Clone, PartialEq)]
pub struct GaResult<const N: usize> {
    /// Best point found (in the problem's units).
    pub best: [f64; N],
    /// Its objective value.
    pub best_value: f64,
    /// Best objective after each generation (index 0: the initial population).
    pub history: Vec<f64>,
    /// Objective evaluations.
    pub evaluations: usize,
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// SBX on one gene pair in [0, 1].
fn sbx(a: f64, b: f64, eta: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let u: f64 = rng.random::<f64>();
    let beta = if u <= 0.5 {
        (2.0 * u).powf(1.0 / (eta + 1.0))
    } else {
        (1.0 / (2.0 * (1.0 - u))).powf(1.0 / (eta + 1.0))
    };
    let c1 = 0.5 * ((1.0 + beta) * a + (1.0 - beta) * b);
    let c2 = 0.5 * ((1.0 - beta) * a + (1.0 + beta) * b);
    (c1.clamp(0.0, 1.0), c2.clamp(0.0, 1.0))
}

/// Minimises `f` over the box `[lo, hi]`; a non-finite value counts as +∞.
pub fn minimize<const N: usize>(
    f: impl Fn(&[f64; N]) -> f64,
    lo: &[f64; N],
    hi: &[f64; N],
    s: &GaSettings,
    seed: u64,
) -> Result<GaResult<N>, GaError> {
    s.validate()?;
    for k in 0..N {
        if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] < hi[k]) {
            return Err(GaError::Bound {
                index: k,
                lo: lo[k],
                hi: hi[k],
            });
        }
    }
    let to_x = |u: &[f64; N]| -> [f64; N] {
        let mut x = [0.0; N];
        for k in 0..N {
            x[k] = lo[k] + (hi[k] - lo[k]) * u[k];
        }
        x
    };
    let eval = |u: &[f64; N]| {
        let v = f(&to_x(u));
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pop: Vec<([f64; N], f64)> = (0..s.population)
        .map(|_| {
            let mut u = [0.0; N];
            for g in &mut u {
                *g = rng.random::<f64>();
            }
            let v = eval(&u);
            (u, v)
        })
        .collect();
    let mut evaluations = s.population;
    let sort = |p: &mut Vec<([f64; N], f64)>| p.sort_by(|a, b| a.1.total_cmp(&b.1));
    sort(&mut pop);
    let mut history = vec![pop[0].1];
    for gen in 0..s.generations {
        let frac = gen as f64 / s.generations.max(1) as f64;
        let sigma = s.mutation_sigma * (1.0 - 0.9 * frac);
        let mut next: Vec<([f64; N], f64)> = pop[..s.elite].to_vec();
        let pick = |rng: &mut ChaCha8Rng| -> usize {
            // Population is sorted: the smallest index among the drawn is the fittest.
            (0..s.tournament)
                .map(|_| rng.random_range(0..s.population))
                .min()
                .unwrap_or(0)
        };
        while next.len() < s.population {
            let (a, b) = (pick(&mut rng), pick(&mut rng));
            let (mut c1, mut c2) = (pop[a].0, pop[b].0);
            if rng.random::<f64>() < s.crossover_rate {
                for k in 0..N {
                    if rng.random::<f64>() < 0.5 {
                        let (x, y) = sbx(c1[k], c2[k], s.sbx_eta, &mut rng);
                        c1[k] = x;
                        c2[k] = y;
                    }
                }
            }
            for c in [&mut c1, &mut c2] {
                for g in c.iter_mut() {
                    if rng.random::<f64>() < s.mutation_rate {
                        *g = (*g + sigma * normal(&mut rng)).clamp(0.0, 1.0);
                    }
                }
            }
            for c in [c1, c2] {
                if next.len() < s.population {
                    let v = eval(&c);
                    evaluations += 1;
                    next.push((c, v));
                }
            }
        }
        pop = next;
        sort(&mut pop);
        history.push(pop[0].1);
    }
    Ok(GaResult {
        best: to_x(&pop[0].0),
        best_value: pop[0].1,
        history,
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_rastrigin_like_bowl() {
        // Multimodal in 2-D: the GA must find the global basin near (0.3, −0.2).
        let f = |p: &[f64; 2]| {
            let (x, y) = (p[0] - 0.3, p[1] + 0.2);
            x * x + y * y + 0.3 * (1.0 - (8.0 * x).cos()) + 0.3 * (1.0 - (8.0 * y).cos())
        };
        let r = minimize(f, &[-3.0, -3.0], &[3.0, 3.0], &GaSettings::default(), 5).unwrap();
        assert!(
            (r.best[0] - 0.3).abs() < 0.05 && (r.best[1] + 0.2).abs() < 0.05,
            "{:?}",
            r.best
        );
        assert!(
            r.history.windows(2).all(|w| w[1] <= w[0]),
            "elitism keeps the best"
        );
        let again = minimize(f, &[-3.0, -3.0], &[3.0, 3.0], &GaSettings::default(), 5).unwrap();
        assert_eq!(r, again);
    }

    #[test]
    fn rejects_bad_settings() {
        let s = GaSettings {
            population: 2,
            ..Default::default()
        };
        assert!(minimize(|_: &[f64; 1]| 0.0, &[0.0], &[1.0], &s, 1).is_err());
        assert!(minimize(
            |_: &[f64; 1]| 0.0,
            &[1.0],
            &[0.0],
            &GaSettings::default(),
            1
        )
        .is_err());
    }
}
