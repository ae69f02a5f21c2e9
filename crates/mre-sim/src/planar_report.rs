//! What a planar run reports: `summary.json` (per-direction §9 indices, peak corner
//! acceleration, peak θ and θ̈, per-pad stroke and current) and `timeseries.csv`; and the
//! planar scenario that loads a record pair from a configuration and runs it.

use std::io::Write as _;
use std::path::Path;

use mre_model::planar::{Plan, PlanarBuilding, PlanarPlant, PADS};
use serde::Serialize;

use crate::config::Config;
use crate::error::{Error, Result};
use crate::indices::Indices;
use crate::planar_controllers::PlanarLaw;
use crate::planar_sim::{run_planar, PlanarRunOutput};
use crate::record_pair::GroundPair;
use crate::report::{peak, rms, RunInfo, Summary};
use crate::sim::{Counters, RunOutput, Trace};

/// The §9 response indices of one direction (x or y) at the floors' geometric centres.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DirectionIndices {
    /// J1: peak absolute floor acceleration, max over floors (m/s²).
    pub peak_abs_accel_mps2: f64,
    /// J2: RMS absolute floor acceleration, max over floors (m/s²).
    pub rms_abs_accel_mps2: f64,
    /// J3: peak inter-storey drift above floor 1, max over storeys (m).
    pub peak_drift_m: f64,
    /// J4: peak floor-1 displacement along the direction (m); 0 on a fixed base.
    pub peak_stroke_m: f64,
    /// J5: RMS floor-1 displacement along the direction (m).
    pub rms_stroke_m: f64,
    /// J6: peak base shear along the direction |Σ m_i a_i| (N).
    pub peak_base_shear_n: f64,
    /// Peak absolute acceleration per floor (m/s²).
    pub peak_abs_accel_per_floor_mps2: Vec<f64>,
}

/// One pad over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PadStats {
    /// Plan position (m).
    pub position_m: [f64; 2],
    /// Peak stroke `|u|` (m).
    pub peak_stroke_m: f64,
    /// RMS stroke (m).
    pub rms_stroke_m: f64,
    /// Whether the stroke left the identification envelope.
    pub left_envelope: bool,
    /// Time with `|u|` beyond the envelope (s).
    pub time_outside_envelope_s: f64,
    /// Peak current (A).
    pub peak_current_a: f64,
    /// RMS current (A).
    pub rms_current_a: f64,
    /// Current total variation per second (A/s).
    pub current_tv_a_per_s: f64,
    /// Coil energy ∫R·I² dt (J).
    pub coil_energy_j: f64,
    /// Control steps where a clamp lowered the pad's current (the loop's, or a law's own).
    pub clamped_steps: u64,
}

/// What identifies a planar run: the first keys of its `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanarRunHeader {
    /// `fixed-base`, `passive`, a controller's name (one instance per pad) or `NAME tied`
    /// (one instance, both pads at its current).
    pub controller: String,
    /// Requested constant pad currents (A) of `passive`; `None` otherwise.
    pub currents_a: Option<[f64; PADS]>,
    /// Record pair name.
    pub record: String,
    /// Component records along x and y.
    pub components: [String; 2],
    /// Scale factor applied to both components.
    pub scale: f64,
    /// PGA of the larger component as run (g).
    pub pga_g: f64,
    /// Duration simulated (s).
    pub duration_s: f64,
    /// Plant step (s).
    pub dt_s: f64,
    /// Control period (s).
    pub ts_s: f64,
}

/// The contents of a planar `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanarSummary {
    /// The run (flattened: its fields are top-level keys).
    #[serde(flatten)]
    pub header: PlanarRunHeader,
    /// The plan (dimensions, eccentricity, pad positions; m).
    pub plan: Plan<f64>,
    /// Indices along x.
    pub x: DirectionIndices,
    /// Indices along y.
    pub y: DirectionIndices,
    /// Peak corner acceleration: the worst of the four plan corners of every floor (m/s²).
    pub peak_corner_accel_mps2: f64,
    /// Peak corner acceleration per floor (m/s²).
    pub peak_corner_accel_per_floor_mps2: Vec<f64>,
    /// Peak |θ| over floors (rad).
    pub peak_theta_rad: f64,
    /// Peak |θ| per floor (rad).
    pub peak_theta_per_floor_rad: Vec<f64>,
    /// Peak |θ̈| over floors (rad/s²).
    pub peak_theta_ddot_radps2: f64,
    /// The pads (empty on a fixed base).
    pub pads: Vec<PadStats>,
    /// Control steps.
    pub control_steps: u64,
    /// Time (s) at which the run diverged.
    pub diverged_at_s: Option<f64>,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

