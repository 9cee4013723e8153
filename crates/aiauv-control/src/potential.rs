//! The artificial potential field of Khatib (1986), *Real-time obstacle avoidance for
//! manipulators and mobile robots* (IJRR 5(1)): the classical avoidance baseline.
//!
//! Every (obstacle, link) pair of the obstacle barrier ([`crate::MarginLayout`]'s obstacle rows)
//! with clearance `ρ` (m, measured from the clearance kept, [`PotentialConfig::clearance`]) within
//! the influence distance `ρ₀` carries the FIRAS potential
//!
//! ```text
//! U(ρ) = ½ η (1/ρ − 1/ρ₀)²   for ρ ≤ ρ₀,   0 beyond,
//! ```
//!
//! and the repulsive joint command is its generalised force, `Jᵀ` of the repulsive force along
//! the clearance's gradient:
//!
//! ```text
//! u_rep = −∂U/∂q = Σ η (1/ρ − 1/ρ₀) / ρ² · ∂ρ/∂q,
//! ```
//!
//! `∂ρ/∂q_k = nᵀ R J_k(p)` with `n` the world normal of the pair's contact, `R` the base attitude
//! and `J_k(p)` the joint-`k` column of the Jacobian of the link's closest core point `p` (base
//! coordinates). The command is added to the nominal `u*` of the β = 0 loop (no barrier weights,
//! no filter). `ρ` is clamped at [`CLEARANCE_FLOOR`] so that the command stays finite at and past
//! contact (there it is that of `ρ = CLEARANCE_FLOOR`, along the same gradient).

use crate::{BarrierWeights, ControlError};
use aiauv_model::ChainPose;
use aiauv_model::geometry::link_contact;

/// The smallest clearance `ρ` (m) the field is evaluated at: 1 mm.
pub const CLEARANCE_FLOOR: f64 = 1e-3;

/// The field's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PotentialConfig {
    /// `η` (rad/s² · m³ of joint command per unit of `∂ρ/∂q`): the gain, > 0.
    pub gain: f64,
    /// `ρ₀` (m): the influence distance, > 0.
    pub range: f64,
    /// Clearance (m, ≥ 0) the field measures `ρ` from: `ρ = clearance of the pair − clearance`.
    pub clearance: f64,
}

impl PotentialConfig {
    /// Checks every setting.
    ///
    /// # Errors
    /// [`ControlError::BadSetting`] naming the field and value.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.gain > 0.0 && self.gain.is_finite()) {
            return Err(ControlError::BadSetting {
                field: "potential.gain",
                value: self.gain,
                valid: "the gain η must be a finite number > 0",
            });
        }
        if !(self.range > CLEARANCE_FLOOR && self.range.is_finite()) {
            return Err(ControlError::BadSetting {
                field: "potential.range",
                value: self.range,
                valid: "the influence distance ρ₀ must be a finite number of metres > 0.001 (the clearance floor)",
            });
        }
        if !(self.clearance >= 0.0 && self.clearance.is_finite()) {
            return Err(ControlError::BadSetting {
                field: "potential.clearance",
                value: self.clearance,
                valid: "the clearance kept must be a finite number of metres ≥ 0",
            });
        }
        Ok(())
    }

    /// `U(ρ)` of one pair (ρ clamped at [`CLEARANCE_FLOOR`]).
    pub fn energy(&self, rho: f64) -> f64 {
        if rho > self.range {
            return 0.0;
        }
        let r = rho.max(CLEARANCE_FLOOR);
        let e = 1.0 / r - 1.0 / self.range;
        0.5 * self.gain * e * e
    }

    /// `−dU/dρ` of one pair: `η (1/ρ − 1/ρ₀) / ρ²` (ρ clamped at [`CLEARANCE_FLOOR`]).
    pub fn force(&self, rho: f64) -> f64 {
        if rho > self.range {
            return 0.0;
        }
        let r = rho.max(CLEARANCE_FLOOR);
        self.gain * (1.0 / r - 1.0 / self.range) / (r * r)
    }
}

/// The field with its buffers. Allocates only in [`PotentialField::new`].
#[derive(Debug, Clone)]
pub struct PotentialField {
    config: PotentialConfig,
    pose: ChainPose,
    q: Vec<f64>,
}

impl PotentialField {
    /// The field over the obstacle pairs of `w`.
    ///
    /// # Errors
    /// [`PotentialConfig::validate`].
    pub fn new(config: PotentialConfig, w: &BarrierWeights) -> Result<Self, ControlError> {
        config.validate()?;
        Ok(Self {
            config,
            pose: w.model.chain.new_pose(),
            q: vec![0.0; w.q_d.len()],
        })
    }

    /// Its settings.
    pub fn config(&self) -> &PotentialConfig {
        &self.config
    }

    /// `U(q) = Σ U(ρ)` over the (obstacle, link) pairs of `w` at the joint angles `q`, with the
    /// base pose and obstacles of `w.context`. Allocates nothing.
    pub fn energy(&mut self, w: &BarrierWeights, q: &[f64]) -> f64 {
        self.q.copy_from_slice(q);
        w.model.chain.pose_into(&self.q, &mut self.pose);
        let ctx = &w.context;
        let mut u = 0.0;
        for shape in &ctx.obstacles {
            for &link in &w.model.obstacles.links {
                let (a, b, r) = w
                    .model
                    .obstacles
                    .link_core(&w.model.chain, &self.pose, ctx, link);
                let rho = link_contact(&a, &b, r, shape).clearance - self.config.clearance;
                u += self.config.energy(rho);
            }
        }
        u
    }

    /// `u_rep = −∂U/∂q` at the joint angles `q` into `out` (n), with the base pose and obstacles
    /// of `w.context`. Allocates nothing.
    pub fn repulsion(&mut self, w: &BarrierWeights, q: &[f64], out: &mut [f64]) {
        self.q.copy_from_slice(q);
        w.model.chain.pose_into(&self.q, &mut self.pose);
        out.fill(0.0);
        let ctx = &w.context;
        for shape in &ctx.obstacles {
            for &link in &w.model.obstacles.links {
                let (a, b, r) = w
                    .model
                    .obstacles
                    .link_core(&w.model.chain, &self.pose, ctx, link);
                let contact = link_contact(&a, &b, r, shape);
                let f = self.config.force(contact.clearance - self.config.clearance);
                if f == 0.0 {
                    continue;
                }
                // ∂ρ/∂q_k = nᵀ R J_k(p_b), p_b the closest core point in base coordinates.
                let nb = ctx.base_r.tr_mul(&contact.normal);
                let p_b = ctx.base_r.tr_mul(&(contact.point - ctx.base_p));
                for (k, o) in out.iter_mut().enumerate() {
                    *o += f * nb.dot(&self.pose.point_jacobian_column(link, &p_b, k));
                }
            }
        }
    }
}
