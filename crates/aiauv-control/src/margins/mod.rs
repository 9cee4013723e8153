//! The one description of every barrier margin: which margins a set of weights has
//! ([`MarginLayout`], built once) and their values at one configuration ([`MarginValues`],
//! reused). The component, the simulator's monitor, the prediction, the ξ(0) search, the recorder,
//! the report and the error messages all ask these two; nobody recomputes offsets or matches a
//! margin's kind to word a message.
//!
//! Order: the collision pairs of (50), then the joints of (47), then every (obstacle, link) pair
//! of the obstacle barrier, obstacle-major.
//!
//! Each kind of margin answers the readers' questions (its name, what its crossing is called,
//! which links it involves and where on the robot it is crossed) and gives its row of the safety
//! filter (its `h`, `ḣ` and `ḧ`'s coefficients, module `row`) in a file of its own: `pair.rs` for
//! the collision pairs, `joint.rs` for the joint limits, `obstacle.rs` for the (obstacle, link)
//! pairs (its distance screen in `obstacle_bounds.rs`); this file only dispatches. A new kind of
//! barrier adds a variant to [`MarginId`], its file here, its arm in each `match` below, its
//! values in `values.rs` and its term of the weights (`weights.rs`).

mod joint;
mod obstacle;
mod obstacle_bounds;
mod pair;
mod row;
mod sliding;
mod values;

pub(crate) use obstacle_bounds::{LinkRates, Screen, obstacle_screen};
pub(crate) use row::RowGeometry;
pub use values::MarginValues;

use crate::BarrierWeights;
use crate::filter_inputs::FilterState;
use aiauv_model::{ChainPose, WorldContext};
use nalgebra::Vector3;
use std::fmt;

/// One barrier margin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum MarginId {
    /// Collision pair `k` of (50) (0-based index into the pair list).
    Pair(usize),
    /// Joint `i` (0-based): its limit barrier (47).
    Joint(usize),
    /// Obstacle `obstacle` (0-based) against link `link` (0-based link number).
    Obstacle {
        /// Obstacle index.
        obstacle: usize,
        /// Link number (0-based).
        link: usize,
    },
}

impl MarginId {
    /// Whether crossing this margin is a contact (two links, or a link and an obstacle), as
    /// opposed to a joint past its limit's barrier.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert!(MarginId::Pair(0).is_contact());
    /// assert!(MarginId::Obstacle { obstacle: 0, link: 3 }.is_contact());
    /// assert!(!MarginId::Joint(2).is_contact());
    /// ```
    pub fn is_contact(&self) -> bool {
        !self.is_joint_limit()
    }

    /// Whether this is a joint's limit barrier (47).
    pub fn is_joint_limit(&self) -> bool {
        matches!(self, MarginId::Joint(_))
    }

    /// The sides of the margin a barrier row watches, one row each: a joint's limit has two (its
    /// upper, `true`, then its lower), a contact one.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert_eq!(MarginId::Joint(2).sides(), &[true, false]);
    /// assert_eq!(MarginId::Pair(0).sides(), &[false]);
    /// assert_eq!(MarginId::Obstacle { obstacle: 0, link: 3 }.sides(), &[false]);
    /// ```
    pub fn sides(&self) -> &'static [bool] {
        if self.is_joint_limit() {
            &[true, false]
        } else {
            &[false]
        }
    }

    /// The pair (0-based index into the pair list) of a collision-pair margin.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert_eq!(MarginId::Pair(4).pair(), Some(4));
    /// assert_eq!(MarginId::Joint(4).pair(), None);
    /// ```
    pub fn pair(&self) -> Option<usize> {
        match *self {
            MarginId::Pair(k) => Some(k),
            _ => None,
        }
    }

    /// The obstacle and the link (both 0-based) of an (obstacle, link) margin.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert_eq!(MarginId::Obstacle { obstacle: 1, link: 6 }.obstacle(), Some((1, 6)));
    /// assert_eq!(MarginId::Pair(0).obstacle(), None);
    /// ```
    pub fn obstacle(&self) -> Option<(usize, usize)> {
        match *self {
            MarginId::Obstacle { obstacle, link } => Some((obstacle, link)),
            _ => None,
        }
    }
}

