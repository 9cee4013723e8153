//! MJCF (MuJoCo) export of a vehicle in its water: the links as nested bodies under a free joint
//! with their dry mass and inertia, hinge joints with the scenario's limits, the barrier shapes as
//! geoms, a torque motor per joint (its range the scenario's torque limit), a thrust motor per
//! thruster site, MuJoCo's fluid model fitted to our drag, buoyancy, and the scenario's obstacles.
//!
//! **Buoyancy.** MuJoCo's fluid models apply no buoyancy. Each link carries a welded child body
//! `link<i>_buoyancy` at its centre of buoyancy: a point mass `ε = 10⁻³ m_i` whose `gravcomp`
//! `ρ V_i / ε` turns its weight into the upward force `ρ V_i g` there; the link's own inertial is
//! reduced by that point mass, so the pair has exactly the link's mass, centre of gravity and
//! inertia (the rigid `M(q)` equals ours), and weight at the centre of gravity against buoyancy at
//! the centre of buoyancy gives our restoring forces and moments `g(q)` (to rounding). The point
//! carries a 10⁻¹² m sphere with a zero ellipsoid fluid model: without a geom MuJoCo would give
//! the body the inertia-box fluid model of its (clamped) inertia, a spurious drag of ~10⁻⁶.
//!
//! **Drag.** `<option density="ρ">` and, per link, a cylinder geom of the link (radius r, length
//! L) with `fluidshape="ellipsoid"`: MuJoCo's quadratic drag `ρ [C_blunt A_proj + C_slender
//! (A_max − A_proj)] |v| v` of the ellipsoid (r, r, L/2), whose two coefficients are solved
//! ([`fluid_coefficients`]) so that axial translation gives our `½ ρ π r² C_d1 u²` and broadside
//! translation our cross-flow `ρ r L C_dC v²`, exactly; the angular coefficient matches our
//! cross-flow moment of a link spinning about a transverse axis through its centre. MuJoCo's
//! linear (viscous) drag is one isotropic Stokes term `6 π β r_D v` for the whole model: the
//! viscosity β is fitted ([`fitted_viscosity`]) so that the vehicle translating broadside feels our
//! transverse linear drag summed over the links; axially ours is smaller by the factor `β_axial`
//! (`hydro.beta`, 0.1), which MuJoCo cannot express. Kutta and Magnus lift are off.
//!
//! **What differs from our hydrodynamics.** Added mass: ours lives inside `M(q)` (strip theory,
//! 74.9 kg transverse on the paper's vehicle); MuJoCo's ellipsoid model has only its velocity
//! terms (forces, no acceleration term), so accelerations differ (the rigid `M(q)` is MuJoCo's).
//! Drag: ours integrates the cross-flow over each link's length with the local velocity `v + s ω`
//! (the quadratic of a sum); MuJoCo takes the centre's translation and the rotation apart, so the
//! two agree for pure translations (checked in scripts/check_mujoco.py to rounding) and differ for
//! combined motion; the roll drag and the rotational linear drag are not matched.
//!
//! **Obstacles.** Static obstacles are world geoms (a half-space is a plane); moving ones are mocap
//! bodies at their place at t = 0, their motion written beside them (drive the mocap body to
//! follow it). Contacts: the links' cylinders collide with obstacles (contype 1, conaffinity 2 against
//! 2 and 1), never with each other (the barrier functions keep them apart); barrier geoms collide
//! with nothing.
//!
//! In the rigid limit MuJoCo's `M(q)` equals ours once its free-joint velocity (linear in the
//! world frame, angular in the body frame) is mapped to ours (both in the body frame).

use crate::geometry::{Motion, v3};
use crate::urdf::{ExportOptions, cylinder_inertia};
use crate::{Hydro, JointAxis, Link, LinkShape, Vehicle};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;
use std::fmt::Write as _;

/// The buoyancy point mass of a link, as a fraction of the link's dry mass.
pub const BUOYANCY_MASS_FRACTION: f64 = 1e-3;

fn indent(s: &mut String, depth: usize) {
    for _ in 0..depth {
        s.push_str("  ");
    }
}

/// Text with the five XML special characters escaped (for names in attributes and comments).
pub fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
        .replace("--", "&#45;&#45;")
}

