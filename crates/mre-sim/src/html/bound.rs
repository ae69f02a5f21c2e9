//! The `bound` page (DESIGN §12, §15): what was run, the bound's J1/J2 against the constant
//! current best *for each index*, every start with its stop reason, the convergence of the
//! start kept (objective and projected-gradient norm per gradient evaluation), the schedule
//! (commanded vs applied current, strong-motion window and whole record), the floor
//! accelerations against the best constant currents and the fixed base, and the floor
//! response spectra.
//!
//! The tables are written as CSV first (`bound.csv`, `starts.csv`) and read back, so the
//! page's cells are the files' cells (the browser check compares them).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::bound::{BoundResult, BoundSettings, StopReason, Target};
use crate::compare::Entry;
use crate::error::{Error, Result};
use crate::floor_spectrum::{default_floor_spectra, write_csv};
use crate::plots::{Panel, Series};
use crate::scenario::Scenario;

use super::figures::{
    envelope, floor_spectra_figure, strong_motion_window, window_of, ENVELOPE_BUCKET_S,
};
use super::jobs::{run_warnings, spectra_peaks_table, write_page};
use super::{Block, Figure, Page, Provenance, Section, Table};

/// The per-index table's file: the schedule and the two best constants, J1, J2 and ratios.
pub const INDICES_CSV: &str = "bound.csv";
/// The starts' table's file: one row per start.
pub const STARTS_CSV: &str = "starts.csv";

/// A stop reason as the tables write it (`converged`, `iterations`, `time`, …).
pub fn stop_label(s: StopReason) -> String {
    format!("{s:?}").to_lowercase()
}

/// `bound.csv`: the clairvoyant schedule, the J1-best and the J2-best constant current, each
/// with J1 and J2 (m/s²) and both over the best constant *for that index* (–).
pub fn indices_csv(res: &BoundResult) -> String {
    let mut s = String::from(
        "configuration,current_a,j1_mps2,j2_mps2,j1_vs_j1_best_constant,j2_vs_j2_best_constant\n",
    );
    let (b1, b2) = (&res.best_j1, &res.best_j2);
    let mut row = |name: &str, cur: &str, j1: f64, j2: f64| {
        let _ = writeln!(
            s,
            "{name},{cur},{j1:.6},{j2:.6},{:.6},{:.6}",
            j1 / b1.j1,
            j2 / b2.j2
        );
    };
    row(
        &format!("clairvoyant-{}", res.target.name()),
        "schedule",
        res.j1(),
        res.j2(),
    );
    row(
        "j1-best-constant",
        &format!("{:.2}", b1.current_a),
        b1.j1,
        b1.j2,
    );
    row(
        "j2-best-constant",
        &format!("{:.2}", b2.current_a),
        b2.j1,
        b2.j2,
    );
    s
}

/// `starts.csv`: every start, its true objective at the start and reached, J1, J2 (m/s²),
/// iterations, forward simulations, the last projected-gradient norm (A), the stop reason,
/// wall time (s) and whether it is the start kept.
pub fn starts_csv(res: &BoundResult) -> String {
    let mut s = String::from(
        "start,objective_start,objective,j1_mps2,j2_mps2,iterations,simulations,\
         projected_gradient_norm_a,stop,wall_time_s,kept\n",
    );
    for (i, r) in res.starts.iter().enumerate() {
        let _ = writeln!(
            s,
            "{},{:.6},{:.6},{:.6},{:.6},{},{},{:.3e},{},{:.2},{}",
            r.start,
            r.objective_start,
            r.objective,
            r.j1,
            r.j2,
            r.iterations,
            r.simulations,
            r.pg_norm,
            stop_label(r.stop),
            r.wall_time_s,
            i == res.best_start
        );
    }
    s
}

/// The settings of the bound as `key = value` lines (TOML-like, for the page).
fn settings_text(settings: &BoundSettings) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "objective = \"{}\"", settings.target.name());
    if let Target::Mix { a, b } = settings.target {
        let _ = writeln!(s, "weights = [{a}, {b}]  # a·J2/J2_best + b·J1/J1_best");
    }
    let _ = writeln!(s, "rate_penalty = {}", settings.rate_penalty);
    let starts: Vec<String> = settings.starts.iter().map(|x| format!("\"{x}\"")).collect();
    let _ = writeln!(s, "starts = [{}]", starts.join(", "));
    let _ = writeln!(
        s,
        "max_iter = {}  # per start and stage",
        settings.solver.max_iter
    );
    let _ = writeln!(
        s,
        "max_time_s = {}  # per start and stage",
        settings.solver.max_time.as_secs_f64()
    );
    let _ = writeln!(s, "pg_tol_a = {:e}", settings.solver.pg_tol);
    let _ = writeln!(
        s,
        "coarse_blocks = {:?}  # periods per block, levels of the first stage",
        settings.coarse_blocks
    );
    let _ = writeln!(s, "lbfgs_memory = {}", settings.solver.lbfgs_memory);
    if settings.target.uses_j1() {
        let _ = writeln!(
            s,
            "j1_scales = {:?}  # stages, fractions of the J1-best constant's J1",
            settings.j1_scales
        );
    }
    let _ = writeln!(s, "j2_sharpness = {}", settings.j2_sharpness);
    s
}

