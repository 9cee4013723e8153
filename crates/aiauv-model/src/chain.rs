//! The kinematic chain of the vehicle, eq. (48): one frame per link at its back end, x along the
//! link; frame i+1 is frame i translated by `L_i` along x_i and rotated by `q_i` about the
//! joint axis (y or z).

use crate::ModelError;
use nalgebra::{Matrix3, Vector3};

/// The axis of a revolute joint, in the frame of the link before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointAxis {
    /// Rotation about the link's y axis (pitch-type joint).
    Y,
    /// Rotation about the link's z axis (yaw-type joint).
    Z,
}

impl JointAxis {
    /// Parses `"y"` / `"z"` (either case).
    ///
    /// # Errors
    /// [`ModelError::UnknownAxis`] naming `field`.
    pub fn parse(field: &str, s: &str) -> Result<Self, ModelError> {
        match s {
            "y" | "Y" => Ok(Self::Y),
            "z" | "Z" => Ok(Self::Z),
            _ => Err(ModelError::UnknownAxis {
                field: field.to_string(),
                value: s.to_string(),
            }),
        }
    }

    /// `"y"` or `"z"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Y => "y",
            Self::Z => "z",
        }
    }

    /// The unit vector of the axis.
    pub fn unit(self) -> Vector3<f64> {
        match self {
            Self::Y => Vector3::y(),
            Self::Z => Vector3::z(),
        }
    }

    /// The rotation by `angle` about the axis (right-handed).
    #[inline]
    pub fn rotation(self, angle: f64) -> Matrix3<f64> {
        let (s, c) = angle.sin_cos();
        match self {
            Self::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Self::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    }
}

impl JointAxis {
    /// `r` times [`JointAxis::rotation`]`(angle)` in place, with only the products that are not
    /// by an exact zero or one of the rotation: the same entries as the full product up to the
    /// sign of an entry that is exactly zero.
    #[inline]
    fn rotate_frame(self, r: &mut Matrix3<f64>, angle: f64) {
        let (s, c) = angle.sin_cos();
        // The two columns the rotation mixes: (0, 2) about y, (0, 1) about z.
        let (a, b, sa, sb) = match self {
            Self::Y => (0, 2, -s, s),
            Self::Z => (0, 1, s, -s),
        };
        for i in 0..3 {
            let (ra, rb) = (r[(i, a)], r[(i, b)]);
            r[(i, a)] = ra * c + rb * sa;
            r[(i, b)] = ra * sb + rb * c;
        }
    }

    /// `r` times [`JointAxis::unit`]: the column of the axis.
    #[inline]
    fn axis_of(self, r: &Matrix3<f64>) -> Vector3<f64> {
        match self {
            Self::Y => r.column(1).into_owned(),
            Self::Z => r.column(2).into_owned(),
        }
    }
}

/// Link lengths and joint axes of an articulated vehicle with `n + 1` links and `n` joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    lengths: Vec<f64>,
    axes: Vec<JointAxis>,
}

impl Chain {
    /// A chain of links with the given lengths (m), joint `i` between link `i` and `i + 1`.
    ///
    /// # Errors
    /// [`ModelError::TooFewLinks`], [`ModelError::WrongLength`] (axes), [`ModelError::NotPositive`]
    /// (lengths).
    pub fn new(lengths: Vec<f64>, axes: Vec<JointAxis>) -> Result<Self, ModelError> {
        if lengths.len() < 2 {
            return Err(ModelError::TooFewLinks {
                found: lengths.len(),
            });
        }
        if axes.len() != lengths.len() - 1 {
            return Err(ModelError::WrongLength {
                field: "vehicle.joint_axes".into(),
                expected: lengths.len() - 1,
                found: axes.len(),
            });
        }
        for (i, &l) in lengths.iter().enumerate() {
            if !(l > 0.0 && l.is_finite()) {
                return Err(ModelError::NotPositive {
                    field: format!("vehicle.link_lengths[{}] (link {})", i, i + 1),
                    value: l,
                });
            }
        }
        Ok(Self { lengths, axes })
    }

