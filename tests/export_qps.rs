//! `mre-sim export-qps`: every line parses, has the documented keys and shapes, `A` is the
//! documented `[I; D]`, and both stored solutions satisfy the KKT conditions (checked by
//! `mre_control::mpc::kkt`, written apart from both solvers) and agree on the objective.

use mre_control::mpc::kkt;
use mre_control::mpc::MpcSettings;
use mre_tests::{run_cli, tmp};
use serde_json::Value;

fn vector(v: &Value, key: &str, len: usize, line: usize) -> Vec<f64> {
    let a = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("line {line}: `{key}` is not a list"));
    assert_eq!(a.len(), len, "line {line}: `{key}` has {} entries", a.len());
    a.iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("line {line}: `{key}` has a non-number"))
        })
        .collect()
}

fn matrix(v: &Value, key: &str, rows: usize, cols: usize, line: usize) -> Vec<f64> {
    let a = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("line {line}: `{key}` is not a list of rows"));
    assert_eq!(a.len(), rows, "line {line}: `{key}` has {} rows", a.len());
    let mut out = Vec::with_capacity(rows * cols);
    for (i, r) in a.iter().enumerate() {
        let r = r
            .as_array()
            .unwrap_or_else(|| panic!("line {line}: `{key}` row {i} is not a list"));
        assert_eq!(
            r.len(),
            cols,
            "line {line}: `{key}` row {i} has {} entries",
            r.len()
        );
        out.extend(r.iter().map(|x| x.as_f64().expect("number")));
    }
    out
}

fn objective(h: &[f64], g: &[f64], u: &[f64]) -> f64 {
    let n = g.len();
    (0..n)
        .map(|i| u[i] * (0.5 * (0..n).map(|j| h[i * n + j] * u[j]).sum::<f64>() + g[i]))
        .sum()
}

