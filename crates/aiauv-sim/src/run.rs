//! The closed loop of the paper's case 1 on the double integrator (13):
//! `x' = [q̇; u* + w]`, `ξ' = (11)`, with `w = w*` or `w = 0`, sampled at a fixed interval,
//! stopped with an error on any barrier crossing, non-finite state or divergence.

use crate::closed_loop::{ClosedLoop, DoubleIntegratorLoop, PlantLoop};
use crate::ode::{Method, Stats, StepError, Stepper};
use crate::predict::{MarginKind, MarginSet, predict_margins};
use crate::prepare::{Prepared, XiMode, prepare};
use crate::search::{Predicted, Prediction, XiSearch, search_xi0_predicted};
use crate::weights::BarrierWeights;
use crate::{DisturbanceMode, PlantModel, RunError, Scenario, SimError};
use aiauv_model::Dynamics;
use aiauv_model::{ChainPose, LinkShape};

use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// Sampled output of a run: named columns, row-major values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Column names (`t`, `q1`.., `qdot1`.., `u1`.., `w1`.., `xi1`.., `clearance_<i>_<j>`..,
    /// `clearance_min`, `xi_clearance_min`, `hji1`, `hji2`, `hji1_printed`, `hji2_printed`, `v1`, `v2`).
    pub columns: Vec<String>,
    /// Values, one row after the other.
    pub values: Vec<f64>,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values
            .len()
            .checked_div(self.columns.len())
            .unwrap_or(0)
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let c = self.columns.len();
        &self.values[i * c..(i + 1) * c]
    }
    /// Index of a column.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    /// A column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.index(name)?;
        Some((0..self.len()).map(|i| self.row(i)[j]).collect())
    }
}

/// Signed distances to every barrier pole, for one configuration: collision margins
/// `d_ij - (l_i + l_j)²`, then joint-limit margins `q_lim² - q²`. Positive = admissible.
struct Monitor {
    pose: ChainPose,
    q: Vec<f64>,
    tmp: Vec<f64>,
}

impl Monitor {
    fn new(w: &BarrierWeights) -> Self {
        let m = w.collision.pairs().len()
            + w.q_d.len()
            + w.obstacles.obstacles.len() * w.obstacles.links.len();
        Self {
            pose: w.chain.new_pose(),
            q: vec![0.0; w.q_d.len()],
            tmp: vec![0.0; m],
        }
    }

    fn margins(&mut self, w: &BarrierWeights, offset: &[f64]) {
        let n = w.q_d.len();
        for i in 0..n {
            self.q[i] = offset[i] + w.q_d[i];
        }
        w.chain.pose_into(&self.q, &mut self.pose);
        let p = w.collision.pairs().len();
        w.collision.margins(&self.pose, &mut self.tmp[..p]);
        for i in 0..n {
            self.tmp[p + i] = w.q_lim[i] * w.q_lim[i] - self.q[i] * self.q[i];
        }
        w.obstacles
            .clearances(&w.chain, &self.pose, &w.context, &mut self.tmp[p + n..]);
    }

    /// First barrier (robot or ξ) whose margin is not positive, for the joint error `q̃` and the
    /// extension `ξ_q`.
    /// With `robot = false` only the ξ configuration is checked (a prediction that looks past
    /// contacts of the robot).
    fn violated(
        &mut self,
        w: &BarrierWeights,
        qe: &[f64],
        xi_q: &[f64],
        robot: bool,
    ) -> Option<(bool, usize)> {
        if robot {
            self.margins(w, qe);
            if let Some(k) = self.tmp.iter().position(|m| !(*m > 0.0)) {
                return Some((true, k));
            }
        }
        // The ξ configuration matters only where the weights have a pole.
        self.margins(w, xi_q);
        self.tmp
            .iter()
            .enumerate()
            .position(|(k, m)| !(*m > 0.0) && Self::has_pole(w, k))
            .map(|k| (false, k))
    }

    /// Whether margin `k` of [`Monitor::margins`] is a pole of the weights (its β ≠ 0).
    fn has_pole(w: &BarrierWeights, k: usize) -> bool {
        let (p, n) = (w.collision.pairs().len(), w.q_d.len());
        if k < p {
            w.beta_c.iter().any(|b| *b != 0.0)
        } else if k < p + n {
            w.beta_l[k - p] != 0.0
        } else {
            w.obstacles.has_pole((k - p - n) / w.obstacles.links.len())
        }
    }