/// Where a margin is spoken of, which decides how [`MarginLayout::say`] words it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MarginEvent {
    /// The robot's configuration crossed it (located between two integration steps).
    Crossed,
    /// The ξ configuration crossed it: the controller's weights pass a pole.
    XiCrossed,
    /// The ξ configuration is next to it: why a step size collapses.
    XiNear,
    /// A predicted run tracks it: the name of its predicted physical margin.
    Predicted,
    /// A recorded sample is past it (the clearance columns negative).
    Sampled,
}

/// Where on the robot a margin is crossed ([`MarginLayout::locate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    /// The point in the world: between the closest points of a pair, on the link's surface
    /// facing the obstacle, at the joint's origin.
    pub point: Vector3<f64>,
    /// The links (0-based) involved: both of a pair, the obstacle's link, the two a joint joins.
    pub links: Vec<usize>,
}

/// The margins of a set of weights, in a fixed order.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginLayout {
    ids: Vec<MarginId>,
    pairs: Vec<(usize, usize)>,
    obstacle_names: Vec<String>,
    obstacle_links: Vec<usize>,
    joints: usize,
}

impl MarginLayout {
    /// The margins of `w`; `obstacle_names` name the obstacles in messages (`#k` where absent).
    pub fn new(w: &BarrierWeights, obstacle_names: &[String]) -> Self {
        let pairs: Vec<(usize, usize)> = w.collision.pairs().iter().map(|p| (p.i, p.j)).collect();
        let mut ids: Vec<MarginId> = (0..pairs.len()).map(MarginId::Pair).collect();
        let joints = w.q_d.len();
        ids.extend((0..joints).map(MarginId::Joint));
        for obstacle in 0..w.obstacles.count() {
            for &link in &w.obstacles.links {
                ids.push(MarginId::Obstacle { obstacle, link });
            }
        }
        let obstacle_names = (0..w.obstacles.count())
            .map(|o| {
                obstacle_names
                    .get(o)
                    .cloned()
                    .unwrap_or_else(|| format!("#{}", o + 1))
            })
            .collect();
        Self {
            ids,
            pairs,
            obstacle_names,
            obstacle_links: w.obstacles.links.clone(),
            joints,
        }
    }

    /// Every margin, in order.
    pub fn ids(&self) -> &[MarginId] {
        &self.ids
    }

    /// Number of margins.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Number of collision pairs.
    pub fn pairs(&self) -> usize {
        self.pairs.len()
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Number of obstacles.
    pub fn obstacles(&self) -> usize {
        self.obstacle_names.len()
    }

    /// The links checked against the obstacles (0-based).
    pub fn obstacle_links(&self) -> &[usize] {
        &self.obstacle_links
    }

    /// Name of obstacle `o`.
    pub fn obstacle_name(&self, o: usize) -> &str {
        &self.obstacle_names[o]
    }

    /// Position of `id` in [`MarginLayout::ids`].
    pub fn index(&self, id: MarginId) -> Option<usize> {
        match id {
            MarginId::Pair(k) => (k < self.pairs.len()).then_some(k),
            MarginId::Joint(i) => (i < self.joints).then_some(self.pairs.len() + i),
            MarginId::Obstacle { obstacle, link } => {
                let k = self.obstacle_links.iter().position(|l| *l == link)?;
                (obstacle < self.obstacles()).then_some(
                    self.pairs.len() + self.joints + obstacle * self.obstacle_links.len() + k,
                )
            }
        }
    }

    /// Whether `id` is a pole of the weights `w` (its β, and an obstacle's weight, ≠ 0).
    pub fn has_pole(&self, w: &BarrierWeights, id: MarginId) -> bool {
        match id {
            MarginId::Pair(_) => pair::has_pole(w),
            MarginId::Joint(i) => joint::has_pole(w, i),
            MarginId::Obstacle { obstacle, .. } => obstacle::has_pole(w, obstacle),
        }
    }

    /// What `id` is, for messages: `links 3 and 7`, `joint 2`, `link 7 and obstacle "pipe"`.
    pub fn describe(&self, id: MarginId) -> MarginName<'_> {
        MarginName { layout: self, id }
    }

