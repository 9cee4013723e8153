//! Every method on the same random scenes: what each buys, on scenes nobody tuned for.

use crate::scenes::random_scene;
use crate::spec::{FilterSpec, PerJoint, Scenario};
use crate::{RunError, RunOutput, ScenarioError, SimError, run};
use aiauv_control::MarginId;
use serde::Serialize;
use std::time::Instant;

/// A way to avoid obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AvoidMethod {
    /// No barrier weights (β = 0), no filter.
    Baseline,
    /// The paper: barrier weights, ξ(0) from the t = 0 search.
    Paper,
    /// The barrier weights with ξ(0) searched on the predicted run (slow).
    Predicted,
    /// The paper's loop with the safety filter.
    Filter,
    /// No barrier weights, with the safety filter.
    FilterBaseline,
    /// No barrier weights, with the safety filter steering the thrusters too.
    FilterThrusters,
    /// `filter-baseline` with rows robust to the model error it is told (`[filter.uncertainty]`).
    Robust,
    /// `filter-thrusters` with rows robust to the model error it is told.
    RobustThrusters,
}

impl AvoidMethod {
    /// Every method, in table order.
    pub const ALL: [AvoidMethod; 8] = [
        AvoidMethod::Baseline,
        AvoidMethod::Paper,
        AvoidMethod::Predicted,
        AvoidMethod::Filter,
        AvoidMethod::FilterBaseline,
        AvoidMethod::FilterThrusters,
        AvoidMethod::Robust,
        AvoidMethod::RobustThrusters,
    ];

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            AvoidMethod::Baseline => "baseline",
            AvoidMethod::Paper => "paper",
            AvoidMethod::Predicted => "predicted",
            AvoidMethod::Filter => "filter",
            AvoidMethod::FilterBaseline => "filter-baseline",
            AvoidMethod::FilterThrusters => "filter-thrusters",
            AvoidMethod::Robust => "robust",
            AvoidMethod::RobustThrusters => "robust-thrusters",
        }
    }

    /// The scene as this method runs it, with `filter` for the filtered methods.
    pub fn apply(self, scene: &Scenario, filter: &FilterSpec) -> Scenario {
        let mut s = match self {
            AvoidMethod::Baseline
            | AvoidMethod::FilterBaseline
            | AvoidMethod::FilterThrusters
            | AvoidMethod::Robust
            | AvoidMethod::RobustThrusters => scene.baseline(),
            _ => scene.clone(),
        };
        s.xi.predict_horizon = None;
        match self {
            AvoidMethod::Predicted => {
                s.xi.predict_horizon = Some(s.simulation.t_end);
                s.xi.predict_clearance = 0.02;
                s.xi.search_max_evaluations = 200;
            }
            AvoidMethod::Filter | AvoidMethod::FilterBaseline | AvoidMethod::FilterThrusters => {
                s.filter = Some(FilterSpec {
                    thrusters: self == AvoidMethod::FilterThrusters,
                    uncertainty: crate::UncertaintySpec::default(),
                    braking: None,
                    ..filter.clone()
                });
            }
            AvoidMethod::Robust | AvoidMethod::RobustThrusters => {
                s.filter = Some(FilterSpec {
                    thrusters: self == AvoidMethod::RobustThrusters,
                    ..filter.clone()
                });
            }
            _ => {}
        }
        s
    }
}

/// One run of one method on one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRun {
    /// Scene index.
    pub scene: u64,
    /// Method.
    pub method: AvoidMethod,
    /// `completed`, `stopped` (the run stopped early) or `search-failed`.
    pub status: String,
    /// Why it stopped (`contact`, `xi-pole`, …), if it did.
    pub stop: Option<String>,
    /// The stop reason or search failure, in words.
    pub reason: Option<String>,
    /// No contact with a link or an obstacle (while the run lasted).
    pub collision_free: bool,
    /// No joint past its barrier limit (the physical limit plus the barrier's margin).
    pub joints_within: bool,
    /// Ran to `t_end` (no stop of the loop: contact, a joint past its barrier, a ξ configuration
    /// through a pole, divergence), collision-free and never saturated: what a user can call safe.
    pub safe: bool,
    /// Why the run is not safe, in a word: `contact`, `contact after relaxing`, `joint limit`,
    /// `saturated`, `controller stopped`, `search failed` (`None` when it is safe).
    pub failure: Option<String>,
    /// ‖q̃‖ < 1e-2 rad at the end of the run, which reached t_end without stopping.
    pub converged: bool,
    /// Never asked for more torque than the limit (no time saturated).
    pub within_torque: bool,
    /// Smallest clearance over pairs and obstacles (m).
    pub min_clearance: f64,
    /// Settle time to 1e-2 rad (s).
    pub settle_time: Option<f64>,
    /// `∫‖u‖² dt`.
    pub effort: f64,
    /// Largest joint torque (N·m).
    pub peak_torque: f64,
    /// Wall-clock time (s).
    pub wall_time_s: f64,
}

