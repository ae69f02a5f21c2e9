//! The planar closed loop (DESIGN §14): the cabinet in plan on two separately driven pads
//! under both ground components, integrated by the planar RK4 at `dt`, a controller sampled
//! every `ts` with its two currents held, each pad's current through its own safety clamp.
//! What a run reports is in [`crate::planar_report`].

use std::time::Instant;

use mre_model::planar::{PlanarPlant, PlanarState, PADS};

use crate::config::SimSettings;
use crate::error::SimError;
use crate::record_pair::GroundPair;
use crate::sim::plant_steps;

pub use mre_control::planar::{ConstantCurrents, PlanarController, PlanarMeasurement};

/// The time histories of a planar run, one row per plant step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanarTrace {
    /// Number of floors.
    pub floors: usize,
    /// Time (s).
    pub t: Vec<f64>,
    /// Ground acceleration `(a_gx, a_gy)` (m/s²).
    pub ag: Vec<[f64; 2]>,
    /// Displacements `(x, y, θ)` per floor (m, m, rad), row-major (`floors` per row).
    pub q: Vec<[f64; 3]>,
    /// Velocities `(ẋ, ẏ, θ̇)` per floor, row-major.
    pub v: Vec<[f64; 3]>,
    /// Absolute accelerations at the geometric centre and the relative angular acceleration
    /// `(a_x, a_y, θ̈)` per floor (m/s², m/s², rad/s²), row-major.
    pub a: Vec<[f64; 3]>,
    /// Worst corner acceleration magnitude of each floor (m/s²), row-major.
    pub corner: Vec<f64>,
    /// Pad currents held over the step (A); zero on a fixed base.
    pub current: Vec<[f64; PADS]>,
    /// Pad strokes `|u_k|` (m); zero on a fixed base.
    pub stroke: Vec<[f64; PADS]>,
    /// Whether the row is a control instant (the clamp was evaluated on it).
    pub control: Vec<bool>,
}

impl PlanarTrace {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the trace has no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The values of floor `i` (0-based) of a row-major per-floor series.
    pub fn floor<'a, X: Copy>(&self, data: &'a [X], i: usize) -> impl Iterator<Item = X> + 'a {
        data.iter().skip(i).step_by(self.floors.max(1)).copied()
    }
}

/// What a planar run gives.
#[derive(Debug, Clone)]
pub struct PlanarRunOutput {
    /// Time histories.
    pub trace: PlanarTrace,
    /// Control steps where a clamp lowered a pad's current, per pad: the loop's clamp or one
    /// inside the controller ([`PlanarController::clamped`]).
    pub clamped_steps: [u64; PADS],
    /// Control steps.
    pub control_steps: u64,
    /// Time (s) at which the run diverged (non-finite state or a pad stroke beyond the stop).
    pub diverged_at_s: Option<f64>,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

fn triplet(g: &GroundPair, t: f64, dt: f64) -> [[f64; 2]; 3] {
    [g.accel_at(t), g.accel_at(t + 0.5 * dt), g.accel_at(t + dt)]
}

/// Runs the planar plant (fixed base or isolated) in closed loop for `duration` (s). On a fixed
/// base the controller is not called and the currents are zero.
pub fn run_planar<const N: usize>(
    plant: &PlanarPlant<f64, N>,
    controller: &mut dyn PlanarController<f64, N>,
    ground: &GroundPair,
    duration: f64,
    settings: &SimSettings,
) -> std::result::Result<PlanarRunOutput, SimError> {
    let ratio = settings.validate()?;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(SimError::NotPositive {
            what: "duration (s)",
            value: duration,
        });
    }
    let start = Instant::now();
    let n = plant_steps(duration, settings)?;
    let isolated = plant.base == mre_model::BaseCondition::Isolated;
    let mut tr = PlanarTrace {
        floors: N,
        ..Default::default()
    };
    let mut s = PlanarState::<f64, N>::rest();
    let mut cmd = [0.0; PADS];
    let (mut clamped, mut control_steps) = ([0u64; PADS], 0u64);
    let mut diverged = None;
    controller.reset();
    for k in 0..=n {
        let t = k as f64 * settings.dt;
        let ag = ground.accel_at(t);
        if !s.is_finite() || plant.stroke(&s) > settings.stop_stroke_m {
            diverged = Some(t);
            break;
        }
        let control = isolated && k % ratio == 0;
        if control {
            let want = controller.step(&PlanarMeasurement { t, state: s, ag });
            let safe = want.map(|i| if i.is_finite() { i } else { 0.0 });
            cmd = plant.clamp_currents(&s, safe);
            control_steps += 1;
            let inner = controller.clamped();
            for p in 0..PADS {
                clamped[p] += u64::from(inner[p] || cmd[p] < want[p]);
            }
        }
        let rel = plant.relative_accel(&s, ag, cmd);
        tr.t.push(t);
        tr.ag.push(ag);
        for ((q, v), r) in s.q.iter().zip(&s.v).zip(&rel) {
            tr.q.push((*q).into());
            tr.v.push((*v).into());
            tr.a.push([r[0] + ag[0], r[1] + ag[1], r[2]]);
            tr.corner.push(plant.corner_accel(r, ag));
        }
        tr.current.push(cmd);
        tr.stroke.push(if isolated {
            core::array::from_fn(|p| plant.pad_deflection(&s, p).norm())
        } else {
            [0.0; PADS]
        });
        tr.control.push(control);
        if k < n {
            s = plant.rk4_step(&s, settings.dt, triplet(ground, t, settings.dt), cmd);
        }
    }
    Ok(PlanarRunOutput {
        trace: tr,
        clamped_steps: clamped,
        control_steps,
        diverged_at_s: diverged,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}
