//! Collecting every problem of a scenario, with the field it concerns.

use crate::FieldProblem;
use crate::spec::PerJoint;
use h2hinf::H2HinfError;
use nalgebra::DMatrix;

/// A number as a user reads it: the shortest exact form, in scientific notation when it is very
/// large or very small (`1e308`, not three hundred digits).
pub(crate) fn num(x: f64) -> String {
    if x.is_finite() && x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// What a number must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Bound {
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
    /// Finite, > 0 and at most the given value.
    PositiveUpTo(f64),
    /// Finite and at most the given value in magnitude.
    AbsUpTo(f64),
    /// > 0, `inf` meaning none (a limit).
    PositiveOrNone,
    /// Finite, ≥ 0 and at most the given value.
    NonNegativeUpTo(f64),
}

impl Bound {
    /// Why `x` is refused, or `None` (`unit` with its leading space, or empty).
    pub(crate) fn refuses(self, x: f64, unit: &str) -> Option<String> {
        let ok = match self {
            Bound::NonNegative => x.is_finite() && x >= 0.0,
            Bound::Positive => x.is_finite() && x > 0.0,
            Bound::PositiveUpTo(m) => x.is_finite() && x > 0.0 && x <= m,
            Bound::AbsUpTo(m) => x.is_finite() && x.abs() <= m,
            Bound::PositiveOrNone => x > 0.0,
            Bound::NonNegativeUpTo(m) => x.is_finite() && x >= 0.0 && x <= m,
        };
        (!ok).then(|| match self {
            Bound::NonNegative => "must be a finite number ≥ 0".to_string(),
            Bound::Positive => "must be a finite number > 0".to_string(),
            Bound::PositiveUpTo(m) => format!("must be a number > 0 and at most {}{unit}", num(m)),
            Bound::AbsUpTo(m) => {
                format!("must be a number between -{0}{unit} and {0}{unit}", num(m))
            }
            Bound::PositiveOrNone => "must be > 0; inf for no limit".to_string(),
            Bound::NonNegativeUpTo(m) => {
                format!("must be a number ≥ 0 and at most {}{unit}", num(m))
            }
        })
    }
}

/// Every problem found so far.
pub(crate) struct Problems(pub(crate) Vec<FieldProblem>);