    /// The pole of the weights nearest to the ξ configuration, described, for a run whose step
    /// size collapsed (the controller's weights, evaluated at ξ, are stiff next to a pole).
    fn nearest_pole(&mut self, w: &BarrierWeights, xi_q: &[f64]) -> Option<String> {
        self.margins(w, xi_q);
        let (k, m) = self
            .tmp
            .iter()
            .enumerate()
            .filter(|(k, _)| Self::has_pole(w, *k))
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
        let what = Self::describe(w, false, k).replace(" crossed the ", " is next to the ");
        Some(format!(
            "nearest pole of the weights, margin {m:.1e}: {what}"
        ))
    }

    fn describe(w: &BarrierWeights, robot: bool, k: usize) -> String {
        let (p, n) = (w.collision.pairs().len(), w.q_d.len());
        if k >= p + n {
            let nl = w.obstacles.links.len();
            let (o, l) = ((k - p - n) / nl, w.obstacles.links[(k - p - n) % nl]);
            let name = &w.obstacles.obstacles[o].name;
            return if robot {
                format!("link {} hit obstacle {name:?}", l + 1)
            } else {
                format!(
                    "the ξ configuration of link {} crossed the barrier of obstacle {name:?} (the controller's weights pass a pole)",
                    l + 1
                )
            };
        }
        match (robot, k < p) {
            (true, true) => {
                let pr = w.collision.pairs()[k];
                let shapes = match w.collision.shape() {
                    LinkShape::Sphere => "spheres",
                    LinkShape::Capsule => "capsules",
                };
                format!(
                    "links {} and {} collided (their {shapes} overlap)",
                    pr.i + 1,
                    pr.j + 1
                )
            }
            (true, false) => format!(
                "joint {} crossed its barrier limit ±{:.6} rad",
                k - p + 1,
                w.q_lim[k - p]
            ),
            (false, true) => {
                let pr = w.collision.pairs()[k];
                format!(
                    "the ξ configuration ξ_q + q_d crossed the collision barrier of links {} and {} (the controller's weights pass a pole)",
                    pr.i + 1,
                    pr.j + 1
                )
            }
            (false, false) => format!(
                "the ξ configuration of joint {} crossed the barrier limit ±{:.6} rad (the controller's weights pass a pole)",
                k - p + 1,
                w.q_lim[k - p]
            ),
        }
    }
}