/// A run that did not start: `status` (`search-failed`, `invalid`) and why.
fn not_run(
    scene: u64,
    method: AvoidMethod,
    status: &str,
    reason: String,
    start: Instant,
) -> CompareRun {
    CompareRun {
        scene,
        method,
        status: status.into(),
        stop: None,
        reason: Some(reason),
        collision_free: false,
        joints_within: false,
        safe: false,
        failure: Some(status.to_string().replace('-', " ")),
        converged: false,
        within_torque: false,
        min_clearance: f64::NAN,
        settle_time: None,
        effort: f64::NAN,
        peak_torque: f64::NAN,
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// Whether the run stopped because a robot barrier of this kind was crossed: a pair or an
/// obstacle (a contact), or a joint past its barrier (not a collision).
fn crossed(out: &RunOutput, joint: bool) -> bool {
    match &out.failure {
        Some(SimError::BarrierCrossed {
            robot: true,
            margin,
            ..
        }) => matches!(margin, MarginId::Joint(_)) == joint,
        _ => false,
    }
}

/// Why a run is not safe, in a word (see [`CompareRun::failure`]).
fn failure_cause(
    out: &RunOutput,
    collision_free: bool,
    within_torque: bool,
) -> Option<&'static str> {
    let relaxed = out
        .summary
        .filter
        .as_ref()
        .is_some_and(|f| f.max_slack.iter().any(|v| *v > 0.0));
    if !collision_free {
        Some(if relaxed {
            "contact after relaxing"
        } else {
            "contact"
        })
    } else if crossed(out, true) {
        Some("joint limit")
    } else if out.failure.is_some() {
        Some("controller stopped")
    } else if !within_torque {
        Some("saturated")
    } else {
        None
    }
}

fn record(scene: u64, method: AvoidMethod, s: &Scenario) -> CompareRun {
    let start = Instant::now();
    let out = match run(s) {
        Ok(o) => o,
        Err(RunError::Search(e)) => {
            return not_run(scene, method, "search-failed", e.to_string(), start);
        }
        Err(e) => return not_run(scene, method, "invalid", e.to_string(), start),
    };
    let sm = &out.summary;
    let obst = sm
        .obstacles
        .values()
        .map(|o| o.min_clearance)
        .fold(f64::INFINITY, f64::min);
    let collision_free = !crossed(&out, false) && sm.min_clearance > 0.0 && obst > 0.0;
    let within_torque = sm
        .torque_saturated_time
        .as_ref()
        .is_none_or(|t| t.iter().all(|v| *v == 0.0));
    let failure = failure_cause(&out, collision_free, within_torque);
    CompareRun {
        scene,
        method,
        status: if out.failure.is_some() {
            "stopped"
        } else {
            "completed"
        }
        .into(),
        stop: out.failure.as_ref().map(|f| f.kind().to_string()),
        reason: out.failure.as_ref().map(|f| f.to_string()),
        collision_free,
        joints_within: !crossed(&out, true),
        safe: failure.is_none(),
        failure: failure.map(str::to_string),
        converged: out.failure.is_none() && sm.final_error_norm < 1e-2,
        within_torque,
        min_clearance: sm.min_clearance.min(obst),
        settle_time: sm.settle_time_1e_2,
        effort: sm.control_effort,
        peak_torque: sm.max_abs_tau.unwrap_or(f64::NAN),
        wall_time_s: start.elapsed().as_secs_f64(),
    }
}

/// What one method achieved over the scenes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRow {
    /// Method.
    pub method: AvoidMethod,
    /// Scenes run.
    pub scenes: usize,
    /// Shares (0..1) of scenes collision-free, converged, within the torque limits, and all three.
    pub collision_free: f64,
    /// Converged share.
    pub converged: f64,
    /// Within-torque share.
    pub within_torque: f64,
    /// Collision-free, converged and within torque.
    pub all_three: f64,
    /// Collision-free and within torque (the filter's target).
    pub collision_free_within_torque: f64,
    /// No joint past its barrier.
    pub joints_within: f64,
    /// Safe: ran to the end, collision-free, joints within their barriers, never saturated.
    pub safe: f64,
    /// Median and worst smallest clearance (m).
    pub median_clearance: f64,
    /// Worst.
    pub worst_clearance: f64,
    /// Median settle time of the runs that settled (s).
    pub median_settle: Option<f64>,
    /// Median `∫‖u‖²`.
    pub median_effort: f64,
    /// Median peak torque (N·m).
    pub median_peak_torque: f64,
    /// Median wall time per run (s).
    pub median_wall_time_s: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| !x.is_nan());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The table rows from the runs.
