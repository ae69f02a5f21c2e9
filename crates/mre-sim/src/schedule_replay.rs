//! A clairvoyant schedule read back from the `schedule.csv` that `mre-sim bound` writes, and
//! replayed by the closed loop exactly as the bound replays its own answer (the safety clamp
//! of [`Replay`], no fail-safe wrapper, the ideal loop): so one expensive bound serves several
//! figures (`mre-sim peak-figure --bound-schedule FILE`).
//!
//! The file: header `t_s,commanded_a,applied_a`, then one row per control period `j`, at
//! `t_s = j·ts`. Only `commanded_a` is replayed (the clamp makes the applied current again);
//! `applied_a` must be a number too. A file is accepted only for a scenario with the same
//! control period and number of periods; errors name the file, the line (the header is line 1)
//! and the column.

use std::path::Path;

use crate::bound::{self, ConstantBest};
use crate::error::{Error, Result};
use crate::report::Summary;
use crate::scenario::Scenario;
use crate::sim::RunOutput;

/// The header of `schedule.csv`.
pub const HEADER: &str = "t_s,commanded_a,applied_a";

/// The key that names a schedule file in errors.
const KEY: &str = "bound-schedule";

/// A replayed schedule with the constant currents best for each index on the same plant.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The replay's summary (controller `label`)…
    pub summary: Summary,
    /// …and its run.
    pub run: RunOutput,
    /// The constant current best for J1 (sweep 0 to i_max in 0.25 A, as the bound's).
    pub best_j1: ConstantBest,
    /// The constant current best for J2.
    pub best_j2: ConstantBest,
}

/// Reads the commanded currents (A, one per control period of period `ts` s) of a
/// `schedule.csv`; `periods` is the number the scenario needs.
pub fn read_schedule(path: &Path, ts: f64, periods: usize) -> Result<Vec<f64>> {
    let text = std::fs::read(path).map_err(|e| Error::read(path, e))?;
    let text = String::from_utf8(text)
        .map_err(|_| Error::config(KEY, format!("{}: not UTF-8 text", path.display())))?;
    parse_schedule(&text, path, ts, periods)
}

/// As [`read_schedule`], from the file's text; `path` names it in errors.
pub fn parse_schedule(text: &str, path: &Path, ts: f64, periods: usize) -> Result<Vec<f64>> {
    let at = |line: usize, msg: String| {
        Error::config(KEY, format!("{}, line {line}: {msg}", path.display()))
    };
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().trim_end_matches('\r');
    if header != HEADER {
        return Err(at(
            1,
            format!("header `{header}` is not `{HEADER}` (a schedule.csv of `mre-sim bound`)"),
        ));
    }
    let mut commanded = Vec::with_capacity(periods);
    for (j, row) in lines.enumerate() {
        let line = j + 2;
        let row = row.trim_end_matches('\r');
        if row.trim().is_empty() {
            return Err(at(line, "empty line".into()));
        }
        let cells: Vec<&str> = row.split(',').collect();
        if cells.len() != 3 {
            return Err(at(
                line,
                format!("{} cell(s), expected 3 ({HEADER})", cells.len()),
            ));
        }
        let mut v = [0.0; 3];
        for (c, (cell, name)) in cells.iter().zip(HEADER.split(',')).enumerate() {
            v[c] = cell
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    at(
                        line,
                        format!("column {name}: `{cell}` is not a finite number"),
                    )
                })?;
        }
        let want_t = j as f64 * ts;
        if (v[0] - want_t).abs() > 1e-9 * (1.0 + want_t) {
            return Err(at(
                line,
                format!(
                    "column t_s: {} where period {j} of the scenario's control period {ts} s \
                     is at {want_t} s (a schedule of another control period?)",
                    v[0]
                ),
            ));
        }
        if v[1] < 0.0 {
            return Err(at(
                line,
                format!(
                    "column commanded_a: {} A is negative (a current is ≥ 0 A)",
                    v[1]
                ),
            ));
        }
        commanded.push(v[1]);
    }
    if commanded.len() != periods {
        return Err(Error::config(
            KEY,
            format!(
                "{}: {} period(s), the scenario has {periods} (a schedule of another record \
                 or duration?)",
                path.display(),
                commanded.len()
            ),
        ));
    }
    Ok(commanded)
}

