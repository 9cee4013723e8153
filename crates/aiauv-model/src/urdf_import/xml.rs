//! Reading the URDF's XML: a child element, a link's name, numbers and origins, the cylinder of a
//! link's collision or visual, and the thrust note of a thruster.

use super::UrdfError;
use nalgebra::{Rotation3, Vector3};
use roxmltree::{Document, Node};

pub(super) fn fail<T>(
    doc: &Document<'_>,
    node: Option<Node<'_, '_>>,
    message: impl Into<String>,
) -> Result<T, UrdfError> {
    let at = node.map_or(String::new(), |n| {
        let p = doc.text_pos_at(n.range().start);
        format!("{}:{}: ", p.row, p.col)
    });
    Err(UrdfError {
        at,
        message: message.into(),
    })
}

/// The `link` attribute of `n`'s child `tag` (a joint's parent or child).
pub(super) fn link_of<'a, 'i: 'a>(n: Node<'a, 'i>, tag: &str) -> Option<&'a str> {
    child(n, tag).and_then(|c| c.attribute("link"))
}

pub(super) fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

pub(super) fn numbers(
    doc: &Document<'_>,
    n: Node<'_, '_>,
    attr: &str,
    len: usize,
    default: f64,
) -> Result<Vec<f64>, UrdfError> {
    let Some(text) = n.attribute(attr) else {
        return Ok(vec![default; len]);
    };
    let v: Vec<f64> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .or_else(|_| {
            fail(
                doc,
                Some(n),
                format!("{attr}=\"{text}\" is not {len} numbers"),
            )
        })?;
    if v.len() != len || v.iter().any(|x| !x.is_finite()) {
        return fail(
            doc,
            Some(n),
            format!("{attr}=\"{text}\" is not {len} finite numbers"),
        );
    }
    Ok(v)
}

pub(super) fn number(doc: &Document<'_>, n: Node<'_, '_>, attr: &str) -> Result<f64, UrdfError> {
    match n.attribute(attr) {
        Some(_) => Ok(numbers(doc, n, attr, 1, 0.0)?[0]),
        None => fail(
            doc,
            Some(n),
            format!("<{}> needs {attr}=\"…\"", n.tag_name().name()),
        ),
    }
}

/// `(xyz, rotation)` of an `<origin>` child (identity when absent).
pub(super) fn origin(
    doc: &Document<'_>,
    n: Node<'_, '_>,
) -> Result<(Vector3<f64>, Rotation3<f64>), UrdfError> {
    let Some(o) = child(n, "origin") else {
        return Ok((Vector3::zeros(), Rotation3::identity()));
    };
    let xyz = numbers(doc, o, "xyz", 3, 0.0)?;
    let rpy = numbers(doc, o, "rpy", 3, 0.0)?;
    Ok((
        Vector3::new(xyz[0], xyz[1], xyz[2]),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    ))
}

/// A link's cylinder: `(radius, far end along x)`, its axis along x.
pub(super) fn cylinder(
    doc: &Document<'_>,
    link: Node<'_, '_>,
) -> Result<Option<(f64, f64)>, UrdfError> {
    for kind in ["visual", "collision"] {
        for part in link.children().filter(|c| c.has_tag_name(kind)) {
            let Some(c) = child(part, "geometry").and_then(|g| child(g, "cylinder")) else {
                continue;
            };
            let (r, len) = (number(doc, c, "radius")?, number(doc, c, "length")?);
            let (xyz, rot) = origin(doc, part)?;
            let axis = rot * Vector3::z();
            if (axis.x.abs() - 1.0).abs() > 1e-9 || xyz.y.abs() > 1e-12 || xyz.z.abs() > 1e-12 {
                return fail(
                    doc,
                    Some(part),
                    "the link's cylinder must lie on its x axis (origin y = z = 0, rpy turning z onto x)",
                );
            }
            return Ok(Some((r, xyz.x + 0.5 * len)));
        }
    }
    Ok(None)
}

/// The limit note `aiauv export urdf` writes after a thruster frame: `<!-- up to F N … -->`.
pub(super) fn thrust_note(n: Node<'_, '_>) -> Option<f64> {
    let mut s = n.next_sibling();
    while let Some(x) = s {
        if x.is_comment() {
            let t = x.text()?.trim();
            return t
                .strip_prefix("up to ")?
                .split_whitespace()
                .next()?
                .parse()
                .ok();
        }
        if x.is_element() {
            return None;
        }
        s = x.next_sibling();
    }
    None
}