impl Problems {
    pub(crate) fn push(&mut self, field: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldProblem {
            field: field.into(),
            message: message.into(),
        });
    }

    /// One value per joint from a scalar or a list; every entry must be finite (each bad one is
    /// named). A list of the wrong length is reported and gives NaN entries, which the checks
    /// that follow do not report again.
    pub(crate) fn per_joint(&mut self, field: &str, v: &PerJoint, n: usize) -> Vec<f64> {
        match v {
            PerJoint::Scalar(s) => {
                if !s.is_finite() {
                    self.push(field, format!("= {} is not a finite number", num(*s)));
                }
                vec![*s; n]
            }
            PerJoint::Vector(v) if v.len() == n => {
                for (i, x) in v.iter().enumerate().filter(|(_, x)| !x.is_finite()) {
                    self.push(
                        format!("{field}[{i}]"),
                        format!("= {x} is not a finite number"),
                    );
                }
                v.clone()
            }
            PerJoint::Vector(v) => {
                self.push(field, format!("has {} entries; the vehicle has {n} joints, so give {n} values or one scalar", v.len()));
                vec![f64::NAN; n]
            }
        }
    }

    /// One value per joint (or link) from a scalar or a list, each within `bound`: a scalar is
    /// checked once, under the field's own name (the user wrote one value, not `n`); a list entry
    /// by entry. A non-finite or out-of-bound value is reported once, never again as a follow-on.
    pub(crate) fn per_joint_in(
        &mut self,
        field: &str,
        v: &PerJoint,
        n: usize,
        bound: Bound,
        unit: &str,
    ) -> Vec<f64> {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match v {
            PerJoint::Scalar(s) => {
                if let Some(why) = bound.refuses(*s, &unit) {
                    self.push(
                        field,
                        format!(
                            "= {}{unit} {why} (one value for all {n}, or a list of {n})",
                            num(*s)
                        ),
                    );
                }
                vec![*s; n]
            }
            PerJoint::Vector(v) if v.len() == n => {
                for (i, x) in v.iter().enumerate() {
                    if let Some(why) = bound.refuses(*x, &unit) {
                        self.push(
                            format!("{field}[{i}]"),
                            format!("= {}{unit} {why}", num(*x)),
                        );
                    }
                }
                v.clone()
            }
            PerJoint::Vector(_) => self.per_joint(field, v, n),
        }
    }

    pub(crate) fn vector(&mut self, field: &str, v: &[f64], len: usize, what: &str) -> Vec<f64> {
        if v.len() != len {
            self.push(
                field,
                format!("has {} entries; it needs {len} ({what})", v.len()),
            );
            return vec![f64::NAN; len];
        }
        for (i, x) in v.iter().enumerate().filter(|(_, x)| !x.is_finite()) {
            self.push(
                format!("{field}[{i}]"),
                format!("= {} is not a finite number", num(*x)),
            );
        }
        v.to_vec()
    }

    pub(crate) fn nonneg(&mut self, field: &str, v: &[f64]) {
        for (i, x) in v.iter().enumerate() {
            if !(*x >= 0.0 && x.is_finite()) {
                self.push(
                    format!("{field}[{i}]"),
                    format!("= {} must be a finite number ≥ 0", num(*x)),
                );
            }
        }
    }

    /// Every entry of `v` within `bound` (each bad one named).
    pub(crate) fn all_in(&mut self, field: &str, v: &[f64], bound: Bound, unit: &str) {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        for (i, x) in v.iter().enumerate() {
            if let Some(why) = bound.refuses(*x, &unit) {
                self.push(
                    format!("{field}[{i}]"),
                    format!("= {}{unit} {why}", num(*x)),
                );
            }
        }
    }

    pub(crate) fn positive(&mut self, field: &str, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.push(field, format!("= {} must be a finite number > 0", num(v)));
        }
    }
}

pub(crate) fn matrix(
    field: &str,
    rows: &[Vec<f64>],
    n: usize,
    p: &mut Problems,
) -> Option<DMatrix<f64>> {
    let r = rows.len();
    let mut finite = true;
    for (i, row) in rows.iter().enumerate() {
        for (j, x) in row.iter().enumerate().filter(|(_, x)| !x.is_finite()) {
            p.push(
                format!("{field}[{i}][{j}]"),
                format!("= {x} is not a finite number"),
            );
            finite = false;
        }
    }
    if !finite {
        return None;
    }
    if rows.iter().any(|row| row.len() != r) {
        p.push(
            field,
            "must be a square matrix (a list of rows of equal length, row-major)",
        );
        return None;
    }
    if r == 2 {
        Some(DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            if i % n == j % n {
                rows[i / n][j / n]
            } else {
                0.0
            }
        }))
    } else if r == 2 * n {
        Some(DMatrix::from_fn(r, r, |i, j| rows[i][j]))
    } else {
        p.push(field, format!("is {r}×{r}; give a 2×2 matrix (applied to every joint, ⊗ I_{n}) or the full {0}×{0} matrix", 2 * n));
        None
    }
}

pub(crate) fn design_field(e: &H2HinfError) -> &'static str {
    match e {
        H2HinfError::GammaTooSmall { .. } => "controller.gamma",
        H2HinfError::NotPositive { name: "b1", .. } => "controller.b1",
        H2HinfError::NotPositive { name: "b2", .. } => "controller.b2",
        H2HinfError::NotPositive { .. } => "controller.kappa",
        H2HinfError::NotSymmetric { which: "R1", .. } => "controller.r1",
        H2HinfError::NotSymmetric { .. } => "controller.r2",
        H2HinfError::NotPositiveDefinite { which: "R1", .. } => "controller.r1",
        _ => "controller.r1, controller.r2",
    }
}