/// Summary of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// `completed` or `failed`.
    pub status: String,
    /// Why the run stopped early.
    pub error: Option<String>,
    /// Last time simulated.
    pub t_final: f64,
    /// `‖q̃(t_final)‖` (rad).
    pub final_error_norm: f64,
    /// `‖q̇(t_final)‖` (rad/s).
    pub final_velocity_norm: f64,
    /// First time after which ‖q̃‖ stays below 1e-2 rad.
    #[serde(rename = "settle_time_1e-2")]
    pub settle_time_1e_2: Option<f64>,
    /// First time after which ‖q̃‖ stays below 1e-3 rad.
    #[serde(rename = "settle_time_1e-3")]
    pub settle_time_1e_3: Option<f64>,
    /// Smallest clearance between link spheres (m) over the samples.
    pub min_clearance: f64,
    /// The pair of links where it occurs, e.g. `3-7`.
    pub min_clearance_pair: String,
    /// When it occurs.
    pub min_clearance_time: f64,
    /// Smallest clearance of every pair.
    pub min_clearance_per_pair: BTreeMap<String, f64>,
    /// Per obstacle: smallest clearance (m), when, and the link.
    pub obstacles: BTreeMap<String, ObstacleClearance>,
    /// Smallest clearance of the ξ configuration (m).
    pub xi_min_clearance: f64,
    /// Largest `|q_i|` (rad).
    pub max_abs_q: f64,
    /// Joint of the largest `|q_i|`.
    pub max_abs_q_joint: usize,
    /// Whether every `|q_i|` stayed within the physical limit.
    pub physical_limits_respected: bool,
    /// Smallest HJI1 (derived form of 10a).
    pub hji1_min: f64,
    /// Largest HJI2 (derived form of 10b).
    pub hji2_max: f64,
    /// Both derived inequalities at every sample.
    pub hji_held: bool,
    /// Smallest printed HJI1.
    pub hji1_printed_min: f64,
    /// Largest printed HJI2.
    pub hji2_printed_max: f64,
    /// Both printed inequalities at every sample.
    pub hji_printed_held: bool,
    /// `∫ ‖u‖² dt`.
    pub control_effort: f64,
    /// `∫ ‖w‖² dt` of the injected disturbance.
    pub disturbance_energy: f64,
    /// `∫ ‖z1‖² dt = ∫ (xᵀQ1x + ‖u‖²) dt` (trapezoid over the samples).
    pub z1_energy: f64,
    /// `∫ ‖w‖² dt` of the disturbance the double integrator sees, `w = q̈ - u*` (trapezoid).
    pub w_energy: f64,
    /// `√(∫‖z1‖² / ∫‖w‖²)`: the attenuation achieved (the game bounds it by γ where (10) holds).
    pub l2_gain_estimate: f64,
    /// `∫ ‖x‖² dt = ∫ (‖q̃‖² + ‖q̇‖²) dt` (trapezoid).
    pub x_energy: f64,
    /// `√(∫‖x‖² / ∫‖w‖²)`: attenuation from the disturbance to the state, independent of `Q1`.
    pub state_gain_estimate: f64,
    /// Largest joint torque (N·m), on the AIAUV.
    pub max_abs_tau: Option<f64>,
    /// Final base roll, pitch, yaw (rad), on the AIAUV.
    pub final_rpy: Option<[f64; 3]>,
    /// The plant model.
    pub plant: String,
    /// ξ(0) used.
    pub xi_initial: Vec<f64>,
    /// `‖ξ(0) - ξ_0‖` (0 when ξ(0) was fixed).
    pub xi_search_distance: f64,
    /// Details of the search, if one ran.
    pub xi_search: Option<XiSearch>,
    /// Integrator and its counters.
    pub solver: SolverSummary,
    /// Number of samples written.
    pub samples: usize,
    /// Wall-clock time of the run (s), search included.
    pub wall_time_s: f64,
}

/// The closest approach to one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleClearance {
    /// Smallest clearance over the samples (m).
    pub min_clearance: f64,
    /// When.
    pub time: f64,
    /// Which link (1-based).
    pub link: usize,
}

/// Integrator settings and counters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverSummary {
    /// `dopri5` or `rk4`.
    pub method: String,
    /// Relative tolerance (dopri5).
    pub rtol: Option<f64>,
    /// Absolute tolerance (dopri5).
    pub atol: Option<f64>,
    /// Step (rk4).
    pub step: Option<f64>,
    /// Counters.
    #[serde(flatten)]
    pub stats: Stats,
}

/// Everything a run produced. `failure` is set when the run stopped early; the trajectory then
/// holds the samples up to that moment.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Samples.
    pub trajectory: Trajectory,
    /// Summary.
    pub summary: Summary,
    /// Why the run stopped early.
    pub failure: Option<SimError>,
}

fn columns<L: ClosedLoop>(sys: &L) -> Vec<String> {
    let w = sys.controller().weights();
    let n = w.q_d.len();
    let mut c = vec!["t".to_string()];
    for p in ["q", "qdot", "u", "w"] {
        c.extend((1..=n).map(|i| format!("{p}{i}")));
    }
    c.extend((1..=2 * n).map(|i| format!("xi{i}")));
    c.extend(
        w.collision
            .pairs()
            .iter()
            .map(|p| format!("clearance_{}_{}", p.i + 1, p.j + 1)),
    );
    for s in [
        "clearance_min",
        "xi_clearance_min",
        "hji1",
        "hji2",
        "hji1_printed",
        "hji2_printed",
        "v1",
        "v2",
        "h1_sq",
    ] {
        c.push(s.into());
    }
    for o in &w.obstacles.obstacles {
        c.push(format!("obstacle_{}", o.name));
        c.push(format!("obstacle_{}_link", o.name));
    }
    c.extend(sys.extra_columns());
    c
}

struct Recorder {
    obst: Vec<f64>,
    row: Vec<f64>,
    clear: Vec<f64>,
    pose: ChainPose,
    q: Vec<f64>,
    x: Vec<f64>,
    dy: Vec<f64>,
    u: Vec<f64>,
}

