//! Barrier functions of the performance weight `Q211` (Sec. III-C): link-sphere collision
//! avoidance (50) and joint-limit avoidance (47), with analytic gradients.

use crate::{Chain, ChainPose, ModelError};
use nalgebra::Vector3;

/// The links of a pair, 0-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkPair {
    /// First link (0-based).
    pub i: usize,
    /// Second link (0-based), `j > i`.
    pub j: usize,
}

/// How a link is approximated by the barriers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkShape {
    /// The paper's sphere: radius `l_i` (half the link length) about the link centre.
    Sphere,
    /// The link's cylinder with rounded ends: its axis segment with radius `r_i` (less
    /// conservative for the long links).
    Capsule,
}

/// The collision function (50) over a list of link pairs.
///
/// `g^c(q) = Σ_(i,j) 1 / (d_ij(q) - ρ_ij²)²`, with `d_ij` the squared distance between the link
/// cores and `ρ_ij` the sum of their radii: for the paper's spheres the centres and `l_i + l_j`,
/// for capsules the closest points of the two axis segments and `r_i + r_j`.
#[derive(Debug, Clone, PartialEq)]
pub struct SelfCollision {
    pairs: Vec<LinkPair>,
    r2: Vec<f64>,
    shape: LinkShape,
    lengths: Vec<f64>,
}

impl SelfCollision {
    /// The pairs of the paper (Sec. IV-A): links 1, 3, 5, 7, 9 without neighbours, 1-based.
    pub const PAPER_PAIRS: [(usize, usize); 6] = [(1, 5), (1, 7), (1, 9), (3, 7), (3, 9), (5, 9)];

    /// The paper's collision function (spheres) for `chain` over pairs given with 1-based link numbers.
    ///
    /// # Errors
    /// [`ModelError::BadPair`] if a pair names a missing link or the same link twice.
    pub fn new(chain: &Chain, pairs_1based: &[(usize, usize)]) -> Result<Self, ModelError> {
        Self::with_shape(chain, pairs_1based, LinkShape::Sphere, &[])
    }

    /// A collision function with the given link shape (`radii`: the link radii, used by capsules).
    ///
    /// # Errors
    /// [`ModelError::BadPair`] as [`SelfCollision::new`]; [`ModelError::WrongLength`] if capsules
    /// are asked for without one radius per link.
    pub fn with_shape(
        chain: &Chain,
        pairs_1based: &[(usize, usize)],
        shape: LinkShape,
        radii: &[f64],
    ) -> Result<Self, ModelError> {
        if shape == LinkShape::Capsule && radii.len() != chain.links() {
            return Err(ModelError::WrongLength {
                field: "link radii".into(),
                expected: chain.links(),
                found: radii.len(),
            });
        }
        let links = chain.links();
        let mut pairs = Vec::with_capacity(pairs_1based.len());
        let mut r2 = Vec::with_capacity(pairs_1based.len());
        for &(a, b) in pairs_1based {
            if a == 0 || b == 0 || a > links || b > links || a == b {
                return Err(ModelError::BadPair { i: a, j: b, links });
            }
            let (i, j) = (a.min(b) - 1, a.max(b) - 1);
            let r = match shape {
                LinkShape::Sphere => 0.5 * (chain.lengths()[i] + chain.lengths()[j]),
                LinkShape::Capsule => radii[i] + radii[j],
            };
            pairs.push(LinkPair { i, j });
            r2.push(r * r);
        }
        Ok(Self {
            pairs,
            r2,
            shape,
            lengths: chain.lengths().to_vec(),
        })
    }

    /// The link shape.
    pub fn shape(&self) -> LinkShape {
        self.shape
    }

    /// Closest points of the cores of pair `k` (centres for spheres), in the pose's frame.
    #[inline]
    pub fn closest_points(&self, pose: &ChainPose, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let p = self.pairs[k];
        let ((a1, b1), (a2, b2)) = (self.core(pose, p.i), self.core(pose, p.j));
        match self.shape {
            LinkShape::Sphere => (a1, a2),
            LinkShape::Capsule => {
                let (s, t) = crate::geometry::closest_between_segments(&a1, &b1, &a2, &b2);
                (a1 + (b1 - a1) * s, a2 + (b2 - a2) * t)
            }
        }
    }

    /// The core of link `j` in the base frame: its axis segment (back end, front end) for a
    /// capsule, its centre twice for a sphere.
    pub fn core(&self, pose: &ChainPose, j: usize) -> (Vector3<f64>, Vector3<f64>) {
        match self.shape {
            LinkShape::Sphere => (pose.centres[j], pose.centres[j]),
            LinkShape::Capsule => (
                pose.origins[j],
                pose.origins[j] + pose.rotations[j].column(0) * self.lengths[j],
            ),
        }
    }

