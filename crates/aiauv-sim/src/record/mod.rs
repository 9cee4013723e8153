//! The trajectory's columns as a layout built once ([`Columns`]), and the recorder that fills
//! one row per output sample. Values are found by field (an offset), never by a name string;
//! the names are derived from the layout and checked unique.

use crate::PlantChoice;
use aiauv_control::{BarrierWeights, Controller, MarginValues, Reference};
use aiauv_model::ChainPose;
use aiauv_model::dynamics::quat_to_matrix;

mod scene;

/// Offsets of every quantity in a trajectory row.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    names: Vec<String>,
    /// Joints.
    pub n: usize,
    /// `q1..` (absolute joint angles, rad).
    pub q: usize,
    /// `qdot1..` (rad/s).
    pub qdot: usize,
    /// `xi1..xi2n`.
    pub xi: usize,
    /// The columns each sample evaluates the closed loop for (none with `columns = "state"`).
    pub derived: Option<Derived>,
    /// `tau1..` (N·m), on the AIAUV.
    pub tau: Option<usize>,
    /// `base_x, base_y, base_z, quat_w..quat_z, roll, pitch, yaw`, on the AIAUV.
    pub base: Option<usize>,
    /// `q_desired1..` (rad), when tracking a trajectory.
    pub q_desired: Option<usize>,
    /// With a safety filter: `u_applied1..` (the filtered input, rad/s²), then `filter_du`
    /// (‖u_applied − u*‖), `filter_active_rows`, `filter_slack_contact`, `filter_slack_limit`,
    /// `filter_slack_torque`.
    pub filter: Option<usize>,
    /// `thrust1..` (N): the thruster forces applied, when the filter steers them.
    pub thrust: Option<usize>,
    /// Number of thrust columns.
    pub n_thrust: usize,
    /// With station-keeping: `base_drift` (‖p − p_h‖, m) and `base_attitude_error` (the angle of
    /// `Q_h⁻¹ Q`, rad).
    pub station: Option<usize>,
    /// With a tip task: `tip_target_x, tip_target_y, tip_target_z` (the target now, world, m) and
    /// `tip_error` (‖tip − target‖, m, the tip at the measured joints and base pose),
    /// `tip_goal_error` (‖tip − goal‖, m, the goal the last waypoint).
    pub tip: Option<usize>,
    /// With `[hardware]` sensors: `q_meas1..`, `qdot_meas1..` (what the controller read at its
    /// last call), added by [`Columns::with_measured`].
    pub measured: Option<usize>,
    /// Scene columns, added by [`Trajectory::with_scene`]: `frame<i>_x, frame<i>_y, frame<i>_z`
    /// (world position of the frame of link `i`, its back end, m) for every link, `tip_x, tip_y,
    /// tip_z` (the front end of the last link), then `pos_obstacle_<name>_x, _y, _z` per obstacle
    /// (its reference point in the world at that instant: the centre of a sphere, the end `a` of a
    /// capsule, the point of a half-space).
    pub scene: Option<usize>,
}

/// Offsets of the columns a sample evaluates the closed loop for: the controller's command and
/// the disturbance at the sample, the clearances and the certificate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Derived {
    /// `u1..`: the game's u* (rad/s²).
    pub u: usize,
    /// `w1..`: the disturbance the double integrator sees, `q̃̈ - u*` (rad/s²).
    pub w: usize,
    /// `clearance_<i>_<j>` per collision pair (m).
    pub pairs: usize,
    /// Number of collision pairs.
    pub n_pairs: usize,
    /// `clearance_min` (m), then `xi_clearance_min`, `hji1`, `hji2`, `hji1_printed`,
    /// `hji2_printed`, `v1`, `v2`, `h1_sq` at the following offsets.
    pub clearance_min: usize,
    /// `obstacle_<name>` (m) and `obstacle_<name>_link` (1-based) per obstacle.
    pub obstacles: usize,
    /// Number of obstacles.
    pub n_obstacles: usize,
}