/// MuJoCo's ellipsoid coefficients `[C_blunt, C_slender, C_angular]` for link `l`, fitted to our
/// drag (MODEL.md): axial translation `½ ρ π r² C_d1 u²`, broadside translation `ρ r L C_dC v²`,
/// and spin `ω` about a transverse axis through the centre `ρ r C_dC L⁴ ω² / 32` (the cross-flow
/// integral `∫ ρ r C_dC |s ω| s ω s ds` over `s ∈ [−L/2, L/2]`).
///
/// MuJoCo's ellipsoid of semi-axes `(r, r, h = L/2)` projects the areas `A_ax = π r²` (axial),
/// `A_br = π r h` (broadside) and `A_max = π r max(r, h)`; its angular drag about a transverse
/// axis is `ρ C_angular (8/15) π r max(r, h)⁴ ω²`. A sphere (`h = r`) cannot tell the two
/// translations apart: it gets their mean and no slender term.
///
/// ```
/// let v = aiauv_model::Vehicle::paper(-0.0425);
/// let [blunt, slender, _] = aiauv_model::mjcf::fluid_coefficients(&v.links[0], &v.hydro);
/// let (r, h) = (0.085, 0.31);
/// let (a_ax, a_br, a_max) = (std::f64::consts::PI * r * r, std::f64::consts::PI * r * h, std::f64::consts::PI * r * h);
/// // Broadside: ρ r L C_dC v² (C_dC = 0.5); axial: ½ ρ π r² C_d1 u² (C_d1 = 0.2), per ρ v².
/// assert!((blunt * a_br + slender * (a_max - a_br) - r * 0.62 * 0.5).abs() < 1e-15);
/// assert!((blunt * a_ax + slender * (a_max - a_ax) - 0.5 * a_ax * 0.2).abs() < 1e-15);
/// ```
pub fn fluid_coefficients(l: &Link, h: &Hydro) -> [f64; 3] {
    let (r, half) = (l.radius, 0.5 * l.length);
    let (a_ax, a_br, a_max) = (PI * r * r, PI * r * half, PI * r * r.max(half));
    let (f_ax, f_br) = (0.5 * PI * r * r * h.cd1, r * l.length * h.cdc);
    // [a_ax, a_max − a_ax; a_br, a_max − a_br] [blunt; slender] = [f_ax; f_br].
    let det = a_ax * (a_max - a_br) - a_br * (a_max - a_ax);
    let (blunt, slender) = if det.abs() <= 1e-12 * a_max * a_max {
        (0.5 * (f_ax / a_ax + f_br / a_br), 0.0)
    } else {
        (
            (f_ax * (a_max - a_br) - f_br * (a_max - a_ax)) / det,
            (a_ax * f_br - a_br * f_ax) / det,
        )
    };
    let spin = r * h.cdc * l.length.powi(4) / 32.0;
    let angular = spin / (8.0 / 15.0 * PI * r * r.max(half).powi(4));
    [blunt, slender, angular]
}

/// The viscosity β (Pa·s) of MuJoCo's Stokes drag `6 π β r_D v` (`r_D` the mean semi-axis of a
/// link's ellipsoid) for which the vehicle translating broadside feels our transverse linear drag
/// `Σ ρ r L C_dL v_ref v`: the sum over the links of ours over the sum of `6 π r_D`.
pub fn fitted_viscosity(v: &Vehicle) -> f64 {
    let h = &v.hydro;
    let ours: f64 = v
        .links
        .iter()
        .map(|l| h.rho * l.radius * l.length * h.cdl * h.v_ref)
        .sum();
    let stokes: f64 = v
        .links
        .iter()
        .map(|l| 6.0 * PI * (2.0 * l.radius + 0.5 * l.length) / 3.0)
        .sum();
    ours / stokes
}

/// The parallel-axis term `m (|d|² I − d dᵀ)`.
fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
}

/// The link's own inertial once the buoyancy point mass `ε` at the centre of buoyancy is taken
/// out of it: mass `m − ε`, centre `c'` and inertia about `c'`, so that the two together have the
/// link's mass, centre of gravity and cylinder inertia.
fn link_inertial(l: &Link, eps: f64) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let (ixx, iyy) = cylinder_inertia(l.mass, l.radius, l.length);
    let total = Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy));
    let rest = l.mass - eps;
    let c = (l.mass * l.cg - eps * l.cb) / rest;
    let inertia = total - parallel_axis(eps, &(l.cb - l.cg)) - parallel_axis(rest, &(c - l.cg));
    (rest, c, inertia)
}