impl Recorder {
    /// One output row at `(t, y)`: the right-hand side (for `u*`, `q̈`, torques), the
    /// certificate, the clearances. `w` is the disturbance the double integrator sees,
    /// `q̈ - u*` (the injected `w*` in case 1, the model mismatch of (42) in cases 2 and 3).
    fn record<L: ClosedLoop>(&mut self, sys: &mut L, t: f64, y: &[f64], out: &mut Trajectory) {
        let n = sys.controller().n();
        let ok = sys.rhs(t, y, &mut self.dy).is_ok();
        self.u.copy_from_slice(sys.controller().u());
        let mut extra = Vec::new();
        sys.extra_values(y, &mut extra);
        sys.error_state(y, &mut self.x);
        let xo = sys.xi_offset();
        let xi = &y[xo..xo + 2 * n];
        let cert = sys.controller_mut().certify(&self.x, xi).ok();
        let w = sys.controller().weights();
        self.row.clear();
        self.row.push(t);
        self.row.extend((0..n).map(|i| self.x[i] + w.q_d[i]));
        self.row.extend_from_slice(&self.x[n..]);
        if ok {
            self.row.extend_from_slice(&self.u);
            let qdd = &self.dy[sys.qdd_offset()..sys.qdd_offset() + n];
            self.row.extend((0..n).map(|i| qdd[i] - self.u[i]));
        } else {
            self.row.extend(std::iter::repeat_n(f64::NAN, 2 * n));
        }
        self.row.extend_from_slice(xi);
        let clearance_min = |offset: &[f64], rec: &mut Self| {
            for i in 0..n {
                rec.q[i] = offset[i] + w.q_d[i];
            }
            w.chain.pose_into(&rec.q, &mut rec.pose);
            w.collision.clearances(&rec.pose, &mut rec.clear);
            rec.clear.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let xi_min = clearance_min(xi, self);
        let x = self.x.clone();
        let robot_min = clearance_min(&x, self);
        self.row.extend_from_slice(&self.clear);
        self.row.push(robot_min);
        self.row.push(xi_min);
        let c = cert.unwrap_or(h2hinf::Certificate {
            hji1: f64::NAN,
            hji2: f64::NAN,
            hji1_printed: f64::NAN,
            hji2_printed: f64::NAN,
            v1: f64::NAN,
            v2: f64::NAN,
            h1_sq: f64::NAN,
            h2_sq: f64::NAN,
        });
        self.row.extend_from_slice(&[
            c.hji1,
            c.hji2,
            c.hji1_printed,
            c.hji2_printed,
            c.v1,
            c.v2,
            c.h1_sq,
        ]);
        // Clearance to each obstacle (smallest over the links) and the link where it occurs.
        let w = sys.controller().weights();
        let ob = &w.obstacles;
        if !ob.obstacles.is_empty() {
            for i in 0..n {
                self.q[i] = self.x[i] + w.q_d[i];
            }
            w.chain.pose_into(&self.q, &mut self.pose);
            let nl = ob.links.len();
            self.obst.resize(ob.obstacles.len() * nl, 0.0);
            ob.clearances(&w.chain, &self.pose, &w.context, &mut self.obst);
            for o in 0..ob.obstacles.len() {
                let (k, v) = (0..nl)
                    .map(|k| (k, self.obst[o * nl + k]))
                    .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
                self.row.push(v);
                self.row.push((ob.links[k] + 1) as f64);
            }
        }
        self.row.extend_from_slice(&extra);
        out.values.extend_from_slice(&self.row);
    }
}

/// What [`simulate`] produced.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// Samples.
    pub trajectory: Trajectory,
    /// Integrator counters.
    pub stats: Stats,
    /// Why the run stopped early.
    pub failure: Option<SimError>,
    /// `[∫‖u‖² dt, ∫‖w_injected‖² dt]` up to the last step.
    pub quadratures: [f64; 2],
}

