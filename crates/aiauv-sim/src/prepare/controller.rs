//! The controller sections of a scenario: weights, design constants, ξ(0) and the reference.

use super::problems::{Bound, Problems, design_field, matrix};
use super::{PredictSettings, XiMode};
use crate::spec::{ScalarOrMatrix, Scenario, TrajectorySpec};
use aiauv_control::Reference;
use h2hinf::{BlockDiag, Design};
use nalgebra::DMatrix;

/// The per-joint weights of (46), `Q1` and the constant blocks, before the barriers join them.
pub(super) struct WeightParts {
    pub(super) alpha: Vec<f64>,
    pub(super) beta_l: Vec<f64>,
    pub(super) beta_c: Vec<f64>,
    pub(super) beta_o: Vec<f64>,
    pub(super) q212: Vec<f64>,
    pub(super) q222: Vec<f64>,
    pub(super) q1: Option<BlockDiag>,
}

/// The `[weights]` section.
pub(super) fn weights(s: &Scenario, n: usize, p: &mut Problems) -> WeightParts {
    let w = &s.weights;
    let nonneg = |p: &mut Problems, f: &str, v| {
        p.per_joint_in(f, v, n, Bound::NonNegativeUpTo(MAX_DESIGN), "")
    };
    let alpha = nonneg(p, "weights.alpha", &w.alpha);
    let beta_l = nonneg(p, "weights.beta_l", &w.beta_l);
    let beta_c = nonneg(p, "weights.beta_c", &w.beta_c);
    let beta_o = nonneg(p, "weights.beta_o", &w.beta_o);
    let q212 = p.per_joint_in("weights.q212", &w.q212, n, Bound::AbsUpTo(MAX_DESIGN), "");
    let q222 = nonneg(p, "weights.q222", &w.q222);
    let q1 = match &s.weights.q1 {
        ScalarOrMatrix::Scalar(v) => {
            p.nonneg("weights.q1", &[*v]);
            Some(BlockDiag::scaled_identity(n, *v))
        }
        ScalarOrMatrix::Matrix(rows) => {
            if rows.len() != 2 * n || rows.iter().any(|r| r.len() != 2 * n) {
                p.push(
                    "weights.q1",
                    format!("must be a scalar or a {0}×{0} matrix", 2 * n),
                );
                None
            } else {
                match BlockDiag::from_dense(
                    "weights.q1",
                    &DMatrix::from_fn(2 * n, 2 * n, |i, j| rows[i][j]),
                ) {
                    Ok(b) => Some(b),
                    Err(e) => {
                        p.push("weights.q1", e.to_string());
                        None
                    }
                }
            }
        }
    };
    WeightParts {
        alpha,
        beta_l,
        beta_c,
        beta_o,
        q212,
        q222,
        q1,
    }
}

/// The largest magnitude (and the inverse of the smallest) of a design constant or a weight.
pub(crate) const MAX_DESIGN: f64 = 1e6;

/// The `[controller]` section, and Assumption 2 against the weights.
pub(super) fn design(s: &Scenario, n: usize, w: &WeightParts, p: &mut Problems) -> Option<Design> {
    let finite = design_scalars(&s.controller, p);
    let design = match (
        matrix("controller.r1", &s.controller.r1, n, p),
        matrix("controller.r2", &s.controller.r2, n, p),
    ) {
        (Some(r1), Some(r2)) if finite => {
            match Design::new(
                n,
                s.controller.gamma,
                s.controller.b1,
                s.controller.b2,
                s.controller.kappa,
                r1,
                r2,
            ) {
                Ok(d) => Some(d),
                Err(e) => {
                    p.push(design_field(&e), e.to_string());
                    None
                }
            }
        }
        _ => None,
    };
    if let (Some(d), Some(q1)) = (&design, &w.q1) {
        assumptions(s, n, w, d, q1, p);
    }
    design
}

/// γ, b1, b2 and κ finite and within the range the design computes in (whether they are).
fn design_scalars(c: &crate::spec::ControllerSpec, p: &mut Problems) -> bool {
    let gamma_min = 2.0 / 3f64.sqrt();
    // Beyond these the design's arithmetic overflows (P̄ and Q2 come out NaN); the lower
    // bounds of Lemma 1 and Assumption 1 are the design's own checks.
    let mut finite = true;
    for (field, v, valid) in [
        (
            "controller.gamma",
            c.gamma,
            format!("> 2/√3 = {gamma_min:.6} (eq. 24)"),
        ),
        ("controller.b1", c.b1, "> 0".to_string()),
        ("controller.b2", c.b2, "> 0".to_string()),
        ("controller.kappa", c.kappa, "> 0".to_string()),
    ] {
        if !v.is_finite() {
            p.push(
                field,
                format!("= {v} is not a finite number; it must be {valid}"),
            );
            finite = false;
        } else if !(v.abs() <= MAX_DESIGN && (v == 0.0 || v.abs() >= 1.0 / MAX_DESIGN)) {
            p.push(
                field,
                format!(
                    "= {} is outside the range the design computes in (magnitudes {} to {}); it must be {valid}",
                    super::problems::num(v),
                    super::problems::num(1.0 / MAX_DESIGN),
                    super::problems::num(MAX_DESIGN)
                ),
            );
            finite = false;
        }
    }
    finite
}

