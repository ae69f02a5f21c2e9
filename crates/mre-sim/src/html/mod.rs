//! `report.html`: one self-contained page per job (DESIGN §15) that a person opens offline.
//!
//! The page holds what was run ([`Provenance`]: command line, configuration as TOML, record
//! files with their sha256, software version and git commit), the warnings and divergences in
//! a box at the top, the tables (read back from the job's CSV files, so the numbers are the
//! CSV's, cell for cell) and the figures as inline SVG. CSS is inline, there is no script and
//! no network fetch: the file works from a disk, a mail attachment or a CI artefact.
//!
//! A job builds a [`Page`] of [`Section`]s of [`Block`]s and calls [`write_report`]; the
//! builders for `run`, `compare`, `suite`, `robust` and `tune` are in [`jobs`], `bound`'s in
//! [`bound`], the in-memory figures in [`figures`]. A future subcommand does the same:
//!
//! ```no_run
//! use mre_sim::html::{write_report, Block, Page, Provenance, Section, Table};
//! # fn main() -> mre_sim::Result<()> {
//! let cfg = mre_sim::config::Config::default();
//! let mut page = Page::new("bound: elcentro", "bound", Provenance::new(&cfg, &["elcentro".into()]));
//! page.sections.push(Section::new("Bound", vec![
//!     Block::Table(Table::from_csv_path(std::path::Path::new("out/bound/bound.csv"), "bounds")?),
//! ]));
//! write_report(std::path::Path::new("out/bound/report.html"), &page)?;
//! # Ok(()) }
//! ```

pub mod bound;
pub mod figures;
pub mod jobs;
mod markdown;
mod provenance;

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};

pub use markdown::markdown_to_html;
pub use provenance::{git_commit, sha256_hex, Provenance, RecordSource, VERSION};

/// The page's file name in every output folder.
pub const FILE_NAME: &str = "report.html";

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A table: a header and rows of cells shown as given (from a CSV file: the file's text).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Caption above the table.
    pub caption: String,
    /// The CSV file (relative to the page) whose cells these are, if any: written as
    /// `data-csv` so that a checker can compare the two.
    pub csv_file: Option<String>,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
    /// Rows drawn as warnings (a divergence, a left envelope), same length as `rows`.
    pub flagged: Vec<bool>,
}

impl Table {
    /// A table of CSV text (first line the header); a row is flagged when its
    /// `diverged_at_s` cell is not empty or its `left_envelope` / `diverged` cell is `true`.
    pub fn from_csv_text(text: &str, caption: &str, csv_file: Option<&str>) -> Result<Self> {
        let name = csv_file.unwrap_or("table");
        let bad = |e: csv::Error| Error::Input(format!("{name}: not a CSV table: {e}"));
        let mut r = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(false)
            .from_reader(text.as_bytes());
        let header: Vec<String> = r.headers().map_err(bad)?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(
                rec.map_err(bad)?
                    .iter()
                    .map(String::from)
                    .collect::<Vec<_>>(),
            );
        }
        let col = |n: &str| header.iter().position(|h| h == n);
        let (div, env, dv) = (col("diverged_at_s"), col("left_envelope"), col("diverged"));
        let flagged = rows
            .iter()
            .map(|row: &Vec<String>| {
                div.is_some_and(|i| !row[i].is_empty())
                    || env.is_some_and(|i| row[i] == "true")
                    || dv.is_some_and(|i| row[i] == "true")
            })
            .collect();
        Ok(Self {
            caption: caption.into(),
            csv_file: csv_file.map(String::from),
            header,
            rows,
            flagged,
        })
    }

    /// The table of the CSV file at `path` (its file name goes into `data-csv`).
    pub fn from_csv_path(path: &Path, caption: &str) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self::from_csv_text(&text, caption, Some(&name))
    }

    fn render(&self, out: &mut String) {
        let csv = self
            .csv_file
            .as_deref()
            .map(|f| format!(" data-csv=\"{}\"", escape(f)))
            .unwrap_or_default();
        let _ = write!(out, "<div class=\"scroll\"><table{csv}>");
        let _ = write!(
            out,
            "<caption>{}</caption><thead><tr>",
            escape(&self.caption)
        );
        for h in &self.header {
            let _ = write!(out, "<th scope=\"col\">{}</th>", escape(h));
        }
        out.push_str("</tr></thead><tbody>");
        for (row, flag) in self.rows.iter().zip(&self.flagged) {
            out.push_str(if *flag {
                "<tr class=\"flagged\" title=\"diverged or left the envelope\">"
            } else {
                "<tr>"
            });
            for (k, c) in row.iter().enumerate() {
                if k == 0 {
                    let _ = write!(out, "<th scope=\"row\">{}</th>", escape(c));
                } else {
                    let _ = write!(out, "<td>{}</td>", escape(c));
                }
            }
            out.push_str("</tr>");
        }
        out.push_str("</tbody></table></div>\n");
    }
}