/// The motion along direction `d` (0 = x, 1 = y) at the floors' centres as a unidirectional
/// run (no current), so that the 1-D [`Summary`] and [`Indices`] apply to it unchanged.
pub fn direction_output(out: &PlanarRunOutput, d: usize) -> RunOutput {
    let tr = &out.trace;
    let trace = Trace {
        floors: tr.floors,
        t: tr.t.clone(),
        ag: tr.ag.iter().map(|a| a[d]).collect(),
        x: tr.q.iter().map(|q| q[d]).collect(),
        v: tr.v.iter().map(|v| v[d]).collect(),
        a: tr.a.iter().map(|a| a[d]).collect(),
        current: vec![None; tr.len()],
        f_desired: vec![None; tr.len()],
        f_isolator: vec![None; tr.len()],
    };
    RunOutput {
        trace,
        counters: Counters::default(),
        diverged_at_s: out.diverged_at_s,
        wall_time_s: out.wall_time_s,
    }
}

/// Settings of a planar run needed for its summary.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarRunInfo {
    /// What identifies the run.
    pub header: PlanarRunHeader,
    /// Identification envelope (m).
    pub envelope_m: f64,
    /// Floor masses (kg).
    pub masses: Vec<f64>,
    /// Coil resistance of one pad (Ω).
    pub coil_resistance_ohm: f64,
    /// The plan.
    pub plan: Plan<f64>,
    /// Whether the cabinet stands on its pads (false: fixed base).
    pub isolated: bool,
}

fn direction_indices(info: &PlanarRunInfo, out: &PlanarRunOutput, d: usize) -> DirectionIndices {
    let h = &info.header;
    let isolated = info.isolated;
    let one = direction_output(out, d);
    let ri = RunInfo {
        controller: h.controller.clone(),
        record: h.record.clone(),
        scale: h.scale,
        duration_s: h.duration_s,
        dt_s: h.dt_s,
        ts_s: h.ts_s,
        envelope_m: isolated.then_some(info.envelope_m),
        pga_g: h.pga_g,
        masses: info.masses.clone(),
        coil_resistance_ohm: None,
    };
    let s = Summary::new(&ri, &one);
    let j = Indices::of(&s, &one.trace);
    DirectionIndices {
        peak_abs_accel_mps2: j.peak_accel,
        rms_abs_accel_mps2: j.rms_accel,
        peak_drift_m: j.peak_drift,
        peak_stroke_m: j.peak_stroke,
        rms_stroke_m: j.rms_stroke,
        peak_base_shear_n: j.peak_base_shear,
        peak_abs_accel_per_floor_mps2: s.peak_abs_accel_mps2,
    }
}

fn pad_stats(info: &PlanarRunInfo, out: &PlanarRunOutput, p: usize) -> PadStats {
    let tr = &out.trace;
    let dt = info.header.dt_s;
    let stroke = || tr.stroke.iter().map(move |s| s[p]);
    let current = || tr.current.iter().map(move |c| c[p]);
    let duration = tr.len().saturating_sub(1) as f64 * dt;
    let tv: f64 = tr
        .current
        .windows(2)
        .map(|w| (w[1][p] - w[0][p]).abs())
        .sum();
    // The current is held over each plant step: the rectangle rule is exact.
    let energy: f64 = current()
        .take(tr.len().saturating_sub(1))
        .map(|i| info.coil_resistance_ohm * i * i * dt)
        .sum();
    let peak_stroke = peak(stroke());
    PadStats {
        position_m: info.plan.pads[p],
        peak_stroke_m: peak_stroke,
        rms_stroke_m: rms(stroke()),
        left_envelope: peak_stroke > info.envelope_m,
        time_outside_envelope_s: stroke().filter(|s| *s > info.envelope_m).count() as f64 * dt,
        peak_current_a: peak(current()),
        rms_current_a: rms(current()),
        current_tv_a_per_s: if duration > 0.0 { tv / duration } else { 0.0 },
        coil_energy_j: energy,
        clamped_steps: out.clamped_steps[p],
    }
}

