//! The AIAUV's state vector, in one layout for every integrator of its motion (37):
//!
//! ```text
//! y = [p (3), Q (4, scalar first), q (n), ζ = (ν_b (6), q̇ (n)), W (1, optional)]
//! ```
//!
//! `p` the base position in the world, `Q` its attitude, `q` the joint angles, `ζ` the
//! generalised velocity (the base twist `ν_b = (v, ω)` in base coordinates, then the joint rates),
//! and `W` the work of the non-inertial forces where an energy balance is kept. The kinematics of
//! the base, `ṗ = R(Q) v` and `Q̇ = ½ Q ⊗ (0, ω)`, are [`base_kinematics`].
//!
//! ```
//! use aiauv_model::StateLayout;
//! let s = StateLayout::new(8);
//! assert_eq!((s.q(), s.twist(), s.qdot()), (7..15, 15..21, 21..29));
//! assert_eq!((s.rigid_dim(), s.work(), s.dim()), (29, 29, 30));
//! assert_eq!(s.component_name(16), "v_y");
//! let y = s.at_rest(&[0.5; 8]);
//! assert_eq!((y[StateLayout::QUAT], y[s.q()][3], y.len()), (1.0, 0.5, 30));
//! ```

use crate::quaternion;
use nalgebra::Vector3;
use std::ops::Range;

/// Index layout of the state of an AIAUV with `n` joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Joints.
    pub n: usize,
}

impl StateLayout {
    /// Base position `p` (3).
    pub const P: usize = 0;
    /// Attitude quaternion `Q` (4, scalar first).
    pub const QUAT: usize = 3;
    /// Joint angles `q` (n).
    pub const Q: usize = 7;

    /// The layout of an AIAUV with `n` joints.
    pub fn new(n: usize) -> Self {
        Self { n }
    }

    /// The joint angles `q`.
    pub fn q(&self) -> Range<usize> {
        Self::Q..Self::Q + self.n
    }

    /// Where the generalised velocity `ζ` (6 + n) starts.
    pub fn zeta(&self) -> usize {
        Self::Q + self.n
    }

    /// The base twist `ν_b = (v, ω)`, base coordinates.
    pub fn twist(&self) -> Range<usize> {
        self.zeta()..self.zeta() + 6
    }

    /// The joint rates `q̇`.
    pub fn qdot(&self) -> Range<usize> {
        self.zeta() + 6..self.zeta() + 6 + self.n
    }

    /// Dimension of the rigid state `(p, Q, q, ζ)`.
    pub fn rigid_dim(&self) -> usize {
        13 + 2 * self.n
    }

    /// Where the work integral `W` sits, after the rigid state.
    pub fn work(&self) -> usize {
        self.rigid_dim()
    }

    /// Dimension of the state with `W`.
    pub fn dim(&self) -> usize {
        self.rigid_dim() + 1
    }

    /// The state with `W` at rest: base at the origin and level, joints at `q`, `W = 0`.
    pub fn at_rest(&self, q: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.dim()];
        y[Self::QUAT] = 1.0;
        y[self.q()].copy_from_slice(q);
        y
    }

    /// The name of component `i` of the state: `base x`, `quaternion[0]`, `q3`, `omega_z`,
    /// `qdot2` (1-based joints), `W`.
    pub fn component_name(&self, i: usize) -> String {
        let n = self.n;
        match i {
            0..3 => ["base x", "base y", "base z"][i].into(),
            3..7 => format!("quaternion[{}]", i - 3),
            i if i < 7 + n => format!("q{}", i - 6),
            i if i < 13 + n => {
                ["v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z"][i - 7 - n].into()
            }
            i if i < 13 + 2 * n => format!("qdot{}", i - 12 - n),
            _ => "W".into(),
        }
    }
}

/// `ṗ = R(Q) v` and `Q̇ = ½ Q ⊗ (0, ω)` (plus a first-order pull back onto |Q| = 1) into
/// `dy[..7]`, for the raw (not normalised) quaternion `qt` and the base twist in `zeta[..6]`.
pub fn base_kinematics(qt: &[f64], zeta: &[f64], dy: &mut [f64]) {
    let norm2: f64 = qt.iter().map(|v| v * v).sum();
    let rot = quaternion::to_matrix(qt);
    let pd = rot * Vector3::new(zeta[0], zeta[1], zeta[2]);
    dy[..3].copy_from_slice(pd.as_slice());
    let (w, x, y, z) = (qt[0], qt[1], qt[2], qt[3]);
    let (ox, oy, oz) = (zeta[3], zeta[4], zeta[5]);
    let pull = 1.0 - norm2;
    dy[3] = 0.5 * (-x * ox - y * oy - z * oz) + pull * w;
    dy[4] = 0.5 * (w * ox + y * oz - z * oy) + pull * x;
    dy[5] = 0.5 * (w * oy + z * ox - x * oz) + pull * y;
    dy[6] = 0.5 * (w * oz + x * oy - y * ox) + pull * z;
}