impl Derived {
    /// `clearance_<i>_<j>` of collision pair `k` (in the order of the weights' pairs).
    pub fn pair(&self, k: usize) -> usize {
        debug_assert!(k < self.n_pairs, "pair {k} of {}", self.n_pairs);
        self.pairs + k
    }

    /// `obstacle_<name>` of obstacle `o`: its least clearance over the links (m).
    pub fn obstacle(&self, o: usize) -> usize {
        debug_assert!(o < self.n_obstacles, "obstacle {o} of {}", self.n_obstacles);
        self.obstacles + 2 * o
    }

    /// `obstacle_<name>_link` of obstacle `o`: the link nearest it (1-based, stored as a number).
    pub fn obstacle_link(&self, o: usize) -> usize {
        self.obstacle(o) + 1
    }
}

/// Offsets of the scalar columns after `clearance_min`.
pub mod scalar {
    /// `xi_clearance_min`.
    pub const XI_CLEARANCE_MIN: usize = 1;
    /// `hji1`.
    pub const HJI1: usize = 2;
    /// `hji2`.
    pub const HJI2: usize = 3;
    /// `hji1_printed`.
    pub const HJI1_PRINTED: usize = 4;
    /// `hji2_printed`.
    pub const HJI2_PRINTED: usize = 5;
    /// `v1`.
    pub const V1: usize = 6;
    /// `v2`.
    pub const V2: usize = 7;
    /// `h1_sq`.
    pub const H1_SQ: usize = 8;
    /// Names, from `clearance_min` on.
    pub const NAMES: [&str; 9] = [
        "clearance_min",
        "xi_clearance_min",
        "hji1",
        "hji2",
        "hji1_printed",
        "hji2_printed",
        "v1",
        "v2",
        "h1_sq",
    ];
}

const FILTER: [&str; 5] = [
    "filter_du",
    "filter_active_rows",
    "filter_slack_contact",
    "filter_slack_limit",
    "filter_slack_torque",
];

const TIP: [&str; 5] = [
    "tip_target_x",
    "tip_target_y",
    "tip_target_z",
    "tip_error",
    "tip_goal_error",
];

const BASE: [&str; 10] = [
    "base_x", "base_y", "base_z", "quat_w", "quat_x", "quat_y", "quat_z", "roll", "pitch", "yaw",
];

/// A header built group by group: each group's offset in it.
struct Header(Vec<String>);

impl Header {
    /// `prefix1 … prefix{count}`.
    fn numbered(&mut self, prefix: &str, count: usize) -> usize {
        let at = self.0.len();
        self.0.extend((1..=count).map(|i| format!("{prefix}{i}")));
        at
    }

    /// The given names.
    fn named<S: Into<String>>(&mut self, names: impl IntoIterator<Item = S>) -> usize {
        let at = self.0.len();
        self.0.extend(names.into_iter().map(Into::into));
        at
    }
}

impl Columns {
    /// The layout of a run with these weights, obstacles, plant and reference.
    pub fn new(
        w: &BarrierWeights,
        obstacle_names: &[String],
        plant: &PlantChoice,
        reference: &Reference,
        filtered: bool,
        thrusters: usize,
        (station, tip): (bool, bool),
    ) -> Self {
        let n = w.q_d.len();
        let mut h = Header(vec!["t".to_string()]);
        let (q, qdot, u, wc) = (
            h.numbered("q", n),
            h.numbered("qdot", n),
            h.numbered("u", n),
            h.numbered("w", n),
        );
        let xi = h.numbered("xi", 2 * n);
        let pairs = h.named(
            w.collision
                .pairs()
                .iter()
                .map(|p| format!("clearance_{}_{}", p.i + 1, p.j + 1)),
        );
        let clearance_min = h.named(scalar::NAMES);
        let obstacles = h.named(
            obstacle_names
                .iter()
                .flat_map(|o| [format!("obstacle_{o}"), format!("obstacle_{o}_link")]),
        );
        let (tau, base) = match plant {
            PlantChoice::DoubleIntegrator => (None, None),
            PlantChoice::Aiauv { .. } => (Some(h.numbered("tau", n)), Some(h.named(BASE))),
        };
        let q_desired = (!reference.is_setpoint() || tip).then(|| h.numbered("q_desired", n));
        let filter = filtered.then(|| {
            let at = h.numbered("u_applied", n);
            h.named(FILTER);
            at
        });
        let thrust = (thrusters > 0).then(|| h.numbered("thrust", thrusters));
        let station = station.then(|| h.named(["base_drift", "base_attitude_error"]));
        let tip = tip.then(|| h.named(TIP));
        let names = h.0;
        Self {
            names,
            n,
            q,
            qdot,
            xi,
            derived: Some(Derived {
                u,
                w: wc,
                pairs,
                n_pairs: w.collision.pairs().len(),
                clearance_min,
                obstacles,
                n_obstacles: obstacle_names.len(),
            }),
            tau,
            base,
            q_desired,
            filter,
            thrust,
            n_thrust: thrusters,
            station,
            tip,
            measured: None,
            scene: None,
        }
    }