impl PlanarSummary {
    /// The summary of a planar run.
    pub fn new(info: &PlanarRunInfo, out: &PlanarRunOutput) -> Self {
        let tr = &out.trace;
        let n = tr.floors;
        let corner: Vec<f64> = (0..n).map(|i| peak(tr.floor(&tr.corner, i))).collect();
        let theta: Vec<f64> = (0..n)
            .map(|i| peak(tr.floor(&tr.q, i).map(|q| q[2])))
            .collect();
        let theta_dd = (0..n)
            .map(|i| peak(tr.floor(&tr.a, i).map(|a| a[2])))
            .fold(0.0, f64::max);
        let pads = if info.isolated {
            (0..PADS).map(|p| pad_stats(info, out, p)).collect()
        } else {
            Vec::new()
        };
        Self {
            header: info.header.clone(),
            plan: info.plan,
            x: direction_indices(info, out, 0),
            y: direction_indices(info, out, 1),
            peak_corner_accel_mps2: corner.iter().copied().fold(0.0, f64::max),
            peak_corner_accel_per_floor_mps2: corner,
            peak_theta_rad: theta.iter().copied().fold(0.0, f64::max),
            peak_theta_per_floor_rad: theta,
            peak_theta_ddot_radps2: theta_dd,
            pads,
            control_steps: out.control_steps,
            diverged_at_s: out.diverged_at_s,
            wall_time_s: out.wall_time_s,
        }
    }

    /// The printed table: the planar indices, one line each.
    pub fn table(&self) -> String {
        let h = &self.header;
        let mut s = format!(
            "planar {} on {} ({} along x, {} along y), PGA {:.3} g, {:.1} s\n",
            h.controller, h.record, h.components[0], h.components[1], h.pga_g, h.duration_s
        );
        if let Some(c) = h.currents_a {
            s += &format!(
                "  pad currents               {:.3} A, {:.3} A\n",
                c[0], c[1]
            );
        }
        for (name, d) in [("x", &self.x), ("y", &self.y)] {
            s += &format!(
                "  {name}: peak accel {:.3} m/s², RMS accel {:.3} m/s², peak drift {:.3} mm, \
                 peak stroke {:.3} mm\n",
                d.peak_abs_accel_mps2,
                d.rms_abs_accel_mps2,
                d.peak_drift_m * 1e3,
                d.peak_stroke_m * 1e3
            );
        }
        s += &format!(
            "  peak corner accel {:.3} m/s², peak θ {:.4e} rad, peak θ̈ {:.3} rad/s²\n",
            self.peak_corner_accel_mps2, self.peak_theta_rad, self.peak_theta_ddot_radps2
        );
        for (k, p) in self.pads.iter().enumerate() {
            s += &format!(
                "  pad {} at ({:.2}, {:.2}) m: peak |u| {:.3} mm, peak current {:.3} A, \
                 clamped steps {}\n",
                k + 1,
                p.position_m[0],
                p.position_m[1],
                p.peak_stroke_m * 1e3,
                p.peak_current_a,
                p.clamped_steps
            );
        }
        if let Some(t) = self.diverged_at_s {
            s += &format!("  DIVERGED at {t:.3} s\n");
        }
        s
    }

    /// Writes `summary.json`.
    pub fn write_json(&self, path: &Path) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        std::fs::write(path, text + "\n")
    }
}

