//! The barrier registry: every kind of barrier margin, which margins a set of weights has
//! ([`MarginLayout`], built once) and their values at one configuration ([`MarginValues`],
//! reused). The component, the monitor, the prediction, the ξ(0) search, the recorder, the report
//! and the error messages ask these; none recomputes offsets or matches a kind to word a message.
//!
//! Order: the collision pairs of (50), the joints of (47), then every (obstacle, link) pair of the
//! obstacle barrier, obstacle-major.
//!
//! **Each kind is a file** answering every question about it: its term `β_i g_i` of the weights
//! (46) and its pull-back, its values, its name and messages, where on the robot it is crossed,
//! and its row of the safety filter (module `row`): `pair.rs`, `joint.rs`, `obstacle.rs` (its
//! distance screen in `obstacle_bounds.rs`).
//!
//! **This file is the registry**: it declares the kinds' data (their fields of
//! [`BarrierModel`], [`BarrierCache`], [`MarginValues`], [`MarginLayout`]) and sends each
//! question to its kind. What is no kind's (`weights.rs`, `values.rs`, `layout.rs`, the filter)
//! calls these functions and matches no kind. A new kind is its file and, here, its `mod`, its
//! [`MarginId`] variant, its fields and its arm in each function (the compiler lists the
//! `match`es; [`q11`] and [`pullback`] list the kinds in the order of (46)'s sum).

mod barrier_weights;
mod joint;
mod layout;
mod obstacle;
mod obstacle_bounds;
mod pair;
mod row;
mod sliding;
mod values;

pub use barrier_weights::BarrierWeights;
pub use layout::{Located, MarginEvent, MarginName};
pub(crate) use obstacle_bounds::{LinkRates, Screen, obstacle_screen};
pub(crate) use row::RowGeometry;

use crate::filter_inputs::FilterState;
use aiauv_model::{Chain, ChainPose, LinkCore, ObstacleBarrier, SelfCollision, WorldContext};
use h2hinf::BlockDiag;
use layout::xi_verb;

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
}

/// What the weights (46) are that no call changes: `Q1 = const` (diagonal blocks),
/// `Q2 = blockdiag(Q211(q), Q222)` with
/// `Q211_i = α_i + β^l_i g^l_i(q_i) + β^c_i g^c(q) + β^o_i g^o(q)`, `q = q̃ + q_d`.
#[derive(Debug, Clone)]
pub struct BarrierModel {
    /// The chain whose configuration the barriers watch.
    pub chain: Chain,
    /// `α_i`.
    pub alpha: Vec<f64>,
    /// The constant `Q1`.
    pub q1: BlockDiag,
    /// The constant `Q212` diagonal.
    pub q212: Vec<f64>,
    /// The constant `Q222` diagonal.
    pub q222: Vec<f64>,
    // The kinds' parameters.
    /// Collision function (50).
    pub collision: SelfCollision,
    /// `β^c_i`.
    pub beta_c: Vec<f64>,
    /// Joint-limit poles `q_lim,i` of (47).
    pub q_lim: Vec<f64>,
    /// `β^l_i`.
    pub beta_l: Vec<f64>,
    /// Obstacles in the world and their barrier (with its `β^o_i`).
    pub obstacles: ObstacleBarrier,
}

/// What the weights' evaluation leaves for the pull-back: the pose and barrier derivatives.
#[derive(Debug, Clone)]
pub struct BarrierCache {
    /// Pose of the chain at the evaluated configuration.
    pub pose: ChainPose,
    /// Absolute configuration `q`.
    pub q: Vec<f64>,
    // The kinds' values and derivatives.
    /// `g^c(q)`.
    pub gc: f64,
    /// `∂g^c/∂q`.
    pub grad_gc: Vec<f64>,
    /// `dg^l_i/dq_i`.
    pub dgl: Vec<f64>,
    /// `g^o(q)`.
    pub go: f64,
    /// `∂g^o/∂q`.
    pub grad_go: Vec<f64>,
    /// The obstacle-checked links' cores at the evaluated configuration, in the world
    /// (left as they were when there are no obstacles).
    pub cores: Vec<LinkCore>,
}

/// The values of every margin at one configuration. Allocates only in [`MarginValues::new`].
#[derive(Debug, Clone)]
pub struct MarginValues {
    pose: ChainPose,
    q: Vec<f64>,
    // The kinds' values.
    /// `d_ij - ρ_ij²` of each pair: the argument of the pole of (50) (positive while apart).
    pub pair_pole: Vec<f64>,
    /// Surface clearance `√d_ij - ρ_ij` (m) of each pair.
    pub pair_clearance: Vec<f64>,
    /// Clearance (m) of each (obstacle, link) pair, obstacle-major.
    pub obstacle_clearance: Vec<f64>,
}

/// The margins of a set of weights, in a fixed order.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginLayout {
    ids: Vec<MarginId>,
    // The kinds' layouts.
    pairs: Vec<(usize, usize)>,
    joints: usize,
    obstacle_names: Vec<String>,
    obstacle_links: Vec<usize>,
}

/// A cache for `w`, every value zero.
pub(crate) fn new_cache(w: &BarrierWeights) -> BarrierCache {
    let n = w.q_d.len();
    BarrierCache {
        pose: w.model.chain.new_pose(),
        q: vec![0.0; n],
        gc: 0.0,
        grad_gc: vec![0.0; n],
        dgl: vec![0.0; n],
        go: 0.0,
        grad_go: vec![0.0; n],
        cores: vec![(Default::default(), Default::default(), 0.0); w.model.obstacles.links.len()],
    }
}