    /// What happened to margin `id` at `event`, in words, with the weights `w` the margin
    /// belongs to (the barrier limits and link shapes they name):
    ///
    /// | | pair | joint | (obstacle, link) |
    /// |---|---|---|---|
    /// | `Crossed` | `links 3 and 7 collided (their capsules overlap)` | `joint 2 crossed its barrier limit ±1.000000 rad` | `link 7 hit obstacle "pipe"` |
    /// | `Predicted` | `predicted clearance of links 3 and 7` | `predicted physical limit of joint 2` | `predicted clearance of link 7 to obstacle "pipe"` |
    /// | `Sampled` | `links 3 and 7 overlap` | `joint 2 at its limit` | `link 7 touches obstacle pipe` |
    ///
    /// and the ξ configuration's `XiCrossed` (`the ξ configuration of joint 2 crossed the
    /// barrier limit ±1.000000 rad (the controller's weights pass a pole)`) and `XiNear` (the
    /// same, `is next to the` for `crossed the`).
    pub fn say(&self, w: &BarrierWeights, id: MarginId, event: MarginEvent) -> String {
        match id {
            MarginId::Pair(k) => pair::say(self.pairs[k], w, event),
            MarginId::Joint(i) => joint::say(i, w, event),
            MarginId::Obstacle { obstacle, link } => {
                obstacle::say(link, &self.obstacle_names[obstacle], event)
            }
        }
    }

    /// Where on the robot margin `id` is crossed, at the chain's pose `pose` (in the base frame)
    /// and the world `ctx` (its base pose, and the obstacles' shapes at that instant); `None`
    /// when `id` is not one of `w`'s or `ctx` lacks its obstacle.
    pub fn locate(
        &self,
        w: &BarrierWeights,
        pose: &ChainPose,
        ctx: &WorldContext,
        id: MarginId,
    ) -> Option<Located> {
        match id {
            MarginId::Pair(k) => (k < self.pairs.len()).then(|| pair::locate(w, pose, ctx, k)),
            MarginId::Joint(i) => joint::locate(w, pose, ctx, i),
            MarginId::Obstacle { obstacle, link } => Some(obstacle::locate(
                w,
                pose,
                ctx,
                ctx.obstacles.get(obstacle)?,
                link,
            )),
        }
    }
}

/// The geometry of the safety filter's row of margin `id` (its side `upper`, for a joint's
/// limit) at the state `st`, its `j_q` into `jq`: the collision pair's, the joint's against its
/// physical limit in `limits`, the (obstacle, link) pair's; the distances less `clearance`.
/// `None` for an obstacle's row without the base's motion (the row is then void).
pub(crate) fn row_geometry(
    id: MarginId,
    upper: bool,
    w: &BarrierWeights,
    st: &FilterState<'_>,
    limits: &[f64],
    clearance: f64,
    jq: &mut [f64],
) -> Option<RowGeometry> {
    Some(match id {
        MarginId::Pair(p) => pair::pair_row(w, st, p, clearance, jq),
        MarginId::Joint(i) => joint::joint_row(st, i, upper, limits[i], jq),
        MarginId::Obstacle { obstacle, link } => {
            obstacle::obstacle_row(w, st, st.base.as_ref()?, obstacle, link, clearance, jq)
        }
    })
}

/// The readable name of one margin ([`MarginLayout::describe`]).
#[derive(Debug, Clone, Copy)]
pub struct MarginName<'a> {
    layout: &'a MarginLayout,
    id: MarginId,
}

impl fmt::Display for MarginName<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.id {
            MarginId::Pair(k) => f.write_str(&pair::name(self.layout.pairs[k])),
            MarginId::Joint(i) => f.write_str(&joint::name(i)),
            MarginId::Obstacle { obstacle, link } => {
                f.write_str(&obstacle::name(link, &self.layout.obstacle_names[obstacle]))
            }
        }
    }
}

/// The verb of a ξ configuration's message: `crossed the` or `is next to the`.
fn xi_verb(event: MarginEvent) -> &'static str {
    if event == MarginEvent::XiNear {
        "is next to"
    } else {
        "crossed"
    }
}
