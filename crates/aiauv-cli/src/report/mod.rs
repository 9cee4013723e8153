//! `report.html`: one self-contained page per run (the 3D scene animated from the trajectory,
//! the curves with a cursor at the animation time, the summary with units, the scenario's TOML),
//! and an index page over the cases of `aiauv reproduce`. The page needs no network and no
//! server: three.js, uPlot and the data are inlined.

mod data;
mod decimate;

pub use data::{ReportData, figure_marks};

use crate::output::write_atomic;
use anyhow::Result;
use std::path::Path;

const TEMPLATE: &str = include_str!("template.html");
const APP_JS: &str = include_str!("app.js");
/// The pages' style sheet.
pub const STYLE_CSS: &str = include_str!("style.css");
const THREE_CORE: &str = include_str!("../../assets/vendor/three-0.184.0/three.core.min.js");
const THREE_MODULE: &str = include_str!("../../assets/vendor/three-0.184.0/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../../assets/vendor/three-0.184.0/OrbitControls.js");
const UPLOT_JS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../../assets/vendor/uplot-1.6.32/uPlot.min.css");

/// Text safe inside a `<script>` element: no `</` can close it early (`<\/` means the same in
/// JavaScript strings and JSON).
fn script_safe(s: &str) -> String {
    s.replace("</", "<\\/")
}

/// `s` as HTML text (also inside a quoted attribute).
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page of one run.
pub fn html(data: &ReportData) -> Result<String> {
    let json = script_safe(&serde_json::to_string(data)?);
    let title = html_escape(&format!("aiauv — {}", data.meta.scenario));
    // Vendored code goes in inert `text/plain` blocks, turned into modules at load time (the page
    // is opened from file://, where module imports of other files are not allowed).
    Ok(TEMPLATE
        .replace("{{TITLE}}", &title)
        .replace("{{UPLOT_CSS}}", UPLOT_CSS)
        .replace("{{STYLE_CSS}}", STYLE_CSS)
        .replace("{{UPLOT_JS}}", &script_safe(UPLOT_JS))
        .replace("{{THREE_CORE}}", &script_safe(THREE_CORE))
        .replace("{{THREE_MODULE}}", &script_safe(THREE_MODULE))
        .replace("{{ORBIT_CONTROLS}}", &script_safe(ORBIT_CONTROLS))
        .replace("{{DATA}}", &json)
        .replace("{{APP_JS}}", &script_safe(APP_JS)))
}

/// Writes `dir/report.html`.
pub fn write(dir: &Path, data: &ReportData) -> Result<()> {
    write_atomic(&dir.join("report.html"), html(data)?.as_bytes())
}

/// One line of the index page.
pub struct IndexEntry {
    /// Case name (its directory).
    pub name: String,
    /// Its description.
    pub description: String,
    /// `completed` or why it stopped.
    pub status: String,
}

/// Markdown (CommonMark with tables) as HTML; raw HTML in the text is shown as text, never
/// interpreted.
pub fn markdown_html(md: &str) -> String {
    use pulldown_cmark::{Event, Options, Parser, html};
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).map(|e| match e {
        Event::Html(t) | Event::InlineHtml(t) => Event::Text(t),
        other => other,
    });
    let mut out = String::new();
    html::push_html(&mut out, events);
    out
}

/// Writes `dir/index.html`: links to `CASE/report.html` and the claims (rendered).
pub fn write_index(dir: &Path, entries: &[IndexEntry], claims_md: &str) -> Result<()> {
    let mut rows = String::new();
    for e in entries {
        rows.push_str(&format!(
            "<tr><td><a href=\"{0}/report.html\">{0}</a></td><td>{1}</td><td>{2}</td></tr>\n",
            html_escape(&e.name),
            html_escape(&e.description),
            html_escape(&e.status)
        ));
    }
    let page = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>aiauv reproduce</title><style>{STYLE_CSS}</style></head>\n<body class=\"index\">\
         <h1>The paper's cases</h1>\n<table class=\"summary\"><thead><tr><th>case</th>\
         <th>description</th><th>status</th></tr></thead><tbody>\n{rows}</tbody></table>\n\
         <h2>Claims of Sec. IV (<a href=\"claims.md\">claims.md</a>)</h2>\n\
         <div class=\"claims\">{}</div>\n</body></html>\n",
        markdown_html(claims_md)
    );
    write_atomic(&dir.join("index.html"), page.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::markdown_html;

    #[test]
    fn the_claims_table_renders_as_html() {
        let md = "# Claims\n\nPaper *P*.\n\n| id | claim | holds |\n|---|---|---|\n\
                  | C1 | `q` stays in \\|q\\| < π/2 | **no** |\n\n<script>x</script>\n";
        let html = markdown_html(md);
        assert!(html.contains("<h1>Claims</h1>"), "{html}");
        assert!(
            html.contains("<table>") && html.contains("<th>claim</th>"),
            "{html}"
        );
        assert!(
            html.contains("<td><code>q</code> stays in |q| &lt; π/2</td>"),
            "{html}"
        );
        assert!(html.contains("<strong>no</strong>"), "{html}");
        assert!(!html.contains("<script>"), "{html}");
        assert!(!html.contains("|---"), "{html}");
    }
}
