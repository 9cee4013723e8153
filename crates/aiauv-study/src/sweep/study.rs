//! Study files: a base scenario, fixed changes to it, the swept fields and their
//! distributions, the number of samples, a seed.
//!
//! ```toml
//! name = "case2-inertia"
//! base = "paper-case2"          # a built-in name, or a scenario file (relative to this file)
//! samples = 1000                # per grid cell
//! seed = 2026
//!
//! [set]                         # fixed changes to the base, by path
//! "simulation.t_end" = 20.0
//!
//! [[param]]
//! path = "plant.inertia_estimate"
//! uniform = [0.3, 1.7]          # or normal = { mean, std, low, high }, log-uniform = [a, b],
//!                               # choice = [..], grid = [..] or grid = { low, high, count }
//!
//! [scenes]                      # random obstacle scenes (scenes::family_scene), optional
//! seed = 7
//! family = "squeeze"            # default, fast, close, squeeze, seabed, accelerating, clutter
//! ```

use super::dist::Dist;
use super::error::{StudyProblem, SweepError};
use super::path::FieldPath;
use super::spec::{StudySpec, apply_set, check_outcome_and_size, parse_params};
use crate::scenes::family_scene;
use aiauv_sim::{BUILTIN, Scenario, prepare};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Value;

/// The most runs a study may hold (samples × grid cells): a million runs of the paper's case 2
/// are ≈ 15 core-hours, and every run's scenario is built and checked before any runs.
pub const MAX_RUNS: u64 = 1_000_000;

/// A swept field, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Where.
    pub path: FieldPath,
    /// How it varies.
    pub dist: Dist,
}

/// A study ready to run: the spec checked, the base scenario resolved, the layout of the runs
/// fixed.
#[derive(Debug, Clone)]
pub struct Study {
    /// The spec.
    pub spec: StudySpec,
    /// The text of the study file.
    pub text: String,
    /// The base scenario with `set` applied, as a TOML tree.
    base: Value,
    /// The base scenario with `set` applied.
    pub base_scenario: Scenario,
    /// The swept fields, in file order.
    pub params: Vec<Param>,
    /// Grid parameters (indices into `params`), slowest-varying first, and their sizes.
    grids: Vec<(usize, usize)>,
    /// The resolved base scenario before `set`, as TOML (shards carry it, so that a merge
    /// needs no file but the shards).
    pub base_toml: String,
    /// FNV-1a of the study text, the base scenario and the crate version.
    pub hash: String,
}

/// One run of a study: its index, where it lies, its sampled values and its scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Run index, `0..runs`.
    pub run: u64,
    /// Grid cell.
    pub cell: u64,
    /// Replicate within the cell (also the scene index).
    pub replicate: u64,
    /// One value per parameter.
    pub values: Vec<Value>,
    /// The scenario of the run.
    pub scenario: Scenario,
}

/// 64-bit FNV-1a, hex.
fn fnv1a(parts: &[&str]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain([0u8]) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

pub(super) fn problem(field: impl Into<String>, message: impl Into<String>) -> StudyProblem {
    StudyProblem {
        field: field.into(),
        message: message.into(),
    }
}

/// The scenario of a TOML tree, or why the scenario reader refuses it.
pub(super) fn read_scenario(tree: &Value) -> Result<Scenario, String> {
    Scenario::deserialize(tree.clone()).map_err(|e| e.to_string().trim().replace('\n', " "))
}

/// A built-in scenario, or a scenario file relative to `dir`.
pub fn load_base(name: &str, dir: &Path) -> Result<Scenario, StudyProblem> {
    if let Some(s) = Scenario::builtin(name) {
        return Ok(s);
    }
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        problem(
            "base",
            format!(
                "{name:?} is neither a built-in scenario ({}) nor a readable file ({}: {e})",
                BUILTIN.join(", "),
                path.display()
            ),
        )
    })?;
    Scenario::from_toml(&text).map_err(|e| problem("base", format!("{}: {e}", path.display())))
}

