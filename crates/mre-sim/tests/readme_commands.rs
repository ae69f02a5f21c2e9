//! Every `mre-sim` command the README shows still parses: the lines of its shell blocks and
//! the inline code spans of its prose that call `mre-sim` (as `mre-sim …`, `target/release/
//! mre-sim …` or `cargo run … -p mre-sim -- …`) are parsed by the command line's own clap
//! definition (`Cli::try_parse_from`), so a flag renamed or removed, a subcommand gone or a
//! value clap refuses fails here. Nothing is run. Prose spans with placeholders (`[…]`,
//! `A|B`, `<x>`, `…`) or without any `--flag` (mere mentions such as `mre-sim tune`) are not
//! commands and are passed over.
#![cfg(feature = "cli")]

use clap::Parser as _;
use mre_sim::cli::Cli;

/// Where a command was found in the README (1-based line) and its words after `mre-sim`.
#[derive(Debug)]
struct Found {
    line: usize,
    words: Vec<String>,
}

/// The words after the `mre-sim` of `text` (one command line or one code span), if it
/// calls `mre-sim`: the binary by name or path, or `cargo run … -p mre-sim -- …`; `cargo
/// build/test -p mre-sim` names the crate, not a command.
fn command_words(text: &str) -> Option<Vec<String>> {
    let words: Vec<&str> = text.split_whitespace().collect();
    for (k, w) in words.iter().enumerate() {
        if *w != "mre-sim" && !w.ends_with("/mre-sim") {
            continue;
        }
        if k > 0 && words[k - 1] == "-p" {
            // `cargo run … -p mre-sim -- ARGS`: the command is after `--`.
            if words.first() == Some(&"cargo") && words.get(1) == Some(&"run") {
                let dash = words[k..].iter().position(|w| *w == "--")?;
                return Some(
                    words[k + dash + 1..]
                        .iter()
                        .map(|s| s.to_string())
                        .collect(),
                );
            }
            return None;
        }
        return Some(words[k + 1..].iter().map(|s| s.to_string()).collect());
    }
    None
}

/// `line` without a shell comment (`#` at a word's start) and a leading prompt.
fn strip_shell(line: &str) -> &str {
    let line = line.trim_start();
    let line = line.strip_prefix("$ ").unwrap_or(line);
    let cut = line
        .char_indices()
        .find(|&(i, c)| c == '#' && (i == 0 || line[..i].ends_with(char::is_whitespace)))
        .map_or(line.len(), |(i, _)| i);
    line[..cut].trim_end()
}

/// Every `mre-sim` command of the README: shell-block lines (continuations joined) and
/// inline code spans of the prose (which may cross a line break).
fn commands(readme: &str) -> Vec<Found> {
    let mut found = Vec::new();
    let mut in_block: Option<bool> = None; // Some(is a shell block)
    let mut prose = String::new(); // the prose, fenced blocks blanked (line numbers kept)
    let mut pending: Option<(usize, String)> = None; // a line ending in `\`
    for (n, raw) in readme.lines().enumerate() {
        let line = n + 1;
        if let Some(lang) = raw.trim_start().strip_prefix("```") {
            in_block = match in_block {
                None => Some(matches!(lang.trim(), "sh" | "bash" | "shell" | "console")),
                Some(_) => None,
            };
            prose.push('\n');
            continue;
        }
        match in_block {
            Some(true) => {
                let text = strip_shell(raw);
                let (start, mut joined) = pending.take().unwrap_or((line, String::new()));
                joined.push_str(text.strip_suffix('\\').unwrap_or(text));
                joined.push(' ');
                if text.ends_with('\\') {
                    pending = Some((start, joined));
                } else if let Some(words) = command_words(&joined) {
                    found.push(Found { line: start, words });
                }
                prose.push('\n');
            }
            Some(false) => prose.push('\n'),
            None => {
                prose.push_str(raw);
                prose.push('\n');
            }
        }
    }
    // Inline code spans (single backticks) of the prose.
    let mut rest = prose.as_str();
    let mut offset = 0;
    while let Some(open) = rest.find('`') {
        let after = &rest[open + 1..];
        let Some(close) = after.find('`') else { break };
        let span = &after[..close];
        let line = prose[..offset + open].matches('\n').count() + 1;
        let placeholder =
            span.contains(['[', ']', '|', '<', '>', '…', '{', '"', '\'']) || span.contains("...");
        if !placeholder {
            if let Some(words) = command_words(span) {
                if words.iter().any(|w| w.starts_with("--")) {
                    found.push(Found { line, words });
                }
            }
        }
        let used = open + 1 + close + 1;
        offset += used;
        rest = &rest[used..];
    }
    found
}

fn readme() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
    std::fs::read_to_string(path).expect("README.md at the repository root")
}

#[test]
fn every_readme_command_parses() {
    let found = commands(&readme());
    // The README's first command and the bulk of its examples are found.
    assert!(
        found
            .iter()
            .any(|f| f.words == ["compare", "--out", "out/compare"]),
        "the README's first command (compare --out out/compare) was not found"
    );
    assert!(found.len() >= 40, "only {} commands found", found.len());
    let failures: Vec<String> = found
        .iter()
        .filter_map(|f| {
            let argv = std::iter::once("mre-sim".to_string()).chain(f.words.iter().cloned());
            Cli::try_parse_from(argv).err().map(|e| {
                let first = e.to_string().lines().next().unwrap_or_default().to_string();
                format!(
                    "README.md line {}: mre-sim {}: {first}",
                    f.line,
                    f.words.join(" ")
                )
            })
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} README commands do not parse:\n{}",
        failures.len(),
        found.len(),
        failures.join("\n")
    );
}

/// The extraction itself: shell lines with comments and continuations, `cargo run -p
/// mre-sim --`, paths to the binary, prose spans across a line break; mentions, crate names
/// and placeholders are not commands.
#[test]
fn commands_are_found_where_the_readme_shows_them() {
    let text = "\
intro `mre-sim run --controller\nnmpc` and `mre-sim tune` and `cargo test -p mre-sim --doc`
and `mre-sim bound [--pga G]` and `mre-sim bound --objective j2|j1`.
```sh
mre-sim record corralitos-000   # a comment
cargo run --release -p mre-sim -- compare --out out/compare
target/release/mre-sim run \\
  --duration 2
cargo build --release -p mre-sim
```
```python
mre-sim ignored --in-python
```
";
    let found = commands(text);
    let got: Vec<(usize, String)> = found.iter().map(|f| (f.line, f.words.join(" "))).collect();
    assert_eq!(
        got,
        [
            (5, "record corralitos-000".to_string()),
            (6, "compare --out out/compare".to_string()),
            (7, "run --duration 2".to_string()),
            (1, "run --controller nmpc".to_string()),
        ]
    );
    // A removed flag fails to parse (what the other test relies on).
    assert!(Cli::try_parse_from(["mre-sim", "run", "--no-such-flag"]).is_err());
}
