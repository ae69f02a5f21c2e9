//! The repository stands alone: every "DESIGN §n" reference in its sources and documents names
//! a section of `docs/design.md`, and nothing points at a design or notes folder outside it.
//!
//! Walks the repository from its root (skipping build output, VCS data and virtual
//! environments) and reads every `.rs`, `.py`, `.pyi`, `.md` and `.toml` file, the Makefile
//! and `.ci/run`. A reference is the word `DESIGN` (or `design.md`), optionally followed by
//! `.md` and a backtick, then `§` and a section number; lists (`§3, §5.1`, `§5.2 and §5.4`) and
//! ranges (`§2–§4`, `§1–3`) are followed, each number checked. `§` followed by something other
//! than a digit (a placeholder such as `§n` in prose) is not a reference.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The repository root (this test crate lives in `tests/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// Directory names never searched: build output, VCS data, caches, virtual environments,
/// fuzzing output.
const SKIP_DIRS: [&str; 9] = [
    "target",
    ".git",
    "node_modules",
    "__pycache__",
    ".venv",
    "venv",
    "corpus",
    "artifacts",
    ".pytest_cache",
];

/// Whether a file is one whose text the checks read.
fn is_checked(path: &Path, root: &Path) -> bool {
    let rel = path.strip_prefix(root).unwrap_or(path);
    if rel == Path::new("Makefile") || rel == Path::new(".ci/run") {
        return true;
    }
    matches!(
        path.extension().and_then(|e| e.to_str()),
        Some("rs" | "py" | "pyi" | "md" | "toml")
    )
}

/// Every checked file under `dir`, in a stable order.
fn files(dir: &Path, root: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        // Symbolic links (e.g. crates/mre-sim/data -> ../../data) are not followed: their
        // targets are walked where they live.
        let meta = std::fs::symlink_metadata(&p).expect("metadata");
        if meta.file_type().is_symlink() {
            continue;
        }
        if meta.is_dir() {
            let hidden = name.starts_with('.') && name != ".ci";
            if !hidden && !SKIP_DIRS.contains(&name) && !name.starts_with("target") {
                files(&p, root, out);
            }
        } else if is_checked(&p, root) {
            out.push(p);
        }
    }
}

/// The section numbers of the design document: every heading's leading number (`## 5.`,
/// `### 5.1`), without a trailing dot.
fn sections(design: &str) -> BTreeSet<String> {
    design
        .lines()
        .filter(|l| l.starts_with('#'))
        .filter_map(|l| {
            let t = l.trim_start_matches('#').trim_start();
            let num: String = t
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let num = num.trim_end_matches('.');
            (!num.is_empty()).then(|| num.to_string())
        })
        .collect()
}

/// A section number at the start of `s` (`5`, `5.2`; a trailing dot is not part of it), and
/// the rest of `s`.
fn number(s: &str) -> Option<(String, &str)> {
    let end = s
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || *c == '.'))
        .map_or(s.len(), |(i, _)| i);
    let num = s[..end].trim_end_matches('.');
    if num.is_empty() || !num.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    Some((num.to_string(), &s[num.len()..]))
}

/// The section numbers a reference names, given the text right after its first `§`.
fn list(mut s: &str) -> Vec<String> {
    let mut out = Vec::new();
    while let Some((n, rest)) = number(s) {
        out.push(n.clone());
        // A range: `–3`, `–§4`, `-§4`.
        let range = rest
            .strip_prefix('–')
            .or_else(|| rest.strip_prefix('-'))
            .map(|r| r.strip_prefix('§').unwrap_or(r));
        if let Some(r) = range {
            if let Some((m, after)) = number(r) {
                if let (Ok(a), Ok(b)) = (n.parse::<u32>(), m.parse::<u32>()) {
                    out.extend((a + 1..b).map(|k| k.to_string()));
                }
                out.push(m);
                s = after;
                if let Some(next) = continuation(s) {
                    s = next;
                    continue;
                }
                break;
            }
        }
        match continuation(rest) {
            Some(next) => s = next,
            None => break,
        }
    }
    out
}

/// After one number: the text after the next `§` of a list (`, §`, ` and §`, `, and §`).
fn continuation(s: &str) -> Option<&str> {
    for sep in [", §", " and §", ", and §", " & §"] {
        if let Some(r) = s.strip_prefix(sep) {
            return Some(r);
        }
    }
    None
}

/// Every reference in `text`: (line, section numbers).
fn references(text: &str) -> Vec<(usize, Vec<String>)> {
    let mut out = Vec::new();
    for trigger in ["DESIGN", "design.md"] {
        let mut from = 0;
        while let Some(i) = text[from..].find(trigger) {
            let at = from + i;
            from = at + trigger.len();
            let mut rest = &text[from..];
            if trigger == "DESIGN" {
                rest = rest.strip_prefix(".md").unwrap_or(rest);
            }
            let rest = rest.trim_start_matches(['`', ' ']);
            if let Some(after) = rest.strip_prefix('§') {
                let nums = list(after);
                if !nums.is_empty() {
                    let line = text[..at].matches('\n').count() + 1;
                    out.push((line, nums));
                }
            }
        }
    }
    out
}