/// The convergence of every start: smoothed objective and projected-gradient norm against
/// the gradient evaluation (the norm on a log axis), one line a start. `None` without
/// history.
pub fn convergence_figure(res: &BoundResult) -> Result<Option<Figure>> {
    struct Line {
        label: String,
        x: Vec<f64>,
        obj: Vec<f64>,
        pg: Vec<f64>,
    }
    let lines: Vec<Line> = res
        .starts
        .iter()
        .zip(&res.histories)
        .enumerate()
        .filter(|(_, (_, h))| !h.is_empty())
        .map(|(i, (r, h))| Line {
            label: if i == res.best_start {
                format!("{} (kept)", r.start)
            } else {
                r.start.clone()
            },
            x: h.iter().map(|e| e.iteration as f64).collect(),
            obj: h.iter().map(|e| e.objective).collect(),
            pg: h.iter().map(|e| e.pg_norm).collect(),
        })
        .collect();
    let drawable = |v: &[f64]| v.iter().any(|y| y.is_finite() && *y > 0.0);
    if !lines.iter().any(|l| drawable(&l.obj)) || !lines.iter().any(|l| drawable(&l.pg)) {
        return Ok(None);
    }
    let kept = &res.starts[res.best_start].start;
    let unit = match res.target {
        Target::Mix { .. } => "(–)".to_string(),
        _ => "(m/s²)".to_string(),
    };
    let series = |y: fn(&Line) -> &[f64]| -> Vec<Series<'_>> {
        lines
            .iter()
            .map(|l| Series {
                label: &l.label,
                x: &l.x,
                y: y(l),
            })
            .collect()
    };
    let panels = vec![
        Panel {
            title: "every start: smoothed objective".into(),
            x_label: "gradient evaluation".into(),
            y_label: format!("objective {unit}"),
            series: series(|l| &l.obj),
            log_x: false,
            log_y: false,
        },
        Panel {
            title: "every start: projected-gradient norm ‖P(u − ∇J) − u‖∞".into(),
            x_label: "gradient evaluation".into(),
            y_label: "projected gradient (A)".into(),
            series: series(|l| &l.pg),
            log_x: false,
            log_y: true,
        },
    ];
    let evaluations: usize = res.histories.iter().map(Vec::len).sum();
    Ok(Some(Figure::from_panels(
        "convergence",
        &format!(
            "Convergence of clairvoyant-{}: {} start(s), {evaluations} gradient evaluations in \
             all (start kept: {kept})",
            res.target.name(),
            lines.len(),
        ),
        "The objective as minimised (smoothed; J1 stages numbered on) and the projected-gradient \
         norm at each gradient evaluation of every start (convergence.csv, one `start` a block).",
        &panels,
        2,
    )?))
}

/// The schedule: commanded and applied current (after the safety clamp) in the strong-motion
/// window, and over the whole record as min/mean/max envelopes.
pub fn schedule_figure(res: &BoundResult) -> Result<Option<Figure>> {
    let k = res.commanded.len().min(res.applied.len());
    if k == 0 {
        return Ok(None);
    }
    let t: Vec<f64> = (0..k).map(|j| j as f64 * res.ts).collect();
    let (i0, i1) = strong_motion_window(&res.run.trace);
    let tr = &res.run.trace.t;
    let (w0, w1) = match (tr.get(i0), tr.get(i1.saturating_sub(1))) {
        (Some(a), Some(b)) if i1 > i0 + 1 => (*a, *b),
        _ => (0.0, t[k - 1]),
    };
    let j0 = t.partition_point(|x| *x < w0);
    let j1 = t.partition_point(|x| *x <= w1).max(j0 + 1).min(k);
    let (ce_t, _, ce_mean, _) = envelope(&t, &res.commanded[..k], ENVELOPE_BUCKET_S);
    let (ae_t, ae_lo, ae_mean, ae_hi) = envelope(&t, &res.applied[..k], ENVELOPE_BUCKET_S);
    let mut panels = vec![Panel {
        title: format!("strongest motion, t = {w0:.1}–{w1:.1} s: one current per period"),
        x_label: "t (s)".into(),
        y_label: "I (A)".into(),
        series: vec![
            Series {
                label: "commanded",
                x: &t[j0..j1],
                y: &res.commanded[j0..j1],
            },
            Series {
                label: "applied (after the clamp)",
                x: &t[j0..j1],
                y: &res.applied[j0..j1],
            },
        ],
        log_x: false,
        log_y: false,
    }];
    if !ae_t.is_empty() && !ce_t.is_empty() {
        panels.push(Panel {
            title: format!("whole record, {ENVELOPE_BUCKET_S} s envelope"),
            x_label: "t (s)".into(),
            y_label: "I (A)".into(),
            series: vec![
                Series {
                    label: "applied max",
                    x: &ae_t,
                    y: &ae_hi,
                },
                Series {
                    label: "applied mean",
                    x: &ae_t,
                    y: &ae_mean,
                },
                Series {
                    label: "applied min",
                    x: &ae_t,
                    y: &ae_lo,
                },
                Series {
                    label: "commanded mean",
                    x: &ce_t,
                    y: &ce_mean,
                },
            ],
            log_x: false,
            log_y: false,
        });
    }
    Ok(Some(Figure::from_panels(
        "schedule",
        &format!(
            "Clairvoyant-{} schedule on {} ×{:.2} ({k} periods of {} s)",
            res.target.name(),
            res.summary.record,
            res.summary.scale,
            res.ts
        ),
        "Left: the current commanded by the schedule and the current the safety clamp lets \
         through, period by period, around the peak ground acceleration (where the two agree \
         only the applied line shows). Right: the whole \
         record as min, mean and max over buckets (schedule.csv holds every period).",
        &panels,
        2,
    )?))
}

