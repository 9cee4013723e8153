//! `aiauv reproduce`: the paper's three cases and every claim of Sec. IV held against them.

use crate::{outdir, output, report, run::write_outputs};
use aiauv_sim::Scenario;
use anyhow::Result;
use std::io::Write as _;
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn reproduce(target: &Path, force: bool) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let dir = outdir::OutputDir::prepare(target, outdir::Origin::new("reproduce", "paper"), force)?;
    let out = dir.path();
    let r = aiauv_study::reproduce()?;
    for (s, res) in [
        (Scenario::paper_case1(), &r.case1),
        (Scenario::paper_case1_plant(), &r.case1_plant),
        (Scenario::paper_case2(), &r.case2),
        (Scenario::paper_case3(), &r.case3),
    ] {
        // The scene columns and the report need the prepared vehicle and world.
        let prep = aiauv_sim::prepare(&s)?;
        write_outputs(&s, &prep, res, &out.join(&s.name), false)?;
    }
    let md = aiauv_study::claims_markdown(&r.claims);
    output::write_atomic(&out.join("claims.md"), md.as_bytes())?;
    report::write_index(out, &report_index(&r), &md)?;
    output::write_atomic(
        &out.join("claims.json"),
        serde_json::to_string_pretty(&r.claims)?.as_bytes(),
    )?;
    for c in &r.claims {
        writeln!(
            so,
            "{:<28} {:<4} {}",
            c.id,
            if c.holds { "yes" } else { "NO" },
            c.measured
        )?;
    }
    dir.commit()?;
    let held = r.claims.iter().filter(|c| c.holds).count();
    writeln!(
        so,
        "{held} of {} claims hold; details in {}",
        r.claims.len(),
        target.join("claims.md").display()
    )?;
    Ok(ExitCode::SUCCESS)
}

/// The lines of the index page of `reproduce`.
fn report_index(r: &aiauv_study::Reproduction) -> Vec<report::IndexEntry> {
    [
        (Scenario::paper_case1(), &r.case1),
        (Scenario::paper_case1_plant(), &r.case1_plant),
        (Scenario::paper_case2(), &r.case2),
        (Scenario::paper_case3(), &r.case3),
    ]
    .into_iter()
    .map(|(s, res)| report::IndexEntry {
        name: s.name,
        description: s.description,
        status: res
            .failure
            .as_ref()
            .map_or("completed".into(), |f| format!("stopped: {f}")),
    })
    .collect()
}
