//! What a study file says, as written (see [`super::study`] for the study built from it).

use super::dist::{Dist, GridSpec, NormalSpec, grid_values};
use super::error::StudyProblem;
use super::path::FieldPath;
use super::study::{MAX_RUNS, Param, problem, read_scenario, set_in};
use aiauv_sim::Scenario;
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Value;

/// A study file as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Short name.
    pub name: String,
    /// What the study asks.
    #[serde(default)]
    pub description: String,
    /// A built-in scenario name or a scenario file (relative to the study file).
    pub base: String,
    /// Samples per grid cell (every run when there is no grid).
    #[serde(default = "one")]
    pub samples: u64,
    /// Seed of every random stream.
    pub seed: u64,
    /// Fixed changes to the base scenario, by path.
    #[serde(default)]
    pub set: BTreeMap<String, Value>,
    /// The swept fields.
    #[serde(default, rename = "param")]
    pub params: Vec<ParamSpec>,
    /// Random obstacle scenes.
    #[serde(default)]
    pub scenes: Option<ScenesSpec>,
    /// What the report plots.
    #[serde(default)]
    pub report: ReportSpec,
}

fn one() -> u64 {
    1
}

/// `[[param]]`: a field and one distribution.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct ParamSpec {
    /// Path of the field in the scenario.
    pub path: String,
    /// `[low, high]`.
    #[serde(default)]
    pub uniform: Option<[f64; 2]>,
    /// `{ mean, std, low, high }`.
    #[serde(default)]
    pub normal: Option<NormalSpec>,
    /// `[low, high]`, `0 < low`.
    #[serde(default)]
    pub log_uniform: Option<[f64; 2]>,
    /// Values drawn with equal probability.
    #[serde(default)]
    pub choice: Option<Vec<Value>>,
    /// Values of a full-factorial grid.
    #[serde(default)]
    pub grid: Option<GridSpec>,
}

/// `[scenes]`: every run gets random obstacles ([`crate::scenes::family_scene`]) in place of the base's. The
/// scene index is the run's replicate: every grid cell draws from the same scene stream, and
/// sees the same scenes where the swept fields do not change which draws are clear of the start
/// and the goal (the barrier weights, the estimates; not the link shape or the goal).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenesSpec {
    /// Seed of the scenes (default: the study's seed).
    #[serde(default)]
    pub seed: Option<u64>,
    /// The family the scenes are drawn from (default `default`).
    #[serde(default = "default_family")]
    pub family: crate::scenes::SceneFamily,
}

fn default_family() -> crate::scenes::SceneFamily {
    crate::scenes::SceneFamily::Default
}

/// `[report]`: the outcome plotted against every swept parameter.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// A numeric outcome column (default `settle_time_1e-2`).
    #[serde(default = "default_outcome")]
    pub outcome: String,
}

fn default_outcome() -> String {
    "settle_time_1e-2".into()
}

impl Default for ReportSpec {
    fn default() -> Self {
        Self {
            outcome: default_outcome(),
        }
    }
}

impl ParamSpec {
    pub(super) fn dist(&self) -> Result<Dist, String> {
        let mut found = Vec::new();
        if let Some([low, high]) = self.uniform {
            found.push(Dist::Uniform { low, high });
        }
        if let Some(n) = &self.normal {
            found.push(Dist::Normal(n.clone()));
        }
        if let Some([low, high]) = self.log_uniform {
            found.push(Dist::LogUniform { low, high });
        }
        if let Some(v) = &self.choice {
            found.push(Dist::Choice(v.clone()));
        }
        if let Some(g) = &self.grid {
            if let GridSpec::Range(r) = g
                && !(1..=MAX_RUNS).contains(&(r.count as u64))
            {
                return Err(format!(
                    "grid count = {} must be between 1 and {MAX_RUNS}",
                    r.count
                ));
            }
            found.push(Dist::Grid(grid_values(g)));
        }
        match found.len() {
            1 => Ok(found.pop().expect("one")),
            0 => Err("needs one distribution: uniform, normal, log-uniform, choice or grid".into()),
            _ => Err("has more than one distribution; give exactly one".into()),
        }
    }
}

/// The base scenario with the study's `set` applied (as a TOML tree, and read back), its
/// obstacles removed when `[scenes]` draws them; every problem into `problems`.
pub(super) fn apply_set(
    spec: &StudySpec,
    base: &Scenario,
    problems: &mut Vec<StudyProblem>,
) -> (Value, Option<Scenario>) {
    let mut tree = Value::try_from(base).expect("a scenario always serialises");
    for (path, value) in &spec.set {
        let field = format!("set.{path:?}");
        match FieldPath::parse(path) {
            Err(m) => problems.push(problem(field, m)),
            Ok(p) => {
                if let Err(m) = set_in(&mut tree, &p, value.clone()) {
                    problems.push(problem(field, m));
                }
            }
        }
    }
    if spec.scenes.is_some()
        && let Some(t) = tree.as_table_mut()
    {
        // The scenes replace the base's obstacles.
        t.remove("obstacles");
    }
    let scenario = match read_scenario(&tree) {
        Ok(s) => Some(s),
        Err(m) => {
            problems.push(problem("set", format!("the base scenario refuses it: {m}")));
            None
        }
    };
    (tree, scenario)
}

/// The swept parameters: each path and distribution parsed, none swept twice, none an obstacle
/// field when `[scenes]` draws the obstacles.
pub(super) fn parse_params(spec: &StudySpec, problems: &mut Vec<StudyProblem>) -> Vec<Param> {
    let mut params = Vec::new();
    for (k, ps) in spec.params.iter().enumerate() {
        let field = format!("param[{k}] ({})", ps.path);
        let path = FieldPath::parse(&ps.path).map_err(|m| problem(&field, m));
        let dist = ps.dist().map_err(|m| problem(&field, m));
        match (path, dist) {
            (Ok(path), Ok(dist)) => {
                for m in dist.problems() {
                    problems.push(problem(&field, m));
                }
                if params.iter().any(|p: &Param| p.path == path) {
                    problems.push(problem(&field, "this path is swept twice"));
                }
                params.push(Param { path, dist });
            }
            (a, b) => problems.extend(a.err().into_iter().chain(b.err())),
        }
    }
    if spec.scenes.is_some() {
        for p in &params {
            if p.path.root() == "obstacles" {
                problems.push(problem(
                    format!("param {}", p.path),
                    "[scenes] draws the obstacles, so obstacle fields cannot be swept with it",
                ));
            }
        }
    }
    params
}

/// The reported outcome is a numeric one, and samples × grid cells stay within [`MAX_RUNS`].
pub(super) fn check_outcome_and_size(
    spec: &StudySpec,
    params: &[Param],
    problems: &mut Vec<StudyProblem>,
) {
    if !super::row::OUTCOMES.contains(&spec.report.outcome.as_str()) {
        problems.push(problem(
            "report.outcome",
            format!(
                "{:?} is not a numeric outcome; choose one of {}",
                spec.report.outcome,
                super::row::OUTCOMES.join(", ")
            ),
        ));
    }
    let runs = params
        .iter()
        .filter_map(|p| match &p.dist {
            Dist::Grid(v) => Some(v.len() as u64),
            _ => None,
        })
        .try_fold(spec.samples, u64::checked_mul);
    if runs.is_none_or(|r| r > MAX_RUNS) {
        problems.push(problem(
            "samples",
            format!(
                "{} samples × the grid cells make {} runs, more than the {MAX_RUNS} a study may hold; split the study",
                spec.samples,
                runs.map_or("more than 2^64".to_string(), |r| r.to_string())
            ),
        ));
    }
}
