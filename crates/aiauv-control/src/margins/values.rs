//! The values of every margin at one configuration ([`MarginValues`], reused): the
//! configuration and its pose, and each kind's values at that pose (the registry's
//! `values_at_pose`).

use super::MarginValues;
use crate::{BarrierCache, BarrierWeights};
use aiauv_model::{Chain, ChainPose};

impl MarginValues {
    /// Buffers for the margins of `w`.
    pub fn new(w: &BarrierWeights) -> Self {
        super::new_values(w)
    }

    /// Evaluates every margin for the joint error `q̃` (so `q = q̃ + q_d`), with the base pose and
    /// obstacles of `w.context`. Allocates nothing.
    pub fn compute(&mut self, w: &BarrierWeights, q_tilde: &[f64]) {
        self.set_q(w, q_tilde);
        w.model.chain.pose_into(&self.q, &mut self.pose);
        super::values_at_pose(w, self);
    }

    /// As [`MarginValues::compute`] (the same values), taking the pose from the weights' cache
    /// `known` when it was evaluated at the same configuration (its `q` equal to `q̃ + q_d`), so
    /// that the kinematics are not evaluated again. Allocates nothing.
    pub fn compute_reusing(&mut self, w: &BarrierWeights, q_tilde: &[f64], known: &BarrierCache) {
        self.set_q(w, q_tilde);
        if same_configuration(&known.q, &self.q) {
            self.pose.copy_from(&known.pose);
        } else {
            w.model.chain.pose_into(&self.q, &mut self.pose);
        }
        super::values_at_pose(w, self);
    }

    fn set_q(&mut self, w: &BarrierWeights, q_tilde: &[f64]) {
        for i in 0..self.q.len() {
            self.q[i] = q_tilde[i] + w.q_d[i];
        }
    }

    /// The absolute configuration `q` of the last [`MarginValues::compute`].
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The pose of the last [`MarginValues::compute`] (in the base frame).
    pub fn pose(&self) -> &ChainPose {
        &self.pose
    }
}

/// The pose of `chain` at `q`: that of `known` when it was evaluated at `q`, else evaluated into
/// `buf`.
pub(super) fn pose_of<'a>(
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