pub fn aggregate(runs: &[CompareRun]) -> Vec<MethodRow> {
    AvoidMethod::ALL
        .iter()
        .filter_map(|&method| {
            let r: Vec<&CompareRun> = runs.iter().filter(|r| r.method == method).collect();
            if r.is_empty() {
                return None;
            }
            let share = |f: &dyn Fn(&CompareRun) -> bool| {
                r.iter().filter(|x| f(x)).count() as f64 / r.len() as f64
            };
            let col = |f: &dyn Fn(&CompareRun) -> f64| r.iter().map(|x| f(x)).collect::<Vec<_>>();
            let settles: Vec<f64> = r.iter().filter_map(|x| x.settle_time).collect();
            Some(MethodRow {
                method,
                scenes: r.len(),
                collision_free: share(&|x| x.collision_free),
                converged: share(&|x| x.converged),
                within_torque: share(&|x| x.within_torque),
                all_three: share(&|x| x.collision_free && x.converged && x.within_torque),
                collision_free_within_torque: share(&|x| x.collision_free && x.within_torque),
                joints_within: share(&|x| x.joints_within),
                safe: share(&|x| x.safe),
                median_clearance: median(col(&|x| x.min_clearance)),
                worst_clearance: col(&|x| x.min_clearance)
                    .into_iter()
                    .filter(|v| !v.is_nan())
                    .fold(f64::INFINITY, f64::min),
                median_settle: (!settles.is_empty()).then(|| median(settles)),
                median_effort: median(col(&|x| x.effort)),
                median_peak_torque: median(col(&|x| x.peak_torque)),
                median_wall_time_s: median(col(&|x| x.wall_time_s)),
            })
        })
        .collect()
}

/// The comparison's template: case 2 on the AIAUV with capsule links, joint torques limited to
/// 150 N·m, 20 s.
pub fn compare_template() -> Scenario {
    let mut s = Scenario::paper_case2();
    s.name = "compare".into();
    s.barriers.link_shape = crate::LinkShapeSpec::Capsule;
    s.plant.torque_limit = Some(PerJoint::Scalar(150.0));
    s.simulation.t_end = 20.0;
    s.simulation.rtol = 1e-7;
    s.simulation.atol = 1e-7;
    s
}

/// Runs `methods` on scenes `0..scenes` of `seed` (the predicted search only on the first
/// `predicted` scenes), in parallel; the result is in (scene, method) order whatever the threads.
///
/// # Errors
/// [`ScenarioError`] when the template is invalid or a scene cannot be drawn.
pub fn compare(
    template: &Scenario,
    filter: &FilterSpec,
    scenes: u64,
    seed: u64,
    predicted: u64,
) -> Result<Vec<CompareRun>, ScenarioError> {
    use rayon::prelude::*;
    let drawn: Vec<Scenario> = (0..scenes)
        .into_par_iter()
        .map(|k| random_scene(template, seed, k))
        .collect::<Result<_, _>>()?;
    let jobs: Vec<(u64, AvoidMethod)> = (0..scenes)
        .flat_map(|k| AvoidMethod::ALL.iter().map(move |m| (k, *m)))
        .filter(|(k, m)| *m != AvoidMethod::Predicted || *k < predicted)
        .collect();
    Ok(jobs
        .par_iter()
        .map(|&(k, m)| record(k, m, &m.apply(&drawn[k as usize], filter)))
        .collect())
}
