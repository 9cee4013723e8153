//! A vehicle from a URDF: a chain of links, each a solid cylinder along its x axis, joined by
//! revolute joints about y or z, with thrusters as frames fixed to the links (`aiauv export urdf`
//! writes such a file; [`from_urdf`] reads it back to the same vehicle).
//!
//! What is read: the root link (the one no joint has as child) is link 1; each `revolute` or
//! `continuous` joint adds the next link, its origin `(L, 0, 0)` in the parent's frame with no
//! rotation (L is the parent's length) and its axis `0 1 0` or `0 0 1`; the last link's length is
//! the far end of its cylinder. A link's radius is its cylinder's (visual, else collision), its
//! mass and centre of gravity its `<inertial>`. The inertia is the solid cylinder's (as in our
//! model): a URDF tensor that differs from it by more than 10⁻⁶ is named in the notes. Displaced
//! volumes are `m / ρ` (neutral buoyancy), centres of buoyancy at the link centres. A link
//! `thruster<k>` fixed to a link is thruster k, its x axis the direction of positive thrust, its
//! limit from the `up to F N` note `aiauv export` writes beside it (else `default_max_thrust`).
//! Joint limits (`lower = −upper`) and efforts are returned for the scenario.
//!
//! ```
//! let v = aiauv_model::Vehicle::paper(-0.0425);
//! let urdf = aiauv_model::urdf::to_urdf(&v, "aiauv");
//! let back = aiauv_model::urdf_import::from_urdf(&urdf, v.hydro, None).unwrap();
//! assert_eq!(back.vehicle, v);
//! ```

use crate::urdf::NO_EFFORT_LIMIT;
use crate::{Effects, Hydro, JointAxis, Link, Vehicle};
use nalgebra::Vector3;
use roxmltree::{Document, Node};

mod bodies;
mod xml;

use bodies::{link_mass, thrusters};
use xml::{child, cylinder, fail, link_of, number, numbers, origin};

/// A vehicle read from a URDF, with what the scenario takes from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The robot's name.
    pub name: String,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// Each joint's limit (rad, the joint moving in `[−limit, limit]`), if the URDF gives one.
    pub joint_limits: Vec<Option<f64>>,
    /// Each joint's effort limit (N·m), if the URDF gives one (other than the "none" stand-in).
    pub torque_limits: Vec<Option<f64>>,
    /// What was read approximately (an inertia tensor other than the cylinder's).
    pub notes: Vec<String>,
}

/// Why a URDF cannot be read as a vehicle: where, and what would do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{at}{message}")]
pub struct UrdfError {
    /// `line:column: ` of the element at fault (empty for the document as a whole).
    pub at: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

/// Reads a vehicle from URDF text; `hydro` gives the water and the coefficients (URDF has none),
/// `default_max_thrust` the limit of thrusters without one.
///
/// # Errors
/// [`UrdfError`] with the line and column of the element that does not fit the model.
pub fn from_urdf(
    text: &str,
    hydro: Hydro,
    default_max_thrust: Option<f64>,
) -> Result<Imported, UrdfError> {
    let doc = Document::parse(text).map_err(|e| UrdfError {
        at: String::new(),
        message: format!("not XML: {e}"),
    })?;
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return fail(
            &doc,
            Some(robot),
            "the document's root element must be <robot>",
        );
    }
    let name = robot.attribute("name").unwrap_or("imported").to_string();
    let links: Vec<Node<'_, '_>> = robot
        .children()
        .filter(|c| c.has_tag_name("link"))
        .collect();
    let joints: Vec<Node<'_, '_>> = robot
        .children()
        .filter(|c| c.has_tag_name("joint"))
        .collect();
    let (chain, moving) = moving_chain(&doc, robot, &links, &joints)?;
    let mut out_links = Vec::new();
    let (mut axes, mut joint_limits, mut torque_limits, mut notes) =
        (vec![], vec![], vec![], vec![]);
    for (i, l) in chain.iter().enumerate() {
        let (link, joint) = chain_link(&doc, *l, moving.get(i).copied(), &hydro, &mut notes)?;
        out_links.push(link);
        if let Some(j) = joint {
            axes.push(j.axis);
            joint_limits.push(j.limit);
            torque_limits.push(j.effort);
        }
    }
    let thrusters = thrusters(&doc, &chain, &joints, default_max_thrust)?;
    let vehicle = Vehicle {
        links: out_links,
        axes,
        hydro,
        thrusters,
        effects: Effects::ALL,
    };
    if let Err(e) = vehicle.validate() {
        return fail(
            &doc,
            Some(robot),
            format!("the vehicle read is not valid: {e}"),
        );
    }
    Ok(Imported {
        name,
        vehicle,
        joint_limits,
        torque_limits,
        notes,
    })
}