/// The MJCF document of `v` in its water, named `name`, with the scenario's settings.
///
/// ```
/// let v = aiauv_model::Vehicle::paper(-0.0425);
/// let opts = aiauv_model::urdf::ExportOptions::paper(&v);
/// let xml = aiauv_model::mjcf::to_mjcf(&v, "aiauv", &opts);
/// // A body per link and its buoyancy point.
/// assert_eq!(xml.matches("<body ").count(), 18);
/// assert_eq!(xml.matches("gravcomp=").count(), 9);
/// // The fitted ellipsoid of each link and the inert one of each buoyancy point.
/// assert_eq!(xml.matches("fluidshape=\"ellipsoid\"").count(), 18);
/// assert_eq!(xml.matches("fluidcoef=\"0 0 0 0 0\"").count(), 9);
/// assert_eq!(xml.matches("type=\"hinge\"").count(), 8);
/// assert_eq!(xml.matches("<site ").count(), 7);
/// ```
pub fn to_mjcf(v: &Vehicle, name: &str, opts: &ExportOptions) -> String {
    let mut s = String::new();
    let h = &v.hydro;
    let _ = writeln!(s, "<mujoco model=\"{}\">", xml_escape(name));
    let _ = writeln!(
        s,
        "  <!-- An articulated underwater vehicle, exported by aiauv. Buoyancy: a point mass per \
         link at its centre of buoyancy with gravcomp = rho V / mass. Drag: MuJoCo's ellipsoid \
         fluid model on each link's cylinder, fitted to aiauv's drag for pure translations; no \
         added mass in M (aiauv has it). Barrier geoms: {}, no contacts; the link cylinders \
         collide with the obstacles only. -->",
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
        "  <option gravity=\"0 0 {}\" density=\"{}\" viscosity=\"{}\" integrator=\"RK4\"/>",
        -h.gravity,
        h.rho,
        fitted_viscosity(v)
    );
    let _ = writeln!(
        s,
        "  <default><geom contype=\"0\" conaffinity=\"0\" rgba=\"0.2 0.4 0.6 1\"/></default>"
    );
    let _ = writeln!(s, "  <worldbody>");
    for o in &opts.obstacles {
        obstacle(&mut s, o);
    }
    let n = v.links.len();
    for (i, l) in v.links.iter().enumerate() {
        let depth = 2 + i;
        link(&mut s, v, opts, i, depth);
        let _ = l;
    }
    for i in (0..n).rev() {
        indent(&mut s, 2 + i);
        let _ = writeln!(s, "</body>");
    }
    let _ = writeln!(s, "  </worldbody>");
    actuators(&mut s, v, opts);
    let _ = writeln!(s, "</mujoco>");
    s
}

/// The opening of link `i`'s body and everything in it but its children.
fn link(s: &mut String, v: &Vehicle, opts: &ExportOptions, i: usize, depth: usize) {
    let l = &v.links[i];
    let (r, len) = (l.radius, l.length);
    body_opening(s, v, opts, i, depth);
    let eps = BUOYANCY_MASS_FRACTION * l.mass;
    let (m, c, j) = link_inertial(l, eps);
    indent(s, depth + 1);
    let _ = writeln!(
        s,
        "<inertial pos=\"{}\" mass=\"{m}\" fullinertia=\"{} {} {} {} {} {}\"/>",
        v3(&c),
        j[(0, 0)],
        j[(1, 1)],
        j[(2, 2)],
        j[(0, 1)],
        j[(0, 2)],
        j[(1, 2)]
    );
    let [blunt, slender, angular] = fluid_coefficients(l, &v.hydro);
    indent(s, depth + 1);
    let _ = writeln!(
        s,
        "<geom name=\"body{}\" type=\"cylinder\" size=\"{r}\" fromto=\"0 0 0 {len} 0 0\" \
         contype=\"1\" conaffinity=\"2\" fluidshape=\"ellipsoid\" fluidcoef=\"{blunt} {slender} {angular} 0 0\"/>",
        i + 1
    );
    barrier_geom(s, opts.shape, i, (r, len), depth);
    indent(s, depth + 1);
    let _ = writeln!(
        s,
        "<body name=\"link{}_buoyancy\" pos=\"{}\" gravcomp=\"{}\"><inertial pos=\"0 0 0\" mass=\"{eps}\" diaginertia=\"0 0 0\"/>\
         <geom name=\"link{0}_buoyancy\" type=\"sphere\" size=\"1e-12\" fluidshape=\"ellipsoid\" fluidcoef=\"0 0 0 0 0\"/></body>",
        i + 1,
        v3(&l.cb),
        v.hydro.rho * l.volume / eps
    );
    for (k, t) in v.thrusters.iter().enumerate().filter(|(_, t)| t.link == i) {
        indent(s, depth + 1);
        let _ = writeln!(
            s,
            "<site name=\"thruster{}\" pos=\"{}\" zaxis=\"{}\" size=\"0.02\"/>",
            k + 1,
            v3(&t.position),
            v3(&t.direction)
        );
    }
}

/// The `<body>` tag of link `i` and its joint (the free joint of the base).
fn body_opening(s: &mut String, v: &Vehicle, opts: &ExportOptions, i: usize, depth: usize) {
    indent(s, depth);
    if i == 0 {
        let _ = writeln!(s, "<body name=\"link1\" pos=\"0 0 0\">");
        indent(s, depth + 1);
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
        let lim = opts.joint_limits.get(i - 1).copied().unwrap_or(PI);
        indent(s, depth + 1);
        let _ = writeln!(
            s,
            "<joint name=\"joint{i}\" type=\"hinge\" axis=\"{axis}\" range=\"{} {lim}\"/>",
            -lim
        );
    }
}