    /// Number of links `n + 1`.
    pub fn links(&self) -> usize {
        self.lengths.len()
    }
    /// Number of joints `n`.
    pub fn joints(&self) -> usize {
        self.axes.len()
    }
    /// Link lengths `L_i = 2 l_i`.
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }
    /// Joint axes.
    pub fn axes(&self) -> &[JointAxis] {
        &self.axes
    }

    /// A pose buffer for this chain.
    pub fn new_pose(&self) -> ChainPose {
        let m = self.links();
        ChainPose {
            origins: vec![Vector3::zeros(); m],
            rotations: vec![Matrix3::identity(); m],
            centres: vec![Vector3::zeros(); m],
            joint_axes: vec![Vector3::zeros(); m - 1],
        }
    }

    /// Forward kinematics in the frame of link 1 (the base), eq. (48)–(49). Allocates nothing.
    pub fn pose_into(&self, q: &[f64], pose: &mut ChainPose) {
        debug_assert_eq!(q.len(), self.joints());
        let mut o = Vector3::zeros();
        let mut r = Matrix3::identity();
        for i in 0..self.links() {
            let l = self.lengths[i];
            pose.origins[i] = o;
            pose.rotations[i] = r;
            let ex = r.column(0).into_owned();
            pose.centres[i] = o + ex * (0.5 * l);
            if i + 1 < self.links() {
                o += ex * l;
                let axis = self.axes[i];
                pose.joint_axes[i] = axis.axis_of(&r);
                axis.rotate_frame(&mut r, q[i]);
            }
        }
    }
}

/// Link frames of a chain at one configuration, in the base (link 1) frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainPose {
    /// Origin of frame i (back end of link i).
    pub origins: Vec<Vector3<f64>>,
    /// Orientation of frame i.
    pub rotations: Vec<Matrix3<f64>>,
    /// Centre of link i, `origin_i + R_i (l_i, 0, 0)`.
    pub centres: Vec<Vector3<f64>>,
    /// Axis of joint i (located at `origins[i + 1]`).
    pub joint_axes: Vec<Vector3<f64>>,
}

impl ChainPose {
    /// Copies `other` (a pose of the same chain) into `self` without allocating.
    pub fn copy_from(&mut self, other: &Self) {
        self.origins.copy_from_slice(&other.origins);
        self.rotations.copy_from_slice(&other.rotations);
        self.centres.copy_from_slice(&other.centres);
        self.joint_axes.copy_from_slice(&other.joint_axes);
    }

    /// The velocity `J_p q̇` (base frame) of the point `p` (base coordinates, now) fixed on link
    /// `link` (0-based): `Σ_{k<link} (a_k × (p − o_{k+1})) q̇_k`, `a_k` the axis of joint `k` at
    /// `o_{k+1}`. The column of joint `k` of `J_p` is `a_k × (p − o_{k+1})`. Allocates nothing.
    pub fn point_velocity(&self, link: usize, p: &Vector3<f64>, qdot: &[f64]) -> Vector3<f64> {
        (0..link).fold(Vector3::zeros(), |v, k| {
            v + self.joint_axes[k].cross(&(p - self.origins[k + 1])) * qdot[k]
        })
    }

    /// The column of joint `k` of the Jacobian of a point `p` fixed on link `link` (base frame):
    /// zero for joints after the link.
    pub fn point_jacobian_column(&self, link: usize, p: &Vector3<f64>, k: usize) -> Vector3<f64> {
        if k < link {
            self.joint_axes[k].cross(&(p - self.origins[k + 1]))
        } else {
            Vector3::zeros()
        }
    }

    /// The acceleration bias `J̇_p q̇` (base frame) of a point `p` fixed on link `link`: its
    /// acceleration is `J_p q̈ + J̇_p q̇`. With `ω_k = Σ_{i<k} a_i q̇_i` the angular velocity of the
    /// link that carries joint `k` (so `ȧ_k = ω_k × a_k`) and `ȯ_{k+1}` the velocity of the joint:
    /// `J̇_p q̇ = Σ_{k<link} q̇_k [(ω_k × a_k) × (p − o_{k+1}) + a_k × (ṗ − ȯ_{k+1})]`.
    /// Allocates nothing; O(link).
    pub fn point_bias(&self, link: usize, p: &Vector3<f64>, qdot: &[f64]) -> Vector3<f64> {
        let v_p = self.point_velocity(link, p, qdot);
        let mut omega = Vector3::zeros();
        let mut bias = Vector3::zeros();
        // Velocity of o_k (the joint before link k), carried up the chain: o_{k+1} is on link k,
        // so v(o_{k+1}) = v(o_k) + ω_k × (o_{k+1} − o_k).
        let mut v_o = Vector3::zeros();
        for k in 0..link {
            let (a, o) = (self.joint_axes[k], self.origins[k + 1]);
            v_o += omega.cross(&(o - self.origins[k]));
            bias += (omega.cross(&a).cross(&(p - o)) + a.cross(&(v_p - v_o))) * qdot[k];
            omega += a * qdot[k];
        }
        bias
    }
}
