//! The box-constrained solver driver: PANOC of `optimization_engine` (L-BFGS directions on
//! the forward-backward envelope, projection on the box `[0, i_max]^K`) over the forward
//! simulation and its adjoint gradient.
//!
//! The driver sees every evaluation through the callbacks: it keeps the history (objective
//! and projected-gradient norm at each gradient evaluation), applies its own stopping test
//! `‖P(u − ∇J) − u‖∞ ≤ tol` at feasible points and the stop flag (Ctrl-C), both by ending
//! the solve from the callback; PANOC bounds iterations and time. Whatever stops it, the
//! best feasible schedule evaluated so far is the answer.

use std::cell::RefCell;
use std::time::Duration;

use optimization_engine::constraints::Rectangle;
use optimization_engine::core::ExitStatus;
use optimization_engine::panoc::{PANOCCache, PANOCOptimizer};
use optimization_engine::{Problem, SolverError};
use std::sync::atomic::{AtomicBool, Ordering};

use super::coarse;
use super::forward::{Plan, Trajectory};
use super::objective::Objective;

/// The cost of a schedule whose run diverged (finite, so that the line search backs off).
const DIVERGED_COST: f64 = 1e20;

/// Limits of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Most PANOC iterations.
    pub max_iter: usize,
    /// Most wall time.
    pub max_time: Duration,
    /// Stop when the projected-gradient norm `‖P(u − ∇J) − u‖∞` falls to this (A).
    pub pg_tol: f64,
    /// L-BFGS memory (pairs).
    pub lbfgs_memory: usize,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            max_iter: 2000,
            max_time: Duration::from_secs(30),
            pg_tol: 1e-8,
            lbfgs_memory: 30,
        }
    }
}

/// One row of `convergence.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterRecord {
    /// Gradient evaluation, counted over all stages of a start (PANOC takes one per
    /// iteration, plus one for each Lipschitz-estimate update).
    pub iteration: usize,
    /// Objective at the iterate (smoothed, as minimised).
    pub objective: f64,
    /// Projected-gradient norm `‖P(u − ∇J) − u‖∞` at the iterate (A).
    pub pg_norm: f64,
}

/// Why a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum StopReason {
    /// The projected gradient (or PANOC's own residual) fell below tolerance.
    Converged,
    /// The iteration limit.
    Iterations,
    /// The time limit.
    Time,
    /// The stop flag (Ctrl-C).
    Interrupted,
    /// A numerical failure inside the solver (the best point so far stands).
    Failed,
}

/// The answer of one solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The best feasible schedule evaluated (A, one per period).
    pub u: Vec<f64>,
    /// Its objective.
    pub objective: f64,
    /// Its projected-gradient norm (A).
    pub pg_norm: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Forward simulations done.
    pub simulations: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// One record per iteration.
    pub history: Vec<IterRecord>,
}

/// Reusable buffers of the objective evaluations.
struct Work<const N: usize> {
    tr: Trajectory<N>,
    grad_a: Vec<f64>,
    /// The block currents last evaluated…
    at: Vec<f64>,
    /// …their fine schedule (one current per period)…
    fine: Vec<f64>,
    /// …and the gradient with respect to it.
    g_fine: Vec<f64>,
    value: f64,
    diverged: bool,
    sims: usize,
    best_u: Vec<f64>,
    best_f: f64,
    history: Vec<IterRecord>,
    stop: Option<StopReason>,
    pg_tol: f64,
}

/// `‖P(u − g) − u‖∞` on the box `[0, hi]`.
pub fn projected_gradient_norm(u: &[f64], g: &[f64], hi: f64) -> f64 {
    u.iter()
        .zip(g)
        .map(|(&x, &d)| ((x - d).clamp(0.0, hi) - x).abs())
        .fold(0.0, f64::max)
}

impl<const N: usize> Plan<N> {
    /// The objective of `u` (its run simulated), or `None` if the run diverged.
    pub fn objective_value(&self, obj: &Objective, u: &[f64]) -> Option<f64> {
        let mut tr = Trajectory::default();
        self.simulate(u, &mut tr);
        if tr.diverged_at_s.is_some() {
            return None;
        }
        let mut ga = vec![0.0; tr.accel.len()];
        let mut gu = vec![0.0; u.len()];
        Some(obj.accel_part(&tr.accel, N, &mut ga) + obj.rate_part(u, &mut gu))
    }

    /// The objective of `u` and its exact gradient (`None` if the run diverged).
    pub fn objective_and_gradient(&self, obj: &Objective, u: &[f64]) -> Option<(f64, Vec<f64>)> {
        let mut tr = Trajectory::default();
        self.simulate(u, &mut tr);
        if tr.diverged_at_s.is_some() {
            return None;
        }
        let mut ga = vec![0.0; tr.accel.len()];
        let mut gu = vec![0.0; u.len()];
        let f = obj.accel_part(&tr.accel, N, &mut ga);
        self.gradient(&tr, &ga, &mut gu);
        let f = f + obj.rate_part(u, &mut gu);
        Some((f, gu))
    }

    fn eval(&self, obj: &Objective, v: &[f64], block: usize, w: &mut Work<N>) {
        if w.at.as_slice() == v {
            return;
        }
        coarse::prolong(v, block, &mut w.fine);
        self.simulate(&w.fine, &mut w.tr);
        w.sims += 1;
        w.at.clear();
        w.at.extend_from_slice(v);
        w.diverged = w.tr.diverged_at_s.is_some();
        if w.diverged {
            w.value = DIVERGED_COST;
            return;
        }
        w.grad_a.resize(w.tr.accel.len(), 0.0);
        // `rate_part` adds its gradient: into `g_fine`, overwritten by the adjoint later.
        w.value =
            obj.accel_part(&w.tr.accel, N, &mut w.grad_a) + obj.rate_part(&w.fine, &mut w.g_fine);
        let hi = self.i_max();
        let feasible = v.iter().all(|&x| (0.0..=hi).contains(&x));
        if feasible && w.value < w.best_f {
            w.best_f = w.value;
            w.best_u.clear();
            w.best_u.extend_from_slice(&w.fine);
        }
    }

