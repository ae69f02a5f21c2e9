//! Export of the condensed MPC QPs of a closed-loop run, one JSON object a line, so that any
//! solver can be checked against the project's two backends on the very problems of the loop.
//!
//! The loop is the article's controller on the device: MPC (Clarabel backend) → neural-network
//! inverse → clamp → MRE isolator driven by the current (`mpc-nn`).
//! Each step's QP is solved in the loop by Clarabel (`u_clarabel`) and, beside the loop, by
//! the fixed-size solver warm-started along the same sequence (`u_fixed`); the fixed solution
//! does not act on the plant.
//!
//! Line format: `min ½uᵀHu + gᵀu  s.t.  lb ≤ Au ≤ ub` with `H` (N × N), `A` ((2N − 1) × N) as
//! lists of rows, `g`, `lb`, `ub`, the two solutions with their multipliers (`y_*`, sign
//! convention of [`mre_control::mpc::qp`]), statuses and iteration counts, the step index
//! `k` and its time `t` (s).

use std::io::Write;

use mre_control::mpc::{
    ClarabelMpc, CondensedQp, FixedOptions, FixedQp, MpcSettings, QpRecord, QpSolution, QpSolver,
};
use mre_control::{Command, Controller, Measurement, NnInverse, TwoStage};
use mre_model::IsolatedPlant;
use serde::{Deserialize, Serialize};

use mre_control::registry::{RegistryError, MPC_NN};
use mre_model::{CABINET_FLOORS as FLOORS, CABINET_STATES as STATES};

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::sim::run_isolated;

/// One exported QP (a line of the file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QpLine {
    /// Control step index (0-based).
    pub k: usize,
    /// Time of the step (s).
    pub t: f64,
    /// Horizon N.
    pub n: usize,
    /// Hessian, N rows of N.
    #[serde(rename = "H")]
    pub h: Vec<Vec<f64>>,
    /// Linear term (N).
    pub g: Vec<f64>,
    /// Constraint matrix, 2N − 1 rows of N: the N box rows `u_j`, then `u_j − u_{j−1}`.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// Lower bounds of `A u` (2N − 1).
    pub lb: Vec<f64>,
    /// Upper bounds of `A u` (2N − 1).
    pub ub: Vec<f64>,
    /// Clarabel's solution (the one applied in the loop), N.
    pub u_clarabel: Vec<f64>,
    /// Clarabel's multipliers of the rows of `A`.
    pub y_clarabel: Vec<f64>,
    /// Clarabel's status (`Solved`, `AlmostSolved`, …).
    pub status_clarabel: String,
    /// Clarabel's interior-point iterations.
    pub iter_clarabel: u32,
    /// The fixed-size solver's solution (warm-started along the sequence), N.
    pub u_fixed: Vec<f64>,
    /// Its multipliers.
    pub y_fixed: Vec<f64>,
    /// Its status.
    pub status_fixed: String,
    /// Its active-set changes.
    pub iter_fixed: u32,
}

/// What an export wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportStats {
    /// Lines written.
    pub lines: usize,
    /// Control steps whose QP was not written (a backend failed, or the rows were empty).
    pub skipped: usize,
    /// Largest `|u0_clarabel − u0_fixed|` (N).
    pub max_first_move_diff: f64,
}

fn rows(flat: &[f64], n: usize) -> Vec<Vec<f64>> {
    flat.chunks(n).map(<[f64]>::to_vec).collect()
}

impl QpLine {
    fn new<const N: usize>(
        k: usize,
        t: f64,
        qp: &CondensedQp<f64, N>,
        clar: &QpSolution<f64, N>,
        fixed: &QpSolution<f64, N>,
    ) -> Self {
        let mut r = QpRecord::from_qp(qp);
        r.push_solution("clarabel", clar);
        r.push_solution("fixed", fixed);
        let (c, f) = (&r.solutions[0], &r.solutions[1]);
        Self {
            k,
            t,
            n: N,
            h: rows(&r.h, N),
            g: r.g.clone(),
            a: rows(&r.a, N),
            lb: r.lb.clone(),
            ub: r.ub.clone(),
            u_clarabel: c.u.clone(),
            y_clarabel: c.y.clone(),
            status_clarabel: format!("{:?}", c.status),
            iter_clarabel: c.iterations,
            u_fixed: f.u.clone(),
            y_fixed: f.y.clone(),
            status_fixed: format!("{:?}", f.status),
            iter_fixed: f.iterations,
        }
    }