/// The floor accelerations of the schedule against the best constant currents and the fixed
/// base in the strong-motion window, one panel per floor (top first).
fn floor_acceleration_figure(entries: &[&Entry], title: &str) -> Result<Option<Figure>> {
    let Some(w) = window_of(entries) else {
        return Ok(None);
    };
    let (i0, i1, t0, t1, n) = (w.i0, w.i1, w.t0, w.t1, w.n);
    let labels = w.labels;
    let cols: Vec<(Vec<f64>, Vec<Vec<f64>>)> = entries
        .iter()
        .map(|e| {
            let tr = &e.output.trace;
            let (a, b) = (i0.min(tr.len()), i1.min(tr.len()));
            let floors = (0..n)
                .map(|f| tr.a_floor(f).skip(a).take(b - a).collect())
                .collect();
            (tr.t[a..b].to_vec(), floors)
        })
        .collect();
    let panels: Vec<Panel> = (0..n)
        .rev()
        .map(|f| Panel {
            title: format!("floor {}: absolute acceleration", f + 1),
            x_label: "t (s)".into(),
            y_label: format!("a{} (m/s²)", f + 1),
            series: cols
                .iter()
                .zip(&labels)
                .filter(|((t, _), _)| !t.is_empty())
                .map(|((t, fl), l)| Series {
                    label: l.as_str(),
                    x: t,
                    y: &fl[f],
                })
                .collect(),
            log_x: false,
            log_y: false,
        })
        .collect();
    Ok(Some(Figure::from_panels(
        "floor-acceleration",
        &format!("Floor accelerations, t = {t0:.1}–{t1:.1} s: {title}"),
        &format!(
            "The schedule replayed by the closed loop against the constant currents best for J1 \
             and for J2 (passive) and the fixed base; {}.",
            labels.join(", ")
        ),
        &panels,
        2.min(n),
    )?))
}

/// The run of the passive isolator at `current_a` on the scenario's record, labelled as
/// `compare` labels it (`passive-2.00A`).
fn passive_entry(sc: &Scenario, current_a: f64) -> Result<Entry> {
    let mut cfg = sc.config().clone();
    cfg.controllers.passive.current_a = current_a;
    let (summary, output) = Scenario::new(cfg)?.run("passive")?;
    Ok(Entry {
        label: format!("passive-{current_a:.2}A"),
        summary,
        output,
    })
}

