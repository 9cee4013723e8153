//! URDF export of the rigid part of a vehicle (links with their dry mass and inertia, revolute
//! joints with the scenario's limits, the barrier shapes as collision geometry, the thrusters as
//! frames), for Pinocchio, MuJoCo or ROS tools. Added mass, drag and buoyancy have no URDF
//! representation and are left out; load the model with a free-flyer root joint.

use crate::{JointAxis, LinkShape, Vehicle};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;

/// What an export takes from the scenario besides the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// Physical limit of each joint (rad): the joint moves in `[-limit, limit]`.
    pub joint_limits: Vec<f64>,
    /// Torque limit of each joint (N·m), if the scenario has one.
    pub torque_limits: Option<Vec<f64>>,
    /// The barrier shape of the links (the collision geometry).
    pub shape: LinkShape,
    /// The scenario's obstacles (the MJCF export writes them; URDF has no world).
    pub obstacles: Vec<crate::geometry::Obstacle>,
}

impl ExportOptions {
    /// The paper's setting for `v`: limits ±π/2, no torque limit, spheres.
    pub fn paper(v: &Vehicle) -> Self {
        Self {
            joint_limits: vec![std::f64::consts::FRAC_PI_2; v.joints()],
            torque_limits: None,
            shape: LinkShape::Sphere,
            obstacles: Vec::new(),
        }
    }
}

/// Effort written when the scenario sets no torque limit (URDF requires the attribute).
pub const NO_EFFORT_LIMIT: f64 = 1e6;

/// Principal moments `(ixx, iyy = izz)` of link `l` as a solid cylinder along x, about its centre
/// of gravity.
pub fn cylinder_inertia(mass: f64, radius: f64, length: f64) -> (f64, f64) {
    (
        0.5 * mass * radius * radius,
        mass * (3.0 * radius * radius + length * length) / 12.0,
    )
}

/// Roll, pitch, yaw (URDF's fixed-axis x-y-z convention) of a rotation taking x to `d` (unit).
pub fn rpy_of_x_to(d: &Vector3<f64>) -> [f64; 3] {
    let x = Vector3::x();
    let axis = x.cross(d);
    let (s, c) = (axis.norm(), x.dot(d));
    let r = if s < 1e-12 {
        if c > 0.0 {
            Matrix3::identity()
        } else {
            // Half turn about z.
            Matrix3::new(-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0)
        }
    } else {
        nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), s.atan2(c))
            .into_inner()
    };
    // R = Rz(yaw) Ry(pitch) Rx(roll).
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let (roll, yaw) = if r[(2, 0)].abs() < 1.0 - 1e-12 {
        (r[(2, 1)].atan2(r[(2, 2)]), r[(1, 0)].atan2(r[(0, 0)]))
    } else {
        (0.0, (-r[(0, 1)]).atan2(r[(1, 1)]))
    };
    [roll, pitch, yaw]
}

/// The URDF document of the rigid part of `v`, named `name`, with the paper's limits (±π/2, no
/// torque limit) and spheres as collision shapes.
///
/// ```
/// let v = aiauv_model::Vehicle::paper(-0.0425);
/// let urdf = aiauv_model::urdf::to_urdf(&v, "aiauv");
/// // 9 links and 7 thruster frames; 8 revolute joints and 7 fixed ones.
/// assert_eq!(urdf.matches("<link ").count(), 16);
/// assert_eq!(urdf.matches("type=\"revolute\"").count(), 8);
/// assert_eq!(urdf.matches("type=\"fixed\"").count(), 7);
/// assert_eq!(urdf.matches("<collision>").count(), 9);
/// ```
pub fn to_urdf(v: &Vehicle, name: &str) -> String {
    to_urdf_with(v, name, &ExportOptions::paper(v))
}

/// The URDF document of the rigid part of `v` with the scenario's joint limits, torque limits and
/// barrier shapes (`opts`). Each thruster is a massless frame `thruster<k>` fixed to its link,
/// its x axis along the direction of positive thrust.
pub fn to_urdf_with(v: &Vehicle, name: &str, opts: &ExportOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Rigid part of an articulated underwater vehicle, exported by aiauv. Collision \
         elements are the barrier shapes of the controller ({}); thrusters are frames with x \
         along the thrust. -->",
        match opts.shape {
            LinkShape::Sphere => "spheres of radius L/2 about the link centres",
            LinkShape::Capsule => "capsules: the link axis with radius r",
        }
    );
    let _ = writeln!(s, "<robot name=\"{name}\">");
    for (i, l) in v.links.iter().enumerate() {
        write_link(&mut s, i, l, opts.shape);
    }
    for (i, a) in v.axes.iter().enumerate() {
        write_joint(&mut s, v, i, *a, opts);
    }
    for (k, t) in v.thrusters.iter().enumerate() {
        write_thruster(&mut s, k, t);
    }
    let _ = writeln!(s, "</robot>");
    s
}