/// One link of the chain and its moving joint to the next (none for the last): its cylinder's
/// radius, its length (the joint's offset, else the cylinder's far end), its mass and centres.
fn chain_link(
    doc: &Document<'_>,
    l: Node<'_, '_>,
    joint: Option<Node<'_, '_>>,
    hydro: &Hydro,
    notes: &mut Vec<String>,
) -> Result<(Link, Option<MovingJoint>), UrdfError> {
    let lname = l.attribute("name").unwrap_or_default();
    let Some((radius, far)) = cylinder(doc, l)? else {
        return fail(
            doc,
            Some(l),
            format!("link {lname:?} has no cylinder (visual or collision): its radius is needed"),
        );
    };
    let joint = joint.map(|j| moving_joint(doc, j)).transpose()?;
    let length = joint.as_ref().map_or(far, |j| j.length);
    let (mass, cg) = link_mass(doc, l, radius, length, notes)?;
    let link = Link {
        length,
        radius,
        mass,
        volume: mass / hydro.rho,
        cg,
        cb: Vector3::new(0.5 * length, 0.0, 0.0),
    };
    Ok((link, joint))
}

/// The vehicle's chain: its links from the root (the one link that is nobody's child) along the
/// moving (revolute or continuous) joints, and those joints; every other joint must be fixed.
fn moving_chain<'a, 'i>(
    doc: &Document<'_>,
    robot: Node<'a, 'i>,
    links: &[Node<'a, 'i>],
    joints: &[Node<'a, 'i>],
) -> Result<(Vec<Node<'a, 'i>>, Vec<Node<'a, 'i>>), UrdfError> {
    let is_child = |l: &str| joints.iter().any(|j| link_of(*j, "child") == Some(l));
    let roots: Vec<_> = links
        .iter()
        .filter(|l| l.attribute("name").is_some_and(|n| !is_child(n)))
        .collect();
    let [root] = roots[..] else {
        return fail(
            doc,
            Some(robot),
            format!(
                "the links must form one tree: {} links are nobody's child",
                roots.len()
            ),
        );
    };
    let link_named = |n: &str| {
        links
            .iter()
            .copied()
            .find(|l| l.attribute("name") == Some(n))
    };
    let mut chain = vec![*root];
    let mut moving = Vec::new();
    loop {
        let here = chain
            .last()
            .and_then(|l| l.attribute("name"))
            .unwrap_or_default();
        let next: Vec<Node<'_, '_>> = joints
            .iter()
            .copied()
            .filter(|j| link_of(*j, "parent") == Some(here))
            .filter(|j| matches!(j.attribute("type"), Some("revolute" | "continuous")))
            .collect();
        match next[..] {
            [] => break,
            [j] => {
                let Some(c) = link_of(j, "child").and_then(link_named) else {
                    return fail(doc, Some(j), "the joint's child link is not in the file");
                };
                moving.push(j);
                chain.push(c);
            }
            _ => {
                return fail(
                    doc,
                    Some(next[1]),
                    format!(
                        "link {here:?} has {} moving joints: the vehicle must be a chain",
                        next.len()
                    ),
                );
            }
        }
    }
    if let Some(j) = joints.iter().find(|j| {
        !matches!(
            j.attribute("type"),
            Some("revolute" | "continuous" | "fixed")
        )
    }) {
        return fail(
            doc,
            Some(*j),
            format!(
                "joint type {:?}: the vehicle's joints are revolute (thrusters fixed)",
                j.attribute("type").unwrap_or("")
            ),
        );
    }
    Ok((chain, moving))
}

/// What a moving joint gives the model: the length of its parent link, its axis, its position
/// limit (revolute joints) and its torque limit.
struct MovingJoint {
    length: f64,
    axis: JointAxis,
    limit: Option<f64>,
    effort: Option<f64>,
}