/// Integrates a closed loop from `x(0)`, `ξ(0)`, sampling every `dt_out`, stopping with an error
/// on a barrier crossing, a non-finite state or divergence; never panics on a failing run.
pub fn simulate<L: ClosedLoop>(
    sys: &mut L,
    sim: &crate::SimulationSpec,
    method: Method,
    x0: &[f64],
    xi0: &[f64],
) -> Simulated {
    let n = sys.controller().n();
    let mut traj = Trajectory {
        columns: columns(sys),
        values: Vec::new(),
    };
    let pairs = sys.controller().weights().collision.pairs().len();
    let mut rec = Recorder {
        obst: Vec::new(),
        row: Vec::with_capacity(traj.columns.len()),
        clear: vec![0.0; pairs],
        pose: sys.controller().weights().chain.new_pose(),
        q: vec![0.0; n],
        x: vec![0.0; 2 * n],
        dy: vec![0.0; sys.dim()],
        u: vec![0.0; n],
    };
    let (stats, failure, quadratures) =
        integrate(sys, sim, method, x0, xi0, true, &mut |sys, t, y| {
            rec.record(sys, t, y, &mut traj)
        });
    Simulated {
        trajectory: traj,
        stats,
        failure,
        quadratures,
    }
}

/// The integration loop shared by [`simulate`] and the prediction of the ξ(0) search: steps,
/// checks every accepted step (non-finite, divergence, barrier crossings of the robot when
/// `robot_contacts` and of the ξ configuration always), and hands every sample to `sample`.
pub(crate) fn integrate<L: ClosedLoop>(
    sys: &mut L,
    sim: &crate::SimulationSpec,
    method: Method,
    x0: &[f64],
    xi0: &[f64],
    robot_contacts: bool,
    sample: &mut dyn FnMut(&mut L, f64, &[f64]),
) -> (Stats, Option<SimError>, [f64; 2]) {
    let n = sys.controller().n();
    let y0 = sys.initial_state(x0, xi0);
    let mut monitor = Monitor::new(sys.controller().weights());
    let mut stepper = Stepper::new(method, 0.0, &y0, 1e-3);
    let n_samples = (sim.t_end / sim.dt_out + 1e-9).floor() as usize;
    let sample_time = |k: usize| {
        if k == n_samples {
            sim.t_end.min(k as f64 * sim.dt_out)
        } else {
            k as f64 * sim.dt_out
        }
    };
    sample(sys, 0.0, &y0);
    let mut next = 1usize;
    let mut buf = vec![0.0; y0.len()];
    let mut xe = vec![0.0; 2 * n];
    let xo = sys.xi_offset();
    let effort = sys.effort_index();
    let mut failure = None;
    while stepper.t() < sim.t_end {
        if stepper.stats().accepted >= sim.max_steps {
            failure = Some(SimError::MaxSteps {
                time: stepper.t(),
                steps: sim.max_steps,
            });
            break;
        }
        if let Err(e) = stepper.step(sys, sim.t_end) {
            failure = Some(match e {
                StepError::StepSizeTooSmall { t, h, cause } => SimError::StepSizeTooSmall {
                    time: t,
                    h,
                    cause: cause.map(|c| c.to_string()).or_else(|| {
                        let y = stepper.y();
                        sys.set_context(t, y);
                        monitor.nearest_pole(sys.controller().weights(), &y[xo..xo + n])
                    }),
                },
                StepError::System { t, error } => SimError::Controller {
                    time: t,
                    message: error.to_string(),
                },
            });
            break;
        }
        let y = stepper.y();
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            failure = Some(SimError::NonFinite {
                time: stepper.t(),
                component: sys.component_name(i),
            });
            break;
        }
        if let Some(i) = y[..effort]
            .iter()
            .position(|v| v.abs() > sim.divergence_limit)
        {
            failure = Some(SimError::Diverged {
                time: stepper.t(),
                component: sys.component_name(i),
                value: y[i],
                limit: sim.divergence_limit,
            });
            break;
        }
        let mut t_stop = stepper.t();
        sys.error_state(y, &mut xe);
        sys.set_context(stepper.t(), y);
        if let Some((robot, k)) = monitor.violated(
            sys.controller().weights(),
            &xe,
            &y[xo..xo + n],
            robot_contacts,
        ) {
            // Bisection on the dense output for the first time a margin reaches zero.
            let (mut a, mut b) = (stepper.t_prev(), stepper.t());
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                stepper.interpolate(m, &mut buf);
                sys.error_state(&buf, &mut xe);
                sys.set_context(m, &buf);
                if monitor
                    .violated(
                        sys.controller().weights(),
                        &xe,
                        &buf[xo..xo + n],
                        robot_contacts,
                    )
                    .is_some()
                {
                    b = m;
                } else {
                    a = m;
                }
            }
            t_stop = a;
            failure = Some(SimError::BarrierCrossed {
                time: b,
                what: Monitor::describe(sys.controller().weights(), robot, k),
            });
        }
        while next <= n_samples && sample_time(next) <= t_stop + 1e-12 {
            stepper.interpolate(sample_time(next), &mut buf);
            sample(sys, sample_time(next), &buf);
            next += 1;
        }
        if failure.is_some() {
            break;
        }
    }
    let y = stepper.y();
    (stepper.stats(), failure, [y[effort], y[effort + 1]])
}

