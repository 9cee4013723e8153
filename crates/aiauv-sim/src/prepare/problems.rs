//! Collecting every problem of a scenario, with the field it concerns.

use crate::FieldProblem;
use crate::spec::PerJoint;
use h2hinf::H2HinfError;
use nalgebra::DMatrix;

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
                    self.push(field, format!("= {s} is not a finite number"));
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
                format!("= {x} is not a finite number"),
            );
        }
        v.to_vec()
    }

    pub(crate) fn nonneg(&mut self, field: &str, v: &[f64]) {
        for (i, x) in v.iter().enumerate() {
            if !(*x >= 0.0 && x.is_finite()) {
                self.push(
                    format!("{field}[{i}]"),
                    format!("= {x} must be a finite number ≥ 0"),
                );
            }
        }
    }

    /// Every entry of `v` a finite number > 0 (each bad one named).
    pub(crate) fn all_positive(&mut self, field: &str, v: &[f64], unit: &str) {
        for (i, x) in v.iter().enumerate() {
            if !(*x > 0.0 && x.is_finite()) {
                self.push(
                    format!("{field}[{i}]"),
                    format!("= {x} {unit} must be a finite number > 0"),
                );
            }
        }
    }

    pub(crate) fn positive(&mut self, field: &str, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.push(field, format!("= {v} must be a finite number > 0"));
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