/// A moving joint read and checked: on its parent's x axis at the far end, turning about y or
/// z, with symmetric limits.
fn moving_joint(doc: &Document<'_>, j: Node<'_, '_>) -> Result<MovingJoint, UrdfError> {
    let (xyz, rot) = origin(doc, j)?;
    if xyz.y.abs() > 1e-12 || xyz.z.abs() > 1e-12 || rot.angle() > 1e-12 || !(xyz.x > 0.0) {
        return fail(
            doc,
            Some(j),
            "the joint must sit on the parent's x axis at its far end: origin xyz=\"L 0 0\" (L > 0), rpy=\"0 0 0\"",
        );
    }
    let a = numbers(doc, child(j, "axis").unwrap_or(j), "xyz", 3, 0.0)?;
    let axis = match a[..] {
        [x, y, z] if x == 0.0 && y == 1.0 && z == 0.0 => JointAxis::Y,
        [x, y, z] if x == 0.0 && y == 0.0 && z == 1.0 => JointAxis::Z,
        _ => {
            return fail(
                doc,
                child(j, "axis").or(Some(j)),
                format!("axis {a:?}: the joints turn about y (0 1 0) or z (0 0 1)"),
            );
        }
    };
    let lim = child(j, "limit");
    let read = |attr: &str| {
        lim.filter(|n| n.attribute(attr).is_some())
            .map(|n| number(doc, n, attr))
            .transpose()
    };
    let (upper, lower) = (read("upper")?, read("lower")?);
    if let (Some(u), Some(lo)) = (upper, lower)
        && (u + lo).abs() > 1e-12 * u.abs().max(1.0)
    {
        return fail(
            doc,
            lim,
            format!("limits [{lo}, {u}]: the joint limits are symmetric (lower = −upper)"),
        );
    }
    let effort = read("effort")?;
    Ok(MovingJoint {
        length: xyz.x,
        axis,
        limit: upper.filter(|_| j.attribute("type") == Some("revolute")),
        effort: effort.filter(|e| *e != NO_EFFORT_LIMIT),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::urdf::{ExportOptions, to_urdf_with};
    use crate::{Dynamics, LinkShape};

    /// M(q) of both vehicles at pseudo-random states: the largest difference relative to the
    /// largest entry.
    fn mass_matrix_gap(a: &Vehicle, b: &Vehicle) -> f64 {
        let (mut da, mut db) = (
            Dynamics::new(a.clone()).unwrap(),
            Dynamics::new(b.clone()).unwrap(),
        );
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst = 0.0_f64;
        for _ in 0..50 {
            let quat = crate::quaternion::normalised(&[r(), r(), r(), r()]);
            let q: Vec<f64> = (0..a.joints()).map(|_| 1.5 * r()).collect();
            let zeta: Vec<f64> = (0..a.joints() + 6).map(|_| r()).collect();
            da.evaluate(&quat, &q, &zeta);
            db.evaluate(&quat, &q, &zeta);
            let scale = da.m().iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let gap = da
                .m()
                .iter()
                .zip(db.m())
                .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            worst = worst.max(gap / scale);
        }
        worst
    }

    #[test]
    fn export_then_import_gives_the_same_vehicle() {
        let mut four = Vehicle::paper(0.0);
        four.links.truncate(4);
        four.axes = vec![JointAxis::Y, JointAxis::Z, JointAxis::Y];
        four.links[1].length = 0.3;
        four.links[1].cg.x = 0.15;
        four.links[1].cb.x = 0.15;
        four.links[2].cg.z = -0.01;
        four.thrusters.retain(|t| t.link < 4);
        for v in [Vehicle::paper(-0.0425), four] {
            for shape in [LinkShape::Sphere, LinkShape::Capsule] {
                let opts = ExportOptions {
                    joint_limits: (0..v.joints()).map(|i| 1.0 + 0.05 * i as f64).collect(),
                    torque_limits: Some(vec![150.0; v.joints()]),
                    shape,
                    obstacles: Vec::new(),
                };
                let back = from_urdf(&to_urdf_with(&v, "x", &opts), v.hydro, None).unwrap();
                assert_eq!(back.vehicle, v);
                assert!(back.notes.is_empty(), "{:?}", back.notes);
                assert_eq!(
                    back.joint_limits,
                    opts.joint_limits
                        .iter()
                        .map(|l| Some(*l))
                        .collect::<Vec<_>>()
                );
                assert_eq!(back.torque_limits, vec![Some(150.0); v.joints()]);
                assert_eq!(mass_matrix_gap(&v, &back.vehicle), 0.0);
            }
        }
    }

    #[test]
    fn a_urdf_outside_the_model_is_refused_with_its_place() {
        let v = Vehicle::paper(-0.0425);
        let urdf = crate::urdf::to_urdf(&v, "x");
        let tilted = urdf.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1 0 0\"/>", 1);
        let e = from_urdf(&tilted, v.hydro, None).unwrap_err();
        assert!(e.message.contains("about y (0 1 0) or z (0 0 1)"), "{e}");
        let line = tilted
            .lines()
            .position(|l| l.contains("xyz=\"1 0 0\""))
            .unwrap()
            + 1;
        assert!(e.at.starts_with(&format!("{line}:")), "{e}");
        let offset = urdf.replacen("<origin xyz=\"0.62 0 0\"", "<origin xyz=\"0.62 0.1 0\"", 1);
        let e = from_urdf(&offset, v.hydro, None).unwrap_err();
        assert!(e.message.contains("origin xyz=\"L 0 0\""), "{e}");
        let e = from_urdf("<robot", v.hydro, None).unwrap_err();
        assert!(e.message.starts_with("not XML"), "{e}");
        // A thruster frame without aiauv's note and no default: said which.
        let bare = urdf.replace("  <!-- up to", "  <!-- limit");
        let e = from_urdf(&bare, v.hydro, None).unwrap_err();
        assert!(
            e.message.contains("thruster1") || e.message.contains("thrust limit"),
            "{e}"
        );
        assert_eq!(
            from_urdf(&bare, v.hydro, Some(40.0))
                .unwrap()
                .vehicle
                .thrusters[0]
                .max_force,
            40.0
        );
    }

    #[test]
    fn another_inertia_is_noted() {
        let v = Vehicle::paper(-0.0425);
        let urdf = crate::urdf::to_urdf(&v, "x");
        let i = urdf.find("ixx=\"").unwrap() + 5;
        let j = i + urdf[i..].find('"').unwrap();
        let changed = format!("{}0.5{}", &urdf[..i], &urdf[j..]);
        let back = from_urdf(&changed, v.hydro, None).unwrap();
        assert_eq!(back.notes.len(), 1);
        assert!(back.notes[0].contains("link1"), "{:?}", back.notes);
    }
}
