//! The trajectory's columns as a layout built once: an offset per quantity ([`Columns`]), the
//! columns a sample evaluates the closed loop for ([`Derived`]) and the names, made from the
//! layout and checked unique.

use crate::PlantChoice;
use aiauv_control::{BarrierWeights, Reference};

/// Offsets of every quantity in a trajectory row.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub(super) names: Vec<String>,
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
    /// With a safety filter: its columns ([`FilterColumns`]).
    pub filter: Option<FilterColumns>,
    /// `thrust1..` (N): the thruster forces applied, when the filter steers them.
    pub thrust: Option<usize>,
    /// Number of thrust columns.
    pub n_thrust: usize,
    /// With station-keeping: its columns ([`StationColumns`]).
    pub station: Option<StationColumns>,
    /// With a tip task: its columns ([`TipColumns`]).
    pub tip: Option<TipColumns>,
    /// With `[hardware]` sensors: `q_meas1..`, `qdot_meas1..` (what the controller read at its
    /// last call), added by [`Columns::with_measured`].
    pub measured: Option<usize>,
    /// Scene columns, added by [`super::Trajectory::with_scene`]: `frame<i>_x, frame<i>_y, frame<i>_z`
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

/// Offsets of the safety filter's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FilterColumns {
    /// `u_applied1..`: the filtered input (rad/s²), one a joint.
    pub u_applied: usize,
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
    pub const SLACKS: usize = 3;
}

/// Offsets of station-keeping's columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StationColumns {
    /// `base_drift`: ‖p − p_h‖ (m).
    pub drift: usize,
    /// `base_attitude_error`: the angle of `Q_h⁻¹ Q` (rad).
    pub attitude: usize,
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
            let u_applied = h.numbered("u_applied", n);
            let at = h.named(FILTER);
            FilterColumns {
                u_applied,
                change: at,
                active_rows: at + 1,
                slack: at + 2,
            }
        });
        let thrust = (thrusters > 0).then(|| h.numbered("thrust", thrusters));
        let station = station.then(|| {
            let at = h.named(["base_drift", "base_attitude_error"]);
            StationColumns {
                drift: at,
                attitude: at + 1,
            }
        });
        let tip = tip.then(|| {
            let at = h.named(TIP);
            TipColumns {
                target: at,
                error: at + 3,
                goal_error: at + 4,
            }
        });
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
