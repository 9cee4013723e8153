//! Every method on the same random scenes: what each buys, on scenes nobody tuned for.
//!
//! Each run is scored against the comparison's clearance `d_safe` (the filter's): *safe* means
//! it ran to the end with no contact, no joint past its barrier, its closest approach at least
//! `d_safe − 1 mm` (the margin kept) and no command the plant had to clip. Scenes are drawn one
//! at a time ([`crate::scenes::family_scene`], independent streams, in a family), the runs go in parallel,
//! and each finished run can be journaled ([`Journal`]) so that an interrupted comparison
//! resumes to the same result.

mod journal;
mod method;
mod score;
mod size;
mod table;

pub use journal::{
    CompareError, Journal, merge_shards, parse_runs, read_journal, read_named, runs_csv, shard_file,
};
pub use method::{
    AvoidMethod, DEFAULT_APF_GAIN, DEFAULT_APF_RANGE, DEFAULT_MPC_DISCOUNT, DEFAULT_MPC_DT,
    DEFAULT_MPC_HORIZON, DEFAULT_OBSERVER_GAIN, DEFAULT_OBSERVER_RATE, MPC_CONTROLLER_RATE,
    default_mpc, default_observer, default_potential,
};
pub use score::{MARGIN_TOLERANCE, run_base_drift};
pub use size::{
    BYTES_PER_RUN, CompareEstimate, DEFAULT_MAX_MEMORY_MB, DEFAULT_MAX_SCENES, WORST_REPORT_MB,
};
pub use table::{MethodRow, PAIRS, Paired, Share, aggregate, paired};

use crate::scenes::{SceneFamily, family_scene};
use aiauv_sim::outcome::{RunStatus, StopKind, UnsafeCause};
use aiauv_sim::{FilterSpec, MpcSpec, PerJoint, PotentialSpec, Scenario};
use serde::{Deserialize, Serialize};

/// One run of one method on one scene (a record of `runs.csv`: flat, in column order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareRun {
    /// Scene index.
    pub scene: u64,
    /// Method.
    pub method: AvoidMethod,
    /// `completed`, `stopped` (the run stopped early), `search-failed` or `invalid`.
    pub status: RunStatus,
    /// Why it stopped (`contact`, `joint-limit`, `xi-pole`, …), if it did.
    pub stop: Option<StopKind>,
    /// Ran to `t_end` (no stop of the loop: contact, a joint past its barrier, a ξ configuration
    /// through a pole, divergence), collision-free, the margin kept, never saturated.
    pub safe: bool,
    /// Why the run is not safe, in a word: `contact`, `contact after relaxing`, `joint limit`,
    /// `controller stopped`, `margin lost`, `saturated`, `search failed`, `invalid` (none when
    /// it is safe).
    pub failure: Option<UnsafeCause>,
    /// No contact with a link or an obstacle (while the run lasted).
    pub collision_free: bool,
    /// The closest approach stayed at least `d_safe − 1 mm` ([`MARGIN_TOLERANCE`]).
    pub kept_margin: bool,
    /// No joint past its barrier limit (the physical limit plus the barrier's margin).
    pub joints_within: bool,
    /// ‖q̃‖ < 1e-2 rad at the end of the run, which reached t_end without stopping.
    pub converged: bool,
    /// The plant clipped a command (a joint torque or a thrust asked beyond its limit) at some
    /// output sample; a command on its bound is not saturated.
    pub saturated: bool,
    /// Closest approach over pairs and obstacles (m); at a contact, the clearance there (≤ 0).
    pub min_clearance: Option<f64>,
    /// The clearance at the contact that stopped the run (m, ≤ 0).
    pub clearance_at_contact: Option<f64>,
    /// `‖q̃‖` at the last sample (rad).
    pub final_error: Option<f64>,
    /// Settle time to 1e-2 rad (s).
    pub settle_time: Option<f64>,
    /// `∫‖u‖² dt`.
    pub effort: Option<f64>,
    /// Largest joint torque applied (N·m).
    pub peak_torque: Option<f64>,
    /// Time with a command clipped (s).
    pub clipped_time: Option<f64>,
    /// Largest distance of the base from its start (m).
    pub base_drift: Option<f64>,
    /// Largest rotation of the base from its initial attitude (rad).
    pub base_attitude_drift: Option<f64>,
    /// The stop reason or search failure, in words.
    pub reason: Option<String>,
    /// Wall-clock time (s).
    pub wall_time_s: f64,
}

