//! The weights (46) at one call ([`BarrierWeights`]): their static [`BarrierModel`] and what
//! each call sets. No kind's: the kinds' parameters are the model's, declared in the registry.

use super::BarrierModel;
use aiauv_model::WorldContext;
use std::sync::Arc;

/// Barrier-shaped weights of eq. (46) at one call: their [`BarrierModel`], built once and
/// shared by every copy, and what each call sets — the reference `q_d` and the world
/// ([`crate::Controller::update`] writes both). Their [`h2hinf::StateWeights`] is in
/// `weights.rs`, their workspace the [`super::BarrierCache`].
#[derive(Debug, Clone)]
pub struct BarrierWeights {
    /// What does not change from call to call.
    pub model: Arc<BarrierModel>,
    /// Desired configuration `q_d` at the current instant (so `q = q̃ + q_d`).
    pub q_d: Vec<f64>,
    /// Time, measured base pose and obstacle shapes at which the obstacle barrier is evaluated.
    pub context: WorldContext,
}

impl BarrierWeights {
    /// The weights of `model` at the reference `q_d` and the world `context`.
    pub fn new(model: BarrierModel, q_d: Vec<f64>, context: WorldContext) -> Self {
        Self {
            model: Arc::new(model),
            q_d,
            context,
        }
    }

    /// The model, to change it before a run (a copy of it when another set of weights shares it).
    pub fn model_mut(&mut self) -> &mut BarrierModel {
        Arc::make_mut(&mut self.model)
    }
}
