//! A run's perturbation: the factors drawn from the run's own ChaCha8 stream, and the
//! perturbed scenario they make.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::PlantIsolator;
use crate::config::{Distribution, RobustConfig};
use crate::imperfect::normal;
use crate::scenario::Scenario;

/// One run's perturbation.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Factors on the floor masses.
    pub mass: Vec<f64>,
    /// Factors on the storey stiffnesses.
    pub stiffness: Vec<f64>,
    /// Factors on the storey dampings.
    pub damping: Vec<f64>,
    /// Factors on the isolator parameters (order of `PARAM_NAMES`).
    pub isolator: [f64; 8],
    /// Factor on the BTU coefficient.
    pub btu_mu: f64,
    /// Measurement delay (control periods).
    pub delay_periods: i64,
    /// Seed of the run's sensor noise.
    pub noise_seed: u64,
}

fn factor(rng: &mut ChaCha8Rng, d: Distribution, h: f64) -> f64 {
    // Always draw, so that the stream's layout does not depend on which ranges are zero.
    match d {
        Distribution::Uniform => 1.0 + h * (2.0 * rng.random::<f64>() - 1.0),
        Distribution::Normal => loop {
            let z = normal(rng);
            if z.abs() <= 2.0 {
                break 1.0 + 0.5 * h * z;
            }
        },
    }
}

/// The perturbation of run `run` for a structure of `floors` floors: a function of
/// (`seed`, `run`) only.
pub fn sample(cfg: &RobustConfig, seed: u64, run: u64, floors: usize) -> Sample {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    let d = cfg.distribution;
    let mass = (0..floors).map(|_| factor(&mut rng, d, cfg.mass)).collect();
    let stiffness = (0..floors)
        .map(|_| factor(&mut rng, d, cfg.stiffness))
        .collect();
    let damping = (0..floors)
        .map(|_| factor(&mut rng, d, cfg.damping))
        .collect();
    let isolator = std::array::from_fn(|_| factor(&mut rng, d, cfg.isolator));
    let btu_mu = factor(&mut rng, d, cfg.btu_mu);
    let delay_periods = rng.random_range(0..=cfg.delay_max_periods.max(0));
    let noise_seed = rng.random::<u64>();
    Sample {
        mass,
        stiffness,
        damping,
        isolator,
        btu_mu,
        delay_periods,
        noise_seed,
    }
}

/// The scenario of one perturbed run: the plant as built (`[plant]`, else the nominal model)
/// times the sample's factors; the sensors' own `[sensors]` noise combined with the study's
/// (independent, so the standard deviations add in quadrature; issue 21, class 5: the
/// controller rows see the configured noise too) and the larger of the two delays.
pub(super) fn perturbed(sc: &Scenario, s: &Sample, noise: [f64; 3]) -> Scenario {
    let cfg = sc.config();
    // `[plant]` was checked when the scenario was built; the nominal model is the fallback.
    let built = cfg.plant.apply(cfg).unwrap_or_else(|_| cfg.clone());
    let times = |v: &[f64], f: &[f64]| v.iter().zip(f).map(|(a, b)| a * b).collect::<Vec<_>>();
    let mut plant = cfg.plant.clone();
    plant.structure.masses = Some(times(&built.structure.masses, &s.mass));
    plant.structure.stiffness = Some(times(&built.structure.stiffness, &s.stiffness));
    plant.structure.damping = Some(times(&built.structure.damping, &s.damping));
    plant.isolator = PlantIsolator::scaled(&built.isolator, &s.isolator);
    plant.btu.mu = Some(built.btu.mu * s.btu_mu);
    let mut sensors = cfg.sensors;
    let own = [
        sensors.noise_x_m,
        sensors.noise_v_mps,
        sensors.noise_ag_mps2,
    ];
    let total = effective_noise(own, noise);
    sensors.noise_x_m = total[0];
    sensors.noise_v_mps = total[1];
    sensors.noise_ag_mps2 = total[2];
    sensors.delay_periods = sensors.delay_periods.max(s.delay_periods);
    sensors.seed = s.noise_seed;
    sc.with_plant_and_sensors(plant, sensors)
}

/// The noise standard deviations of a perturbed run: the configured ones and the study's,
/// added in quadrature (x m, v m/s, a_g m/s²).
fn effective_noise(own: [f64; 3], study: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| own[k].hypot(study[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn samples_depend_on_seed_and_run_only_and_stay_in_range() {
        let rc = RobustConfig::default();
        assert_eq!(sample(&rc, 7, 3, 3), sample(&rc, 7, 3, 3));
        assert_ne!(sample(&rc, 7, 3, 3), sample(&rc, 7, 4, 3));
        assert_ne!(sample(&rc, 7, 3, 3), sample(&rc, 8, 3, 3));
        let normal = RobustConfig {
            distribution: Distribution::Normal,
            ..rc
        };
        for r in 0..200 {
            for c in [&rc, &normal] {
                let s = sample(c, 1, r, 3);
                for f in s.mass.iter().chain(&s.stiffness).chain(&s.isolator) {
                    assert!((0.8..=1.2).contains(f), "{f}");
                }
                assert!((0..=1).contains(&s.delay_periods));
            }
        }
    }
}
