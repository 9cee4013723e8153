//! The trajectory's layout, built once: an offset per group ([`Columns`]; the groups with
//! sub-columns are the types of `groups.rs`), the names made group by group and checked unique,
//! and the layout of `columns = "state"`.

use super::Run;
use super::groups::{
    BaseColumns, Derived, FilterColumns, Header, MeasuredColumns, StationColumns, TipColumns,
    scalar,
};
use crate::PlantChoice;
use aiauv_control::{BarrierWeights, Reference};

/// Offsets of every quantity in a trajectory row.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub(super) names: Vec<String>,
    /// Joints.
    pub n: usize,
    /// `q1..` (absolute joint angles, rad).
    pub q: Run,
    /// `qdot1..` (rad/s).
    pub qdot: Run,
    /// `xi1..xi2n`.
    pub xi: Run,
    /// The columns each sample evaluates the closed loop for (none with `columns = "state"`).
    pub derived: Option<Derived>,
    /// `tau1..` (N·m), on the AIAUV.
    pub tau: Option<Run>,
    /// On the AIAUV: the base's pose ([`BaseColumns`]).
    pub base: Option<BaseColumns>,
    /// `q_desired1..` (rad), when tracking a trajectory.
    pub q_desired: Option<Run>,
    /// With a safety filter: its columns ([`FilterColumns`]).
    pub filter: Option<FilterColumns>,
    /// `thrust1..` (N): the thruster forces applied, when the filter steers them.
    pub thrust: Option<Run>,
    /// With station-keeping: its columns ([`StationColumns`]).
    pub station: Option<StationColumns>,
    /// With a tip task: its columns ([`TipColumns`]).
    pub tip: Option<TipColumns>,
    /// With `[hardware]` sensors: `q_meas1..`, `qdot_meas1..` (what the controller read at its
    /// last call), added by [`Columns::with_measured`].
    pub measured: Option<MeasuredColumns>,
    /// Scene columns, added by [`super::Trajectory::with_scene`]: `frame<i>_x, frame<i>_y, frame<i>_z`
    /// (world position of the frame of link `i`, its back end, m) for every link, `tip_x, tip_y,
    /// tip_z` (the front end of the last link), then `pos_obstacle_<name>_x, _y, _z` per obstacle
    /// (its reference point in the world at that instant: the centre of a sphere, the end `a` of a
    /// capsule, the point of a half-space).
    pub scene: Option<usize>,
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
        let pairs = Run::new(
            h.named(
                w.model
                    .collision
                    .pairs()
                    .iter()
                    .map(|p| format!("clearance_{}_{}", p.i + 1, p.j + 1)),
            ),
            w.model.collision.pairs().len(),
        );
        let clearance_min = h.named(scalar::NAMES);
        let obstacles = h.named(
            obstacle_names
                .iter()
                .flat_map(|o| [format!("obstacle_{o}"), format!("obstacle_{o}_link")]),
        );
        let (tau, base) = match plant {
            PlantChoice::DoubleIntegrator => (None, None),
            PlantChoice::Aiauv { .. } => {
                (Some(h.numbered("tau", n)), Some(BaseColumns::add(&mut h)))
            }
        };
        let q_desired = (!reference.is_setpoint() || tip).then(|| h.numbered("q_desired", n));
        let filter = filtered.then(|| FilterColumns::add(&mut h, n));
        let thrust = (thrusters > 0).then(|| h.numbered("thrust", thrusters));
        let station = station.then(|| StationColumns::add(&mut h));
        let tip = tip.then(|| TipColumns::add(&mut h));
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
                clearance_min,
                obstacles,
                n_obstacles: obstacle_names.len(),
            }),
            tau,
            base,
            q_desired,
            filter,
            thrust,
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
        let xi = Run::new(names.len(), 2 * n);
        names.extend_from_slice(&self.names[self.xi.range()]);
        let base = self.base.map(|b| {
            let at = names.len();
            names.extend_from_slice(&self.names[b.position..b.position + BaseColumns::LEN]);
            BaseColumns::at(at)
        });
        // A trajectory reference is a function of time alone (a tip task's is not, and a
        // scenario with one is refused this layout).
        let q_desired = self.q_desired.map(|j| {
            let at = names.len();
            names.extend_from_slice(&self.names[j.range()]);
            Run::new(at, n)
        });
        Self {
            names,
            n,
            q: Run::new(1, n),
            qdot: Run::new(1 + n, n),
            xi,
            derived: None,
            tau: None,
            base,
            q_desired,
            filter: None,
            thrust: None,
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
            self.measured = Some(MeasuredColumns {
                q: Run::new(at, n),
                qdot: Run::new(at + n, n),
            });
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
