//! `benchmark.html` of `aiauv compare`: the comparison on one self-contained page (its tables,
//! the closest-approach figure inlined) and, for every method, its worst run — the scene it came
//! nearest an obstacle in — rerun with its 3D report beside the page (`worst/METHOD/report.html`),
//! the exact scenario (`worst/METHOD/scene.toml`) and the command that replays it.

use crate::output::write_atomic;
use crate::report::{self, ReportData, html_escape};
use aiauv_study::compare::{AvoidMethod, CompareRun, CompareSpec};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

/// The worst run of `method`: its smallest closest approach (a contact first), the lowest scene
/// among equals; `None` when none of its runs measured a clearance.
pub(super) fn worst(runs: &[CompareRun], method: AvoidMethod) -> Option<&CompareRun> {
    runs.iter()
        .filter(|r| r.method == method && r.min_clearance.is_some())
        .min_by(|a, b| {
            let (x, y) = (a.min_clearance.unwrap(), b.min_clearance.unwrap());
            x.total_cmp(&y).then(a.scene.cmp(&b.scene))
        })
}

/// `bytes` in standard base64 (RFC 4648, padded).
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Reruns `s` into `dir`: `scene.toml` always, `report.html` when the run has a trajectory.
/// Returns what became of the run, in words, when it has no report.
fn rerun(s: &aiauv_sim::Scenario, dir: &Path) -> Result<Option<String>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomic(&dir.join("scene.toml"), s.to_toml().as_bytes())?;
    let mut prep = aiauv_sim::prepare(s).map_err(aiauv_sim::RunError::from)?;
    let result = match aiauv_sim::run_prepared(&mut prep) {
        Ok(r) => r,
        Err(e) => return Ok(Some(format!("no report: the ξ(0) search failed ({e})"))),
    };
    let scene = result
        .trajectory
        .with_scene(&prep.vehicle.chain(), &prep.world);
    let summary = aiauv_sim::summary_json(&result.summary);
    report::write(
        dir,
        &ReportData::new(s, &prep, &scene, &summary, result.failure.as_ref()),
    )?;
    Ok(None)
}

/// Writes `out/benchmark.html` (and `out/worst/`) for the finished comparison whose Markdown
/// table is `md` and whose figure is `out/clearances.png`.
pub(super) fn write(spec: &CompareSpec, runs: &[CompareRun], md: &str, out: &Path) -> Result<()> {
    let png = std::fs::read(out.join("clearances.png"))
        .with_context(|| format!("cannot read {}", out.join("clearances.png").display()))?;
    let mut worst_rows = String::new();
    for m in AvoidMethod::ALL {
        let Some(r) = worst(runs, m) else { continue };
        let dir = out.join("worst").join(m.name());
        let scenario = spec.scenario(r.scene, m)?;
        let note = rerun(&scenario, &dir)?;
        let rel = format!("worst/{}", m.name());
        let closest = match r.min_clearance {
            Some(c) if c <= 0.0 => "contact".to_string(),
            Some(c) => format!("{c:.4} m"),
            None => "–".into(),
        };
        let outcome = match (&r.failure, r.safe) {
            (_, true) => "safe".to_string(),
            (Some(f), _) => f.to_string(),
            (None, false) => r.status.to_string(),
        };
        let report = match note {
            None => format!("<a href=\"{rel}/report.html\">3D report</a>"),
            Some(n) => html_escape(&n),
        };
        let _ = writeln!(
            worst_rows,
            "<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{closest}</td><td>{}</td>\
             <td>{report}</td><td><a href=\"{rel}/scene.toml\">scene.toml</a></td>\
             <td><code>aiauv run {rel}/scene.toml --out out/{}-scene-{}</code></td></tr>",
            m.name(),
            r.scene,
            html_escape(&outcome),
            m.name(),
            r.scene
        );
    }
    // The tables first, then the figure and the worst runs, then the rest of the Markdown (paired
    // comparisons, causes, the runs of the filtered methods that are not safe).
    let (head, rest) = md.split_at(md.find("\n## ").unwrap_or(md.len()));
    let title = format!(
        "aiauv compare — {} scenes of the {} family, seed {}",
        spec.scenes, spec.family, spec.seed
    );
    let page = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\
         <style>{}\n.bench table {{ border-collapse: collapse; margin: 0.5em 0; font-size: 0.85rem; }}\n\
         .bench th, .bench td {{ border-bottom: 1px solid #ddd; padding: 3px 8px; text-align: left; vertical-align: top; }}\n\
         img.figure {{ max-width: 100%; border: 1px solid #ddd; }}\n\
         body.bench {{ max-width: 80rem; }}</style></head>\n\
         <body class=\"index bench\">\n{}\n\
         <h2>Closest approach of every run</h2>\n\
         <img class=\"figure\" alt=\"closest approach per run, by method\" src=\"data:image/png;base64,{}\">\n\
         <h2>The worst run of each method</h2>\n\
         <p>The scene in which each method came nearest an obstacle (a contact first), rerun with its \
         3D report; <code>scene.toml</code> is the exact scenario (the method's settings and the \
         scene's world applied), and the command replays it.</p>\n\
         <table class=\"summary\"><thead><tr><th>method</th><th>scene</th><th>closest approach</th>\
         <th>outcome</th><th>report</th><th>scenario</th><th>replay</th></tr></thead><tbody>\n\
         {worst_rows}</tbody></table>\n{}\n\
         <p class=\"foot\">Written by aiauv {} (<code>table.md</code>, <code>table.json</code> and \
         <code>runs.csv</code> beside this page hold the same results).</p>\n</body></html>\n",
        html_escape(&title),
        crate::report::STYLE_CSS,
        report::markdown_html(head),
        base64(&png),
        report::markdown_html(rest),
        env!("CARGO_PKG_VERSION"),
    );
    write_atomic(&out.join("benchmark.html"), page.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::base64;

    /// The test vectors of RFC 4648, section 10.
    #[test]
    fn base64_is_rfc_4648() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded, "{plain:?}");
        }
        assert_eq!(base64(&[0xff, 0xfe, 0xfd]), "//79");
    }
}
