//! MJCF (MuJoCo) export of the rigid part of a vehicle: the links as nested bodies under a free
//! joint with their dry mass and inertia, hinge joints with the scenario's limits, the barrier
//! shapes as geoms (contacts off: the barrier functions keep the links apart), a torque motor per
//! joint (its range the scenario's torque limit) and a thrust motor per thruster site.
//!
//! Added mass, drag and buoyancy are left out (MuJoCo's fluid model is not this one): in the
//! rigid limit MuJoCo's `M(q)` equals ours once its free-joint velocity (linear in the world
//! frame, angular in the body frame) is mapped to ours (both in the body frame).

use crate::urdf::{ExportOptions, cylinder_inertia};
use crate::{JointAxis, LinkShape, Vehicle};
use std::fmt::Write as _;

fn indent(s: &mut String, depth: usize) {
    for _ in 0..depth {
        s.push_str("  ");
    }
}

/// The MJCF document of the rigid part of `v`, named `name`, with the scenario's settings.
///
/// ```
/// let v = aiauv_model::Vehicle::paper(-0.0425);
/// let opts = aiauv_model::urdf::ExportOptions::paper(&v);
/// let xml = aiauv_model::mjcf::to_mjcf(&v, "aiauv", &opts);
/// assert_eq!(xml.matches("<body ").count(), 9);
/// assert_eq!(xml.matches("type=\"hinge\"").count(), 8);
/// assert_eq!(xml.matches("<site ").count(), 7);
/// ```
pub fn to_mjcf(v: &Vehicle, name: &str, opts: &ExportOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "<mujoco model=\"{name}\">");
    let _ = writeln!(
        s,
        "  <!-- Rigid part of an articulated underwater vehicle, exported by aiauv: no added \
         mass, drag or buoyancy. Geoms are the barrier shapes ({}), contacts off. -->",
        match opts.shape {
            LinkShape::Sphere => "spheres of radius L/2 about the link centres",
            LinkShape::Capsule => "capsules: the link axis with radius r",
        }
    );
    let _ = writeln!(
        s,
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>"
    );
    let _ = writeln!(
        s,
        "  <option gravity=\"0 0 {}\" integrator=\"RK4\"/>",
        -v.hydro.gravity
    );
    let _ = writeln!(
        s,
        "  <default><geom contype=\"0\" conaffinity=\"0\" rgba=\"0.2 0.4 0.6 1\"/></default>"
    );
    let _ = writeln!(s, "  <worldbody>");
    let n = v.links.len();
    for (i, l) in v.links.iter().enumerate() {
        let depth = 2 + i;
        let (m, r, len) = (l.mass, l.radius, l.length);
        let (ixx, iyy) = cylinder_inertia(m, r, len);
        indent(&mut s, depth);
        if i == 0 {
            let _ = writeln!(s, "<body name=\"link1\" pos=\"0 0 0\">");
            indent(&mut s, depth + 1);
            let _ = writeln!(s, "<freejoint name=\"base\"/>");
        } else {
            let _ = writeln!(
                s,
                "<body name=\"link{}\" pos=\"{} 0 0\">",
                i + 1,
                v.links[i - 1].length
            );
            let axis = match v.axes[i - 1] {
                JointAxis::Y => "0 1 0",
                JointAxis::Z => "0 0 1",
            };
            let lim = opts
                .joint_limits
                .get(i - 1)
                .copied()
                .unwrap_or(std::f64::consts::PI);
            indent(&mut s, depth + 1);
            let _ = writeln!(
                s,
                "<joint name=\"joint{i}\" type=\"hinge\" axis=\"{axis}\" range=\"{} {lim}\"/>",
                -lim
            );
        }
        indent(&mut s, depth + 1);
        let _ = writeln!(
            s,
            "<inertial pos=\"{} {} {}\" mass=\"{m}\" diaginertia=\"{ixx} {iyy} {iyy}\"/>",
            l.cg.x, l.cg.y, l.cg.z
        );
        indent(&mut s, depth + 1);
        match opts.shape {
            LinkShape::Sphere => {
                let _ = writeln!(
                    s,
                    "<geom name=\"barrier{}\" type=\"sphere\" size=\"{}\" pos=\"{} 0 0\" rgba=\"0.3 0.7 0.3 0.3\"/>",
                    i + 1,
                    0.5 * len,
                    0.5 * len
                );
                indent(&mut s, depth + 1);
                let _ = writeln!(
                    s,
                    "<geom name=\"body{}\" type=\"cylinder\" size=\"{r}\" fromto=\"0 0 0 {len} 0 0\"/>",
                    i + 1
                );
            }
            LinkShape::Capsule => {
                let _ = writeln!(
                    s,
                    "<geom name=\"barrier{}\" type=\"capsule\" size=\"{r}\" fromto=\"0 0 0 {len} 0 0\"/>",
                    i + 1
                );
            }
        }
        for (k, t) in v.thrusters.iter().enumerate().filter(|(_, t)| t.link == i) {
            indent(&mut s, depth + 1);
            let d = t.direction;
            let _ = writeln!(
                s,
                "<site name=\"thruster{}\" pos=\"{} {} {}\" zaxis=\"{} {} {}\" size=\"0.02\"/>",
                k + 1,
                t.position.x,
                t.position.y,
                t.position.z,
                d.x,
                d.y,
                d.z
            );
        }
    }
    for i in (0..n).rev() {
        indent(&mut s, 2 + i);
        let _ = writeln!(s, "</body>");
    }
    let _ = writeln!(s, "  </worldbody>");
    let _ = writeln!(s, "  <actuator>");
    for i in 0..v.joints() {
        let range = opts
            .torque_limits
            .as_ref()
            .and_then(|t| t.get(i))
            .map(|l| format!(" ctrlrange=\"{} {l}\"", -l))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "    <motor name=\"tau{}\" joint=\"joint{}\" gear=\"1\"{range}/>",
            i + 1,
            i + 1
        );
    }
    for (k, t) in v.thrusters.iter().enumerate() {
        let _ = writeln!(
            s,
            "    <motor name=\"thrust{}\" site=\"thruster{}\" gear=\"0 0 1 0 0 0\" ctrlrange=\"{} {}\"/>",
            k + 1,
            k + 1,
            -t.max_force,
            t.max_force
        );
    }
    let _ = writeln!(s, "  </actuator>");
    let _ = writeln!(s, "</mujoco>");
    s
}