    /// Minimises `obj` over the box from `start` (clipped into it).
    pub fn minimise(
        &self,
        obj: &Objective,
        start: &[f64],
        settings: &SolverSettings,
        stop: Option<&AtomicBool>,
        on_iter: &mut dyn FnMut(&IterRecord),
    ) -> Solution {
        self.minimise_blocked(obj, start, 1, settings, stop, on_iter)
    }

    /// Minimises `obj` over schedules holding one current over each block of `block`
    /// periods ([`coarse`]), from the fine schedule `start` (restricted to the blocks and
    /// clipped into the box). The answer [`Solution::u`] is the fine schedule; its
    /// projected-gradient norm is the block problem's.
    pub fn minimise_blocked(
        &self,
        obj: &Objective,
        start: &[f64],
        block: usize,
        settings: &SolverSettings,
        stop: Option<&AtomicBool>,
        on_iter: &mut dyn FnMut(&IterRecord),
    ) -> Solution {
        let hi = self.i_max();
        let fine_k = self.periods();
        let block = block.max(1);
        let mut u: Vec<f64> = coarse::restrict(start, block)
            .into_iter()
            .map(|x| x.clamp(0.0, hi))
            .collect();
        let k = u.len();
        let mut best_start = vec![0.0; fine_k];
        coarse::prolong(&u, block, &mut best_start);
        let work = RefCell::new(Work::<N> {
            tr: Trajectory::default(),
            grad_a: Vec::new(),
            at: Vec::new(),
            fine: vec![0.0; fine_k],
            g_fine: vec![0.0; fine_k],
            value: f64::INFINITY,
            diverged: false,
            sims: 0,
            best_u: best_start,
            best_f: f64::INFINITY,
            history: Vec::new(),
            stop: None,
            pg_tol: settings.pg_tol,
        });
        let on_iter = RefCell::new(on_iter);
        let lo = vec![0.0; k];
        let up = vec![hi; k];
        let bounds = Rectangle::new(Some(&lo), Some(&up));
        let cost = |x: &[f64], c: &mut f64| -> Result<(), SolverError> {
            let mut w = work.borrow_mut();
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                w.stop = Some(StopReason::Interrupted);
                return Err(SolverError::Cost("interrupted"));
            }
            self.eval(obj, x, block, &mut w);
            *c = w.value;
            Ok(())
        };
        let grad = |x: &[f64], g: &mut [f64]| -> Result<(), SolverError> {
            let mut w = work.borrow_mut();
            self.eval(obj, x, block, &mut w);
            if w.diverged {
                g.iter_mut().for_each(|v| *v = 0.0);
                return Ok(());
            }
            let w = &mut *w;
            self.gradient(&w.tr, &w.grad_a, &mut w.g_fine);
            obj.rate_part(&w.fine, &mut w.g_fine);
            coarse::restrict_gradient(&w.g_fine, block, g);
            let rec = IterRecord {
                iteration: w.history.len(),
                objective: w.value,
                pg_norm: projected_gradient_norm(x, g, hi),
            };
            w.history.push(rec);
            (*on_iter.borrow_mut())(&rec);
            let feasible = x.iter().all(|&v| (0.0..=hi).contains(&v));
            if feasible && rec.pg_norm <= w.pg_tol {
                // The driver's stopping test: end the solve here (PANOC stops on an error).
                w.stop = Some(StopReason::Converged);
                return Err(SolverError::Cost("converged"));
            }
            if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                w.stop = Some(StopReason::Interrupted);
                return Err(SolverError::Cost("interrupted"));
            }
            Ok(())
        };
        let problem = Problem::new(&bounds, grad, cost);
        // PANOC's own residual tolerance: below what the driver's projected-gradient test
        // needs, so that the driver's test (in the gradient callback) decides.
        let mut cache = PANOCCache::new(k, settings.pg_tol * 1e-3, settings.lbfgs_memory.max(1));
        let status = {
            let mut solver = PANOCOptimizer::new(problem, &mut cache)
                .with_max_iter(settings.max_iter)
                .with_max_duration(settings.max_time);
            solver.solve(&mut u)
        };
        let iterations = match &status {
            Ok(s) => s.iterations(),
            Err(_) => work.borrow().history.len(),
        };
        let reason = {
            let w = work.borrow();
            match (&status, w.stop) {
                (_, Some(r)) => r,
                (Ok(s), None) => match s.exit_status() {
                    ExitStatus::Converged => StopReason::Converged,
                    ExitStatus::NotConvergedIterations => StopReason::Iterations,
                    ExitStatus::NotConvergedOutOfTime => StopReason::Time,
                },
                // A numerical failure inside PANOC ends the solve; the best point stands.
                (Err(_), None) => StopReason::Failed,
            }
        };
        let w = work.into_inner();
        let history = w.history;
        let best_u = w.best_u;
        let (objective, pg_norm) = match self.objective_and_gradient(obj, &best_u) {
            Some((f, g)) => {
                let mut gv = vec![0.0; k];
                coarse::restrict_gradient(&g, block, &mut gv);
                let v = coarse::restrict(&best_u, block);
                (f, projected_gradient_norm(&v, &gv, hi))
            }
            None => (f64::INFINITY, f64::INFINITY),
        };
        Solution {
            u: best_u,
            objective,
            pg_norm,
            iterations,
            simulations: w.sims,
            stop: reason,
            history,
        }
    }
}