/// The `bound` page: writes `bound.csv`, `starts.csv`, `floor_spectra.csv` and
/// `report.html` into `dir` (which holds the bound's other files); returns the page's path.
pub fn bound_report(
    dir: &Path,
    sc: &Scenario,
    settings: &BoundSettings,
    res: &BoundResult,
) -> Result<PathBuf> {
    if res.starts.is_empty() || res.best_start >= res.starts.len() {
        return Err(Error::Input("bound report: the bound ran no start".into()));
    }
    let cfg = sc.config();
    let write = |name: &str, text: String| -> Result<()> {
        crate::atomic::write_text(&dir.join(name), &text)
    };
    write(INDICES_CSV, indices_csv(res))?;
    write(STARTS_CSV, starts_csv(res))?;
    let label = format!("clairvoyant-{}", res.target.name());
    let title = format!(
        "{label} on {} ×{:.2}",
        res.summary.record, res.summary.scale
    );
    let mut page = Page::new(
        &format!("bound: {title}"),
        "bound",
        Provenance::new(cfg, std::slice::from_ref(&cfg.record.name)),
    );
    let me = Entry {
        label: label.clone(),
        summary: res.summary.clone(),
        output: res.run.clone(),
    };
    // References: the fixed base and the best constant for each index (one run if the same).
    let fixed = {
        let (summary, output) = sc.run(mre_control::registry::FIXED_BASE)?;
        Entry {
            label: mre_control::registry::FIXED_BASE.into(),
            summary,
            output,
        }
    };
    let mut constants = vec![passive_entry(sc, res.best_j2.current_a)?];
    if res.best_j1.current_a != res.best_j2.current_a {
        constants.push(passive_entry(sc, res.best_j1.current_a)?);
    }
    page.warnings = run_warnings(&[&me]);
    for r in &res.starts {
        match r.stop {
            StopReason::Failed => page.warnings.push(format!(
                "start {}: the solver failed numerically (its best point so far stands)",
                r.start
            )),
            StopReason::Interrupted => page.warnings.push(format!(
                "start {}: interrupted (Ctrl-C); later starts were not run",
                r.start
            )),
            _ => {}
        }
        if !r.objective.is_finite() {
            page.warnings.push(format!(
                "start {}: its schedule's run DIVERGED (objective {})",
                r.start, r.objective
            ));
        }
    }
    let (r1, r2) = (res.j1() / res.best_j1.j1, res.j2() / res.best_j2.j2);
    page.sections.push(Section::new(
        "Bound against the best constant currents",
        vec![
            Block::Text(format!(
                "The clairvoyant schedule minimising {} reaches J1 = {:.4} m/s² ({r1:.3} × the \
                 J1-best constant {:.2} A) and J2 = {:.4} m/s² ({r2:.3} × the J2-best constant \
                 {:.2} A). Each index is judged against the constant current best for that \
                 index (sweep 0 to i_max in 0.25 A). The cells are those of {INDICES_CSV}.",
                res.target.name().to_uppercase(),
                res.j1(),
                res.best_j1.current_a,
                res.j2(),
                res.best_j2.current_a,
            )),
            Block::Table(Table::from_csv_path(
                &dir.join(INDICES_CSV),
                &format!("{INDICES_CSV}: J1 peak and J2 RMS floor acceleration (m/s²)"),
            )?),
        ],
    ));
    let mut conv = vec![
        Block::Text(format!(
            "Every start, its true objective where it began and where it ended, and why its \
             last stage stopped; the start kept is marked `true` in `kept` ({}). The cells \
             are those of {STARTS_CSV}.",
            res.starts[res.best_start].start
        )),
        Block::Table(Table::from_csv_path(
            &dir.join(STARTS_CSV),
            &format!("{STARTS_CSV}: every start"),
        )?),
    ];
    if let Some(f) = convergence_figure(res)? {
        conv.push(Block::Figure(f));
    }
    page.sections
        .push(Section::new("Starts and convergence", conv));
    let mut sched = Vec::new();
    if let Some(f) = schedule_figure(res)? {
        sched.push(Block::Figure(f));
    }
    page.sections.push(Section::new("Schedule", sched));
    let mut refs: Vec<&Entry> = vec![&fixed];
    refs.extend(constants.iter());
    refs.push(&me);
    let mut acc = Vec::new();
    if let Some(f) = floor_acceleration_figure(&refs, &title)? {
        acc.push(Block::Figure(f));
    }
    let spectra: Vec<_> = refs
        .iter()
        .map(|e| Ok((e.label.clone(), default_floor_spectra(&e.output.trace)?)))
        .collect::<Result<_>>()?;
    if let Some((_, s)) = spectra.last() {
        write_csv(&dir.join("floor_spectra.csv"), s)?;
    }
    if let Some(f) = floor_spectra_figure(&spectra, &title)? {
        acc.push(Block::Figure(f));
    }
    acc.push(Block::Table(spectra_peaks_table(&spectra)?));
    acc.push(Block::Code(res.summary.table()));
    page.sections
        .push(Section::new("Floor accelerations of the schedule", acc));
    page.sections.push(Section::new(
        "Bound settings",
        vec![Block::Code(settings_text(settings))],
    ));
    page.sections.push(Section::new(
        "Files",
        vec![Block::List(vec![
            "summary.json, timeseries.csv: the schedule replayed by the closed loop".into(),
            "schedule.csv: commanded and applied current per period (A)".into(),
            "convergence.csv: objective and projected-gradient norm per evaluation, every start"
                .into(),
            format!("{INDICES_CSV}, {STARTS_CSV}, bound.json: the tables above"),
            "floor_spectra.csv: the schedule's floor response spectra (5 % damping)".into(),
        ])],
    ));
    write_page(dir, &page)
}
