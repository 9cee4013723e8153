//! The constraints of the ξ(0) search, typed by kind.

use super::{HJI_TOL, PREDICTED_TOL};

/// What a constraint of the search is, and so how its feasibility is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// HJI1 ≥ 0 or HJI2 ≤ 0 at t = 0 (to [`HJI_TOL`]).
    Hji,
    /// A joint bound of the ξ configuration (exact).
    JointBound,
    /// A collision pair of the ξ configuration apart (strict).
    Collision,
    /// A margin of the predicted run, or its completion (to [`PREDICTED_TOL`]).
    Predicted,
}

/// One constraint in the form `value ≤ 0`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Constraint {
    pub(crate) kind: ConstraintKind,
    pub(crate) name: String,
    pub(crate) value: f64,
}

impl Constraint {
    pub(crate) fn new(kind: ConstraintKind, name: impl Into<String>, value: f64) -> Self {
        Self {
            kind,
            name: name.into(),
            value,
        }
    }

    pub(crate) fn holds(&self) -> bool {
        let v = self.value;
        match self.kind {
            ConstraintKind::Predicted => v <= PREDICTED_TOL,
            ConstraintKind::Hji => v <= HJI_TOL,
            ConstraintKind::Collision => v < 0.0,
            ConstraintKind::JointBound => v <= 0.0,
        }
    }
}