    /// The QP back in the solvers' form. `du_max` fills the unused rate entry 0.
    /// Errors name the field whose size does not fit `N`.
    pub fn to_qp<const N: usize>(&self, du_max: f64) -> Result<CondensedQp<f64, N>> {
        let rows = 2 * N - 1;
        if self.n != N || self.g.len() != N || self.h.len() != N {
            return Err(Error::Export(format!(
                "QP of step {}: n = {}, expected {N}",
                self.k, self.n
            )));
        }
        if self.lb.len() != rows || self.ub.len() != rows {
            return Err(Error::Export(format!(
                "QP of step {}: lb/ub must have {rows} entries",
                self.k
            )));
        }
        let mut qp = CondensedQp::<f64, N>::new(nalgebra::SMatrix::zeros(), 1.0, du_max);
        for (i, row) in self.h.iter().enumerate() {
            if row.len() != N {
                return Err(Error::Export(format!(
                    "QP of step {}: H row {i} has {} entries",
                    self.k,
                    row.len()
                )));
            }
            for (j, v) in row.iter().enumerate() {
                qp.h[(i, j)] = *v;
            }
        }
        for j in 0..N {
            qp.g[j] = self.g[j];
            qp.lo[j] = self.lb[j];
            qp.hi[j] = self.ub[j];
        }
        for j in 1..N {
            qp.rate_lo[j] = self.lb[N + j - 1];
            qp.rate_hi[j] = self.ub[N + j - 1];
        }
        Ok(qp)
    }
}

/// `mpc-nn` on Clarabel with a fixed-size solver shadowing it, writing each step's QP.
struct Recorder<'w, const N: usize> {
    ctl: TwoStage<ClarabelMpc<FLOORS, STATES, N>, NnInverse<f64>, f64>,
    fixed: FixedQp<f64, N>,
    fixed_sol: QpSolution<f64, N>,
    out: &'w mut dyn Write,
    k: usize,
    stats: ExportStats,
    error: Option<std::io::Error>,
}

impl<const N: usize> Controller<f64, FLOORS> for Recorder<'_, N> {
    fn name(&self) -> &'static str {
        "mpc-nn"
    }

    fn step(&mut self, m: &Measurement<f64, FLOORS>) -> Command<f64> {
        let cmd = Controller::<f64, FLOORS>::step(&mut self.ctl, m);
        let k = self.k;
        self.k += 1;
        let mpc = &self.ctl.primary;
        let (qp, sol) = (&mpc.last_qp(), mpc.last_solution());
        if qp.empty_row().is_some() || !sol.status.is_ok() {
            self.stats.skipped += 1;
            return cmd;
        }
        self.fixed.solve_step(qp, &mut self.fixed_sol);
        if !self.fixed_sol.status.is_ok() {
            self.stats.skipped += 1;
            return cmd;
        }
        let line = QpLine::new(k, m.t, qp, sol, &self.fixed_sol);
        self.stats.max_first_move_diff = self
            .stats
            .max_first_move_diff
            .max((line.u_clarabel[0] - line.u_fixed[0]).abs());
        if self.error.is_none() {
            let r = serde_json::to_writer(&mut *self.out, &line)
                .map_err(std::io::Error::other)
                .and_then(|_| self.out.write_all(b"\n"));
            match r {
                Ok(()) => self.stats.lines += 1,
                Err(e) => self.error = Some(e),
            }
        }
        cmd
    }

    fn reset(&mut self) {
        Controller::<f64, FLOORS>::reset(&mut self.ctl);
        QpSolver::reset(&mut self.fixed);
        self.k = 0;
    }
}

