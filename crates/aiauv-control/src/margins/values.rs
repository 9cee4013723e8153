//! The values of every margin at one configuration ([`MarginValues`], reused).

use super::{MarginId, MarginLayout};
use crate::{BarrierCache, BarrierWeights};
use aiauv_model::{Chain, ChainPose};

/// The values of every margin at one configuration. Allocates only in [`MarginValues::new`].
#[derive(Debug, Clone)]
pub struct MarginValues {
    pose: ChainPose,
    q: Vec<f64>,
    /// `d_ij - ρ_ij²` of each pair: the argument of the pole of (50) (positive while apart).
    pub pair_pole: Vec<f64>,
    /// Surface clearance `√d_ij - ρ_ij` (m) of each pair.
    pub pair_clearance: Vec<f64>,
    /// Clearance (m) of each (obstacle, link) pair, obstacle-major.
    pub obstacle_clearance: Vec<f64>,
}

impl MarginValues {
    /// Buffers for the margins of `w`.
    pub fn new(w: &BarrierWeights) -> Self {
        let p = w.collision.pairs().len();
        Self {
            pose: w.chain.new_pose(),
            q: vec![0.0; w.q_d.len()],
            pair_pole: vec![0.0; p],
            pair_clearance: vec![0.0; p],
            obstacle_clearance: vec![0.0; w.obstacles.count() * w.obstacles.links.len()],
        }
    }

    /// Evaluates every margin for the joint error `q̃` (so `q = q̃ + q_d`), with the base pose and
    /// obstacles of `w.context`. Allocates nothing.
    pub fn compute(&mut self, w: &BarrierWeights, q_tilde: &[f64]) {
        self.set_q(w, q_tilde);
        w.chain.pose_into(&self.q, &mut self.pose);
        self.margins_at_pose(w);
    }

    /// As [`MarginValues::compute`] (the same values), taking the pose from the weights' cache
    /// `known` when it was evaluated at the same configuration (its `q` equal to `q̃ + q_d`), so
    /// that the kinematics are not evaluated again. Allocates nothing.
    pub fn compute_reusing(&mut self, w: &BarrierWeights, q_tilde: &[f64], known: &BarrierCache) {
        self.set_q(w, q_tilde);
        if same_configuration(&known.q, &self.q) {
            self.pose.copy_from(&known.pose);
        } else {
            w.chain.pose_into(&self.q, &mut self.pose);
        }
        self.margins_at_pose(w);
    }

    fn set_q(&mut self, w: &BarrierWeights, q_tilde: &[f64]) {
        for i in 0..self.q.len() {
            self.q[i] = q_tilde[i] + w.q_d[i];
        }
    }

    /// The margins at `self.pose`.
    fn margins_at_pose(&mut self, w: &BarrierWeights) {
        w.collision.margins_and_clearances(
            &self.pose,
            &mut self.pair_pole,
            &mut self.pair_clearance,
        );
        w.obstacles.clearances(
            &w.chain,
            &self.pose,
            &w.context,
            &mut self.obstacle_clearance,
        );
    }

    /// Surface clearance `√d_ij - ρ_ij` (m) of each collision pair at the joint error `q̃` into
    /// `out` (the values of [`MarginValues::pair_clearance`]), the pose taken from `known` when
    /// it is at that configuration, else evaluated into `pose` (`q` a buffer of `n`). Allocates
    /// nothing.
    pub fn pair_clearances_reusing(
        w: &BarrierWeights,
        q_tilde: &[f64],
        known: &BarrierCache,
        buffers: (&mut [f64], &mut ChainPose),
        out: &mut [f64],
    ) {
        let (q, pose) = buffers;
        for i in 0..q.len() {
            q[i] = q_tilde[i] + w.q_d[i];
        }
        let pose = pose_of(&w.chain, q, known, pose);
        w.collision.clearances(pose, out);
    }

    /// The absolute configuration `q` of the last [`MarginValues::compute`].
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The pose of the last [`MarginValues::compute`] (in the base frame).
    pub fn pose(&self) -> &ChainPose {
        &self.pose
    }

    /// The argument of margin `k` of `layout` in the weights' pole (zero at the pole, positive on
    /// the admissible side): `d - ρ²` of a pair, `q_lim² - q²` of a joint, the clearance of an
    /// (obstacle, link) pair.
    pub fn pole(&self, layout: &MarginLayout, w: &BarrierWeights, k: usize) -> f64 {
        match layout.ids[k] {
            MarginId::Pair(p) => self.pair_pole[p],
            MarginId::Joint(i) => w.q_lim[i] * w.q_lim[i] - self.q[i] * self.q[i],
            MarginId::Obstacle { .. } => {
                self.obstacle_clearance[k - layout.pairs.len() - layout.joints]
            }
        }
    }

    /// The physical margin of margin `k`: surface clearance (m) of a pair or an (obstacle, link)
    /// pair, `limit_i - |q_i|` (rad) of a joint, with the physical limits `limits`.
    pub fn physical(&self, layout: &MarginLayout, limits: &[f64], k: usize) -> f64 {
        match layout.ids[k] {
            MarginId::Pair(p) => self.pair_clearance[p],
            MarginId::Joint(i) => limits[i] - self.q[i].abs(),
            MarginId::Obstacle { .. } => {
                self.obstacle_clearance[k - layout.pairs.len() - layout.joints]
            }
        }
    }

    /// Smallest clearance over the links of obstacle `o`, and the link (0-based) where it occurs.
    pub fn nearest_link(&self, layout: &MarginLayout, o: usize) -> (f64, usize) {
        let nl = layout.obstacle_links.len();
        (0..nl)
            .map(|k| {
                (
                    self.obstacle_clearance[o * nl + k],
                    layout.obstacle_links[k],
                )
            })
            .fold(
                (
                    f64::INFINITY,
                    layout.obstacle_links.first().copied().unwrap_or(0),
                ),
                |a, b| if b.0 < a.0 { b } else { a },
            )
    }
}

/// The pose of `chain` at `q`: that of `known` when it was evaluated at `q`, else evaluated into
/// `buf`.
fn pose_of<'a>(
    chain: &Chain,
    q: &[f64],
    known: &'a BarrierCache,
    buf: &'a mut ChainPose,
) -> &'a ChainPose {
    if same_configuration(&known.q, q) {
        &known.pose
    } else {
        chain.pose_into(q, buf);
        buf
    }
}

/// Whether two configurations are the same numbers bit for bit (so that the pose of one is the
/// pose of the other exactly, signed zeros included).
fn same_configuration(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}