/// Refuses a scenario whose loop is not ideal: a clairvoyant schedule is an open-loop
/// schedule of the ideal loop, as the bound computes it.
pub fn check_ideal_loop(sc: &Scenario) -> Result<()> {
    if sc.config().loop_is_ideal() {
        return Ok(());
    }
    Err(Error::config(
        "sensors / coil / faults",
        "a clairvoyant schedule is replayed on the ideal loop, as the bound computes it: \
         turn off sensor imperfections, coil dynamics and faults (a [plant] mismatch is \
         allowed)",
    ))
}

/// Control periods of a run of `sc` (`⌊n / r⌋ + 1`, the bound's [`bound::Plan::periods`]).
pub fn periods_of(sc: &Scenario) -> Result<usize> {
    let sim = &sc.config().sim;
    let ratio = sim.validate()?;
    Ok(crate::sim::plant_steps(sc.duration(), sim)? / ratio + 1)
}

/// Reads the schedule of file `path` for scenario `sc` ([`check_ideal_loop`], then
/// [`read_schedule`] with the scenario's period and number of periods).
pub fn read_for(sc: &Scenario, path: &Path) -> Result<Vec<f64>> {
    check_ideal_loop(sc)?;
    read_schedule(path, sc.config().sim.ts, periods_of(sc)?)
}

/// Replays `commanded` (A, one per control period, as [`read_for`] gives it) on scenario
/// `sc`, named `label` (1–6 floors), as the bound replays its own schedule.
pub fn replay(sc: &Scenario, commanded: Vec<f64>, label: &str) -> Result<Replayed> {
    check_ideal_loop(sc)?;
    match sc.floors() {
        1 => replay_sized::<1>(sc, commanded, label),
        2 => replay_sized::<2>(sc, commanded, label),
        3 => replay_sized::<3>(sc, commanded, label),
        4 => replay_sized::<4>(sc, commanded, label),
        5 => replay_sized::<5>(sc, commanded, label),
        6 => replay_sized::<6>(sc, commanded, label),
        n => Err(Error::config(
            "structure.masses",
            format!("has {n} entries; a structure has 1 to 6 floors"),
        )),
    }
}

fn replay_sized<const N: usize>(
    sc: &Scenario,
    commanded: Vec<f64>,
    label: &str,
) -> Result<Replayed> {
    let plan = bound::plan_of::<N>(sc)?;
    if commanded.len() != plan.periods() {
        return Err(Error::config(
            KEY,
            format!(
                "{} current(s) for the scenario's {} control periods",
                commanded.len(),
                plan.periods()
            ),
        ));
    }
    let (best_j1, best_j2, _) = bound::constant_sweep(&plan)?;
    let (summary, run) = bound::replay_in_loop(sc, &plan, commanded, label)?;
    Ok(Replayed {
        summary,
        run,
        best_j1,
        best_j2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, periods: usize) -> Result<Vec<f64>> {
        parse_schedule(text, Path::new("s.csv"), 0.005, periods)
    }

    #[test]
    fn a_schedule_of_bound_reads_back() {
        let text = "t_s,commanded_a,applied_a\n0,1.5,1.5\n0.005,6,3.2\r\n0.01,0,0\n";
        assert_eq!(parse(text, 3).unwrap(), vec![1.5, 6.0, 0.0]);
    }

    #[test]
    fn bad_schedules_are_refused_with_line_and_column() {
        let h = "t_s,commanded_a,applied_a\n";
        let cases = [
            ("t,i\n0,1\n", 1, "s.csv, line 1: header `t,i`"),
            (&format!("{h}0,1,1\n"), 2, "1 period(s), the scenario has 2"),
            (
                &format!("{h}0,1,1\n0.005,x,1\n"),
                2,
                "line 3: column commanded_a: `x`",
            ),
            (
                &format!("{h}0,1,1\n0.005,nan,1\n"),
                2,
                "line 3: column commanded_a: `nan`",
            ),
            (
                &format!("{h}0,1,1\n0.005,1\n"),
                2,
                "line 3: 2 cell(s), expected 3",
            ),
            (
                &format!("{h}0,1,1\n0.01,1,1\n"),
                2,
                "line 3: column t_s: 0.01 where period 1",
            ),
            (
                &format!("{h}0,-1,0\n"),
                1,
                "line 2: column commanded_a: -1 A is negative",
            ),
            (&format!("{h}0,1,1\n\n"), 1, "line 3: empty line"),
        ];
        for (text, periods, want) in cases {
            let e = parse(text, periods).unwrap_err().to_string();
            assert!(e.contains(want), "{e} (wanted {want})");
            assert!(e.starts_with(KEY), "{e}");
        }
    }
}