/// Link `i` (0-based): its inertia, its cylinder and its barrier shape as the collision element.
fn write_link(s: &mut String, i: usize, l: &crate::Link, shape: LinkShape) {
    let (m, r, len) = (l.mass, l.radius, l.length);
    let (ixx, iyy) = cylinder_inertia(m, r, len);
    let _ = writeln!(s, "  <link name=\"link{}\">", i + 1);
    let _ = writeln!(s, "    <inertial>");
    let _ = writeln!(
        s,
        "      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>",
        l.cg.x, l.cg.y, l.cg.z
    );
    let _ = writeln!(s, "      <mass value=\"{m}\"/>");
    let _ = writeln!(
        s,
        "      <inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{iyy}\"/>"
    );
    let _ = writeln!(s, "    </inertial>");
    let _ = writeln!(s, "    <visual>");
    let _ = writeln!(
        s,
        "      <origin xyz=\"{} 0 0\" rpy=\"0 1.5707963267948966 0\"/>",
        0.5 * len
    );
    let _ = writeln!(
        s,
        "      <geometry><cylinder radius=\"{r}\" length=\"{len}\"/></geometry>"
    );
    let _ = writeln!(s, "    </visual>");
    match shape {
        LinkShape::Sphere => {
            let _ = writeln!(s, "    <collision>");
            let _ = writeln!(s, "      <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>", 0.5 * len);
            let _ = writeln!(
                s,
                "      <geometry><sphere radius=\"{}\"/></geometry>",
                0.5 * len
            );
            let _ = writeln!(s, "    </collision>");
        }
        LinkShape::Capsule => {
            // URDF has no capsule: the cylinder and a sphere at each end.
            let _ = writeln!(s, "    <collision>");
            let _ = writeln!(
                s,
                "      <origin xyz=\"{} 0 0\" rpy=\"0 1.5707963267948966 0\"/>",
                0.5 * len
            );
            let _ = writeln!(
                s,
                "      <geometry><cylinder radius=\"{r}\" length=\"{len}\"/></geometry>"
            );
            let _ = writeln!(s, "    </collision>");
            for x in [0.0, len] {
                let _ = writeln!(s, "    <collision>");
                let _ = writeln!(s, "      <origin xyz=\"{x} 0 0\" rpy=\"0 0 0\"/>");
                let _ = writeln!(s, "      <geometry><sphere radius=\"{r}\"/></geometry>");
                let _ = writeln!(s, "    </collision>");
            }
        }
    }
    let _ = writeln!(s, "  </link>");
}

/// Joint `i` (0-based) about `a`, with the scenario's limits (or none).
fn write_joint(s: &mut String, v: &Vehicle, i: usize, a: JointAxis, opts: &ExportOptions) {
    let axis = match a {
        JointAxis::Y => "0 1 0",
        JointAxis::Z => "0 0 1",
    };
    let lim = opts
        .joint_limits
        .get(i)
        .copied()
        .unwrap_or(std::f64::consts::PI);
    let effort = opts
        .torque_limits
        .as_ref()
        .and_then(|t| t.get(i).copied())
        .unwrap_or(NO_EFFORT_LIMIT);
    let _ = writeln!(s, "  <joint name=\"joint{}\" type=\"revolute\">", i + 1);
    let _ = writeln!(s, "    <parent link=\"link{}\"/>", i + 1);
    let _ = writeln!(s, "    <child link=\"link{}\"/>", i + 2);
    let _ = writeln!(
        s,
        "    <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>",
        v.links[i].length
    );
    let _ = writeln!(s, "    <axis xyz=\"{axis}\"/>");
    if opts.torque_limits.is_none() {
        let _ = writeln!(
            s,
            "    <!-- the scenario sets no torque limit: effort {NO_EFFORT_LIMIT} stands for none; no velocity limit either -->"
        );
    }
    let _ = writeln!(
        s,
        "    <limit lower=\"{}\" upper=\"{lim}\" effort=\"{effort}\" velocity=\"{NO_EFFORT_LIMIT}\"/>",
        -lim
    );
    let _ = writeln!(s, "  </joint>");
}

/// Thruster `k` (0-based): a massless frame fixed to its link, x along the thrust.
fn write_thruster(s: &mut String, k: usize, t: &crate::Thruster) {
    let [roll, pitch, yaw] = rpy_of_x_to(&t.direction);
    let _ = writeln!(
        s,
        "  <link name=\"thruster{}\"/>  <!-- up to {} N along x -->",
        k + 1,
        t.max_force
    );
    let _ = writeln!(
        s,
        "  <joint name=\"thruster{}_mount\" type=\"fixed\">",
        k + 1
    );
    let _ = writeln!(s, "    <parent link=\"link{}\"/>", t.link + 1);
    let _ = writeln!(s, "    <child link=\"thruster{}\"/>", k + 1);
    let _ = writeln!(
        s,
        "    <origin xyz=\"{} {} {}\" rpy=\"{roll} {pitch} {yaw}\"/>",
        t.position.x, t.position.y, t.position.z
    );
    let _ = writeln!(s, "  </joint>");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_takes_x_to_the_direction() {
        for d in [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let [r, p, y] = rpy_of_x_to(&d);
            let m = nalgebra::Rotation3::from_euler_angles(r, p, y);
            assert!((m * Vector3::x() - d).norm() < 1e-12, "{d:?}");
        }
    }
}