fn export_n<const N: usize>(
    sc: &Scenario,
    settings: &MpcSettings,
    out: &mut dyn Write,
) -> Result<ExportStats> {
    let cfg = sc.config();
    let iso = cfg.isolator()?;
    let building = cfg.building::<FLOORS>()?;
    let btu = cfg.btu(building.total_mass())?;
    let mpc = ClarabelMpc::<FLOORS, STATES, N>::clarabel(settings, &building, iso, btu).map_err(
        |source| RegistryError::Mpc {
            name: MPC_NN,
            source,
        },
    )?;
    let nn = match &cfg.controllers.nn.weights {
        None => NnInverse::<f64>::default_network_with(iso),
        Some(p) => {
            NnInverse::<f64>::load(p, iso).map_err(|source| RegistryError::Weights { source })?
        }
    };
    let opts = FixedOptions {
        max_iter: settings.max_iter,
        tol: settings.feas_tol.max(100.0 * f64::EPSILON) * settings.u_max,
    };
    let fixed = FixedQp::new(&mpc.last_qp().h, opts).map_err(|source| RegistryError::Mpc {
        name: MPC_NN,
        source,
    })?;
    let mut rec = Recorder::<N> {
        ctl: TwoStage::new("mpc-nn", mpc, nn, btu),
        fixed,
        fixed_sol: QpSolution::default(),
        out,
        k: 0,
        stats: ExportStats {
            lines: 0,
            skipped: 0,
            max_first_move_diff: 0.0,
        },
        error: None,
    };
    let plant = IsolatedPlant {
        building,
        isolator: iso,
        btu,
    };
    run_isolated(&plant, &mut rec, sc.record(), sc.duration(), &cfg.sim)?;
    if let Some(e) = rec.error {
        return Err(Error::write("the QP output", e));
    }
    Ok(rec.stats)
}

/// Runs `mpc-nn` (Clarabel in the loop, NN inverse, device actuator) on the scenario with
/// horizon `horizon` (5, 10, 20, 30 or 50) and writes each step's QP to `out` as a JSON line.
pub fn export_qps(sc: &Scenario, horizon: usize, out: &mut dyn Write) -> Result<ExportStats> {
    if sc.floors() != FLOORS {
        return Err(Error::Export(format!(
            "the QP export runs the {FLOORS}-floor cabinet; this structure has {} floors",
            sc.floors()
        )));
    }
    let mut s = sc.config().controllers.mpc;
    s.horizon = horizon;
    s.ts = sc.config().sim.ts;
    s.validate().map_err(|source| RegistryError::Mpc {
        name: MPC_NN,
        source,
    })?;
    match horizon {
        5 => export_n::<5>(sc, &s, out),
        10 => export_n::<10>(sc, &s, out),
        20 => export_n::<20>(sc, &s, out),
        30 => export_n::<30>(sc, &s, out),
        50 => export_n::<50>(sc, &s, out),
        n => Err(Error::Export(format!(
            "horizon {n}: supported horizons are 5, 10, 20, 30, 50"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn qp() -> CondensedQp<f64, 3> {
        let mut h = nalgebra::SMatrix::<f64, 3, 3>::identity() * 2.0;
        h[(0, 1)] = 0.5;
        h[(1, 0)] = 0.5;
        let mut q = CondensedQp::new(h, 10.0, 4.0);
        q.g = nalgebra::SVector::from([1.0, -2.0, 3.0]);
        q.lo[0] = -1.5;
        q.hi[0] = 2.5;
        q.rate_lo[2] = -3.0;
        q.rate_hi[1] = 1.0;
        q
    }

    #[test]
    fn line_round_trips_to_the_solvers_form() {
        let q = qp();
        let s = QpSolution::<f64, 3> {
            u: [0.1, 0.2, 0.3],
            status: mre_control::SolveStatus::Solved,
            ..Default::default()
        };
        let line = QpLine::new(7, 0.035, &q, &s, &s);
        assert_eq!(line.a.len(), 5);
        assert_eq!(line.a[3], vec![-1.0, 1.0, 0.0]);
        assert_eq!(line.lb[0], -1.5);
        assert_eq!(line.ub[3], 1.0);
        let text = serde_json::to_string(&line).unwrap();
        assert!(text.contains("\"H\":[[2.0,0.5,0.0]"), "{text}");
        let back: QpLine = serde_json::from_str(&text).unwrap();
        let q2 = back.to_qp::<3>(4.0).unwrap();
        assert_eq!(q2, q);
    }

    #[test]
    fn wrong_sizes_are_named() {
        let s = QpSolution::<f64, 3>::default();
        let mut line = QpLine::new(7, 0.035, &qp(), &s, &s);
        let e = line.to_qp::<5>(4.0).unwrap_err().to_string();
        assert!(e.contains("n = 3, expected 5"), "{e}");
        line.lb.pop();
        let e = line.to_qp::<3>(4.0).unwrap_err().to_string();
        assert!(e.contains("lb/ub"), "{e}");
        let mut line = QpLine::new(7, 0.035, &qp(), &s, &s);
        line.h[1].push(0.0);
        let e = line.to_qp::<3>(4.0).unwrap_err().to_string();
        assert!(e.contains("H row 1"), "{e}");
    }
}
