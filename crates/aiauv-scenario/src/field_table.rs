//! One entry of the scenario reference ([`FieldDoc`]), and how the reference's table is written
//! and put together: the table itself (`reference/fields.rs`) and the entries written beside
//! what they describe (the obstacles' shapes, `world.rs`) both build on this.

/// One field of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldDoc {
    /// Dotted path (`[[tables]]` without index, e.g. `obstacles.shape.radius`).
    pub path: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// Unit (`1` for a pure number, empty for text and choices).
    pub unit: &'static str,
    /// Default when the key is left out (`required` if it cannot be).
    pub default: &'static str,
    /// What is accepted.
    pub valid: &'static str,
}

/// The entry of `path`.
pub(crate) const fn f(
    path: &'static str,
    meaning: &'static str,
    unit: &'static str,
    default: &'static str,
    valid: &'static str,
) -> FieldDoc {
    FieldDoc {
        path,
        meaning,
        unit,
        default,
        valid,
    }
}

/// The entries of `parts`, in order, as one table of `N` (their total; a wrong `N` fails the
/// build).
pub(crate) const fn concat<const N: usize>(parts: [&[FieldDoc]; 3]) -> [FieldDoc; N] {
    let mut out = [f("", "", "", "", ""); N];
    let (mut k, mut p) = (0, 0);
    while p < parts.len() {
        let mut i = 0;
        while i < parts[p].len() {
            out[k] = parts[p][i];
            k += 1;
            i += 1;
        }
        p += 1;
    }
    assert!(k == N, "the table's length is the sum of its parts");
    out
}