#[test]
fn the_reference_parser_follows_lists_and_ranges() {
    let refs =
        |t: &str| -> Vec<Vec<String>> { references(t).into_iter().map(|(_, n)| n).collect() };
    let v = |xs: &[&str]| xs.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(refs("see DESIGN §3."), vec![v(&["3"])]);
    assert_eq!(refs("(DESIGN §5.2, §5.4): x"), vec![v(&["5.2", "5.4"])]);
    assert_eq!(refs("(DESIGN §2–§4)"), vec![v(&["2", "3", "4"])]);
    assert_eq!(refs("`DESIGN.md` §1–3 of"), vec![v(&["1", "2", "3"])]);
    assert_eq!(
        refs("DESIGN §5.2's last; `docs/design.md` §16"),
        vec![v(&["5.2"]), v(&["16"])]
    );
    assert_eq!(
        refs("DESIGN defaults; \"DESIGN §n\" means"),
        Vec::<Vec<String>>::new()
    );
    assert_eq!(refs("a\nb DESIGN §9 and §10"), vec![v(&["9", "10"])]);
    assert_eq!(references("a\nb DESIGN §9")[0].0, 2);
    let s = sections("# T\n## 1. Units\n### 5.1 MPC\n## 12. Bound (planned)\ntext # 7.\n");
    assert_eq!(
        s,
        ["1", "12", "5.1"].iter().map(|x| x.to_string()).collect()
    );
}

#[test]
fn every_design_reference_names_a_section_of_docs_design_md() {
    let root = root();
    let design = std::fs::read_to_string(root.join("docs/design.md"))
        .expect("docs/design.md exists: the design document is part of the repository");
    let known = sections(&design);
    // The numbering the code's references were written against: §1 … §15, with §5.1–§5.4.
    for n in (1..=15)
        .map(|k| k.to_string())
        .chain((1..=4).map(|k| format!("5.{k}")))
    {
        assert!(known.contains(&n), "docs/design.md has no section {n}");
    }
    let mut all = Vec::new();
    files(&root, &root, &mut all);
    assert!(
        all.len() > 50,
        "found only {} files under {}",
        all.len(),
        root.display()
    );
    let mut bad = Vec::new();
    let mut count = 0;
    for p in &all {
        let Ok(text) = std::fs::read_to_string(p) else {
            continue;
        };
        for (line, nums) in references(&text) {
            for n in nums {
                count += 1;
                if !known.contains(&n) {
                    let rel = p.strip_prefix(&root).unwrap_or(p);
                    bad.push(format!("{}:{line}: DESIGN §{n}", rel.display()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "references to sections docs/design.md lacks:\n{}",
        bad.join("\n")
    );
    // The code cites the design about 120 times; far fewer means the scan missed files.
    assert!(count >= 100, "only {count} DESIGN references found");
}

#[test]
fn nothing_points_outside_the_repository_for_its_design() {
    let root = root();
    let mut all = Vec::new();
    files(&root, &root, &mut all);
    // Built at run time so that this file does not match itself.
    let parent = ["..", "/shared"].concat();
    let folder = ["shared", "/"].concat();
    let mut bad = Vec::new();
    for p in &all {
        let Ok(text) = std::fs::read_to_string(p) else {
            continue;
        };
        let rel = p.strip_prefix(&root).unwrap_or(p);
        let comments_allowed = rel == Path::new("Makefile") || rel == Path::new(".ci/run");
        for (i, line) in text.lines().enumerate() {
            if comments_allowed && line.trim_start().starts_with('#') {
                continue;
            }
            // The folder name followed by a slash, as a path component: at the start of
            // the line, or after a separator or a quote.
            let as_folder = line.match_indices(&folder).any(|(j, _)| {
                line[..j]
                    .chars()
                    .next_back()
                    .is_none_or(|c| matches!(c, '/' | ' ' | '`' | '"' | '\'' | '(' | '='))
            });
            if line.contains(&parent) || as_folder {
                bad.push(format!("{}:{}: {}", rel.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "files referring to a {folder} path:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_readme_and_every_crate_say_where_the_design_is() {
    let root = root();
    let mut need = vec![root.join("README.md")];
    for dir in std::fs::read_dir(root.join("crates")).expect("crates/") {
        let lib = dir.expect("entry").path().join("src/lib.rs");
        if lib.exists() {
            need.push(lib);
        }
    }
    assert!(
        need.len() >= 7,
        "README and six crates expected, found {}",
        need.len() - 1
    );
    for p in need {
        let text = std::fs::read_to_string(&p).expect("readable");
        assert!(
            text.contains("docs/design.md"),
            "{} does not say that DESIGN means docs/design.md",
            p.display()
        );
    }
}
