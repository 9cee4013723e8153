//! The trajectory's column groups: each names its columns and knows their offsets, so that a
//! reader asks the group (`filter.change`, `base.quaternion`, `derived.obstacle(o)`) instead of
//! counting from its first column. The groups with sub-columns (the filter's, the base's,
//! station-keeping's, the tip task's) also write their values into a row, beside their names: a
//! column of such a group is its name, its offset and its value, here.

use aiauv_control::FilterReport;
use aiauv_control::station::StationConfig;
use aiauv_model::dynamics::quat_to_matrix;
use nalgebra::{Matrix3, Vector3};

use super::Run;

/// Offsets of the columns a sample evaluates the closed loop for: the controller's command and
/// the disturbance at the sample, the clearances and the certificate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Derived {
    /// `u1..`: the game's u* (rad/s²).
    pub u: Run,
    /// `w1..`: the disturbance the double integrator sees, `q̃̈ - u*` (rad/s²).
    pub w: Run,
    /// `clearance_<i>_<j>` per collision pair (m).
    pub pairs: Run,
    /// `clearance_min` (m), then `xi_clearance_min`, `hji1`, `hji2`, `hji1_printed`,
    /// `hji2_printed`, `v1`, `v2`, `h1_sq` at the following offsets.
    pub clearance_min: usize,
    /// `obstacle_<name>` (m) and `obstacle_<name>_link` (1-based) per obstacle.
    pub obstacles: usize,
    /// Number of obstacles.
    pub n_obstacles: usize,
}

/// Offsets of the safety filter's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FilterColumns {
    /// `u_applied1..`: the filtered input (rad/s²), one a joint.
    pub u_applied: Run,
    /// `filter_du`: ‖u_applied − u*‖ (rad/s²).
    pub change: usize,
    /// `filter_active_rows`: the rows active at the optimum.
    pub active_rows: usize,
    /// `filter_slack_contact`, `filter_slack_limit`, `filter_slack_torque`: the largest slack of
    /// each class ([`FilterColumns::SLACKS`] columns).
    pub slack: usize,
}

impl FilterColumns {
    /// The slack columns, one a class of rows.
    pub const SLACKS: usize = aiauv_control::SLACK_CLASSES;

    const NAMES: [&str; 2 + Self::SLACKS] = [
        "filter_du",
        "filter_active_rows",
        "filter_slack_contact",
        "filter_slack_limit",
        "filter_slack_torque",
    ];

    /// The group added to `h`, for `n` joints.
    pub(super) fn add(h: &mut Header, n: usize) -> Self {
        let u_applied = h.numbered("u_applied", n);
        let at = h.named(Self::NAMES);
        Self {
            u_applied,
            change: at,
            active_rows: at + 1,
            slack: at + 2,
        }
    }

    /// The filtered input `u_applied` and the filter's report `r` into `row`.
    pub(super) fn write(&self, row: &mut [f64], u_applied: &[f64], r: &FilterReport) {
        // One column a joint: a wrong length is refused.
        self.u_applied.of_mut(row).copy_from_slice(u_applied);
        row[self.change] = r.change;
        row[self.active_rows] = r.active_rows as f64;
        row[self.slack..self.slack + Self::SLACKS].copy_from_slice(&r.slack);
    }
}

/// The joints the controller read at its last call (with `[hardware]` sensors).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeasuredColumns {
    /// `q_meas1..` (rad).
    pub q: Run,
    /// `qdot_meas1..` (rad/s).
    pub qdot: Run,
}

/// Offsets of the base's pose columns: `base_x, base_y, base_z`, `quat_w..quat_z`, `roll, pitch,
/// yaw`, in that order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BaseColumns {
    /// `base_x, base_y, base_z`: the position in the world (m).
    pub position: usize,
    /// `quat_w, quat_x, quat_y, quat_z`: the attitude, normalised.
    pub quaternion: usize,
    /// `roll, pitch, yaw` (ZYX, rad).
    pub rpy: usize,
}

impl BaseColumns {
    /// The group's columns.
    pub const LEN: usize = 10;

    const NAMES: [&str; Self::LEN] = [
        "base_x", "base_y", "base_z", "quat_w", "quat_x", "quat_y", "quat_z", "roll", "pitch",
        "yaw",
    ];

    /// The group added to `h`.
    pub(super) fn add(h: &mut Header) -> Self {
        Self::at(h.named(Self::NAMES))
    }

    /// The group starting at column `first`.
    pub(super) fn at(first: usize) -> Self {
        Self {
            position: first,
            quaternion: first + 3,
            rpy: first + 7,
        }
    }

    /// The base at position `p` with attitude `qt` (any non-zero quaternion) into `row`: the
    /// position, the normalised quaternion, and roll, pitch, yaw (ZYX).
    pub(super) fn write(&self, row: &mut [f64], p: &[f64], qt: &[f64]) {
        let out = &mut row[self.position..self.position + Self::LEN];
        out[..3].copy_from_slice(p);
        out[3..7].copy_from_slice(&aiauv_model::quaternion::normalised(qt));
        let r = quat_to_matrix(&out[3..7]);
        out[7] = r[(2, 1)].atan2(r[(2, 2)]);
        out[8] = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        out[9] = r[(1, 0)].atan2(r[(0, 0)]);
    }

