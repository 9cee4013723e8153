//! Barrier functions of the performance weight `Q211` (Sec. III-C): link-sphere collision
//! avoidance (50) and joint-limit avoidance (47), with analytic gradients.

use crate::{Chain, ChainPose, ModelError};

/// The links of a pair, 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkPair {
    /// First link (0-based).
    pub i: usize,
    /// Second link (0-based), `j > i`.
    pub j: usize,
}

/// The collision function (50) over a list of link pairs, each link a sphere of radius
/// `l_i` (half its length) about its centre.
///
/// `g^c(q) = Σ_(i,j) 1 / (d_ij(q) - (l_i + l_j)²)²`, `d_ij` the squared centre distance.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereCollision {
    pairs: Vec<LinkPair>,
    r2: Vec<f64>,
}

impl SphereCollision {
    /// The pairs of the paper (Sec. IV-A): links 1, 3, 5, 7, 9 without neighbours, 1-based.
    pub const PAPER_PAIRS: [(usize, usize); 6] = [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)];

    /// A collision function for `chain` over pairs given with 1-based link numbers.
    ///
    /// # Errors
    /// [`ModelError::BadPair`] if a pair names a missing link or the same link twice.
    pub fn new(chain: &Chain, pairs_1based: &[(usize, usize)]) -> Result<Self, ModelError> {
        let links = chain.links();
        let mut pairs = Vec::with_capacity(pairs_1based.len());
        let mut r2 = Vec::with_capacity(pairs_1based.len());
        for &(a, b) in pairs_1based {
            if a == 0 || b == 0 || a > links || b > links || a == b {
                return Err(ModelError::BadPair { i: a, j: b, links });
            }
            let (i, j) = (a.min(b) - 1, a.max(b) - 1);
            let r = 0.5 * (chain.lengths()[i] + chain.lengths()[j]);
            pairs.push(LinkPair { i, j });
            r2.push(r * r);
        }
        Ok(Self { pairs, r2 })
    }

    /// The pairs (0-based).
    pub fn pairs(&self) -> &[LinkPair] {
        &self.pairs
    }

    /// `(l_i + l_j)²` of each pair.
    pub fn radius_sq(&self) -> &[f64] {
        &self.r2
    }

    /// `d_ij(q) - (l_i + l_j)²` for each pair: positive while the spheres are apart.
    pub fn margins(&self, pose: &ChainPose, out: &mut [f64]) {
        for (k, p) in self.pairs.iter().enumerate() {
            out[k] = (pose.centres[p.j] - pose.centres[p.i]).norm_squared() - self.r2[k];
        }
    }

    /// Centre-distance clearance `|c_j - c_i| - (l_i + l_j)` (m) of each pair.
    pub fn clearances(&self, pose: &ChainPose, out: &mut [f64]) {
        for (k, p) in self.pairs.iter().enumerate() {
            out[k] = (pose.centres[p.j] - pose.centres[p.i]).norm() - self.r2[k].sqrt();
        }
    }

    /// `∂d_ij/∂q` of one pair added, times `scale`, into `grad`.
    ///
    /// Only the joints between the two links move one relative to the other:
    /// `∂d_ij/∂q_k = 2 (c_j - c_i) · (a_k × (c_j - o_{k+1}))` for `i ≤ k < j`.
    pub fn add_distance_gradient(
        &self,
        pose: &ChainPose,
        pair: usize,
        scale: f64,
        grad: &mut [f64],
    ) {
        let p = self.pairs[pair];
        let diff = pose.centres[p.j] - pose.centres[p.i];
        for k in p.i..p.j {
            let lever = pose.centres[p.j] - pose.origins[k + 1];
            grad[k] += scale * 2.0 * diff.dot(&pose.joint_axes[k].cross(&lever));
        }
    }

    /// `g^c(q)` (50), and its gradient written into `grad` when given. Allocates nothing.
    pub fn value_grad(&self, pose: &ChainPose, grad: Option<&mut [f64]>) -> f64 {
        let mut g = 0.0;
        match grad {
            None => {
                for (k, p) in self.pairs.iter().enumerate() {
                    let m = (pose.centres[p.j] - pose.centres[p.i]).norm_squared() - self.r2[k];
                    g += 1.0 / (m * m);
                }
            }
            Some(grad) => {
                grad.iter_mut().for_each(|v| *v = 0.0);
                for (k, p) in self.pairs.iter().enumerate() {
                    let m = (pose.centres[p.j] - pose.centres[p.i]).norm_squared() - self.r2[k];
                    g += 1.0 / (m * m);
                    // d/dd (d - r²)^-2 = -2 (d - r²)^-3
                    self.add_distance_gradient(pose, k, -2.0 / (m * m * m), grad);
                }
            }
        }
        g
    }
}

/// Joint-limit function (47), `g^l_i(q_i) = 1 / (q_i² - q_lim,i²)²`.
#[inline]
pub fn joint_limit(q: f64, q_lim: f64) -> f64 {
    let m = q * q - q_lim * q_lim;
    1.0 / (m * m)
}

/// Derivative of (47), `-4 q_i / (q_i² - q_lim,i²)³`.
#[inline]
pub fn joint_limit_derivative(q: f64, q_lim: f64) -> f64 {
    let m = q * q - q_lim * q_lim;
    -4.0 * q / (m * m * m)
}
