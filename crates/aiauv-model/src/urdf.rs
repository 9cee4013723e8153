//! URDF export of the rigid part of a vehicle (links with their dry mass and inertia, revolute
//! joints), for Pinocchio, MuJoCo or ROS tools. Added mass, drag and buoyancy have no URDF
//! representation and are left out; load the model with a free-flyer root joint.

use crate::{JointAxis, Vehicle};
use std::fmt::Write as _;

/// The URDF document of the rigid part of `v`, named `name`.
///
/// ```
/// let urdf = aiauv_model::urdf::to_urdf(&aiauv_model::Vehicle::paper(-0.0425), "aiauv");
/// assert_eq!(urdf.matches("<link ").count(), 9);
/// assert_eq!(urdf.matches("type=\"revolute\"").count(), 8);
/// ```
pub fn to_urdf(v: &Vehicle, name: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- Rigid part of an articulated underwater vehicle, exported by aiauv. -->"
    );
    let _ = writeln!(s, "<robot name=\"{name}\">");
    for (i, l) in v.links.iter().enumerate() {
        let (m, r, len) = (l.mass, l.radius, l.length);
        let ixx = 0.5 * m * r * r;
        let iyy = m * (3.0 * r * r + len * len) / 12.0;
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
        let _ = writeln!(s, "  </link>");
    }
    for (i, a) in v.axes.iter().enumerate() {
        let axis = match a {
            JointAxis::Y => "0 1 0",
            JointAxis::Z => "0 0 1",
        };
        let _ = writeln!(s, "  <joint name=\"joint{}\" type=\"revolute\">", i + 1);
        let _ = writeln!(s, "    <parent link=\"link{}\"/>", i + 1);
        let _ = writeln!(s, "    <child link=\"link{}\"/>", i + 2);
        let _ = writeln!(
            s,
            "    <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>",
            v.links[i].length
        );
        let _ = writeln!(s, "    <axis xyz=\"{axis}\"/>");
        let _ = writeln!(
            s,
            "    <limit lower=\"-3.14159\" upper=\"3.14159\" effort=\"1000\" velocity=\"100\"/>"
        );
        let _ = writeln!(s, "  </joint>");
    }
    let _ = writeln!(s, "</robot>");
    s
}
