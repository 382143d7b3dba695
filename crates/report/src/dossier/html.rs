//! The report as one self-contained HTML page: inline CSS, inline SVG plots,
//! no network. Readable on a phone (one column, plots scale with their box,
//! wide tables scroll inside their box) and printable on A4 (each section on a
//! new page, plots never wider than the page).

use std::fmt::Write;

use super::{sections, Dossier, Outcome, ReportDoc};
use crate::svg::escape;

const CSS: &str = r#"
:root { --fg: #1a1a1a; --muted: #5a5a5a; --ok: #1b7f3b; --bad: #b00020; --line: #d9d9d9; --accent: #0b57d0; }
* { box-sizing: border-box; }
html { -webkit-text-size-adjust: 100%; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; color: var(--fg); margin: 0; background: #fff; }
header, main, footer { max-width: 1180px; margin: 0 auto; padding: 0 16px; }
header { padding-top: 12px; }
h1 { font-size: 1.55em; margin: .4em 0 .2em; }
h2 { font-size: 1.3em; border-bottom: 2px solid #333; padding-bottom: .15em; margin: 1.6em 0 .5em; }
h3 { font-size: 1.05em; margin: 1.2em 0 .4em; }
p { margin: .4em 0; }
code { font-size: .92em; background: #f3f3f3; padding: 0 .25em; border-radius: 3px; overflow-wrap: anywhere; }
.muted { color: var(--muted); font-size: .92em; }
.context { border-left: 4px solid #f2b01e; background: #fff8e6; padding: .5em .8em; margin: .6em 0; }
.warning { border-left: 4px solid var(--bad); background: #fdecee; padding: .4em .8em; margin: .6em 0; }
.warning ul { margin: .2em 0; padding-left: 1.2em; }
.warning li { overflow-wrap: anywhere; }
nav h2 { font-size: 1.05em; border: 0; margin: 1em 0 .2em; }
nav ol { columns: 2 15em; column-gap: 2em; padding-left: 1.4em; margin: .3em 0; }
nav a, a { color: var(--accent); }
.table-wrap { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: .3em 0 .9em; }
th, td { border-bottom: 1px solid var(--line); padding: .3em .6em; text-align: left; vertical-align: top; }
th { background: #f4f4f4; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.ok { color: var(--ok); font-weight: 600; }
.bad { color: var(--bad); font-weight: 600; }
.plots { display: grid; grid-template-columns: repeat(auto-fill, minmax(min(100%, 480px), 1fr)); gap: 12px; margin: .6em 0; }
figure { margin: 0; border: 1px solid var(--line); padding: 4px; min-width: 0; break-inside: avoid; }
figure.wide { grid-column: 1 / -1; }
figure svg { display: block; width: 100%; height: auto; }
.plot-frame { overflow-x: auto; }
figcaption { font-size: .85em; color: var(--muted); padding: 2px 4px; overflow-wrap: anywhere; }
ul.files { columns: 2 18em; font-size: .9em; padding-left: 1.2em; }
ul.files li, ul.assumptions li { overflow-wrap: anywhere; }
pre { overflow-x: auto; font-size: 12px; background: #f6f6f6; padding: 8px; margin: .4em 0; }
details { margin: .6em 0; }
details summary { cursor: pointer; color: var(--accent); }
.tag { display: inline-block; font-size: .8em; background: #eef2f8; border-radius: 3px; padding: 0 .35em; margin: 0 .2em .1em 0; }
footer { color: var(--muted); font-size: .85em; padding-bottom: 24px; margin-top: 2em; }
.drawings { grid-template-columns: repeat(auto-fit, minmax(min(100%, 340px), 1fr)); }
@media (min-width: 900px) { .drawings { grid-template-columns: 2fr 1fr; } }
@media (max-width: 600px) {
  body { font-size: 14px; }
  table.summary thead { display: none; }
  table.summary, table.summary tbody, table.summary tr, table.summary td { display: block; width: 100%; }
  table.summary tr { border-bottom: 1px solid #999; padding: .35em 0; }
  table.summary td { border: 0; padding: .1em .2em; }
  table.summary td:first-child { font-weight: 600; }
  table.summary td:last-child::before { content: "from: "; color: var(--muted); }
  header, main, footer { padding: 0 10px; }
  th, td { padding: .25em .4em; }
  h1 { font-size: 1.3em; }
  /* A plot squeezed to a phone's width would draw its 12-unit labels at 5 px:
     drawn at 65 % of its size or more (labels of 7.8 px), a wide one scrolls
     sideways in its frame, as a wide table does. */
  figure svg { min-width: calc(0.65 * var(--w)); }
}
@media print {
  @page { size: A4; margin: 12mm 11mm; }
  body { font-size: 9.5pt; line-height: 1.35; }
  th, td { padding: .2em .45em; }
  header, main, footer { max-width: none; padding: 0; }
  section { break-before: page; }
  section.first { break-before: auto; }
  h2, h3 { break-after: avoid; }
  tr, figure, .context, .warning { break-inside: avoid; }
  .plots { grid-template-columns: 1fr 1fr; gap: 6px; }
  figure.wide { grid-column: 1 / -1; }
  figure svg { max-height: 125mm; }
  .table-wrap, .plot-frame { overflow: visible; }
  details, nav { display: none; }
  a { color: inherit; text-decoration: none; }
}
"#;

/// Checks the page makes of itself once laid out (read by the rendering
/// tests, harmless elsewhere): the number of plots, how many are wider than a
/// box that does not scroll, and the smallest scale a plot is drawn at (its
/// width on the page over its own).
const SCRIPT: &str = r#"
window.addEventListener("load", function () {
  var plots = document.querySelectorAll("figure svg");
  var over = 0, empty = 0, scale = Infinity;
  plots.forEach(function (s) {
    var frame = s.parentElement;
    var r = s.getBoundingClientRect(), box = frame.getBoundingClientRect();
    if (r.width > box.width + 0.5 && getComputedStyle(frame).overflowX === "visible") over++;
    if (r.width < 1 || r.height < 1) empty++;
    var vb = s.viewBox && s.viewBox.baseVal;
    if (vb && vb.width > 0) scale = Math.min(scale, r.width / vb.width);
  });
  var d = document.documentElement.dataset;
  d.plots = plots.length;
  d.plotsOverflowing = over;
  d.plotsEmpty = empty;
  d.plotsSmallestScale = isFinite(scale) ? scale.toFixed(3) : "none";
  d.pageOverflow = document.documentElement.scrollWidth > window.innerWidth + 1 ? "yes" : "no";
});
"#;

/// An SVG document as an inline element that scales with its box: the XML
/// header dropped, the fixed size replaced by the view box and an aspect ratio.
pub(crate) fn inline_svg(svg: &str, label: &str) -> String {
    let body = match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => return String::new(),
    };
    let Some(end) = body.find('>') else {
        return String::new();
    };
    let tag = &body[..end];
    let attr = |name: &str| -> Option<f64> {
        let key = format!(" {name}=\"");
        let i = tag.find(&key)? + key.len();
        let j = tag[i..].find('"')? + i;
        tag[i..j].parse().ok()
    };
    let (w, h) = (attr("width").unwrap_or(800.0), attr("height").unwrap_or(480.0));
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" preserveAspectRatio=\"xMidYMid meet\" role=\"img\" aria-label=\"{}\" style=\"aspect-ratio: {w} / {h}; max-width: {w}px; --w: {w}px\"{}",
        escape(label),
        body[end..].trim_end()
    )
}

/// A figure of one SVG with its caption.
pub(crate) fn figure(out: &mut String, svg: &str, caption: &str, wide: bool) {
    let _ = writeln!(
        out,
        "<figure{}><div class=\"plot-frame\">{}</div><figcaption>{}</figcaption></figure>",
        if wide { " class=\"wide\"" } else { "" },
        inline_svg(svg, caption),
        escape(caption)
    );
}

/// A table: header cells and rows of cells (already HTML); cells whose text
/// starts with a digit, a sign or a dash-for-missing are right-aligned.
pub(crate) fn table(out: &mut String, head: &[&str], rows: &[Vec<String>]) {
    table_class(out, "", head, rows)
}

/// [`table`] with a class on the `<table>`.
pub(crate) fn table_class(out: &mut String, class: &str, head: &[&str], rows: &[Vec<String>]) {
    if class.is_empty() {
        out.push_str("<div class=\"table-wrap\"><table>\n<thead><tr>");
    } else {
        let _ = write!(out, "<div class=\"table-wrap\"><table class=\"{class}\">\n<thead><tr>");
    }
    for h in head {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    // A column is right-aligned when every cell in it is a bare number.
    let is_number = |c: &str| {
        let c = c
            .strip_prefix("<strong>")
            .and_then(|c| c.strip_suffix("</strong>"))
            .unwrap_or(c);
        c.chars()
            .next()
            .is_some_and(|ch| ch.is_ascii_digit() || ch == '-' || ch == '+' || ch == '—')
            && !c.contains(' ')
    };
    let numeric: Vec<bool> = (0..head.len())
        .map(|j| rows.iter().all(|r| r.get(j).is_some_and(|c| is_number(c))))
        .collect();
    for r in rows {
        out.push_str("<tr>");
        for (j, c) in r.iter().enumerate() {
            let num = numeric.get(j).copied().unwrap_or(false);
            let label = head.get(j).map_or(String::new(), |h| escape(h));
            let _ = write!(
                out,
                "<td data-label=\"{label}\"{}>{c}</td>",
                if num { " class=\"num\"" } else { "" }
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table></div>\n");
}

fn open_section(out: &mut String, id: &str, title: &str, first: bool) {
    let _ = write!(
        out,
        "<section id=\"{}\"{}>\n<h2>{}</h2>\n",
        escape(id),
        if first { " class=\"first\"" } else { "" },
        escape(title)
    );
}

/// Escaped text, its backticked spans (a key, a command) set as code.
fn with_code(s: &str) -> String {
    let parts: Vec<String> = s.split('`').map(escape).collect();
    // An odd count of backticks is not a set of spans: left as they are.
    if parts.len() % 2 == 0 {
        return escape(s);
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if i % 2 == 1 {
                format!("<code>{p}</code>")
            } else {
                p.clone()
            }
        })
        .collect()
}

/// The warnings of an analysis, above its numbers: the page is read and
/// printed without the command's text output, where they also stand.
fn warnings(out: &mut String, warnings: &[String]) {
    if warnings.is_empty() {
        return;
    }
    out.push_str("<div class=\"warning\"><strong>Warning</strong><ul>\n");
    for w in warnings {
        let _ = writeln!(out, "<li>{}</li>", escape(w));
    }
    out.push_str("</ul></div>\n");
}

/// The summary's line naming the sections that hold warnings, with their counts.
fn warned_sections(out: &mut String, doc: &ReportDoc) {
    let warned: Vec<String> = doc
        .analyses
        .iter()
        .filter(|e| !e.warnings.is_empty())
        .map(|e| {
            format!(
                "<a href=\"#{}\">{}</a> ({})",
                anchor(&e.id),
                escape(&e.id),
                e.warnings.len()
            )
        })
        .collect();
    if !warned.is_empty() {
        let _ = writeln!(
            out,
            "<p class=\"warning\">Warnings, in the sections of: {}.</p>",
            warned.join(", ")
        );
    }
}

/// The section id of an entry (ids are folder names; `.` is kept out of anchors).
pub(crate) fn anchor(id: &str) -> String {
    id.replace('.', "_")
}

/// The report page.
pub fn html(d: &Dossier<'_>, doc: &ReportDoc) -> String {
    let mut out = String::new();
    let title = format!("{}: overturn report", d.tractor.name);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<header>\n<h1>{}</h1>\n",
        escape(&title),
        escape(&title)
    );
    let _ = writeln!(
        out,
        "<p class=\"muted\">Tractor file <code>{}</code>{}. Every analysis of <code>overturn</code> that applies to this tractor{}.</p>",
        escape(&d.tractor_file),
        d.tractor
            .source
            .as_ref()
            .map_or(String::new(), |s| format!("; source: {}", escape(s))),
        if d.quick {
            ", without the longer simulations (<code>--quick</code>)"
        } else {
            ""
        }
    );
    let _ = writeln!(out, "<p class=\"context\">{}</p>", escape(doc.standards_note));
    let ran: Vec<&super::Entry> = d.entries.iter().filter(|e| e.doc().is_some()).collect();
    let not_run: Vec<&super::Entry> = d.entries.iter().filter(|e| e.doc().is_none()).collect();
    let mut nav = String::from("<nav><h2>Contents</h2><ol>\n<li><a href=\"#summary\">Summary</a></li>\n<li><a href=\"#tractor\">The tractor</a></li>\n<li><a href=\"#assumptions\">Assumptions and defaults</a></li>\n");
    for e in &ran {
        let _ = writeln!(nav, "<li><a href=\"#{}\">{}</a></li>", anchor(&e.id), escape(&e.title));
    }
    if !not_run.is_empty() {
        nav.push_str("<li><a href=\"#not-run\">Analyses not run</a></li>\n");
    }
    nav.push_str("<li><a href=\"#measured\">Measured against computed</a></li>\n<li><a href=\"#methods\">Methods and energy audits</a></li>\n</ol></nav>\n");
    out.push_str("</header>\n<main>\n");

    // Summary.
    open_section(&mut out, "summary", "Summary", true);
    let rows: Vec<Vec<String>> = doc
        .standards
        .iter()
        .map(|s| {
            let mark = match s.within {
                Some(true) if s.standard.is_some() => "<span class=\"ok\">✓</span> ",
                Some(false) => "<span class=\"bad\">✗</span> ",
                _ => "",
            };
            let link = d
                .entry(&s.source)
                .filter(|e| e.doc().is_some())
                .map_or(escape(&s.source), |e| {
                    format!("<a href=\"#{}\">{}</a>", anchor(&e.id), escape(&e.id))
                });
            vec![
                escape(&s.quantity),
                format!("<strong>{}</strong>", escape(&s.value)),
                format!(
                    "{mark}{}{}",
                    with_code(&s.verdict),
                    s.standard.as_ref().map_or(String::new(), |st| format!(
                        "<br><span class=\"muted\">{}</span>",
                        escape(st)
                    ))
                ),
                link,
            ]
        })
        .collect();
    table_class(
        &mut out,
        "summary",
        &["quantity", "value", "against (context)", "from"],
        &rows,
    );
    out.push_str("<p class=\"muted\">✓: on the safe side of the figure quoted; ✗: not. Falling angles are the overturn angles of the general quasi-static method (docs/methods.md §4) and of the simulated tilt table (§8); ROPS energies are those of the roll-plane model (§10).</p>\n");
    if !not_run.is_empty() {
        let _ = writeln!(
            out,
            "<p>Not run: {} (<a href=\"#not-run\">why</a>).</p>",
            not_run.iter().map(|e| escape(&e.id)).collect::<Vec<_>>().join(", ")
        );
    }
    warned_sections(&mut out, doc);
    out.push_str(&nav);
    out.push_str("</section>\n");

    // The tractor.
    open_section(&mut out, "tractor", "The tractor", false);
    sections::tractor(&mut out, d);
    out.push_str("</section>\n");

    // Assumptions.
    open_section(&mut out, "assumptions", "Assumptions and defaults", false);
    out.push_str("<p class=\"muted\">Every assumption of the tractor file and every default an analysis applied, listed once, with the analyses that state it.</p>\n<ul class=\"assumptions\">\n");
    for a in &doc.assumptions {
        let _ = writeln!(
            out,
            "<li>{} {}</li>",
            escape(&a.text),
            a.used_by
                .iter()
                .map(|u| format!("<span class=\"tag\">{}</span>", escape(u)))
                .collect::<String>()
        );
    }
    if doc.assumptions.is_empty() {
        out.push_str("<li>none</li>\n");
    }
    out.push_str("</ul>\n</section>\n");

    // One section per analysis.
    for e in &ran {
        open_section(&mut out, &anchor(&e.id), &e.title, false);
        let _ = writeln!(
            out,
            "<p class=\"muted\">As <code>overturn {}</code>.</p>",
            escape(&e.command)
        );
        if let Outcome::Done { doc, artifacts } = &e.outcome {
            warnings(&mut out, &doc.warnings());
            sections::analysis(&mut out, e, doc);
            // The plots two to a row, then the pictures that take a row each.
            let name = |a: &crate::Artifact| a.path.rsplit('/').next().unwrap_or(&a.path).to_string();
            let wide = |n: &str| n.starts_with("filmstrip") || n.starts_with("picture");
            let svgs: Vec<&crate::Artifact> = artifacts.iter().filter(|a| a.path.ends_with(".svg")).collect();
            if !svgs.is_empty() {
                out.push_str("<div class=\"plots\">\n");
                for last in [false, true] {
                    for a in svgs.iter().filter(|a| wide(&name(a)) == last) {
                        figure(&mut out, &a.contents, &format!("{}/{}", e.id, name(a)), last);
                    }
                }
                out.push_str("</div>\n");
            }
            let files = e.files();
            if !files.is_empty() {
                out.push_str("<details><summary>Files of this analysis</summary><ul class=\"files\">\n");
                for f in &files {
                    let _ = writeln!(out, "<li><a href=\"{0}\">{0}</a></li>", escape(&f.path));
                }
                out.push_str("</ul></details>\n");
            }
            let _ = writeln!(
                out,
                "<details><summary>The command's text output</summary><pre>{}</pre></details>",
                escape(&doc.text())
            );
        }
        out.push_str("</section>\n");
    }

    if !not_run.is_empty() {
        open_section(&mut out, "not-run", "Analyses not run", false);
        let rows: Vec<Vec<String>> = not_run
            .iter()
            .map(|e| {
                let (status, why) = match &e.outcome {
                    Outcome::Skipped(r) => ("skipped", r.as_str()),
                    Outcome::Failed(r) => ("failed", r.as_str()),
                    Outcome::Done { .. } => ("done", ""),
                };
                vec![
                    escape(&e.title),
                    status.into(),
                    with_code(why),
                    format!("<code>overturn {}</code>", escape(&e.command)),
                ]
            })
            .collect();
        table(&mut out, &["analysis", "status", "why", "to run it alone"], &rows);
        out.push_str("</section>\n");
    }

    open_section(&mut out, "measured", "Measured against computed", false);
    sections::measured(&mut out, doc);
    out.push_str("</section>\n");

    open_section(&mut out, "methods", "Methods and energy audits", false);
    sections::methods(&mut out, d, doc);
    out.push_str("</section>\n");

    let _ = write!(
        out,
        "</main>\n<footer>overturn {} · {} · {}</footer>\n<script>{SCRIPT}</script>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION"),
        super::SCHEMA,
        escape(super::STANDARDS_NOTE)
    );
    out
}

#[cfg(test)]
mod tests {
    use super::with_code;

    #[test]
    fn backticked_spans_are_code_and_the_rest_escaped() {
        assert_eq!(
            with_code("skipped: `wheels.front_tyre` is missing & <needed>"),
            "skipped: <code>wheels.front_tyre</code> is missing &amp; &lt;needed&gt;"
        );
        assert_eq!(with_code("a ` b"), "a ` b");
    }
}
