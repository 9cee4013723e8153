//! What a link and the vehicle carry beside the chain: a link's mass and inertia (checked against
//! the model's uniform cylinder), and the thrusters.

use super::UrdfError;
use super::xml::{child, fail, number, origin, thrust_note};
use crate::Thruster;
use crate::urdf::cylinder_inertia;
use nalgebra::Vector3;
use roxmltree::{Document, Node};

/// A link's mass and centre of gravity from its `<inertial>`; a note when its inertia tensor is
/// not the solid cylinder's the model uses.
pub(super) fn link_mass(
    doc: &Document<'_>,
    l: Node<'_, '_>,
    radius: f64,
    length: f64,
    notes: &mut Vec<String>,
) -> Result<(f64, Vector3<f64>), UrdfError> {
    let lname = l.attribute("name").unwrap_or_default();
    let Some(inertial) = child(l, "inertial") else {
        return fail(
            doc,
            Some(l),
            format!("link {lname:?} has no <inertial>: its mass is needed"),
        );
    };
    let Some(mass_node) = child(inertial, "mass") else {
        return fail(
            doc,
            Some(inertial),
            "the <inertial> has no <mass value=\"…\"/>",
        );
    };
    let mass = number(doc, mass_node, "value")?;
    let (cg, rot) = origin(doc, inertial)?;
    if let Some(t) = child(inertial, "inertia") {
        let (ixx, iyy) = cylinder_inertia(mass, radius, length);
        let got = [
            number(doc, t, "ixx")?,
            number(doc, t, "iyy")?,
            number(doc, t, "izz")?,
        ];
        let off = ["ixy", "ixz", "iyz"]
            .iter()
            .map(|a| {
                t.attribute(*a)
                    .map_or(0.0, |v| v.parse().unwrap_or(f64::NAN))
                    .abs()
            })
            .fold(0.0, f64::max);
        let worst = (got[0] - ixx)
            .abs()
            .max((got[1] - iyy).abs())
            .max((got[2] - iyy).abs())
            .max(off);
        if rot.angle() > 1e-12 || !(worst <= 1e-6 * iyy.max(ixx)) {
            notes.push(format!(
                "link {lname:?}: its inertia tensor {got:?} (off-diagonal up to {off}) is not the solid cylinder's [{ixx}, {iyy}, {iyy}] kg·m²; the model uses the cylinder's"
            ));
        }
    }
    Ok((mass, cg))
}

/// The thrusters: links `thruster<k>` fixed to a link of the chain, in the order of k.
pub(super) fn thrusters(
    doc: &Document<'_>,
    chain: &[Node<'_, '_>],
    joints: &[Node<'_, '_>],
    default_max_thrust: Option<f64>,
) -> Result<Vec<Thruster>, UrdfError> {
    let mut found = Vec::new();
    for j in joints
        .iter()
        .filter(|j| j.attribute("type") == Some("fixed"))
    {
        let target = child(*j, "child")
            .and_then(|c| c.attribute("link"))
            .unwrap_or_default();
        let Some(k) = target
            .strip_prefix("thruster")
            .and_then(|k| k.parse::<usize>().ok())
        else {
            continue;
        };
        let parent = child(*j, "parent")
            .and_then(|c| c.attribute("link"))
            .unwrap_or_default();
        let Some(link) = chain
            .iter()
            .position(|l| l.attribute("name") == Some(parent))
        else {
            return fail(
                doc,
                Some(*j),
                format!(
                    "thruster {target:?} is fixed to {parent:?}, which is not a link of the chain"
                ),
            );
        };
        let (position, rot) = origin(doc, *j)?;
        let frame = doc
            .root_element()
            .children()
            .find(|l| l.has_tag_name("link") && l.attribute("name") == Some(target));
        let max_force = match frame.and_then(thrust_note).or(default_max_thrust) {
            Some(f) => f,
            None => {
                return fail(
                    doc,
                    Some(*j),
                    format!(
                        "thruster {target:?} has no thrust limit (URDF has no element for it): give one for every thruster"
                    ),
                );
            }
        };
        // Rounding of the rpy angles (cos(π/2) = 6e-17) off an axis-aligned direction.
        let mut direction = rot * Vector3::x();
        direction
            .iter_mut()
            .filter(|c| c.abs() < 1e-12)
            .for_each(|c| *c = 0.0);
        let direction = direction.normalize();
        found.push((
            k,
            Thruster {
                link,
                position,
                direction,
                max_force,
            },
        ));
    }
    found.sort_by_key(|(k, _)| *k);
    Ok(found.into_iter().map(|(_, t)| t).collect())
}