fn settle_time(t: &[f64], err: &[f64], thr: f64) -> Option<f64> {
    if err.last().is_none_or(|e| !(*e < thr)) {
        return None;
    }
    let last_bad = err.iter().rposition(|e| !(*e < thr));
    Some(match last_bad {
        None => t[0],
        Some(i) => t[i + 1],
    })
}

/// Runs a scenario: validation, ξ(0) search, simulation, summary.
///
/// # Errors
/// [`RunError`] when the scenario is invalid or the ξ(0) search finds nothing. A simulation that
/// stops early is not an error here: [`RunOutput::failure`] says why, and the output keeps what
/// was computed.
pub fn run(s: &Scenario) -> Result<RunOutput, RunError> {
    let start = Instant::now();
    let mut prep = prepare(s)?;
    let x0 = prep.x0();
    let (xi0, search) = match prep.xi.clone() {
        XiMode::Fixed(v) => (v, None),
        XiMode::Search {
            from,
            max_evaluations,
            predict,
        } => {
            let phys = prep.physical_limit.clone();
            let predicted =
                predict.and_then(|(horizon, clearance)| predictor(&prep, horizon, clearance));
            let r = search_xi0_predicted(
                &mut prep.controller,
                &x0,
                &from,
                &phys,
                max_evaluations,
                predicted,
            )?;
            (r.xi0.clone(), Some(r))
        }
    };
    let worst = prep.disturbance == DisturbanceMode::WorstCase;
    let sim = prep.scenario.simulation.clone();
    let out = match s.plant.model {
        PlantModel::DoubleIntegrator => {
            let mut sys = DoubleIntegratorLoop {
                ctrl: &mut prep.controller,
                worst_case: worst,
            };
            simulate(&mut sys, &sim, prep.method, &x0, &xi0)
        }
        PlantModel::Aiauv => {
            let method = prep.method;
            let mut sys = plant_loop(&mut prep, worst);
            simulate(&mut sys, &sim, method, &x0, &xi0)
        }
    };
    let summary = summarize(&prep, &out, xi0, search, start.elapsed().as_secs_f64());
    Ok(RunOutput {
        trajectory: out.trajectory,
        summary,
        failure: out.failure,
    })
}

/// The prediction of the trajectory-constrained ξ(0) search: the scenario's own closed loop over
/// `horizon`, every barrier margin of the weights kept at `clearance` (joints within their
/// physical limits, torques within `xi.predict_max_torque`). `None` when there is nothing to
/// constrain: without barrier weights (β = 0) there is no pole to keep off.
pub fn predictor(prep: &Prepared, horizon: f64, clearance: f64) -> Option<Predicted<'static>> {
    let own = prep.clone();
    let mut set = MarginSet::of(own.weights());
    if let Some(tau) = own.scenario.xi.predict_max_torque {
        set = set.with_torque_limit(own.n, tau);
    }
    if set.is_empty() {
        return None;
    }
    let required = set
        .kinds
        .iter()
        .map(|k| match k {
            MarginKind::Joint(_) | MarginKind::Torque(..) => 0.0,
            _ => clearance,
        })
        .collect();
    let mut sim = own.scenario.simulation.clone();
    sim.t_end = horizon;
    let (x0, phys) = (own.x0(), own.physical_limit.clone());
    let worst = own.disturbance == DisturbanceMode::WorstCase;
    let names = set.names.clone();
    let predict = move |xi0: &[f64]| -> Prediction {
        let mut own = own.clone();
        let mut out = vec![0.0; set.len()];
        let method = own.method;
        let r = match own.scenario.plant.model {
            PlantModel::DoubleIntegrator => {
                let mut sys = DoubleIntegratorLoop {
                    ctrl: &mut own.controller,
                    worst_case: worst,
                };
                predict_margins(&mut sys, &set, &sim, method, &phys, &x0, xi0, &mut out)
            }
            PlantModel::Aiauv => {
                let mut sys = plant_loop(&mut own, worst);
                predict_margins(&mut sys, &set, &sim, method, &phys, &x0, xi0, &mut out)
            }
        };
        Prediction {
            margins: out,
            failure: r.map(|e| (e.time() / horizon, e.to_string())),
        }
    };
    Some(Predicted {
        names,
        required,
        predict: Box::new(predict),
    })
}