impl CompareRun {
    /// The record without its wall time (what does not depend on the machine).
    pub fn without_time(&self) -> Self {
        Self {
            wall_time_s: 0.0,
            ..self.clone()
        }
    }
}

/// The comparison's template: case 2 on the AIAUV with capsule links, joint torques limited to
/// 150 N·m, 20 s, at most 20 000 integration steps a run.
pub fn compare_template() -> Scenario {
    let mut s = Scenario::paper_case2();
    s.name = "compare".into();
    s.barriers.link_shape = aiauv_sim::LinkShapeSpec::Capsule;
    s.plant.torque_limit = Some(PerJoint::Scalar(150.0));
    s.simulation.t_end = 20.0;
    s.simulation.rtol = 1e-7;
    s.simulation.atol = 1e-7;
    // A run that needs more steps than this is one whose loop chatters (seed 2027, scene 92 of
    // the robust methods: hours at the default budget); it stops, counted against its method.
    s.simulation.max_steps = 20_000;
    s
}

/// What a comparison runs: every method on scenes `0..scenes` of `seed` (the predicted search
/// only on the first `predicted`), scored against the filter's clearance.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSpec {
    /// The template the scenes are drawn for ([`compare_template`]).
    pub template: Scenario,
    /// The safety filter of the filtered methods; its clearance is `d_safe` for every method.
    pub filter: FilterSpec,
    /// Scenes.
    pub scenes: u64,
    /// Seed of the scenes.
    pub seed: u64,
    /// Scenes the predicted search runs on (the first ones).
    pub predicted: u64,
    /// The family the scenes are drawn from.
    pub family: SceneFamily,
    /// The potential field of `potential-field`.
    pub potential: PotentialSpec,
    /// The MPC of `mpc`.
    pub mpc: MpcSpec,
    /// The methods run (in table order; empty: every one).
    pub only: Vec<AvoidMethod>,
    /// The world every scene is run in (its seeds drawn per scene: [`world_seed`]).
    pub world: aiauv_sim::WorldPreset,
    /// Run only the scenes of this shard (`k % N == i`; `None`: every scene). Not part of the
    /// comparison's [`CompareSpec::identity`]: the shards of one comparison share it.
    pub shard: Option<crate::sweep::Shard>,
}

/// What names a comparison in its journal and its shards' files: every option that changes a
/// run, and the version that ran it (the shard is not among them).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Identity {
    aiauv: String,
    scenes: u64,
    seed: u64,
    predicted: u64,
    filter: FilterSpec,
    family: SceneFamily,
    potential: PotentialSpec,
    only: Vec<AvoidMethod>,
    mpc: MpcSpec,
    // Still water keeps the identity it had before worlds existed (its journals resume).
    #[serde(default, skip_serializing_if = "is_still")]
    world: aiauv_sim::WorldPreset,
}

fn is_still(w: &aiauv_sim::WorldPreset) -> bool {
    *w == aiauv_sim::WorldPreset::Still
}

/// The seed of scene `k`'s world (gusts, sensors, detections) in a comparison of `seed`.
pub fn world_seed(seed: u64, k: u64) -> u64 {
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(k)
}