    /// The layout of `columns = "state"` for the same run: `t`, `q`, `q̇`, `ξ`, on the AIAUV the
    /// base pose, and a tracked trajectory's `q_desired`, in that order (the measured joints are
    /// appended after it by [`Columns::with_measured`]). Every other group is absent.
    pub fn state(&self) -> Self {
        let n = self.n;
        let mut names = self.names[..1 + 2 * n].to_vec();
        let xi = names.len();
        names.extend_from_slice(&self.names[self.xi..self.xi + 2 * n]);
        let base = self.base.map(|j| {
            let at = names.len();
            names.extend_from_slice(&self.names[j..j + BASE.len()]);
            at
        });
        // A trajectory reference is a function of time alone (a tip task's is not, and a
        // scenario with one is refused this layout).
        let q_desired = self.q_desired.map(|j| {
            let at = names.len();
            names.extend_from_slice(&self.names[j..j + n]);
            at
        });
        Self {
            names,
            n,
            q: 1,
            qdot: 1 + n,
            xi,
            derived: None,
            tau: None,
            base,
            q_desired,
            filter: None,
            thrust: None,
            n_thrust: 0,
            station: None,
            tip: None,
            measured: None,
            scene: None,
        }
    }

    /// This layout with the measured joints appended ([`Columns::measured`]; unchanged if
    /// present).
    pub fn with_measured(mut self) -> Self {
        if self.measured.is_none() {
            let at = self.names.len();
            let n = self.n;
            self.names.extend((1..=n).map(|i| format!("q_meas{i}")));
            self.names.extend((1..=n).map(|i| format!("qdot_meas{i}")));
            self.measured = Some(at);
        }
        self
    }

    /// Which set of columns this is: [`ColumnSet::State`](crate::ColumnSet::State) when the
    /// derived columns are absent.
    pub fn set(&self) -> crate::ColumnSet {
        match self.derived {
            Some(_) => crate::ColumnSet::All,
            None => crate::ColumnSet::State,
        }
    }

    /// The column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are none (never: `t` is always there).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// `Err(name)` for the first name that appears twice.
    pub fn check_unique(&self) -> Result<(), String> {
        let mut seen = std::collections::HashSet::new();
        match self.names.iter().find(|n| !seen.insert(n.as_str())) {
            Some(n) => Err(n.clone()),
            None => Ok(()),
        }
    }
}

/// Sampled output of a run: a row of [`Columns`] per sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The layout.
    pub layout: Columns,
    /// Values, one row after the other.
    pub values: Vec<f64>,
}

impl Trajectory {
    /// Column names.
    pub fn columns(&self) -> &[String] {
        self.layout.names()
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / self.layout.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let c = self.layout.len();
        &self.values[i * c..(i + 1) * c]
    }
    /// The values of column `j` (an offset of the layout).
    pub fn series(&self, j: usize) -> Vec<f64> {
        (0..self.len()).map(|i| self.row(i)[j]).collect()
    }
    /// A column by name (for users; the library reads by offset).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.layout.names().iter().position(|c| c == name)?;
        Some(self.series(j))
    }
}

