//! What was run: the command line, the configuration as TOML, the records with their sha256,
//! the software version and the git commit it was built from.

use std::fmt::Write as _;

use super::escape;
use crate::config::Config;

// The build identity and the hash live with the batch provenance (no `plots` feature needed).
pub use crate::provenance::{git_commit, sha256_hex, VERSION};

/// Where one record came from.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSource {
    /// The name or path as given.
    pub spec: String,
    /// Event, station and component (bundled records), else the path.
    pub description: String,
    /// The file (under `data/` for bundled records).
    pub file: String,
    /// sha256 of the file's bytes, or why it could not be read.
    pub sha256: String,
    /// `tuning` or `held-out` for a bundled record (DESIGN §9), else `external`.
    pub set: String,
}

impl RecordSource {
    /// The provenance of a record given by bundled name or path.
    pub fn of(spec: &str) -> Self {
        if let Some(b) = crate::catalogue::find(spec) {
            return Self {
                spec: spec.into(),
                description: b.description.into(),
                file: format!("data/{}", b.file),
                sha256: sha256_hex(b.text.as_bytes()),
                set: b.set.label().into(),
            };
        }
        let sha256 = match std::fs::read(spec) {
            Ok(bytes) => sha256_hex(&bytes),
            Err(e) => format!("(cannot read: {e})"),
        };
        Self {
            spec: spec.into(),
            description: "file given on the command line or in the configuration".into(),
            file: spec.into(),
            sha256,
            set: "external".into(),
        }
    }
}

/// What was run.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// The command line, shell-quoted.
    pub command_line: String,
    /// Software version.
    pub version: String,
    /// Git commit ([`git_commit`]).
    pub commit: String,
    /// The configuration as TOML (after command-line overrides).
    pub config_toml: String,
    /// The records used.
    pub records: Vec<RecordSource>,
}

fn shell_quote(a: &str) -> String {
    let plain = !a.is_empty()
        && a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        a.into()
    } else {
        format!("'{}'", a.replace('\'', "'\\''"))
    }
}

impl Provenance {
    /// The provenance of this process's command line, configuration `cfg` and `records`
    /// (names or paths).
    pub fn new(cfg: &Config, records: &[String]) -> Self {
        let command_line = std::env::args()
            .map(|a| shell_quote(&a))
            .collect::<Vec<_>>()
            .join(" ");
        let config_toml = toml::to_string(cfg)
            .unwrap_or_else(|e| format!("# the configuration could not be written as TOML: {e}"));
        Self {
            command_line,
            version: VERSION.into(),
            commit: git_commit().into(),
            config_toml,
            records: records.iter().map(|r| RecordSource::of(r)).collect(),
        }
    }

    /// The "What was run" section.
    pub(super) fn render_html(&self) -> String {
        let mut out =
            String::from("<section id=\"provenance\"><h2>What was run</h2><dl class=\"prov\">");
        let mut item = |k: &str, v: &str| {
            let _ = write!(
                out,
                "<dt>{}</dt><dd><code>{}</code></dd>",
                escape(k),
                escape(v)
            );
        };
        item("command line", &self.command_line);
        item("software", &format!("mre-sim {}", self.version));
        item("git commit", &self.commit);
        out.push_str("</dl>");
        if !self.records.is_empty() {
            out.push_str(
                "<div class=\"scroll\"><table class=\"records\"><caption>Records</caption><thead><tr>\
                 <th>record</th><th>set</th><th>description</th><th>file</th><th>sha256</th>\
                 </tr></thead><tbody>",
            );
            for r in &self.records {
                let _ = write!(
                    out,
                    "<tr><th scope=\"row\">{}</th><td>{}</td><td style=\"text-align:left\">{}</td>\
                     <td style=\"text-align:left\">{}</td><td><code>{}</code></td></tr>",
                    escape(&r.spec),
                    escape(&r.set),
                    escape(&r.description),
                    escape(&r.file),
                    escape(&r.sha256)
                );
            }
            out.push_str("</tbody></table></div>");
        }
        let _ = writeln!(
            out,
            "<details><summary>Configuration (TOML, after command-line overrides)</summary>\
             <pre><code>{}</code></pre></details></section>",
            escape(&self.config_toml)
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_records_carry_the_sha256_of_their_bytes() {
        let r = RecordSource::of("elcentro");
        assert_eq!(r.sha256.len(), 64);
        let b = crate::catalogue::find("elcentro").unwrap();
        let again = sha256_hex(b.text.as_bytes());
        assert_eq!(r.sha256, again);
        assert_eq!(r.set, "held-out");
        // The empty input's digest is the published one (FIPS 180-4 test vector).
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        let missing = RecordSource::of("no/such/file.AT2");
        assert!(
            missing.sha256.starts_with("(cannot read"),
            "{}",
            missing.sha256
        );
    }

    #[test]
    fn the_configuration_round_trips_through_its_toml() {
        let cfg = Config::default();
        let p = Provenance::new(&cfg, &[]);
        let back = Config::from_toml(&p.config_toml).unwrap();
        assert_eq!(back, cfg);
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote("--out=x/y"), "--out=x/y");
    }
}
