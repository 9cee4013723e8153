//! `aiauv scene`: the TOML of one random scene of `compare`, a method's settings applied.

use crate::filter_args::FilterArgs;
use crate::scenario_file::emit;
use anyhow::Result;
use std::process::ExitCode;

pub(crate) fn scene(
    seed: u64,
    index: u64,
    family: aiauv_study::scenes::SceneFamily,
    m: aiauv_study::compare::AvoidMethod,
    filter: &FilterArgs,
) -> Result<ExitCode> {
    use aiauv_study::compare::compare_template;
    let s = aiauv_study::scenes::family_scene(&compare_template(), family, seed, index)?;
    emit(
        &m.apply_with(&s, &filter.spec()?, &filter.potential(), &filter.mpc())
            .to_toml(),
    )?;
    Ok(ExitCode::SUCCESS)
}