/// What the loop knows at a sample, besides the controller's own state.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Time.
    pub t: f64,
    /// Measured joint angles (rad).
    pub q: &'a [f64],
    /// Measured joint rates (rad/s).
    pub qdot: &'a [f64],
    /// Joint accelerations of the plant (`None` if they could not be evaluated).
    pub qdd: Option<&'a [f64]>,
    /// The u* of the command, when it is not the controller's last evaluation (a held command).
    pub u: Option<&'a [f64]>,
    /// The input applied (filtered), when it is not the controller's last evaluation.
    pub u_applied: Option<&'a [f64]>,
    /// The filter's report, when it is not that of the controller's last evaluation.
    pub filter: Option<aiauv_control::FilterReport>,
    /// Base position and (raw) quaternion, on the AIAUV.
    pub base: Option<(&'a [f64], &'a [f64])>,
    /// Joint torques applied, on the AIAUV.
    pub tau: Option<&'a [f64]>,
    /// Thruster forces applied, on the AIAUV.
    pub thrust: Option<&'a [f64]>,
    /// What the sensors gave the controller at its last call (`q`, `q̇`), when not the truth.
    pub measured: Option<(&'a [f64], &'a [f64])>,
}

impl<'a> Sample<'a> {
    /// A sample of the state alone (for [`Recorder::record_state`]): nothing evaluated.
    pub fn state(
        t: f64,
        (q, qdot): (&'a [f64], &'a [f64]),
        base: Option<(&'a [f64], &'a [f64])>,
        measured: Option<(&'a [f64], &'a [f64])>,
    ) -> Self {
        Self {
            t,
            q,
            qdot,
            qdd: None,
            u: None,
            u_applied: None,
            filter: None,
            base,
            tau: None,
            thrust: None,
            measured,
        }
    }
}

/// Fills rows. Allocates only in [`Recorder::new`] and when the trajectory grows.
#[derive(Debug, Clone)]
pub struct Recorder {
    row: Vec<f64>,
    /// The ξ configuration, its pose (when the controller's is not at it) and its clearances.
    xi_q: Vec<f64>,
    xi_pose: ChainPose,
    xi_clearance: Vec<f64>,
    qdd_d: Vec<f64>,
    scratch: Vec<f64>,
    /// The pose of the measured joints, for the tip.
    tip_pose: ChainPose,
}

impl Recorder {
    /// A recorder for the weights of a run.
    pub fn new(w: &BarrierWeights, layout: &Columns) -> Self {
        Self {
            row: vec![0.0; layout.len()],
            xi_q: vec![0.0; layout.n],
            xi_pose: w.chain.new_pose(),
            xi_clearance: vec![0.0; w.collision.pairs().len()],
            qdd_d: vec![0.0; layout.n],
            scratch: vec![0.0; 2 * layout.n],
            tip_pose: w.chain.new_pose(),
        }
    }

