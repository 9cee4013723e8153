//! The vehicle of the paper: Table I and Sec. IV-A.

use crate::{Chain, JointAxis};

/// Link lengths (m), Table I.
pub const PAPER_LINK_LENGTHS: [f64; 9] =
    [0.62, 0.104, 0.584, 0.104, 0.726, 0.104, 0.584, 0.104, 0.37];
/// Link masses (kg), Table I.
pub const PAPER_LINK_MASSES: [f64; 9] = [14.3, 6.0, 12.7, 6.0, 9.8, 6.0, 12.7, 6.0, 7.8];
/// Link radius (m), Sec. IV-A.
pub const PAPER_LINK_RADIUS: f64 = 0.085;
/// Joints 1, 3, 5, 7 rotate about z, joints 2, 4, 6, 8 about y (Sec. IV-A).
pub const PAPER_JOINT_AXES: [JointAxis; 8] = [
    JointAxis::Z,
    JointAxis::Y,
    JointAxis::Z,
    JointAxis::Y,
    JointAxis::Z,
    JointAxis::Y,
    JointAxis::Z,
    JointAxis::Y,
];

impl Chain {
    /// The paper's 9-link, 8-joint chain.
    pub fn paper() -> Self {
        Self::new(PAPER_LINK_LENGTHS.to_vec(), PAPER_JOINT_AXES.to_vec())
            .expect("the paper's chain is valid")
    }
}