/// Joints of a scenario tree (`goal.q_initial`'s length) and links (`vehicle.link_lengths`').
fn sizes(tree: &Value) -> (usize, usize) {
    let len = |a: &str, b: &str| {
        tree.get(a)
            .and_then(|t| t.get(b))
            .and_then(Value::as_array)
            .map_or(0, Vec::len)
    };
    (len("goal", "q_initial"), len("vehicle", "link_lengths"))
}

/// Sets `path` to `value` in `tree`, spreading a scalar over the joints (or the links, under
/// `vehicle`).
pub(super) fn set_in(tree: &mut Value, path: &FieldPath, value: Value) -> Result<(), String> {
    let (joints, links) = sizes(tree);
    let n = if path.root() == "vehicle" {
        links
    } else {
        joints
    };
    path.set(tree, value, n)
}

impl Study {
    /// Reads a study file; the base scenario is resolved relative to its directory.
    ///
    /// # Errors
    /// [`SweepError::Io`], [`SweepError::Parse`], or [`SweepError::Invalid`] listing every
    /// problem of the spec, its paths and its distributions' extremes.
    pub fn from_file(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(SweepError::io(path))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_text(&text, &path.display().to_string(), |name| {
            load_base(name, dir)
        })
    }

    /// A study from its text, `load` resolving the base scenario.
    ///
    /// # Errors
    /// As [`Study::from_file`].
    pub fn from_text(
        text: &str,
        origin: &str,
        load: impl FnOnce(&str) -> Result<Scenario, StudyProblem>,
    ) -> Result<Self, SweepError> {
        let spec: StudySpec = toml::from_str(text).map_err(|e| SweepError::Parse {
            path: origin.into(),
            message: e.to_string(),
        })?;
        let base = load(&spec.base).map_err(|p| SweepError::Invalid(vec![p]))?;
        Self::new(spec, text.to_string(), base)
    }

    /// A study from its spec, its text (hashed) and its resolved base scenario.
    ///
    /// # Errors
    /// [`SweepError::Invalid`] listing every problem found.
    pub fn new(spec: StudySpec, text: String, base: Scenario) -> Result<Self, SweepError> {
        let mut problems = Vec::new();
        if spec.samples == 0 {
            problems.push(problem("samples", "must be at least 1"));
        }
        let base_toml = base.to_toml();
        let (tree, base_scenario) = apply_set(&spec, &base, &mut problems);
        let params = parse_params(&spec, &mut problems);
        check_outcome_and_size(&spec, &params, &mut problems);
        let (Some(base_scenario), true) = (base_scenario, problems.is_empty()) else {
            return Err(SweepError::Invalid(problems));
        };
        let grids = params
            .iter()
            .enumerate()
            .filter_map(|(k, p)| match &p.dist {
                Dist::Grid(v) => Some((k, v.len())),
                _ => None,
            })
            .collect();
        let hash = fnv1a(&[
            concat!("aiauv-sweep ", env!("CARGO_PKG_VERSION")),
            &text,
            &base_toml,
        ]);
        let study = Self {
            spec,
            text,
            base: tree,
            base_scenario,
            params,
            grids,
            base_toml,
            hash,
        };
        study.check_extremes()?;
        Ok(study)
    }

    /// Every parameter at each of its extremes (the others as in the base): an unknown path,
    /// a value of the wrong type or out of its valid range is reported with the parameter.
    fn check_extremes(&self) -> Result<(), SweepError> {
        let mut problems = Vec::new();
        if let Err(e) = prepare(&self.base_scenario) {
            problems.push(problem("base", e.to_string()));
        }
        for p in &self.params {
            for v in p.dist.probes() {
                let field = format!("param {}", p.path);
                let mut tree = self.base.clone();
                let res = set_in(&mut tree, &p.path, v.clone())
                    .and_then(|()| read_scenario(&tree))
                    .and_then(|s| prepare(&s).map(|_| ()).map_err(|e| e.to_string()));
                if let Err(m) = res {
                    problems.push(problem(
                        field,
                        format!("at {v} the scenario is invalid: {m}"),
                    ));
                    break;
                }
            }
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(SweepError::Invalid(problems))
        }
    }