    /// Where the closest points of pair `k` lie on the cores of its links `i` and `j`, as
    /// parameters `(s, t) ∈ [0, 1]²` along them (`(0, 0)` for spheres).
    pub fn closest_parameters(&self, pose: &ChainPose, k: usize) -> (f64, f64) {
        let p = self.pairs[k];
        match self.shape {
            LinkShape::Sphere => (0.0, 0.0),
            LinkShape::Capsule => {
                let ((a1, b1), (a2, b2)) = (self.core(pose, p.i), self.core(pose, p.j));
                crate::geometry::closest_between_segments(&a1, &b1, &a2, &b2)
            }
        }
    }

    /// The pairs (0-based).
    pub fn pairs(&self) -> &[LinkPair] {
        &self.pairs
    }

    /// `(l_i + l_j)²` of each pair.
    pub fn radius_sq(&self) -> &[f64] {
        &self.r2
    }

    /// `d_ij(q) - ρ_ij²` for each pair: positive while the shapes are apart.
    pub fn margins(&self, pose: &ChainPose, out: &mut [f64]) {
        for k in 0..self.pairs.len() {
            let (a, b) = self.closest_points(pose, k);
            out[k] = (b - a).norm_squared() - self.r2[k];
        }
    }

    /// Surface clearance `√d_ij - ρ_ij` (m) of each pair.
    pub fn clearances(&self, pose: &ChainPose, out: &mut [f64]) {
        for k in 0..self.pairs.len() {
            let (a, b) = self.closest_points(pose, k);
            out[k] = (b - a).norm() - self.r2[k].sqrt();
        }
    }

    /// [`SelfCollision::margins`] and [`SelfCollision::clearances`] (the same values) in one pass
    /// over the pairs: the closest points found once a pair.
    pub fn margins_and_clearances(&self, pose: &ChainPose, margins: &mut [f64], clear: &mut [f64]) {
        for k in 0..self.pairs.len() {
            let (a, b) = self.closest_points(pose, k);
            let d = b - a;
            margins[k] = d.norm_squared() - self.r2[k];
            clear[k] = d.norm() - self.r2[k].sqrt();
        }
    }

    /// `∂d_ij/∂q` of one pair added, times `scale`, into `grad`.
    ///
    /// The closest points move with their links (their parameters may be held fixed: the
    /// distance is stationary in them), and only the joints between the two links move one
    /// relative to the other: `∂d_ij/∂q_k = 2 (p_j - p_i) · (a_k × (p_j - o_{k+1}))` for `i ≤ k < j`.
    pub fn add_distance_gradient(
        &self,
        pose: &ChainPose,
        pair: usize,
        scale: f64,
        grad: &mut [f64],
    ) {
        let (pi, pj) = self.closest_points(pose, pair);
        self.add_gradient_at(pose, pair, (&pi, &pj), scale, grad);
    }

    /// [`SelfCollision::add_distance_gradient`] at the pair's closest points `(p_i, p_j)`,
    /// already found.
    #[inline]
    fn add_gradient_at(
        &self,
        pose: &ChainPose,
        pair: usize,
        (pi, pj): (&Vector3<f64>, &Vector3<f64>),
        scale: f64,
        grad: &mut [f64],
    ) {
        let p = self.pairs[pair];
        let diff = pj - pi;
        for k in p.i..p.j {
            let lever = pj - pose.origins[k + 1];
            grad[k] += scale * 2.0 * diff.dot(&pose.joint_axes[k].cross(&lever));
        }
    }

    /// `g^c(q)` (50), and its gradient written into `grad` when given. Allocates nothing.
    pub fn value_grad(&self, pose: &ChainPose, grad: Option<&mut [f64]>) -> f64 {
        let mut g = 0.0;
        match grad {
            None => {
                for k in 0..self.pairs.len() {
                    let (a, b) = self.closest_points(pose, k);
                    let m = (b - a).norm_squared() - self.r2[k];
                    g += 1.0 / (m * m);
                }
            }
            Some(grad) => {
                grad.iter_mut().for_each(|v| *v = 0.0);
                for k in 0..self.pairs.len() {
                    let (a, b) = self.closest_points(pose, k);
                    let m = (b - a).norm_squared() - self.r2[k];
                    g += 1.0 / (m * m);
                    // d/dd (d - ρ²)^-2 = -2 (d - ρ²)^-3
                    self.add_gradient_at(pose, k, (&a, &b), -2.0 / (m * m * m), grad);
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