/// Writes the planar `timeseries.csv`: time, both ground components, per floor `x, y, θ`,
/// absolute centre accelerations `a_x, a_y`, `θ̈` and the worst corner acceleration, per pad
/// the current and the stroke `|u|`.
pub fn write_timeseries(path: &Path, out: &PlanarRunOutput) -> std::io::Result<()> {
    let tr = &out.trace;
    let n = tr.floors;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut header = vec!["t_s".to_string(), "agx_mps2".into(), "agy_mps2".into()];
    for i in 1..=n {
        for c in ["x{}_m", "y{}_m", "theta{}_rad", "ax{}_mps2", "ay{}_mps2"] {
            header.push(c.replace("{}", &i.to_string()));
        }
        header.push(format!("thetaddot{i}_radps2"));
        header.push(format!("corner{i}_mps2"));
    }
    for p in 1..=PADS {
        header.push(format!("current{p}_a"));
        header.push(format!("stroke{p}_m"));
    }
    writeln!(w, "{}", header.join(","))?;
    let mut line = String::with_capacity(512);
    for k in 0..tr.len() {
        use std::fmt::Write as _;
        line.clear();
        let _ = write!(line, "{:.6},{:e},{:e}", tr.t[k], tr.ag[k][0], tr.ag[k][1]);
        for i in 0..n {
            let (q, a) = (tr.q[k * n + i], tr.a[k * n + i]);
            let _ = write!(
                line,
                ",{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                q[0],
                q[1],
                q[2],
                a[0],
                a[1],
                a[2],
                tr.corner[k * n + i]
            );
        }
        for p in 0..PADS {
            let _ = write!(line, ",{},{:e}", tr.current[k][p], tr.stroke[k][p]);
        }
        writeln!(w, "{line}")?;
    }
    w.flush()
}

/// A configuration with a record pair loaded and scaled, for planar runs.
#[derive(Debug, Clone)]
pub struct PlanarScenario {
    /// The configuration (structure, isolator, limits, btu, coil, record scaling, sim).
    pub config: Config,
    /// The plan.
    pub plan: Plan<f64>,
    /// The ground motion pair, scaled (m/s²).
    pub ground: GroundPair,
    /// Duration (s).
    pub duration: f64,
    /// Scale factor applied.
    pub scale: f64,
}

/// Name of the fixed-base "controller".
pub const FIXED_BASE: &str = "fixed-base";

/// The pair called `name`: a bundled pair (`elcentro-pair`, …), or any single record (bundled
/// name or path) as the x component with the ground at rest along y; unscaled.
pub fn load_pair(name: &str) -> Result<GroundPair> {
    Ok(match crate::record_pair::find(name) {
        Some(_) => GroundPair::bundled(name)?,
        None => {
            let x = crate::record::resolve(name)?;
            let y = crate::record::GroundMotion::new(
                format!("{name} (y at rest)"),
                x.dt,
                vec![0.0; x.len()],
                "no motion along y",
            )?;
            GroundPair::new(name, x, y)?
        }
    })
}

impl PlanarScenario {
    /// Loads the pair named by `config.record.name`: a bundled pair (`elcentro-pair`, …), or
    /// any single record (bundled name or path) as the x component with the ground at rest
    /// along y. Scaling (`record.scale` or `record.pga_g`, by the larger component) and
    /// `record.duration` apply.
    pub fn new(config: Config, plan: Plan<f64>) -> Result<Self> {
        let ground = load_pair(&config.record.name)?;
        Self::with_pair(config, plan, ground)
    }

    /// A scenario on a pair given as data.
    pub fn with_pair(config: Config, plan: Plan<f64>, ground: GroundPair) -> Result<Self> {
        crate::planar_refusals::check(&config)?;
        let scale = config
            .record
            .scale_factor(|target| Ok(ground.factor_for_pga(target)?))?;
        let ground = ground.scaled(scale)?;
        let duration = config.record.duration_of(ground.duration())?;
        config.sim.validate()?;
        plan.validate().map_err(|source| Error::Model {
            section: "plan",
            source,
        })?;
        crate::sim::plant_steps(duration, &config.sim)?;
        Ok(Self {
            config,
            plan,
            ground,
            duration,
            scale,
        })
    }