    /// Grid cells (1 without a grid).
    pub fn cells(&self) -> u64 {
        self.grids.iter().map(|(_, n)| *n as u64).product()
    }

    /// Runs: cells × samples.
    pub fn runs(&self) -> u64 {
        self.cells() * self.spec.samples
    }

    /// Run `run`: its grid values from its cell, the others drawn from its own stream
    /// (ChaCha8 seeded with the study's seed, stream `run`), its scene from
    /// `(scene seed, replicate)`.
    ///
    /// # Errors
    /// The problems of this run's scenario.
    pub fn sample(&self, run: u64) -> Result<Sample, StudyProblem> {
        let (cell, replicate) = (run / self.spec.samples, run % self.spec.samples);
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed);
        rng.set_stream(run);
        let mut grid_at = BTreeMap::new();
        let mut rest = cell;
        for &(k, n) in self.grids.iter().rev() {
            grid_at.insert(k, (rest % n as u64) as usize);
            rest /= n as u64;
        }
        let field = || format!("run {run}");
        let mut tree = self.base.clone();
        let mut values = Vec::with_capacity(self.params.len());
        for (k, p) in self.params.iter().enumerate() {
            let v = match (&p.dist, grid_at.get(&k)) {
                (Dist::Grid(vals), Some(&i)) => vals[i].clone(),
                (d, _) => d
                    .draw(&mut rng)
                    .map_err(|m| problem(field(), format!("{}: {m}", p.path)))?,
            };
            set_in(&mut tree, &p.path, v.clone()).map_err(|m| problem(field(), m))?;
            values.push(v);
        }
        let describe = |values: &[Value]| {
            self.params
                .iter()
                .zip(values)
                .map(|(p, v)| format!("{} = {v}", p.path))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut scenario = read_scenario(&tree)
            .map_err(|m| problem(field(), format!("({}) {m}", describe(&values))))?;
        scenario.name = format!("{}-run{run}", self.spec.name);
        if let Some(sc) = &self.spec.scenes {
            scenario = family_scene(
                &scenario,
                sc.family,
                sc.seed.unwrap_or(self.spec.seed),
                replicate,
            )
            .map_err(|e| problem(field(), format!("({}) {e}", describe(&values))))?;
            scenario.name = format!("{}-run{run}", self.spec.name);
        } else if let Err(e) = prepare(&scenario) {
            return Err(problem(field(), format!("({}) {e}", describe(&values))));
        }
        Ok(Sample {
            run,
            cell,
            replicate,
            values,
            scenario,
        })
    }

    /// Every run's sample, checked, in parallel: the runs in `select`, or the problems of
    /// every run of the study (the first 20 listed) — a study whose distributions reach an
    /// invalid scenario anywhere runs nowhere, whatever the shard.
    ///
    /// # Errors
    /// [`SweepError::Invalid`] with the runs whose scenario is invalid.
    pub fn samples(&self, select: impl Fn(u64) -> bool + Sync) -> Result<Vec<Sample>, SweepError> {
        use rayon::prelude::*;
        // Every run is checked; only the selected ones are kept.
        let all: Vec<Result<Sample, StudyProblem>> = (0..self.runs())
            .into_par_iter()
            .filter_map(|r| match self.sample(r) {
                Ok(_) if !select(r) => None,
                res => Some(res),
            })
            .collect();
        let bad: Vec<StudyProblem> = all.iter().filter_map(|r| r.clone().err()).collect();
        if !bad.is_empty() {
            let n = bad.len();
            let mut shown: Vec<StudyProblem> = bad.into_iter().take(20).collect();
            if n > 20 {
                shown.push(problem("…", format!("{} more runs are invalid", n - 20)));
            }
            return Err(SweepError::Invalid(shown));
        }
        Ok(all.into_iter().filter_map(Result::ok).collect())
    }
}
