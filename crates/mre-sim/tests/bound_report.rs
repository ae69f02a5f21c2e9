//! The bound's `report.html` (DESIGN §12, §15): its tables hold the cells of `bound.csv` and
//! `starts.csv`, those files hold the bound's own numbers, every figure is inline SVG with
//! drawn lines, `floor_spectra.csv` is the spectrum of the replayed run, and nothing is
//! fetched or scripted.

use std::time::Duration;

use mre_sim::bound::{self, BoundSettings, SolverSettings, Target};
use mre_sim::config::Config;
use mre_sim::floor_spectrum::{default_floor_spectra, write_csv};
use mre_sim::html::bound::{bound_report, stop_label, INDICES_CSV, STARTS_CSV};
use mre_sim::scenario::Scenario;

fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

/// The cells of the `<table data-csv="file">` in `html`, header then rows, in order.
fn table_cells(html: &str, file: &str) -> Vec<Vec<String>> {
    let start = html
        .find(&format!("data-csv=\"{file}\""))
        .unwrap_or_else(|| panic!("no table of {file}"));
    let end = start + html[start..].find("</table>").unwrap();
    let t = &html[start..end];
    let mut rows = Vec::new();
    for tr in t.split("<tr").skip(1) {
        let tr = &tr[..tr.find("</tr>").unwrap_or(tr.len())];
        let mut cells = Vec::new();
        let mut rest = tr;
        // Cells open with `<th` or `<td` followed by `>` or attributes (not `<thead`).
        while let Some(i) = rest.find("<t") {
            let after = &rest[i + 3..];
            let is_cell = matches!(&rest[i + 2..i + 3], "h" | "d")
                && (after.starts_with('>') || after.starts_with(' '));
            if is_cell {
                let open = i + 3 + after.find('>').unwrap() + 1;
                let close = open + rest[open..].find("</t").unwrap();
                cells.push(rest[open..close].to_string());
                rest = &rest[close..];
            } else {
                rest = &rest[i + 2..];
            }
        }
        rows.push(cells);
    }
    rows
}

#[test]
fn bound_report_holds_the_bounds_numbers_and_figures() {
    let mut cfg = Config::default();
    cfg.record.scale = 2.0;
    cfg.record.duration = Some(3.0);
    let sc = Scenario::new(cfg).unwrap();
    let settings = BoundSettings {
        target: Target::J2,
        starts: vec![bound::BEST_CONSTANT.into(), "sliding-mode".into()],
        solver: SolverSettings {
            max_iter: 25,
            max_time: Duration::from_secs(60),
            ..Default::default()
        },
        ..Default::default()
    };
    let res = bound::bound(&sc, &settings, None, &mut |_, _| {}).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("bound_report");
    std::fs::create_dir_all(&dir).unwrap();
    let page = bound_report(&dir, &sc, &settings, &res).unwrap();
    let html = std::fs::read_to_string(&page).unwrap();

    // bound.csv: the bound's J1/J2, each over the constant best for that index.
    let indices = csv_rows(&std::fs::read_to_string(dir.join(INDICES_CSV)).unwrap());
    assert_eq!(indices.len(), 4, "header + schedule + two constants");
    let num = |r: usize, c: usize| indices[r][c].parse::<f64>().unwrap();
    assert_eq!(indices[1][0], "clairvoyant-j2");
    assert!((num(1, 2) - res.j1()).abs() < 1e-6 && (num(1, 3) - res.j2()).abs() < 1e-6);
    assert!((num(1, 5) - res.j2() / res.best_j2.j2).abs() < 1e-6);
    assert!((num(2, 4) - 1.0).abs() < 1e-12 && (num(3, 5) - 1.0).abs() < 1e-12);
    // The J2 bound starts at the J2-best constant and keeps its best point: never above it.
    assert!(num(1, 5) <= 1.0 + 1e-9, "J2 ratio {}", num(1, 5));
    assert!((num(3, 1) - res.best_j2.current_a).abs() < 1e-9);

    // starts.csv: one row per start, the kept one marked, its stop reason named.
    let starts = csv_rows(&std::fs::read_to_string(dir.join(STARTS_CSV)).unwrap());
    assert_eq!(starts.len(), 1 + res.starts.len());
    for (row, r) in starts[1..].iter().zip(&res.starts) {
        assert_eq!(row[0], r.start);
        assert_eq!(row[8], stop_label(r.stop));
        assert!(
            ["converged", "iterations", "time", "interrupted", "failed"].contains(&row[8].as_str())
        );
        assert_eq!(row[5].parse::<usize>().unwrap(), r.iterations);
    }
    let kept: Vec<bool> = starts[1..].iter().map(|r| r[10] == "true").collect();
    assert_eq!(kept.iter().filter(|k| **k).count(), 1);
    assert!(kept[res.best_start]);

    // The page's tables are the files' cells, header and rows.
    assert_eq!(table_cells(&html, INDICES_CSV), indices);
    assert_eq!(table_cells(&html, STARTS_CSV), starts);

    // Figures: inline SVG with lines, the four the page promises.
    for name in [
        "convergence",
        "schedule",
        "floor-acceleration",
        "floor-spectra",
    ] {
        let at = html
            .find(&format!("data-figure=\"{name}\""))
            .unwrap_or_else(|| panic!("no figure {name}"));
        let fig = &html[at..at + html[at..].find("</figure>").unwrap()];
        assert!(fig.contains("<svg"), "{name}: not inline SVG");
        assert!(
            fig.matches("<polyline").count() + fig.matches("<path").count() >= 2,
            "{name}: nothing drawn"
        );
    }
    assert!(html.contains("every start"));
    // The convergence figure draws every start, and each start's history is kept.
    assert_eq!(res.histories.len(), res.starts.len());
    assert!(res.histories.iter().all(|h| !h.is_empty()));
    // Evaluations are numbered on over a start's levels and stages, never backwards.
    for h in &res.histories {
        assert!(h.windows(2).all(|w| w[1].iteration > w[0].iteration));
    }
    let at = html.find("data-figure=\"convergence\"").unwrap();
    let fig = &html[at..at + html[at..].find("</figure>").unwrap()];
    for r in &res.starts {
        assert!(
            fig.contains(&r.start),
            "convergence figure without start {}",
            r.start
        );
    }
    assert!(
        fig.matches("<polyline").count() + fig.matches("<path").count() >= 2 * res.starts.len()
    );
    // The settings section records every solver setting.
    for key in [
        "coarse_blocks = [16, 4, 1]",
        "lbfgs_memory = 30",
        "max_iter = 25",
        "rate_penalty = 0",
        "pg_tol_a = ",
    ] {
        assert!(html.contains(key), "settings without {key}");
    }
    assert!(!html.contains("<script") && !html.contains("src=\"http"));

    // floor_spectra.csv is the spectrum of the replayed schedule's run.
    let s = default_floor_spectra(&res.run.trace).unwrap();
    let again = dir.join("again.csv");
    write_csv(&again, &s).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("floor_spectra.csv")).unwrap(),
        std::fs::read_to_string(again).unwrap()
    );
}