impl CompareSpec {
    /// The comparison's name (one line of JSON): what its journal and its shards' files begin
    /// with, so that a resume or a merge takes only runs of the same comparison.
    pub fn identity(&self) -> String {
        let id = Identity {
            aiauv: env!("CARGO_PKG_VERSION").into(),
            scenes: self.scenes,
            seed: self.seed,
            predicted: self.predicted,
            filter: self.filter.clone(),
            family: self.family,
            potential: self.potential.clone(),
            only: self.only.clone(),
            mpc: self.mpc.clone(),
            world: self.world,
        };
        // Through a JSON value: its keys sorted, as journals have always been named.
        serde_json::to_value(&id)
            .expect("a comparison serialises")
            .to_string()
    }

    /// The whole comparison (no shard) that [`CompareSpec::identity`] names, on
    /// [`compare_template`].
    ///
    /// # Errors
    /// [`CompareError::Merge`] naming `path` when `line` is no comparison's identity, or one of
    /// another version of aiauv.
    pub fn from_identity(line: &str, path: &std::path::Path) -> Result<Self, CompareError> {
        let fail = |message: String| CompareError::Merge {
            dir: path.into(),
            message,
        };
        let id: Identity = serde_json::from_str(line)
            .map_err(|e| fail(format!("its first line names no comparison ({e})")))?;
        if id.aiauv != env!("CARGO_PKG_VERSION") {
            return Err(fail(format!(
                "it was run by aiauv {}, this is {}: merge with the version that ran it",
                id.aiauv,
                env!("CARGO_PKG_VERSION")
            )));
        }
        Ok(Self {
            template: compare_template(),
            filter: id.filter,
            scenes: id.scenes,
            seed: id.seed,
            predicted: id.predicted,
            family: id.family,
            potential: id.potential,
            mpc: id.mpc,
            only: id.only,
            world: id.world,
            shard: None,
        })
    }

    /// Scene `k` as every method runs it: drawn from its family, in the comparison's world
    /// (seeded per scene).
    ///
    /// # Errors
    /// [`CompareError::Scenario`] when the scene cannot be drawn.
    pub fn scene(&self, k: u64) -> Result<Scenario, CompareError> {
        let scene = family_scene(&self.template, self.family, self.seed, k)?;
        Ok(self.world.apply_seeded(&scene, world_seed(self.seed, k)))
    }

    /// The scenario `method` runs on scene `k` (what `aiauv run` replays).
    ///
    /// # Errors
    /// As [`CompareSpec::scene`].
    pub fn scenario(&self, k: u64, method: AvoidMethod) -> Result<Scenario, CompareError> {
        Ok(method.apply_with(&self.scene(k)?, &self.filter, &self.potential, &self.mpc))
    }

    /// Whether scene `k` is run (it is one of the comparison's, and of its shard).
    pub fn runs_scene(&self, k: u64) -> bool {
        k < self.scenes && self.shard.is_none_or(|s| s.contains(k))
    }

    /// The methods run on scene `k` (none for a scene of another shard).
    pub fn methods(&self, k: u64) -> impl Iterator<Item = AvoidMethod> + '_ {
        let run = self.runs_scene(k);
        AvoidMethod::ALL.into_iter().filter(move |m| {
            run && (self.only.is_empty() || self.only.contains(m))
                && (*m != AvoidMethod::Predicted || k < self.predicted)
        })
    }

    /// The methods the comparison runs (on at least one scene).
    pub fn methods_run(&self) -> usize {
        AvoidMethod::ALL
            .into_iter()
            .filter(|m| {
                (self.only.is_empty() || self.only.contains(m))
                    && (*m != AvoidMethod::Predicted || self.predicted > 0)
            })
            .count()
    }

    /// Runs in all (of the shard, when there is one).
    pub fn runs(&self) -> u64 {
        let chosen = |m: AvoidMethod| self.only.is_empty() || self.only.contains(&m);
        let per = AvoidMethod::ALL
            .into_iter()
            .filter(|m| *m != AvoidMethod::Predicted && chosen(*m))
            .count() as u64;
        // Scenes of the shard among the first `k`: those `j < k` with `j % N == i`.
        let among = |k: u64| match self.shard {
            None => k,
            Some(s) => k / s.count + u64::from(k % s.count > s.index),
        };
        let predicted = if chosen(AvoidMethod::Predicted) {
            among(self.predicted.min(self.scenes))
        } else {
            0
        };
        among(self.scenes)
            .saturating_mul(per)
            .saturating_add(predicted)
    }
}