/// Assumption 2 (15) on `Q112` and `Q212`, and `Q1` positive semidefinite, for the design `d`.
fn assumptions(
    s: &Scenario,
    n: usize,
    w: &WeightParts,
    d: &Design,
    q1: &BlockDiag,
    p: &mut Problems,
) {
    let bound = d.b1() * d.b2();
    let scalar_q212 = matches!(s.weights.q212, crate::spec::PerJoint::Scalar(_));
    for (name, v, scalar) in [
        ("weights.q1 (block Q112)", &q1.q12, false),
        ("weights.q212", &w.q212, scalar_q212),
    ] {
        for (i, x) in v.iter().enumerate() {
            if (scalar && i > 0) || !x.is_finite() {
                // A non-finite value is refused already.
                continue;
            }
            let name = if scalar {
                name.to_string()
            } else {
                format!("{name}[{i}]")
            };
            if !(x * x < bound) {
                p.push(
                    name,
                    format!("= {x}: Assumption 2 (eq. 15) needs its square below b1·b2 = {bound}"),
                );
            }
        }
    }
    for k in 0..n {
        if q1.q11[k] * q1.q22[k] < q1.q12[k] * q1.q12[k] {
            p.push(
                "weights.q1",
                format!("is not positive semidefinite at joint {}", k + 1),
            );
        }
    }
}

/// The `[xi]` section.
pub(super) fn xi(s: &Scenario, n: usize, p: &mut Problems) -> XiMode {
    match (&s.xi.initial, &s.xi.search_from) {
        (Some(v), None) => {
            if let Some(h) = s.xi.predict_horizon {
                p.push(
                    "xi.predict_horizon",
                    format!(
                        "= {h} s applies to the search: give `search_from` instead of `initial`"
                    ),
                );
            }
            XiMode::Fixed(p.vector("xi.initial", v, 2 * n, "2n entries: ξ_q then ξ_q̇"))
        }
        (None, Some(v)) => XiMode::Search {
            from: p.vector("xi.search_from", v, 2 * n, "2n entries: ξ_q then ξ_q̇"),
            max_evaluations: s.xi.search_max_evaluations,
            max_seconds: {
                let v = s.xi.search_max_seconds;
                if !(v > 0.0) {
                    p.push(
                        "xi.search_max_seconds",
                        format!("= {v} s must be > 0 (inf: no limit)"),
                    );
                }
                v
            },
            predict: s.xi.predict_horizon.map(|h| {
                if !(h > 0.0 && h <= s.simulation.t_end) {
                    p.push(
                        "xi.predict_horizon",
                        format!(
                            "= {h} s must be > 0 and at most simulation.t_end = {} s",
                            s.simulation.t_end
                        ),
                    );
                }
                if !(s.xi.predict_clearance >= 0.0 && s.xi.predict_clearance.is_finite()) {
                    p.push(
                        "xi.predict_clearance",
                        format!("= {} m must be a finite number ≥ 0", s.xi.predict_clearance),
                    );
                }
                if let Some(tau) = s.xi.predict_max_torque {
                    if !(tau > 0.0 && tau.is_finite()) {
                        p.push(
                            "xi.predict_max_torque",
                            format!("= {tau} N·m must be a finite number > 0"),
                        );
                    }
                    if s.plant.model != crate::PlantModel::Aiauv {
                        p.push(
                            "xi.predict_max_torque",
                            "applies to the AIAUV plant (plant.model = \"aiauv\"): the double integrator has no torques",
                        );
                    }
                }
                PredictSettings {
                    horizon: h,
                    clearance: s.xi.predict_clearance,
                    max_torque: s.xi.predict_max_torque,
                }
            }),
        },
        _ => {
            p.push("xi", "give exactly one of `initial = [...]` (ξ(0) fixed) or `search_from = [...]` (ξ_0 of the search)");
            XiMode::Fixed(vec![0.0; 2 * n])
        }
    }
}

/// The joint reference: the setpoint `goal.q_desired`, or `goal.trajectory`.
pub(super) fn reference(s: &Scenario, q_d: &[f64], p: &mut Problems) -> Reference {
    let n = q_d.len();
    let r = match &s.goal.trajectory {
        None => Reference::Setpoint(q_d.to_vec()),
        Some(TrajectorySpec::Waypoints { times, points }) => Reference::Waypoints {
            times: times.clone(),
            points: points.clone(),
        },
        Some(TrajectorySpec::Sinusoid {
            amplitude,
            period,
            phase,
        }) => Reference::Sinusoid {
            centre: q_d.to_vec(),
            amplitude: p.per_joint("goal.trajectory.amplitude", amplitude, n),
            period: *period,
            phase: p.per_joint("goal.trajectory.phase", phase, n),
        },
    };
    if let Err(e) = r.validate(n) {
        p.push("goal.trajectory", e.to_string());
    }
    r
}
