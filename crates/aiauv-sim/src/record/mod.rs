//! The trajectory: its layout (`layout.rs`, [`Columns`]) with its typed groups (`groups.rs`),
//! the recorder that fills one row per output sample ([`Recorder`]), and the scene columns
//! (`scene.rs`). Values are found by field (an offset), never by a name string.

use aiauv_control::{BarrierWeights, Controller, MarginValues, Reference};
use aiauv_model::ChainPose;
use aiauv_model::dynamics::quat_to_matrix;

mod groups;
mod layout;
mod run;
mod scene;

pub use groups::{
    BaseColumns, Derived, FilterColumns, MeasuredColumns, StationColumns, TipColumns, scalar,
};
pub use layout::Columns;
pub use run::Run;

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
            xi_pose: w.model.chain.new_pose(),
            xi_clearance: vec![0.0; w.model.collision.pairs().len()],
            qdd_d: vec![0.0; layout.n],
            scratch: vec![0.0; 2 * layout.n],
            tip_pose: w.model.chain.new_pose(),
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
        c.q.of_mut(row).copy_from_slice(s.q);
        c.qdot.of_mut(row).copy_from_slice(s.qdot);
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
                    row[d.u.col(i)] = u[i];
                    row[d.w.col(i)] = qdd[i] - self.qdd_d[i] - ua[i];
                }
            }
            None => {
                d.u.of_mut(row).fill(f64::NAN);
                d.w.of_mut(row).fill(f64::NAN);
            }
        }
        c.xi.of_mut(row).copy_from_slice(ctrl.xi_evaluated());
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
        d.pairs.of_mut(row).copy_from_slice(&m.pair_clearance);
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
    if let (Some(j), Some(tau)) = (c.tau, s.tau) {
        j.of_mut(row).copy_from_slice(tau);
    }
    if let (Some(b), Some((p, qt))) = (c.base, s.base) {
        b.write(row, p, qt);
    }
    if let Some(j) = c.q_desired {
        j.of_mut(row).copy_from_slice(ctrl.q_desired());
    }
    if let (Some(fc), Some(f)) = (c.filter, ctrl.filter()) {
        let ua = s.u_applied.unwrap_or(ctrl.u_applied());
        fc.write(row, ua, &s.filter.unwrap_or(f.report()));
    }
    if let (Some(j), Some(f)) = (c.thrust, s.thrust)
        && f.len() == j.len()
    {
        j.of_mut(row).copy_from_slice(f);
    }
    if let (Some(j), Some((q, qd))) = (c.measured, s.measured) {
        j.q.of_mut(row).copy_from_slice(q);
        j.qdot.of_mut(row).copy_from_slice(qd);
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
            j.of_mut(&mut self.row).copy_from_slice(q_d);
        }
        let row = &mut self.row;
        row[0] = s.t;
        c.q.of_mut(row).copy_from_slice(s.q);
        c.qdot.of_mut(row).copy_from_slice(s.qdot);
        c.xi.of_mut(row).copy_from_slice(xi);
        if let (Some(b), Some((p, qt))) = (c.base, s.base) {
            b.write(row, p, qt);
        }
        if let (Some(j), Some((q, qd))) = (c.measured, s.measured) {
            j.q.of_mut(row).copy_from_slice(q);
            j.qdot.of_mut(row).copy_from_slice(qd);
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
    if let (Some(sc), Some(st)) = (c.station, ctrl.station()) {
        sc.write(row, &p, &qt, st.config());
    }
    if let (Some(tc), Some(task)) = (c.tip, ctrl.tip_task()) {
        let (target, _, _) = task.target_at(s.t);
        let chain = &ctrl.weights().model.chain;
        chain.pose_into(s.q, pose);
        let tip = nalgebra::Vector3::from(p)
            + quat_to_matrix(&qt) * aiauv_control::tip::tip_in_base(chain, pose);
        let goal = task.config().path.last().copied().unwrap_or(target);
        tc.write(row, &tip, &target, &goal);
    }
}