    /// One row from the controller's last evaluation (at the sample's measurement and ξ) and the
    /// plant's `s`.
    pub fn record(&mut self, ctrl: &mut Controller, s: &Sample<'_>, out: &mut Trajectory) {
        let c = &out.layout;
        let Some(d) = c.derived else {
            // A state layout: the ξ of the controller's last evaluation, nothing evaluated.
            return self.record_state(s, ctrl.xi_evaluated(), ctrl.reference(), out);
        };
        let n = c.n;
        let row = &mut self.row;
        row[0] = s.t;
        row[c.q..c.q + n].copy_from_slice(s.q);
        row[c.qdot..c.qdot + n].copy_from_slice(s.qdot);
        let (q_d, qd_d) = self.scratch.split_at_mut(n);
        if ctrl.tip_task().is_some() {
            // The tip task's reference is the controller's at its last evaluation (at this
            // sample's measurement in the continuous loop, at the last call when held).
            self.qdd_d.copy_from_slice(ctrl.qdd_desired());
        } else {
            ctrl.reference().eval(s.t, q_d, qd_d, &mut self.qdd_d);
        }
        match s.qdd {
            Some(qdd) => {
                let u = s.u.unwrap_or(ctrl.u_star());
                let ua = s.u_applied.unwrap_or(ctrl.u_applied());
                for i in 0..n {
                    row[d.u + i] = u[i];
                    row[d.w + i] = qdd[i] - self.qdd_d[i] - ua[i];
                }
            }
            None => row[d.u..d.u + 2 * n].fill(f64::NAN),
        }
        row[c.xi..c.xi + 2 * n].copy_from_slice(ctrl.xi_evaluated());
        // The kinematics at ξ are those of the controller's evaluation at ξ, and those at the
        // state those of the certificate's weights at x (computed first for that reason).
        MarginValues::pair_clearances_reusing(
            ctrl.weights(),
            &ctrl.xi_evaluated()[..n],
            ctrl.game().cache_at_xi(),
            (&mut self.xi_q, &mut self.xi_pose),
            &mut self.xi_clearance,
        );
        let cert = ctrl.certificate().ok();
        ctrl.margins();
        let (m, layout) = (ctrl.last_margins(), ctrl.margin_layout());
        row[d.pairs..d.pairs + d.n_pairs].copy_from_slice(&m.pair_clearance);
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        row[d.clearance_min] = min(&m.pair_clearance);
        row[d.clearance_min + scalar::XI_CLEARANCE_MIN] = min(&self.xi_clearance);
        for o in 0..d.n_obstacles {
            let (v, link) = m.nearest_link(layout, o);
            row[d.obstacle(o)] = v;
            row[d.obstacle_link(o)] = (link + 1) as f64;
        }
        let at = d.clearance_min;
        let vals = cert.map_or([f64::NAN; 7], |k| {
            [
                k.hji1,
                k.hji2,
                k.hji1_printed,
                k.hji2_printed,
                k.v1,
                k.v2,
                k.h1_sq,
            ]
        });
        row[at + scalar::HJI1..at + scalar::H1_SQ + 1].copy_from_slice(&vals);
        optional_columns(ctrl, s, c, row);
        intervention_columns(ctrl, s, c, &mut self.tip_pose, row);
        out.values.extend_from_slice(row);
    }
}

/// The optional groups of a full row read off the sample and the controller: the torques, the
/// base pose, the tracked reference, the filter's input and report, the thrust and the measured
/// joints.
fn optional_columns(ctrl: &Controller, s: &Sample<'_>, c: &Columns, row: &mut [f64]) {
    let n = c.n;
    if let (Some(j), Some(tau)) = (c.tau, s.tau) {
        row[j..j + n].copy_from_slice(tau);
    }
    if let (Some(j), Some((p, qt))) = (c.base, s.base) {
        base_columns(p, qt, &mut row[j..j + 10]);
    }
    if let Some(j) = c.q_desired {
        row[j..j + n].copy_from_slice(ctrl.q_desired());
    }
    if let (Some(j), Some(f)) = (c.filter, ctrl.filter()) {
        let ua = s.u_applied.unwrap_or(ctrl.u_applied());
        row[j..j + n].copy_from_slice(ua);
        let r = s.filter.unwrap_or(f.report());
        row[j + n] = r.change;
        row[j + n + 1] = r.active_rows as f64;
        row[j + n + 2..j + n + 5].copy_from_slice(&r.slack);
    }
    if let (Some(j), Some(f)) = (c.thrust, s.thrust)
        && f.len() == c.n_thrust
    {
        row[j..j + c.n_thrust].copy_from_slice(f);
    }
    if let (Some(j), Some((q, qd))) = (c.measured, s.measured) {
        row[j..j + n].copy_from_slice(q);
        row[j + n..j + 2 * n].copy_from_slice(qd);
    }
}

