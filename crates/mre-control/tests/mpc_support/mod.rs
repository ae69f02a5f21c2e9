//! Helpers shared by the MPC tests: the El Centro record, a closed loop with an ideal
//! actuator, random feasible QPs, and the KKT check of a solution.
#![allow(dead_code)]

use mre_control::mpc::kkt::{self, KktReport};
use mre_control::mpc::{CondensedQp, QpSolution};
use mre_control::{Measurement, PrimaryLaw};
use mre_model::{Actuation, Btu, IsolatedPlant, Isolator, Plant, ShearBuilding, State};
use nalgebra::SMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The El Centro 1940 N–S record (PEER AT2: 4 header lines, values in g, dt = 0.01 s), in m/s².
pub fn elcentro() -> Vec<f64> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2"
    );
    let text = std::fs::read_to_string(path).expect("El Centro record in data/elcentro");
    let values: Vec<f64> = text
        .lines()
        .skip(4)
        .flat_map(|l| l.split_whitespace())
        .map(|v| v.parse::<f64>().expect("number in the AT2 record") * mre_model::G)
        .collect();
    assert_eq!(values.len(), 5372, "NPTS of RSN6");
    values
}

/// Record dt (s).
pub const RECORD_DT: f64 = 0.01;
/// Plant step (s).
pub const PLANT_DT: f64 = 1e-3;
/// Plant steps per control period (Ts = 5 ms).
pub const SUBSTEPS: usize = 5;

/// Ground acceleration at time t by linear interpolation (0 after the end).
pub fn ag_at(rec: &[f64], t: f64) -> f64 {
    let s = t / RECORD_DT;
    let i = s.floor() as usize;
    if i + 1 >= rec.len() {
        return 0.0;
    }
    let f = s - i as f64;
    rec[i] * (1.0 - f) + rec[i + 1] * f
}

/// The reference plant: the cabinet on the default isolator.
pub fn plant() -> IsolatedPlant<f64, 3> {
    IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).unwrap()
}

/// The rolling resistance of the cabinet.
pub fn btu() -> Btu<f64> {
    plant().btu
}

/// One closed-loop step record.
pub struct LoopStep {
    /// Control step index.
    pub k: usize,
    /// Measurement given to the law.
    pub m: Measurement<f64, 3>,
    /// Force applied over the period (N).
    pub u: f64,
    /// Diagnostics of the law.
    pub diag: mre_control::Diagnostics,
}

/// Runs a law on the plant with an ideal actuator (isolator force = desired force) for
/// `seconds` of the record; `each` sees the law after every control step.
pub fn run_ideal<L: PrimaryLaw<f64, 3>>(
    law: &mut L,
    rec: &[f64],
    seconds: f64,
    mut each: impl FnMut(&L, &LoopStep),
) -> State<f64, 3> {
    let plant = plant();
    let mut s = State::<f64, 3>::rest();
    let steps = (seconds / (PLANT_DT * SUBSTEPS as f64)).round() as usize;
    for k in 0..steps {
        let t = k as f64 * PLANT_DT * SUBSTEPS as f64;
        let m = Measurement {
            t,
            state: s,
            ag: ag_at(rec, t),
        };
        let (u, diag) = law.desired_force(&m);
        law.observe_applied(u);
        each(law, &LoopStep { k, m, u, diag });
        for i in 0..SUBSTEPS {
            let t0 = t + i as f64 * PLANT_DT;
            let ag = [t0, t0 + PLANT_DT / 2.0, t0 + PLANT_DT].map(|tt| ag_at(rec, tt));
            s = plant.rk4_step(&s, PLANT_DT, ag, Actuation::Force(u));
        }
    }
    s
}

/// A random feasible condensed QP: SPD Hessian of moderate condition, bounds built around a
/// random feasible point, with a linear term that pushes the minimiser outside them.
pub fn random_qp<const N: usize>(rng: &mut ChaCha8Rng) -> CondensedQp<f64, N> {
    let b = SMatrix::<f64, N, N>::from_fn(|_, _| rng.random_range(-1.0..1.0));
    let h = b * b.transpose() + SMatrix::<f64, N, N>::identity() * rng.random_range(0.05..1.0);
    let mut qp = CondensedQp::new(h, 1.0, 1.0);
    let mut feas = [0.0; N];
    for (i, f) in feas.iter_mut().enumerate() {
        *f = rng.random_range(-1.0..1.0);
        let w = rng.random_range(0.0..1.0);
        qp.lo[i] = *f - w * rng.random_range(0.0..1.0);
        qp.hi[i] = *f + w * rng.random_range(0.0..1.0);
    }
    for j in 1..N {
        let d = feas[j] - feas[j - 1];
        qp.rate_lo[j] = d - rng.random_range(0.0..0.5);
        qp.rate_hi[j] = d + rng.random_range(0.0..0.5);
    }
    for i in 0..N {
        qp.g[i] = rng.random_range(-5.0..5.0);
    }
    qp
}

/// A seeded generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// The KKT report of a solution, through the dense export (independent of the solvers).
pub fn kkt_of<const N: usize>(qp: &CondensedQp<f64, N>, s: &QpSolution<f64, N>) -> KktReport {
    let rec = mre_control::mpc::QpRecord::from_qp(qp);
    let y: Vec<f64> = (0..CondensedQp::<f64, N>::ROWS)
        .map(|i| s.row_multiplier(i))
        .collect();
    let active_tol = 1e-5 * rec.ub.iter().map(|v| v.abs()).fold(1.0, f64::max);
    kkt::check(
        &rec.h, &rec.g, &rec.a, &rec.lb, &rec.ub, &s.u, &y, active_tol,
    )
    .unwrap()
}

/// Number of rows of a QP active (within `tol`) at a solution.
pub fn active_rows<const N: usize>(qp: &CondensedQp<f64, N>, u: &[f64; N], tol: f64) -> usize {
    (0..CondensedQp::<f64, N>::ROWS)
        .filter(|&i| {
            let (lo, hi) = qp.row_bounds(i);
            let v = qp.row_value(i, u);
            v - lo <= tol || hi - v <= tol
        })
        .count()
}