/// Link `i`'s barrier shape as a visual geom (its radius `r`, length `len`).
fn barrier_geom(s: &mut String, shape: LinkShape, i: usize, (r, len): (f64, f64), depth: usize) {
    indent(s, depth + 1);
    let (i, half) = (i + 1, 0.5 * len);
    let rgba = "rgba=\"0.3 0.7 0.3 0.3\"";
    let _ = match shape {
        LinkShape::Sphere => writeln!(
            s,
            "<geom name=\"barrier{i}\" type=\"sphere\" size=\"{half}\" pos=\"{half} 0 0\" {rgba}/>"
        ),
        LinkShape::Capsule => writeln!(
            s,
            "<geom name=\"barrier{i}\" type=\"capsule\" size=\"{r}\" fromto=\"0 0 0 {len} 0 0\" {rgba}/>"
        ),
    };
}

/// An obstacle: a world geom if static, a mocap body at its place at t = 0 otherwise.
fn obstacle(s: &mut String, o: &crate::geometry::Obstacle) {
    let name = xml_escape(&o.name);
    let style = "contype=\"2\" conaffinity=\"1\" rgba=\"0.8 0.5 0.2 0.5\"";
    let shape = o.at(0.0);
    let origin = shape.reference_point();
    if matches!(o.motion, Motion::Static) {
        let place = shape.mjcf_geom(true);
        let _ = writeln!(s, "    <geom name=\"obstacle_{name}\" {place} {style}/>");
        return;
    }
    let geom = shape.mjcf_geom(false);
    let motion = match &o.motion {
        Motion::Static => String::new(),
        Motion::ConstantVelocity(v) => format!("moves at {} m/s", v3(v)),
        Motion::Waypoints(w) => format!(
            "follows {} waypoints (offsets from here, linear in time)",
            w.len()
        ),
        Motion::Periodic {
            amplitude,
            period,
            phase,
        } => format!(
            "moves by {} m × sin(2π t / {period} s + {phase})",
            v3(amplitude)
        ),
    };
    let _ = writeln!(
        s,
        "    <!-- obstacle {name} {}: set its mocap position to follow it -->",
        xml_escape(&motion)
    );
    let _ = writeln!(
        s,
        "    <body name=\"obstacle_{name}\" mocap=\"true\" pos=\"{}\"><geom name=\"obstacle_{name}\" {geom} {style}/></body>",
        v3(&origin)
    );
}

fn actuators(s: &mut String, v: &Vehicle, opts: &ExportOptions) {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_link_and_its_buoyancy_point_have_the_links_inertia() {
        let v = Vehicle::paper(-0.0425);
        for l in &v.links {
            let eps = BUOYANCY_MASS_FRACTION * l.mass;
            let (m, c, j) = link_inertial(l, eps);
            assert!((m + eps - l.mass).abs() < 1e-15 * l.mass);
            let com = (m * c + eps * l.cb) / l.mass;
            assert!((com - l.cg).norm() < 1e-15);
            let about_cg = j + parallel_axis(m, &(c - l.cg)) + parallel_axis(eps, &(l.cb - l.cg));
            let (ixx, iyy) = cylinder_inertia(l.mass, l.radius, l.length);
            let want = Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy));
            assert!(
                (about_cg - want).abs().max() < 1e-15,
                "{about_cg} vs {want}"
            );
            // Still a physical inertia (triangle inequality of the principal moments).
            assert!(j[(0, 0)] > 0.0 && j[(1, 1)] + j[(2, 2)] >= j[(0, 0)]);
        }
    }

    #[test]
    fn the_viscosity_gives_our_broadside_linear_drag() {
        let v = Vehicle::paper(-0.0425);
        let beta = fitted_viscosity(&v);
        let h = &v.hydro;
        let mujoco: f64 = v
            .links
            .iter()
            .map(|l| 6.0 * PI * beta * (2.0 * l.radius + 0.5 * l.length) / 3.0)
            .sum();
        let ours: f64 = v
            .links
            .iter()
            .map(|l| h.rho * l.radius * l.length * h.cdl * h.v_ref)
            .sum();
        assert!((mujoco - ours).abs() < 1e-12 * ours);
    }

    #[test]
    fn names_are_escaped() {
        assert_eq!(
            xml_escape("a<b>&\"c'--"),
            "a&lt;b&gt;&amp;&quot;c&apos;&#45;&#45;"
        );
    }
}