impl Recorder {
    /// One row of a state layout ([`Columns::state`]): `s.t`, `s.q`, `s.q̇`, `xi`, the base pose,
    /// the `reference` at `s.t` when tracking, and the measured joints, evaluating nothing of the
    /// closed loop.
    pub fn record_state(
        &mut self,
        s: &Sample<'_>,
        xi: &[f64],
        reference: &Reference,
        out: &mut Trajectory,
    ) {
        let c = &out.layout;
        let n = c.n;
        if let Some(j) = c.q_desired {
            let (q_d, qd_d) = self.scratch.split_at_mut(n);
            reference.eval(s.t, q_d, qd_d, &mut self.qdd_d);
            self.row[j..j + n].copy_from_slice(q_d);
        }
        let row = &mut self.row;
        row[0] = s.t;
        row[c.q..c.q + n].copy_from_slice(s.q);
        row[c.qdot..c.qdot + n].copy_from_slice(s.qdot);
        row[c.xi..c.xi + 2 * n].copy_from_slice(xi);
        if let (Some(j), Some((p, qt))) = (c.base, s.base) {
            base_columns(p, qt, &mut row[j..j + 10]);
        }
        if let (Some(j), Some((q, qd))) = (c.measured, s.measured) {
            row[j..j + n].copy_from_slice(q);
            row[j + n..j + 2 * n].copy_from_slice(qd);
        }
        out.values.extend_from_slice(row);
    }
}

/// The angle (rad) of `Q_h⁻¹ Q` for unit quaternions `[w, x, y, z]`: `2 atan2(‖ε‖, |η|)`, exact
/// for small angles (where `2 acos η` loses half the digits).
pub fn attitude_error(hold: &[f64; 4], q: &[f64; 4]) -> f64 {
    let h = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        hold[0], hold[1], hold[2], hold[3],
    ));
    let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q[0], q[1], q[2], q[3],
    ));
    let e = h.inverse() * q;
    2.0 * e.imag().norm().atan2(e.w.abs())
}

/// The station-keeping and tip-task columns.
fn intervention_columns(
    ctrl: &Controller,
    s: &Sample<'_>,
    c: &Columns,
    pose: &mut ChainPose,
    row: &mut [f64],
) {
    let base = s
        .base
        .map(|(p, qt)| ([p[0], p[1], p[2]], aiauv_model::quaternion::normalised(qt)));
    let (p, qt) = base.unwrap_or(([0.0; 3], [1.0, 0.0, 0.0, 0.0]));
    if let (Some(j), Some(st)) = (c.station, ctrl.station()) {
        let h = st.config();
        let d: f64 = (0..3)
            .map(|k| (p[k] - h.hold_position[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        row[j] = d;
        row[j + 1] = attitude_error(&h.hold_orientation, &qt);
    }
    if let (Some(j), Some(task)) = (c.tip, ctrl.tip_task()) {
        let (target, _, _) = task.target_at(s.t);
        let chain = &ctrl.weights().chain;
        chain.pose_into(s.q, pose);
        let tip = nalgebra::Vector3::from(p)
            + quat_to_matrix(&qt) * aiauv_control::tip::tip_in_base(chain, pose);
        row[j..j + 3].copy_from_slice(&target);
        row[j + 3] = (tip - nalgebra::Vector3::from(target)).norm();
        let goal = task.config().path.last().copied().unwrap_or(target);
        row[j + 4] = (tip - nalgebra::Vector3::from(goal)).norm();
    }
}

/// Base position, normalised quaternion, and roll, pitch, yaw (ZYX) into `out` (10).
fn base_columns(p: &[f64], qt: &[f64], out: &mut [f64]) {
    out[..3].copy_from_slice(p);
    out[3..7].copy_from_slice(&aiauv_model::quaternion::normalised(qt));
    let r = quat_to_matrix(&out[3..7]);
    out[7] = r[(2, 1)].atan2(r[(2, 2)]);
    out[8] = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    out[9] = r[(1, 0)].atan2(r[(0, 0)]);
}