    /// The base's position (m) in a trajectory row.
    pub fn position_in<'a>(&self, row: &'a [f64]) -> &'a [f64; 3] {
        row[self.position..self.position + 3]
            .try_into()
            .expect("three columns")
    }

    /// The base's attitude quaternion (scalar first) in a trajectory row.
    pub fn quaternion_in<'a>(&self, row: &'a [f64]) -> &'a [f64; 4] {
        row[self.quaternion..self.quaternion + 4]
            .try_into()
            .expect("four columns")
    }

    /// The base's pose in a trajectory row: its position and its rotation matrix.
    pub fn pose_in(&self, row: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
        (
            Vector3::from(*self.position_in(row)),
            quat_to_matrix(self.quaternion_in(row)),
        )
    }
}

/// Offsets of station-keeping's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StationColumns {
    /// `base_drift`: ‖p − p_h‖ (m).
    pub drift: usize,
    /// `base_attitude_error`: the angle of `Q_h⁻¹ Q` (rad).
    pub attitude: usize,
}

impl StationColumns {
    /// The group added to `h`.
    pub(super) fn add(h: &mut Header) -> Self {
        let at = h.named(["base_drift", "base_attitude_error"]);
        Self {
            drift: at,
            attitude: at + 1,
        }
    }

    /// The drift and attitude error of the base at `p` with the unit attitude `qt` from the
    /// hold pose of `hold` into `row`.
    pub(super) fn write(&self, row: &mut [f64], p: &[f64; 3], qt: &[f64; 4], hold: &StationConfig) {
        let d: f64 = (0..3)
            .map(|k| (p[k] - hold.hold_position[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        row[self.drift] = d;
        row[self.attitude] = super::attitude_error(&hold.hold_orientation, qt);
    }
}

/// Offsets of the tip task's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TipColumns {
    /// `tip_target_x, tip_target_y, tip_target_z`: the target now (world, m).
    pub target: usize,
    /// `tip_error`: ‖tip − target‖ (m), the tip at the measured joints and base pose.
    pub error: usize,
    /// `tip_goal_error`: ‖tip − goal‖ (m), the goal the last waypoint.
    pub goal_error: usize,
}

impl TipColumns {
    const NAMES: [&str; 5] = [
        "tip_target_x",
        "tip_target_y",
        "tip_target_z",
        "tip_error",
        "tip_goal_error",
    ];

    /// The group added to `h`.
    pub(super) fn add(h: &mut Header) -> Self {
        let at = h.named(Self::NAMES);
        Self {
            target: at,
            error: at + 3,
            goal_error: at + 4,
        }
    }

    /// The target now, and the tip's distances to it and to the goal, into `row` (world, m).
    pub(super) fn write(
        &self,
        row: &mut [f64],
        tip: &Vector3<f64>,
        target: &[f64; 3],
        goal: &[f64; 3],
    ) {
        row[self.target..self.target + 3].copy_from_slice(target);
        row[self.error] = (tip - Vector3::from(*target)).norm();
        row[self.goal_error] = (tip - Vector3::from(*goal)).norm();
    }
}

impl Derived {
    /// `clearance_<i>_<j>` of collision pair `k` (in the order of the weights' pairs).
    pub fn pair(&self, k: usize) -> usize {
        self.pairs.col(k)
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

/// A header built group by group: each group's offset in it.
pub(super) struct Header(pub(super) Vec<String>);

impl Header {
    /// `prefix1 … prefix{count}`.
    pub(super) fn numbered(&mut self, prefix: &str, count: usize) -> Run {
        let at = self.0.len();
        self.0.extend((1..=count).map(|i| format!("{prefix}{i}")));
        Run::new(at, count)
    }

    /// The given names.
    pub(super) fn named<S: Into<String>>(&mut self, names: impl IntoIterator<Item = S>) -> usize {
        let at = self.0.len();
        self.0.extend(names.into_iter().map(Into::into));
        at
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The base's pose read out of a row: the position as written, and the attitude of the unit
    /// quaternion of a 90° turn about z (`(cos 45°, 0, 0, sin 45°)`) as that turn's matrix.
    #[test]
    fn the_base_pose_is_read_from_its_own_columns() {
        let b = BaseColumns::at(2);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let row = [9.0, 9.0, 1.0, -2.0, 3.0, h, 0.0, 0.0, h, 0.0, 0.0, 0.5, 9.0];
        assert_eq!(b.position_in(&row), &[1.0, -2.0, 3.0]);
        assert_eq!(b.quaternion_in(&row), &[h, 0.0, 0.0, h]);
        let (p, r) = b.pose_in(&row);
        assert_eq!(p, Vector3::new(1.0, -2.0, 3.0));
        let turn = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        assert!((r - turn).abs().max() < 1e-15, "{r}");
    }
}