/// A figure: SVG text drawn inline, with a caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Short name (an HTML id and the `data-figure` attribute).
    pub name: String,
    /// Caption below the figure.
    pub caption: String,
    /// The SVG document (`<svg …>…</svg>`; an XML prolog is dropped).
    pub svg: String,
}

impl Figure {
    /// A figure drawn from panels ([`crate::plots::render_svg`]).
    pub fn from_panels(
        name: &str,
        title: &str,
        caption: &str,
        panels: &[crate::plots::Panel],
        columns: usize,
    ) -> Result<Self> {
        Ok(Self {
            name: name.into(),
            caption: caption.into(),
            svg: crate::plots::render_svg(title, panels, columns)?,
        })
    }

    /// The figure of an SVG file a job wrote (e.g. `acceleration.svg`).
    pub fn from_svg_file(path: &Path, caption: &str) -> Result<Self> {
        let svg = std::fs::read_to_string(path).map_err(|e| Error::read(path, e))?;
        let name = path
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Self {
            name,
            caption: caption.into(),
            svg,
        })
    }

    fn render(&self, out: &mut String) {
        let svg = match self.svg.find("<svg") {
            Some(i) => &self.svg[i..],
            None => self.svg.as_str(),
        };
        let _ = writeln!(
            out,
            "<figure class=\"fig\" id=\"fig-{0}\" data-figure=\"{0}\">{svg}<figcaption>{1}</figcaption></figure>",
            escape(&self.name),
            escape(&self.caption)
        );
    }
}

/// One piece of a section.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph of plain text (escaped).
    Text(String),
    /// A list of plain-text items (escaped).
    List(Vec<String>),
    /// Markdown produced by the job itself (`summary.md`, `tune.md`), converted by
    /// [`markdown_to_html`].
    Markdown(String),
    /// Preformatted text (TOML, a fixed-width table).
    Code(String),
    /// A table.
    Table(Table),
    /// A figure.
    Figure(Figure),
    /// Blocks folded away under a summary line (`<details>`), open or closed.
    Details {
        /// The summary line.
        summary: String,
        /// Shown unfolded at first.
        open: bool,
        /// The folded blocks.
        blocks: Vec<Block>,
    },
}

impl Block {
    fn render(&self, out: &mut String) {
        match self {
            Block::Text(t) => {
                let _ = writeln!(out, "<p>{}</p>", escape(t));
            }
            Block::List(items) => {
                out.push_str("<ul>");
                for i in items {
                    let _ = write!(out, "<li>{}</li>", escape(i));
                }
                out.push_str("</ul>\n");
            }
            Block::Markdown(md) => out.push_str(&markdown_to_html(md)),
            Block::Code(c) => {
                let _ = writeln!(out, "<pre><code>{}</code></pre>", escape(c));
            }
            Block::Table(t) => t.render(out),
            Block::Figure(f) => f.render(out),
            Block::Details {
                summary,
                open,
                blocks,
            } => {
                let _ = write!(
                    out,
                    "<details{}><summary>{}</summary>",
                    if *open { " open" } else { "" },
                    escape(summary)
                );
                for b in blocks {
                    b.render(out);
                }
                out.push_str("</details>\n");
            }
        }
    }
}

/// A titled section of the page (listed in the contents).
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Content.
    pub blocks: Vec<Block>,
}

impl Section {
    /// A section.
    pub fn new(heading: &str, blocks: Vec<Block>) -> Self {
        Self {
            heading: heading.into(),
            blocks,
        }
    }
}

/// A whole report page.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// Title (top of the page and the browser tab).
    pub title: String,
    /// The job (`compare`, `suite`, …).
    pub job: String,
    /// What was run.
    pub provenance: Provenance,
    /// Warnings and divergences, shown in a box above everything else.
    pub warnings: Vec<String>,
    /// The sections, in order (after the warnings, before "What was run").
    pub sections: Vec<Section>,
}

impl Page {
    /// An empty page.
    pub fn new(title: &str, job: &str, provenance: Provenance) -> Self {
        Self {
            title: title.into(),
            job: job.into(),
            provenance,
            warnings: Vec::new(),
            sections: Vec::new(),
        }
    }
}