    fn info(&self, law: &PlanarLaw) -> Result<PlanarRunInfo> {
        let (controller, currents) = (law.label(), law.currents());
        Ok(PlanarRunInfo {
            header: PlanarRunHeader {
                controller,
                currents_a: currents,
                record: self.ground.name.clone(),
                components: [self.ground.x.name.clone(), self.ground.y.name.clone()],
                scale: self.scale,
                pga_g: self.ground.pga_g(),
                duration_s: self.duration,
                dt_s: self.config.sim.dt,
                ts_s: self.config.sim.ts,
            },
            envelope_m: self.config.limits.envelope_m,
            masses: self.config.structure.masses.clone(),
            coil_resistance_ohm: self.config.coil.resistance_ohm,
            plan: self.plan,
            isolated: law.isolated(),
        })
    }

    /// Runs the fixed base (`currents = None`) or the pads at constant currents (A).
    pub fn run(&self, currents: Option<[f64; PADS]>) -> Result<(PlanarSummary, PlanarRunOutput)> {
        self.run_law(&currents.map_or(PlanarLaw::FixedBase, PlanarLaw::Passive))
    }

    /// Runs the cabinet under a pad law (fixed base, constant currents or a controller).
    pub fn run_law(&self, law: &PlanarLaw) -> Result<(PlanarSummary, PlanarRunOutput)> {
        let i_max = self.config.limits.i_max;
        if let Some(c) = law.currents() {
            if let Some(k) = c
                .iter()
                .position(|i| !(i.is_finite() && (0.0..=i_max).contains(i)))
            {
                return Err(Error::config(
                    "--current",
                    format!(
                        "pad {} current {} A must lie in [0, {i_max}] A",
                        k + 1,
                        c[k]
                    ),
                ));
            }
        }
        if let PlanarLaw::PerPad(name) | PlanarLaw::Tied(name) | PlanarLaw::Mpc(name) = law {
            // `planar-mpc-nn` runs the network of `mpc-nn` on each pad.
            crate::plausibility::check_nn_period(&self.config, name.trim_start_matches("planar-"))?;
        }
        let out = match self.config.floors()? {
            1 => self.run_n::<1, 2, 6>(law),
            2 => self.run_n::<2, 4, 12>(law),
            3 => self.run_n::<3, 6, 18>(law),
            4 => self.run_n::<4, 8, 24>(law),
            5 => self.run_n::<5, 10, 30>(law),
            6 => self.run_n::<6, 12, 36>(law),
            n => Err(Error::config(
                "structure.masses",
                format!("has {n} entries; a structure has 1 to 6 floors"),
            )),
        }?;
        let summary = PlanarSummary::new(&self.info(law)?, &out);
        Ok((summary, out))
    }

    fn run_n<const N: usize, const S: usize, const S6: usize>(
        &self,
        law: &PlanarLaw,
    ) -> Result<PlanarRunOutput> {
        let shear = self.config.building::<N>()?;
        let building = PlanarBuilding::new(shear, self.plan).map_err(|source| Error::Model {
            section: "plan",
            source,
        })?;
        let model = |source| Error::Model {
            section: "isolator",
            source,
        };
        let plant = if law.isolated() {
            let btu = self.config.btu(shear.total_mass())?;
            PlanarPlant::isolated(building, &self.config.isolator()?, &btu).map_err(model)?
        } else {
            PlanarPlant::fixed_base(building).map_err(model)?
        };
        let mut ctl = crate::planar_controllers::build::<N, S, S6>(law, &self.config, &plant)?;
        run_planar(
            &plant,
            ctl.as_mut(),
            &self.ground,
            self.duration,
            &self.config.sim,
        )
        .map_err(|e| Error::config("sim", e.to_string()))
    }

    /// Runs and writes `summary.json` and `timeseries.csv` into `dir`.
    pub fn run_to_dir(
        &self,
        law: &PlanarLaw,
        dir: &Path,
    ) -> Result<(PlanarSummary, PlanarRunOutput)> {
        let (summary, out) = self.run_law(law)?;
        std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
        let path = dir.join("summary.json");
        summary
            .write_json(&path)
            .map_err(|e| Error::write(&path, e))?;
        let path = dir.join("timeseries.csv");
        write_timeseries(&path, &out).map_err(|e| Error::write(&path, e))?;
        Ok((summary, out))
    }
}
