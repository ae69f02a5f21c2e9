//! `suite --bound` (DESIGN §12): the clairvoyant rows of every record and level, and the
//! "gap closed" of every run per index:
//! `(best constant − run) / (best constant − clairvoyant)`, with "best constant" the constant
//! current best for that index and "clairvoyant" the lowest value of that index among the
//! case's clairvoyant schedules (each is a feasible schedule, so the lowest is the tightest
//! known bound). 1 means the run reaches the bound, 0 the best constant, below 0 worse than it.
//!
//! Each bound is cached in a directory under a sha256 of its inputs (the scaled record's
//! samples, the scale, the duration, the whole configuration, the bound settings, the
//! objective, the code version and git commit), so a rerun reads it instead of recomputing.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::bound::{self, BoundSettings, Target};
use crate::error::{Error, Result};
use crate::indices::{best_per_index, ratio, referenced_values, vs_best_per_index, Indices};
use crate::suite::{cases, Case, LoopStats, Role, Row, SuiteResult, SuiteSpec};

/// The clairvoyant rows of a case: configuration label and objective.
pub fn objectives() -> [(&'static str, Target); 3] {
    [
        ("clairvoyant-j1", Target::J1),
        ("clairvoyant-j2", Target::J2),
        ("clairvoyant-mix", Target::Mix { a: 1.0, b: 1.0 }),
    ]
}

/// What `suite --bound` does.
#[derive(Debug, Clone)]
pub struct BoundSuiteSpec {
    /// Settings of every bound (starts, solver budget per start and stage); the target is
    /// set per row from [`objectives`].
    pub settings: BoundSettings,
    /// Cache directory.
    pub cache_dir: PathBuf,
}

/// How many bounds were read from the cache and how many computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CacheCounts {
    /// Read from the cache.
    pub hits: usize,
    /// Computed (and written to the cache).
    pub computed: usize,
}

/// What a row needs of one bound (the cached value).
#[derive(Debug, Clone, PartialEq)]
struct BoundRun {
    j: Indices,
    diverged_at_s: Option<f64>,
    stats: LoopStats,
    wall_time_s: f64,
}

