//! The obstacle barrier, beside the paper's collision (50) and joint-limit (47) functions:
//!
//! ```text
//! g^o(q) = Σ_o w_o Σ_links 1 / m_{o,link}(q)²
//! ```
//!
//! `m` the surface clearance (m) between a link shape and an obstacle, from the measured base pose,
//! the joint angles and the obstacle's shape at the current instant. It enters `Q211_i` as
//! `β^o_i g^o` beside the self-collision and joint-limit terms of (46).

use crate::geometry::{Shape, link_contact};
use crate::{Chain, ChainPose, LinkShape};
use nalgebra::{Matrix3, Vector3};

/// Where the vehicle and the obstacles are at one instant: what the obstacle barrier needs beside
/// the joint angles.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldContext {
    /// Time (s).
    pub t: f64,
    /// Base position in the world (m).
    pub base_p: Vector3<f64>,
    /// Base orientation in the world.
    pub base_r: Matrix3<f64>,
    /// Each obstacle's shape at `t`, in the world (as measured).
    pub obstacles: Vec<Shape>,
}

impl WorldContext {
    /// At `t = 0`, base at the origin and level, with these obstacle shapes.
    pub fn new(obstacles: Vec<Shape>) -> Self {
        Self {
            t: 0.0,
            base_p: Vector3::zeros(),
            base_r: Matrix3::identity(),
            obstacles,
        }
    }
}

/// A link's core in the world: the two ends of its segment (one point twice for spheres) and
/// its radius (m).
pub type LinkCore = (Vector3<f64>, Vector3<f64>, f64);

/// The obstacle barrier `g^o` over a set of links.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleBarrier {
    /// Weight `w_o` of each obstacle (0: monitored, no pole).
    pub weights: Vec<f64>,
    /// `β^o_i`.
    pub beta_o: Vec<f64>,
    /// Links (0-based) checked against the obstacles.
    pub links: Vec<usize>,
    /// Link approximation.
    pub shape: LinkShape,
    /// Link radii (for capsules).
    pub radii: Vec<f64>,
}

impl ObstacleBarrier {
    /// No obstacles, `n` joints.
    pub fn none(n: usize) -> Self {
        Self {
            weights: Vec::new(),
            beta_o: vec![0.0; n],
            links: Vec::new(),
            shape: LinkShape::Sphere,
            radii: Vec::new(),
        }
    }

    /// Number of obstacles.
    pub fn count(&self) -> usize {
        self.weights.len()
    }

    /// Whether obstacle `o` puts a pole in the weights (some `β^o_i ≠ 0` and `w_o ≠ 0`).
    pub fn has_pole(&self, o: usize) -> bool {
        self.weights[o] != 0.0 && self.beta_o.iter().any(|b| *b != 0.0)
    }

    /// Core segment (its two ends; one point for spheres) and radius of link `j`, in the world.
    pub fn link_core(
        &self,
        chain: &Chain,
        pose: &ChainPose,
        ctx: &WorldContext,
        j: usize,
    ) -> LinkCore {
        let w = |p: Vector3<f64>| ctx.base_p + ctx.base_r * p;
        match self.shape {
            LinkShape::Sphere => {
                let c = w(pose.centres[j]);
                (c, c, 0.5 * chain.lengths()[j])
            }
            LinkShape::Capsule => {
                let a = pose.origins[j];
                let b = a + pose.rotations[j].column(0) * chain.lengths()[j];
                (w(a), w(b), self.radii[j])
            }
        }
    }

    /// Clearance of every (obstacle, link) pair into `out` (obstacle-major: `o * links + k`).
    pub fn clearances(&self, chain: &Chain, pose: &ChainPose, ctx: &WorldContext, out: &mut [f64]) {
        let nl = self.links.len();
        for (k, &j) in self.links.iter().enumerate() {
            let (a, b, r) = self.link_core(chain, pose, ctx, j);
            for (o, shape) in ctx.obstacles.iter().enumerate() {
                out[o * nl + k] = link_contact(&a, &b, r, shape).clearance;
            }
        }
    }

    /// Every checked link's core ([`ObstacleBarrier::link_core`]) into `cores`, in the order of
    /// [`ObstacleBarrier::links`]: what [`ObstacleBarrier::value`] and
    /// [`ObstacleBarrier::value_grad`] read once per link instead of once per (obstacle, link).
    pub fn link_cores(
        &self,
        chain: &Chain,
        pose: &ChainPose,
        ctx: &WorldContext,
        cores: &mut [LinkCore],
    ) {
        assert_eq!(cores.len(), self.links.len(), "one core per checked link");
        for (core, &j) in cores.iter_mut().zip(&self.links) {
            *core = self.link_core(chain, pose, ctx, j);
        }
    }

    /// `g^o` alone: the value of [`ObstacleBarrier::value_grad`], without the gradient, from the
    /// links' cores at this pose ([`ObstacleBarrier::link_cores`]). Allocates nothing.
    pub fn value(&self, ctx: &WorldContext, cores: &[LinkCore]) -> f64 {
        let mut g = 0.0;
        for (shape, &w) in ctx.obstacles.iter().zip(&self.weights) {
            if w == 0.0 {
                continue;
            }
            for (a, b, r) in cores {
                let m = link_contact(a, b, *r, shape).clearance;
                g += w / (m * m);
            }
        }
        g
    }

    /// `g^o` and its gradient with respect to the joint angles (written into `grad`), from the
    /// links' cores at `pose` ([`ObstacleBarrier::link_cores`]). Allocates nothing.
    pub fn value_grad(
        &self,
        pose: &ChainPose,
        ctx: &WorldContext,
        cores: &[LinkCore],
        grad: &mut [f64],
    ) -> f64 {
        grad.iter_mut().for_each(|v| *v = 0.0);
        let mut g = 0.0;
        for (shape, &w) in ctx.obstacles.iter().zip(&self.weights) {
            if w == 0.0 {
                continue;
            }
            for (&j, (a, b, r)) in self.links.iter().zip(cores) {
                let c = link_contact(a, b, *r, shape);
                let m = c.clearance;
                g += w / (m * m);
                // ∂m/∂q_k = n · (a_k × (p - o_{k+1})) in the base frame, for the joints before link j.
                let n_b = ctx.base_r.tr_mul(&c.normal);
                let p_b = ctx.base_r.tr_mul(&(c.point - ctx.base_p));
                let s = -2.0 * w / (m * m * m);
                for k in 0..j {
                    grad[k] += s * n_b.dot(&pose.joint_axes[k].cross(&(p_b - pose.origins[k + 1])));
                }
            }
        }
        g
    }
}