/// The runs of a comparison: every one, or those done before it was interrupted.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareBatch {
    /// The runs done (those given plus the new ones), in (scene, method) order.
    pub runs: Vec<CompareRun>,
    /// Runs in all.
    pub total: usize,
}

impl CompareBatch {
    /// Whether every run is done.
    pub fn complete(&self) -> bool {
        self.runs.len() == self.total
    }
}

/// Runs the comparison, skipping the runs in `done` (from a journal) and calling `finished` with
/// every new run as it finishes (to journal it). Scenes are drawn one at a time and the runs go in
/// parallel on the current rayon pool; the result does not depend on the threads or the order.
/// A stop requested with [`aiauv_sim::interrupt::request`] (Ctrl-C) ends the batch: no run starts
/// after it, and a run it interrupts is left out (it is no result), so the batch comes back
/// incomplete.
///
/// # Errors
/// [`CompareError::Scenario`] when a scene cannot be drawn; what `finished` returns.
pub fn compare_runs(
    spec: &CompareSpec,
    done: &[CompareRun],
    finished: &(dyn Fn(&CompareRun) -> Result<(), CompareError> + Sync),
) -> Result<CompareBatch, CompareError> {
    use rayon::prelude::*;
    use std::collections::HashSet;
    let have: HashSet<(u64, AvoidMethod)> = done.iter().map(|r| (r.scene, r.method)).collect();
    let stop = aiauv_sim::interrupt::requested;
    let new: Vec<Vec<CompareRun>> = (0..spec.scenes)
        .into_par_iter()
        .filter(|k| spec.runs_scene(*k))
        .map(|k| -> Result<Vec<CompareRun>, CompareError> {
            let todo: Vec<AvoidMethod> = spec
                .methods(k)
                .filter(|m| !have.contains(&(k, *m)))
                .collect();
            if todo.is_empty() || stop() {
                return Ok(Vec::new());
            }
            let scene = spec.scene(k)?;
            todo.par_iter()
                .filter_map(|&m| {
                    if stop() {
                        return None;
                    }
                    let run = m.apply_with(&scene, &spec.filter, &spec.potential, &spec.mpc);
                    let r = score::record(k, m, &run, spec.filter.clearance)?;
                    Some(finished(&r).map(|()| r))
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    let mut runs: Vec<CompareRun> = done
        .iter()
        .filter(|r| spec.methods(r.scene).any(|m| m == r.method))
        .cloned()
        .chain(new.into_iter().flatten())
        .collect();
    runs.sort_by_key(|r| (r.scene, r.method));
    runs.dedup_by_key(|r| (r.scene, r.method));
    Ok(CompareBatch {
        runs,
        total: usize::try_from(spec.runs()).unwrap_or(usize::MAX),
    })
}

/// Runs `methods` on scenes `0..scenes` of `seed` (the predicted search only on the first
/// `predicted` scenes), in parallel; the result is in (scene, method) order whatever the threads
/// (only the runs done when a stop was requested, if one was).
///
/// # Errors
/// [`CompareError::Scenario`] when the template is invalid or a scene cannot be drawn.
pub fn compare(
    template: &Scenario,
    filter: &FilterSpec,
    scenes: u64,
    seed: u64,
    predicted: u64,
) -> Result<Vec<CompareRun>, CompareError> {
    let spec = CompareSpec {
        template: template.clone(),
        filter: filter.clone(),
        scenes,
        seed,
        predicted,
        family: SceneFamily::Default,
        potential: default_potential(),
        mpc: default_mpc(),
        only: Vec::new(),
        world: aiauv_sim::WorldPreset::Still,
        shard: None,
    };
    Ok(compare_runs(&spec, &[], &|_| Ok(()))?.runs)
}