/// The cache key of one bound: sha256 over every input that can change its result.
fn cache_key(case: &Case, settings: &BoundSettings) -> Result<String> {
    let sc = &case.scenario;
    let cfg = serde_json::to_string(sc.config())
        .map_err(|e| Error::config("suite --bound", format!("configuration: {e}")))?;
    let mut bytes = Vec::with_capacity(sc.record().accel.len() * 8 + 1024);
    bytes.extend_from_slice(b"mre-sim bound cache v1\n");
    for part in [
        env!("CARGO_PKG_VERSION"),
        option_env!("MRE_GIT_COMMIT").unwrap_or("unknown (not built from a git checkout)"),
        &format!("{settings:?}"),
        &cfg,
    ] {
        bytes.extend_from_slice(part.as_bytes());
        bytes.push(b'\n');
    }
    for v in [sc.scale(), sc.duration(), sc.record().dt] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    for a in &sc.record().accel {
        bytes.extend_from_slice(&a.to_le_bytes());
    }
    // Written here, not taken from `crate::html`: that module needs the `plots` feature,
    // which the Python module builds without.
    use sha2::{Digest, Sha256};
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

fn to_json(b: &BoundRun) -> serde_json::Value {
    let j = &b.j;
    let st = &b.stats;
    serde_json::json!({
        "indices": [j.peak_accel, j.rms_accel, j.peak_drift, j.peak_stroke, j.rms_stroke,
            j.peak_base_shear, j.peak_current, j.rms_current, j.current_tv, j.coil_energy,
            j.time_outside],
        "diverged": j.diverged,
        "diverged_at_s": b.diverged_at_s,
        "stats": [st.idle_current_a, st.at_limit_fraction, st.rms_force_error_n],
        "counts": [st.inverse_handed_off_steps, st.saturated_low_steps, st.saturated_high_steps],
        "wall_time_s": b.wall_time_s,
    })
}

fn from_json(v: &serde_json::Value) -> Option<BoundRun> {
    let nums = |k: &str| -> Option<Vec<f64>> {
        v.get(k)?
            .as_array()?
            .iter()
            .map(|x| Some(x.as_f64().unwrap_or(f64::NAN)))
            .collect()
    };
    let i = nums("indices")?;
    let s = nums("stats")?;
    let c: Vec<u64> = v
        .get("counts")?
        .as_array()?
        .iter()
        .map(|x| x.as_u64())
        .collect::<Option<_>>()?;
    if i.len() != 11 || s.len() != 3 || c.len() != 3 {
        return None;
    }
    Some(BoundRun {
        j: Indices {
            peak_accel: i[0],
            rms_accel: i[1],
            peak_drift: i[2],
            peak_stroke: i[3],
            rms_stroke: i[4],
            peak_base_shear: i[5],
            peak_current: i[6],
            rms_current: i[7],
            current_tv: i[8],
            coil_energy: i[9],
            time_outside: i[10],
            diverged: v.get("diverged")?.as_bool()?,
        },
        diverged_at_s: v.get("diverged_at_s")?.as_f64(),
        stats: LoopStats {
            idle_current_a: s[0],
            at_limit_fraction: s[1],
            rms_force_error_n: s[2],
            inverse_handed_off_steps: c[0],
            saturated_low_steps: c[1],
            saturated_high_steps: c[2],
        },
        wall_time_s: v.get("wall_time_s")?.as_f64()?,
    })
}

/// One bound, from the cache when its inputs were seen before.
fn bound_cached(
    case: &Case,
    settings: &BoundSettings,
    dir: &Path,
    counts: &[AtomicUsize; 2],
) -> Result<BoundRun> {
    let key = cache_key(case, settings)?;
    let path = dir.join(format!("{key}.json"));
    if let Ok(text) = std::fs::read_to_string(&path) {
        if let Some(b) = serde_json::from_str(&text)
            .ok()
            .as_ref()
            .and_then(from_json)
        {
            counts[0].fetch_add(1, Ordering::Relaxed);
            return Ok(b);
        }
    }
    let res = bound::bound(&case.scenario, settings, None, &mut |_, _| {})?;
    let b = BoundRun {
        j: Indices::of(&res.summary, &res.run.trace),
        diverged_at_s: res.summary.diverged_at_s,
        stats: LoopStats::of(&res.summary),
        wall_time_s: res.wall_time_s,
    };
    // Written whole under a temporary name, then renamed: a reader never sees half a file.
    let tmp = dir.join(format!("{key}.json.tmp-{}", std::process::id()));
    let text = serde_json::to_string_pretty(&to_json(&b))
        .map_err(|e| Error::config("suite --bound", e.to_string()))?;
    std::fs::write(&tmp, text).map_err(|e| Error::write(&tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::write(&path, e))?;
    counts[1].fetch_add(1, Ordering::Relaxed);
    Ok(b)
}

/// Adds the clairvoyant rows to every case of `res` (after the case's rows) and fills every
/// row's gap closed; `progress` is called once per finished bound with the number in all.
pub fn add_bounds(
    base: &crate::config::Config,
    spec: &SuiteSpec,
    bspec: &BoundSuiteSpec,
    res: &mut SuiteResult,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<CacheCounts> {
    let cs = cases(base, &spec.records, &spec.levels_g)?;
    std::fs::create_dir_all(&bspec.cache_dir).map_err(|e| Error::write(&bspec.cache_dir, e))?;
    let objs = objectives();
    let work: Vec<(usize, usize)> = (0..cs.len())
        .flat_map(|c| (0..objs.len()).map(move |o| (c, o)))
        .collect();
    let counts = [AtomicUsize::new(0), AtomicUsize::new(0)];
    let done = AtomicUsize::new(0);
    let runs: Vec<Result<BoundRun>> = work
        .par_iter()
        .map(|&(c, o)| {
            let mut s = bspec.settings.clone();
            s.target = objs[o].1;
            let r = bound_cached(&cs[c], &s, &bspec.cache_dir, &counts).map_err(|e| {
                Error::Compare(format!(
                    "bound {} of {} at {} g: {}",
                    objs[o].0,
                    cs[c].record,
                    cs[c].level_g,
                    crate::error::report(&e)
                ))
            });
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(work.len().max(n));
            r
        })
        .collect();
    let mut runs = runs.into_iter();
    let mut rows = Vec::with_capacity(res.rows.len() + work.len());
    let mut old = std::mem::take(&mut res.rows).into_iter().peekable();
    for case in &cs {
        let mut block: Vec<Row> = Vec::new();
        while let Some(r) = old.next_if(|r| r.record == case.record && r.level_g == case.level_g) {
            block.push(r);
        }
        let swept: Vec<Indices> = block
            .iter()
            .filter(|r| matches!(r.role, Role::Sweep | Role::BestConstant))
            .map(|r| r.j)
            .collect();
        let (Some(fixed), Some(j1_best)) = (
            block
                .iter()
                .find(|r| r.role == Role::FixedBase)
                .map(|r| r.j),
            block
                .iter()
                .find(|r| r.role == Role::BestConstant)
                .map(|r| r.j),
        ) else {
            return Err(Error::Compare(format!(
                "{} at {} g: the suite rows lack the fixed base or the sweep",
                case.record, case.level_g
            )));
        };
        let per_index = best_per_index(&swept);
        let best_current_a = block[0].best_current_a;
        for (label, _) in objs {
            let b = runs.next().expect("one bound per case and objective")?;
            let j = b.j;
            let jv = referenced_values(&j);
            let pv = referenced_values(&j1_best);
            block.push(Row {
                record: case.record.clone(),
                set: case.set,
                level_g: case.level_g,
                scale: case.scenario.scale(),
                configuration: label.to_string(),
                role: Role::Clairvoyant,
                current_a: None,
                diverged_at_s: b.diverged_at_s,
                j,
                stats: b.stats,
                vs_fixed: [
                    ratio(j.peak_accel, fixed.peak_accel),
                    ratio(j.rms_accel, fixed.rms_accel),
                    ratio(j.peak_drift, fixed.peak_drift),
                    ratio(j.peak_base_shear, fixed.peak_base_shear),
                ],
                vs_passive: std::array::from_fn(|n| ratio(jv[n], pv[n])),
                vs_best: vs_best_per_index(&j, &swept, &per_index),
                best_current_a,
                gap_closed: [f64::NAN; 2],
            });
        }
        fill_gap_closed(&mut block, &swept, &per_index);
        rows.extend(block);
    }
    rows.extend(old);
    res.rows = rows;
    Ok(CacheCounts {
        hits: counts[0].load(Ordering::Relaxed),
        computed: counts[1].load(Ordering::Relaxed),
    })
}

/// The gap closed of J1 and J2 for every row of one case's `block` (its clairvoyant rows
/// included): `(best − x) / (best − clairvoyant)`, NaN when the bound does not improve on
/// the best constant.
pub fn fill_gap_closed(block: &mut [Row], swept: &[Indices], per_index: &[usize; 6]) {
    let best = [
        swept[per_index[0]].peak_accel,
        swept[per_index[1]].rms_accel,
    ];
    let clair = |f: &dyn Fn(&Indices) -> f64| {
        block
            .iter()
            .filter(|r| r.role == Role::Clairvoyant && !r.j.diverged)
            .map(|r| f(&r.j))
            .fold(f64::INFINITY, f64::min)
    };
    let bound = [clair(&|j| j.peak_accel), clair(&|j| j.rms_accel)];
    for r in block.iter_mut() {
        let x = [r.j.peak_accel, r.j.rms_accel];
        r.gap_closed = std::array::from_fn(|n| gap_closed(best[n], x[n], bound[n]));
    }
}

/// `(best − x) / (best − bound)`; NaN when `bound` is not below `best`.
pub fn gap_closed(best: f64, x: f64, bound: f64) -> f64 {
    if bound.is_finite() && best - bound > 0.0 {
        (best - x) / (best - bound)
    } else {
        f64::NAN
    }
}

/// The `summary.md` section of the bound: per set and level, the median gap closed of every
/// configuration (empty when the suite has no clairvoyant rows).
pub fn gap_markdown(res: &SuiteResult, levels: &[f64]) -> String {
    use std::fmt::Write as _;
    if !res.rows.iter().any(|r| r.role == Role::Clairvoyant) {
        return String::new();
    }
    let mut s = String::from(
        "\n## Physical limit: gap closed (median over records)\n\n\
         Gap closed = (best constant − configuration) / (best constant − clairvoyant), per index: \
         J1 against the J1-best constant and the lowest J1 of the case's clairvoyant schedules, \
         J2 likewise. 1 reaches the bound, 0 the best constant.\n",
    );
    for set in [
        crate::catalogue::RecordSet::HeldOut,
        crate::catalogue::RecordSet::Tuning,
    ] {
        for &level in levels {
            let rows: Vec<&Row> = res
                .rows
                .iter()
                .filter(|r| r.set == set && r.level_g == level && r.role != Role::Sweep)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let _ = writeln!(
                s,
                "\n### {} records, PGA {level} g\n\n| configuration | J1/J1-best median | J2/J2-best median | J1 gap closed median | J2 gap closed median |\n|---|---|---|---|---|",
                set.label()
            );
            let mut names: Vec<String> = Vec::new();
            for r in &rows {
                let n = if r.role == Role::BestConstant {
                    crate::suite::BEST_J1_LABEL.to_string()
                } else {
                    r.configuration.clone()
                };
                if !names.contains(&n) {
                    names.push(n);
                }
            }
            for n in names {
                let sel: Vec<&&Row> = rows
                    .iter()
                    .filter(|r| {
                        (r.role == Role::BestConstant && n == crate::suite::BEST_J1_LABEL)
                            || (r.role != Role::BestConstant && r.configuration == n)
                    })
                    .collect();
                let med = |f: &dyn Fn(&Row) -> f64| {
                    crate::indices::median(&sel.iter().map(|r| f(r)).collect::<Vec<_>>())
                };
                let _ = writeln!(
                    s,
                    "| {n} | {} | {} | {} | {} |",
                    crate::indices::md_num(med(&|r| r.vs_best[0]), 3),
                    crate::indices::md_num(med(&|r| r.vs_best[1]), 3),
                    crate::indices::md_num(med(&|r| r.gap_closed[0]), 3),
                    crate::indices::md_num(med(&|r| r.gap_closed[1]), 3),
                );
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_closed_is_one_at_the_bound_and_zero_at_the_best_constant() {
        assert_eq!(gap_closed(2.0, 2.0, 1.0), 0.0);
        assert_eq!(gap_closed(2.0, 1.0, 1.0), 1.0);
        assert_eq!(gap_closed(2.0, 1.5, 1.0), 0.5);
        assert_eq!(gap_closed(2.0, 3.0, 1.0), -1.0);
        assert!(gap_closed(2.0, 1.5, 2.0).is_nan());
        assert!(gap_closed(2.0, 1.5, f64::INFINITY).is_nan());
    }

    #[test]
    fn the_cache_value_round_trips() {
        let b = BoundRun {
            j: Indices {
                peak_accel: 1.5,
                rms_accel: 0.25,
                diverged: false,
                coil_energy: 12.0,
                ..Default::default()
            },
            diverged_at_s: None,
            stats: LoopStats {
                idle_current_a: 0.1,
                at_limit_fraction: 0.2,
                rms_force_error_n: f64::NAN,
                inverse_handed_off_steps: 3,
                saturated_low_steps: 4,
                saturated_high_steps: 5,
            },
            wall_time_s: 1.0,
        };
        let back = from_json(&serde_json::from_str(&to_json(&b).to_string()).unwrap()).unwrap();
        assert_eq!(back.j, b.j);
        assert_eq!(back.stats.saturated_high_steps, 5);
        assert!(back.stats.rms_force_error_n.is_nan());
    }
}
