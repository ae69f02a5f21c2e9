//! The small Markdown the jobs write (`summary.md`, `tune.md`, `table.md`) as HTML: headings,
//! pipe tables, bullet lists, paragraphs and `code` spans. Everything is escaped first; no
//! raw HTML passes through.

use std::fmt::Write as _;

use super::escape;

/// `code` spans and **bold** of one escaped line.
fn inline(s: &str) -> String {
    let e = escape(s);
    let mut out = String::with_capacity(e.len());
    for (k, part) in e.split('`').enumerate() {
        if k % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            for (j, p) in part.split("**").enumerate() {
                if j % 2 == 1 {
                    let _ = write!(out, "<strong>{p}</strong>");
                } else {
                    out.push_str(p);
                }
            }
        }
    }
    out
}

/// The cells of a table row; `\|` is a literal bar inside a cell.
fn cells(line: &str) -> Vec<String> {
    let t = line.trim().trim_start_matches('|').trim_end_matches('|');
    let mut out = vec![String::new()];
    let mut chars = t.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                if let Some(s) = out.last_mut() {
                    s.push('|');
                }
            }
            '|' => out.push(String::new()),
            c => {
                if let Some(s) = out.last_mut() {
                    s.push(c);
                }
            }
        }
    }
    out.iter().map(|s| s.trim().to_string()).collect()
}

fn is_rule(line: &str) -> bool {
    let t = line.trim();
    t.starts_with('|') && t.chars().all(|c| "|-: ".contains(c))
}

/// The HTML of `md`.
pub fn markdown_to_html(md: &str) -> String {
    let lines: Vec<&str> = md.lines().collect();
    let mut out = String::new();
    let mut i = 0;
    let mut para: Vec<&str> = Vec::new();
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if !para.is_empty() {
            let _ = writeln!(out, "<p>{}</p>", inline(&para.join(" ")));
            para.clear();
        }
    };
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim();
        if t.is_empty() {
            flush(&mut para, &mut out);
            i += 1;
        } else if let Some(h) = t.strip_prefix('#') {
            flush(&mut para, &mut out);
            let level = 1 + h.chars().take_while(|c| *c == '#').count();
            let text = h.trim_start_matches('#').trim();
            // The page has its own h1/h2: job headings start at h3.
            let lv = (level + 2).min(6);
            let _ = writeln!(out, "<h{lv}>{}</h{lv}>", inline(text));
            i += 1;
        } else if t.starts_with('|') {
            flush(&mut para, &mut out);
            out.push_str("<div class=\"scroll\"><table class=\"md\">");
            let header = cells(t);
            let mut j = i + 1;
            out.push_str("<thead><tr>");
            for h in &header {
                let _ = write!(out, "<th>{}</th>", inline(h));
            }
            out.push_str("</tr></thead><tbody>");
            while j < lines.len() && lines[j].trim().starts_with('|') {
                if !is_rule(lines[j]) {
                    out.push_str("<tr>");
                    for (k, c) in cells(lines[j]).iter().enumerate() {
                        let tag = if k == 0 { "th" } else { "td" };
                        let _ = write!(out, "<{tag}>{}</{tag}>", inline(c));
                    }
                    out.push_str("</tr>");
                }
                j += 1;
            }
            out.push_str("</tbody></table></div>\n");
            i = j;
        } else if t.starts_with("- ") || t.starts_with("* ") {
            flush(&mut para, &mut out);
            out.push_str("<ul>");
            while i < lines.len() {
                let s = lines[i].trim();
                if let Some(item) = s.strip_prefix("- ").or_else(|| s.strip_prefix("* ")) {
                    let _ = write!(out, "<li>{}", inline(item));
                    out.push_str("</li>");
                    i += 1;
                } else if !s.is_empty() && lines[i].starts_with("  ") {
                    // A continuation line of the previous item.
                    let _ = out.pop_str_li();
                    let _ = write!(out, " {}</li>", inline(s));
                    i += 1;
                } else {
                    break;
                }
            }
            out.push_str("</ul>\n");
        } else {
            para.push(t);
            i += 1;
        }
    }
    flush(&mut para, &mut out);
    out
}

/// Removing the closing `</li>` to continue an item.
trait PopLi {
    fn pop_str_li(&mut self) -> bool;
}

impl PopLi for String {
    fn pop_str_li(&mut self) -> bool {
        if self.ends_with("</li>") {
            self.truncate(self.len() - "</li>".len());
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headings_tables_lists_and_escaping() {
        let md = "# Title\n\nSome `a<b>` text\nmore **bold**.\n\n| x | y |\n|---|--:|\n| a | 1 |\n| \\|Σ\\| | 2 |\n\n- one\n  cont\n- two\n";
        let h = markdown_to_html(md);
        assert!(h.contains("<h3>Title</h3>"), "{h}");
        assert!(
            h.contains("<p>Some <code>a&lt;b&gt;</code> text more <strong>bold</strong>.</p>"),
            "{h}"
        );
        assert!(
            h.contains(
                "<thead><tr><th>x</th><th>y</th></tr></thead><tbody><tr><th>a</th><td>1</td></tr>"
            ),
            "{h}"
        );
        assert!(h.contains("<tr><th>|Σ|</th><td>2</td></tr>"), "{h}");
        assert!(h.contains("<ul><li>one cont</li><li>two</li></ul>"), "{h}");
        assert!(!markdown_to_html("<script>x</script>").contains("<script"));
    }
}