const CSS: &str = "\
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0 auto;max-width:1320px;\
padding:0 1.2em 3em;color:#1b1b1b;line-height:1.45}\
h1{font-size:1.6em;margin:.8em 0 .2em}h2{border-bottom:2px solid #ddd;padding-bottom:.15em;margin-top:1.6em}\
.meta{color:#555;font-size:.92em}nav{font-size:.92em}nav a{margin-right:1em}\
.warnings{border:2px solid #c0392b;background:#fdecea;padding:.5em 1em;border-radius:6px}\
.warnings h2{border:none;margin:.2em 0;color:#a02a1e;font-size:1.2em}\
.ok{border:2px solid #2e8b57;background:#eaf7ef;padding:.4em 1em;border-radius:6px}\
.scroll{overflow-x:auto;max-width:100%}\
table{border-collapse:collapse;font-size:.84em;margin:.6em 0 1.2em;font-variant-numeric:tabular-nums}\
caption{text-align:left;font-weight:600;padding:.3em 0}\
th,td{border:1px solid #ccc;padding:.2em .45em;text-align:right;white-space:nowrap}\
thead th{background:#f1f3f5;position:sticky;top:0}tbody th{text-align:left;background:#fafafa}\
tr.flagged td,tr.flagged th{background:#fde2e0}\
figure.fig{margin:1em 0 1.6em;display:block}figure.fig svg{max-width:100%;height:auto;display:block;\
border:1px solid #e3e3e3}figcaption{font-size:.9em;color:#444;margin-top:.3em}\
pre{background:#f6f8fa;border:1px solid #e1e4e8;padding:.6em;overflow-x:auto;font-size:.85em}\
dl.prov{display:grid;grid-template-columns:max-content 1fr;gap:.2em 1em}dl.prov dt{font-weight:600}\
dl.prov dd{margin:0;word-break:break-all}details{margin:.5em 0}summary{cursor:pointer;font-weight:600}\
";

/// The page as HTML text.
pub fn render(page: &Page) -> String {
    let mut out = String::with_capacity(1 << 16);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <meta name=\"generator\" content=\"mre-sim {} ({})\">\
         <title>{}</title><style>{CSS}</style></head><body>\n",
        escape(VERSION),
        escape(&page.provenance.commit),
        escape(&page.title)
    );
    let _ = writeln!(out, "<h1>{}</h1>", escape(&page.title));
    let p = &page.provenance;
    let _ = writeln!(
        out,
        "<p class=\"meta\">mre-sim {} · commit {} · job <code>{}</code> · <code>{}</code></p>",
        escape(&p.version),
        escape(&p.commit),
        escape(&page.job),
        escape(&p.command_line)
    );
    out.push_str("<nav>Contents: <a href=\"#warnings\">Warnings</a>");
    for (k, s) in page.sections.iter().enumerate() {
        let _ = write!(out, "<a href=\"#s{k}\">{}</a>", escape(&s.heading));
    }
    out.push_str("<a href=\"#provenance\">What was run</a></nav>\n");
    if page.warnings.is_empty() {
        out.push_str(
            "<div id=\"warnings\" class=\"ok\">No warnings, no divergence, no run left the \
             isolator's envelope.</div>\n",
        );
    } else {
        let _ = write!(
            out,
            "<div id=\"warnings\" class=\"warnings\"><h2>Warnings and divergences ({})</h2><ul>",
            page.warnings.len()
        );
        for w in &page.warnings {
            let _ = write!(out, "<li>{}</li>", escape(w));
        }
        out.push_str("</ul></div>\n");
    }
    for (k, s) in page.sections.iter().enumerate() {
        let _ = writeln!(out, "<section id=\"s{k}\"><h2>{}</h2>", escape(&s.heading));
        for b in &s.blocks {
            b.render(&mut out);
        }
        out.push_str("</section>\n");
    }
    out.push_str(&p.render_html());
    out.push_str("</body></html>\n");
    out
}

/// Writes `page` to `path` (usually `<out>/report.html`): the function every job calls.
pub fn write_report(path: &Path, page: &Page) -> Result<()> {
    crate::atomic::write_text(path, &render(page))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_csv_cells_kept_verbatim() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        let t = Table::from_csv_text(
            "name,a1_peak_mps2,diverged_at_s\nfixed-base,1.2345678901234567,\n<x>,2,3.5\n",
            "peaks",
            Some("table.csv"),
        )
        .unwrap();
        assert_eq!(t.rows[0][1], "1.2345678901234567");
        assert_eq!(t.flagged, [false, true]);
        let mut page = Page::new(
            "t <1>",
            "compare",
            Provenance::new(&crate::config::Config::default(), &["elcentro".into()]),
        );
        page.sections
            .push(Section::new("Table", vec![Block::Table(t)]));
        let html = render(&page);
        assert!(html.contains("data-csv=\"table.csv\""));
        assert!(html.contains("<td>1.2345678901234567</td>"));
        assert!(html.contains("<th scope=\"row\">&lt;x&gt;</th>"));
        assert!(html.contains("<title>t &lt;1&gt;</title>"));
        assert!(!html.contains("<script"), "the page needs no script");
        assert!(
            !html.contains(" src=") && !html.contains("href=\"http"),
            "no fetch"
        );
    }

    #[test]
    fn a_ragged_csv_is_refused_with_its_name() {
        let e = Table::from_csv_text("a,b\n1\n", "x", Some("suite.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("suite.csv: not a CSV table"),
            "{e}"
        );
    }
}