#[test]
fn export_qps_lines_are_valid_and_optimal() {
    let dir = tmp("export-qps");
    let file = dir.join("qps.jsonl");
    let f = file.to_str().unwrap();
    run_cli(&[
        "export-qps",
        "--out",
        f,
        "--horizon",
        "10",
        "--duration",
        "4",
    ])
    .unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let s = MpcSettings::default();
    let (n, m) = (10usize, 19usize);
    let mut count = 0;
    let mut last_k = None;
    let mut active_rows = 0;
    let mut hard_active = 0;
    for (i, l) in text.lines().enumerate() {
        let line = i + 1;
        let v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("line {line}: {e}"));
        assert_eq!(v["n"].as_u64(), Some(n as u64), "line {line}: n");
        let k = v["k"].as_u64().expect("k") as usize;
        assert!(
            last_k.is_none_or(|p| k > p),
            "line {line}: steps out of order"
        );
        last_k = Some(k);
        let t = v["t"].as_f64().expect("t");
        assert!(
            (t - k as f64 * 5e-3).abs() < 1e-9,
            "line {line}: t = {t} for k = {k}"
        );
        let h = matrix(&v, "H", n, n, line);
        let a = matrix(&v, "A", m, n, line);
        let g = vector(&v, "g", n, line);
        let (lb, ub) = (vector(&v, "lb", m, line), vector(&v, "ub", m, line));
        // A = [I_N; D]: box rows, then u_j − u_{j−1}.
        for r in 0..m {
            for c in 0..n {
                let want = if r < n {
                    f64::from(u8::from(r == c))
                } else if c == r - n + 1 {
                    1.0
                } else if c == r - n {
                    -1.0
                } else {
                    0.0
                };
                assert_eq!(a[r * n + c], want, "line {line}: A[{r}][{c}]");
            }
        }
        for r in 0..n {
            for c in 0..n {
                assert!(
                    (h[r * n + c] - h[c * n + r]).abs() <= 1e-12 * h[r * n + r].abs(),
                    "line {line}: H not symmetric"
                );
            }
        }
        for r in 0..m {
            assert!(lb[r] <= ub[r], "line {line}: row {r} has lb > ub");
        }
        // Tolerances on the problem's own scales (Clarabel's are relative to them): moves
        // u_max, objective u_max²·max H_ii, gradient u_max·max H_ii. The fixed-size solver is
        // exact to rounding: every KKT condition, tight. Clarabel runs at the loop's
        // tolerance: an interior point leaves multipliers of order μ/slack on rows it does not
        // touch (narrow semi-active bands), so for it the sign condition is judged through
        // complementarity (multiplier × distance, objective units), which bounds the gap.
        let hmax = (0..n).map(|i| h[i * n + i]).fold(0.0, f64::max);
        let (obj_scale, grad) = (s.u_max * s.u_max * hmax, s.u_max * hmax);
        let mut objs = Vec::new();
        for b in ["clarabel", "fixed"] {
            let u = vector(&v, &format!("u_{b}"), n, line);
            let y = vector(&v, &format!("y_{b}"), m, line);
            let st = v[format!("status_{b}")].as_str().expect("status");
            assert!(
                st == "Solved" || st == "AlmostSolved",
                "line {line}: {b} {st}"
            );
            let r = kkt::check(&h, &g, &a, &lb, &ub, &u, &y, 1e-5 * s.u_max).expect("sizes");
            // Clarabel stops on a duality gap relative to the objective itself where that
            // exceeds the problem's scale (the hard stretch, beyond the envelope).
            let gap_scale = obj_scale.max(objective(&h, &g, &u).abs());
            let ok = if b == "fixed" {
                r.holds(1e-9, 1e-9 * grad, 1e-9 * s.u_max, 1e-9 * obj_scale)
            } else {
                r.stationarity <= 1e-6 * r.scale + 1e-9 * grad
                    && r.primal <= 1e-6 * s.u_max
                    && r.complementarity <= 1e-6 * gap_scale
            };
            assert!(ok, "line {line}: {b} fails KKT: {r:?}");
            let active = y.iter().filter(|y| y.abs() > 0.0).count();
            active_rows += active;
            if t >= 2.0 {
                hard_active += active;
            }
            objs.push(objective(&h, &g, &u));
        }
        // Both are optimal for the same strictly convex QP: the same objective, to Clarabel's
        // relative gap (1e-6 of the objective itself where it exceeds the problem's scale, as
        // on the hard stretch, where the state beyond the envelope makes g large).
        let obj_tol = 1e-6 * obj_scale.max(objs[0].abs()).max(objs[1].abs());
        assert!(
            (objs[0] - objs[1]).abs() <= obj_tol,
            "line {line}: objectives {} vs {}",
            objs[0],
            objs[1]
        );
        let u0 = (
            vector(&v, "u_clarabel", n, line)[0],
            vector(&v, "u_fixed", n, line)[0],
        );
        assert!(
            (u0.0 - u0.1).abs() <= 1e-3 * s.u_max,
            "line {line}: first moves {u0:?}"
        );
        count += 1;
    }
    // 4 s at 5 ms: 801 control steps, through the strongest shaking of the record (2–4 s,
    // stroke beyond the 5 mm envelope, the band pinning u₀); none may be missing.
    assert_eq!(count, 801, "lines written");
    // The record must exercise the constraints, or the KKT check above proves little.
    assert!(active_rows > 0, "no constraint was ever active");
    assert!(
        hard_active > 0,
        "no constraint active on the hard stretch (t >= 2 s)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_qps_rejects_bad_options() {
    let dir = tmp("export-qps-bad");
    let f = dir.join("q.jsonl");
    let f = f.to_str().unwrap();
    let e = run_cli(&[
        "export-qps",
        "--out",
        f,
        "--horizon",
        "7",
        "--duration",
        "0.1",
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("horizon"), "{e}");
    let e = run_cli(&["export-qps", "--out", f, "--duration=-1"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("duration"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