/// The closed loop on the AIAUV of a prepared scenario.
pub fn plant_loop(prep: &mut Prepared, worst_case: bool) -> PlantLoop<'_> {
    let pl = prep.scenario.plant.clone();
    let plant = Dynamics::new(prep.vehicle.clone()).expect("validated vehicle");
    let m = prep.vehicle.thrusters.len();
    let thrust = if pl.thrust.is_empty() {
        vec![0.0; m]
    } else {
        pl.thrust.clone()
    };
    PlantLoop::new(
        &mut prep.controller,
        plant,
        pl.inertia_estimate,
        pl.drag_estimate,
        worst_case,
        thrust,
    )
}

fn summarize(
    prep: &Prepared,
    out: &Simulated,
    xi0: Vec<f64>,
    search: Option<XiSearch>,
    wall: f64,
) -> Summary {
    let (tr, stats, failure, quad) = (
        &out.trajectory,
        out.stats,
        out.failure.as_ref(),
        out.quadratures,
    );
    let n = prep.n;
    let col = |s: &str| tr.column(s).unwrap_or_default();
    let t = col("t");
    let rows = tr.len();
    let norm = |prefix: &str, offset: &[f64]| -> Vec<f64> {
        let cols: Vec<Vec<f64>> = (1..=n).map(|i| col(&format!("{prefix}{i}"))).collect();
        (0..rows)
            .map(|r| {
                (0..n)
                    .map(|i| (cols[i][r] - offset[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .collect()
    };
    let err = norm("q", &prep.q_d);
    let vel = norm("qdot", &vec![0.0; n]);
    let w = prep.weights();
    let mut per_pair = BTreeMap::new();
    let (mut min_c, mut min_pair, mut min_t) = (f64::INFINITY, String::new(), f64::NAN);
    for p in w.collision.pairs() {
        let name = format!("{}-{}", p.i + 1, p.j + 1);
        let c = col(&format!("clearance_{}_{}", p.i + 1, p.j + 1));
        let (k, v) =
            c.iter().enumerate().fold(
                (0, f64::INFINITY),
                |a, (k, v)| if *v < a.1 { (k, *v) } else { a },
            );
        if v < min_c {
            (min_c, min_pair, min_t) = (v, name.clone(), t.get(k).copied().unwrap_or(f64::NAN));
        }
        per_pair.insert(name, v);
    }
    let mut obstacles = BTreeMap::new();
    for o in &w.obstacles.obstacles {
        let c = col(&format!("obstacle_{}", o.name));
        let l = col(&format!("obstacle_{}_link", o.name));
        let (k, v) =
            c.iter().enumerate().fold(
                (0, f64::INFINITY),
                |a, (k, v)| if *v < a.1 { (k, *v) } else { a },
            );
        obstacles.insert(
            o.name.clone(),
            ObstacleClearance {
                min_clearance: v,
                time: t.get(k).copied().unwrap_or(f64::NAN),
                link: l.get(k).map_or(0, |x| *x as usize),
            },
        );
    }
    let (mut max_q, mut max_j, mut phys_ok) = (0.0_f64, 0, true);
    for i in 0..n {
        for v in col(&format!("q{}", i + 1)) {
            if v.abs() > max_q {
                (max_q, max_j) = (v.abs(), i + 1);
            }
            if v.abs() > prep.physical_limit[i] * (1.0 + 1e-9) {
                phys_ok = false;
            }
        }
    }
    let min = |v: Vec<f64>| {
        v.into_iter().fold(
            f64::INFINITY,
            |a, b| if b < a || b.is_nan() { b } else { a },
        )
    };
    let max = |v: Vec<f64>| {
        v.into_iter().fold(
            f64::NEG_INFINITY,
            |a, b| if b > a || b.is_nan() { b } else { a },
        )
    };
    let (h1, h2, h1p, h2p) = (
        min(col("hji1")),
        max(col("hji2")),
        min(col("hji1_printed")),
        max(col("hji2_printed")),
    );
    // ∫ ‖z1‖² = ∫ xᵀQ1x + ‖u‖², trapezoid over samples.
    let h1sq = col("h1_sq");
    let us: Vec<Vec<f64>> = (1..=n).map(|i| col(&format!("u{i}"))).collect();
    let z1: Vec<f64> = (0..rows)
        .map(|r| h1sq[r] + (0..n).map(|i| us[i][r].powi(2)).sum::<f64>())
        .collect();
    let trapezoid = |f: &[f64]| {
        (1..rows)
            .map(|r| 0.5 * (f[r] + f[r - 1]) * (t[r] - t[r - 1]))
            .sum::<f64>()
    };
    let z1_energy = trapezoid(&z1);
    let ws: Vec<Vec<f64>> = (1..=n).map(|i| col(&format!("w{i}"))).collect();
    let w2: Vec<f64> = (0..rows)
        .map(|r| (0..n).map(|i| ws[i][r].powi(2)).sum::<f64>())
        .collect();
    let w_energy = trapezoid(&w2);
    let x2: Vec<f64> = (0..rows)
        .map(|r| err[r] * err[r] + vel[r] * vel[r])
        .collect();
    let x_energy = trapezoid(&x2);
    let taus: Vec<Vec<f64>> = (1..=n)
        .filter_map(|i| tr.column(&format!("tau{i}")))
        .collect();
    let max_abs_tau =
        (!taus.is_empty()).then(|| taus.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs())));
    let final_rpy = tr.column("roll").and_then(|r| {
        let (p, y) = (col("pitch"), col("yaw"));
        Some([*r.last()?, *p.last()?, *y.last()?])
    });
    let (method, rtol, atol, step) = match prep.method {
        Method::Dopri5 { rtol, atol } => ("dopri5", Some(rtol), Some(atol), None),
        Method::Rk4 { h } => ("rk4", None, None, Some(h)),
    };
    Summary {
        scenario: prep.scenario.name.clone(),
        status: if failure.is_some() {
            "failed"
        } else {
            "completed"
        }
        .into(),
        error: failure.map(|f| f.to_string()),
        t_final: t.last().copied().unwrap_or(0.0),
        final_error_norm: err.last().copied().unwrap_or(f64::NAN),
        final_velocity_norm: vel.last().copied().unwrap_or(f64::NAN),
        settle_time_1e_2: if failure.is_some() {
            None
        } else {
            settle_time(&t, &err, 1e-2)
        },
        settle_time_1e_3: if failure.is_some() {
            None
        } else {
            settle_time(&t, &err, 1e-3)
        },
        min_clearance: min_c,
        min_clearance_pair: min_pair,
        min_clearance_time: min_t,
        min_clearance_per_pair: per_pair,
        obstacles,
        xi_min_clearance: min(col("xi_clearance_min")),
        max_abs_q: max_q,
        max_abs_q_joint: max_j,
        physical_limits_respected: phys_ok,
        hji1_min: h1,
        hji2_max: h2,
        hji_held: h1 >= 0.0 && h2 <= 0.0,
        hji1_printed_min: h1p,
        hji2_printed_max: h2p,
        hji_printed_held: h1p >= 0.0 && h2p <= 0.0,
        control_effort: quad[0],
        disturbance_energy: quad[1],
        z1_energy,
        w_energy,
        l2_gain_estimate: if w_energy > 0.0 {
            (z1_energy / w_energy).sqrt()
        } else {
            f64::NAN
        },
        x_energy,
        state_gain_estimate: if w_energy > 0.0 {
            (x_energy / w_energy).sqrt()
        } else {
            f64::NAN
        },
        max_abs_tau,
        final_rpy,
        plant: format!("{:?}", prep.scenario.plant.model),
        xi_search_distance: search.as_ref().map_or(0.0, |s| s.distance),
        xi_initial: xi0,
        xi_search: search,
        solver: SolverSummary {
            method: method.into(),
            rtol,
            atol,
            step,
            stats,
        },
        samples: rows,
        wall_time_s: wall,
    }
}