/// Each kind's barrier at the cache's pose and `q`, with its derivatives when `derivatives`
/// (else they are left as they were). Allocates nothing.
pub(crate) fn evaluate(w: &BarrierWeights, c: &mut BarrierCache, derivatives: bool) {
    pair::evaluate(w, c, derivatives);
    joint::evaluate(w, c, derivatives);
    obstacle::evaluate(w, c, derivatives);
}

/// `Q211_i = α_i + β^l_i g^l_i + β^c_i g^c + β^o_i g^o` (46) from the cache [`evaluate`] left,
/// summed left to right in the order of (46) — not the layout's — which fixes the bits every
/// recorded run holds: a new kind's term goes last.
pub(crate) fn q11(w: &BarrierWeights, c: &BarrierCache, i: usize) -> f64 {
    w.model.alpha[i] + joint::weight(w, c, i) + pair::weight(w, c, i) + obstacle::weight(w, c, i)
}

/// Adds `Σ_k cot_k ∂Q211_k/∂q_j` to `grad[j]` for each joint `j`: the pull-back of [`q11`]'s
/// barrier terms with the cotangent `cot` of `Q211`. Allocates nothing.
pub(crate) fn pullback(w: &BarrierWeights, c: &BarrierCache, cot: &[f64], grad: &mut [f64]) {
    debug_assert!(grad.len() >= w.q_d.len(), "a gradient over q̃ at least");
    // The terms in the order of (46), as in `q11`.
    let joint = joint::pullback(w, c, cot);
    let pair = pair::pullback(w, c, cot);
    let obstacle = obstacle::pullback(w, c, cot);
    for (j, g) in grad.iter_mut().enumerate().take(w.q_d.len()) {
        *g += joint(j) + pair(j) + obstacle(j);
    }
}

/// `j ↦ (Σ_k cot_k β_k) ∂g/∂q_j`: the pull-back of a term `β_i g(q)` whose one barrier `g` every
/// joint's weight shares (the pairs' `g^c`, the obstacles' `g^o`), with its gradient `grad_g`.
fn shared_barrier_pullback<'a>(
    beta: &[f64],
    grad_g: &'a [f64],
    cot: &[f64],
) -> impl Fn(usize) -> f64 + 'a {
    let mut s = 0.0;
    for (c, b) in cot.iter().zip(beta) {
        s += c * b;
    }
    move |j| s * grad_g[j]
}

/// Buffers for the margins of `w`.
fn new_values(w: &BarrierWeights) -> MarginValues {
    let p = w.model.collision.pairs().len();
    MarginValues {
        pose: w.model.chain.new_pose(),
        q: vec![0.0; w.q_d.len()],
        pair_pole: vec![0.0; p],
        pair_clearance: vec![0.0; p],
        obstacle_clearance: vec![0.0; w.model.obstacles.count() * w.model.obstacles.links.len()],
    }
}

/// Every kind's values at `v`'s pose. Allocates nothing.
fn values_at_pose(w: &BarrierWeights, v: &mut MarginValues) {
    pair::values(w, v);
    obstacle::values(w, v);
}

impl MarginLayout {
    /// The margins of `w`; `obstacle_names` name the obstacles in messages (`#k` where absent).
    pub fn new(w: &BarrierWeights, obstacle_names: &[String]) -> Self {
        let mut layout = Self {
            ids: Vec::new(),
            pairs: Vec::new(),
            joints: 0,
            obstacle_names: Vec::new(),
            obstacle_links: Vec::new(),
        };
        pair::lay_out(w, &mut layout);
        joint::lay_out(w, &mut layout);
        obstacle::lay_out(w, obstacle_names, &mut layout);
        layout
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

    /// `id`'s readable name ([`MarginName`]).
    fn name(&self, id: MarginId) -> String {
        match id {
            MarginId::Pair(k) => pair::name(self.pairs[k]),
            MarginId::Joint(i) => joint::name(i),
            MarginId::Obstacle { obstacle, link } => {
                obstacle::name(link, &self.obstacle_names[obstacle])
            }
        }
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

impl MarginValues {
    /// The argument of margin `k` of `layout` in the weights' pole (zero at the pole, positive on
    /// the admissible side): `d - ρ²` of a pair, `q_lim² - q²` of a joint, the clearance of an
    /// (obstacle, link) pair.
    pub fn pole(&self, layout: &MarginLayout, w: &BarrierWeights, k: usize) -> f64 {
        match layout.ids[k] {
            MarginId::Pair(p) => self.pair_pole[p],
            MarginId::Joint(i) => joint::pole(w, &self.q, i),
            MarginId::Obstacle { .. } => self.obstacle_clearance[obstacle::value_index(layout, k)],
        }
    }

    /// The physical margin of margin `k`: surface clearance (m) of a pair or an (obstacle, link)
    /// pair, `limit_i - |q_i|` (rad) of a joint, with the physical limits `limits`.
    pub fn physical(&self, layout: &MarginLayout, limits: &[f64], k: usize) -> f64 {
        match layout.ids[k] {
            MarginId::Pair(p) => self.pair_clearance[p],
            MarginId::Joint(i) => limits[i] - self.q[i].abs(),
            MarginId::Obstacle { .. } => self.obstacle_clearance[obstacle::value_index(layout, k)],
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
