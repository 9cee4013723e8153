//! Which plant a run simulates, as `prepare` validated it: beneath the closed loop, the recorder
//! and the summary, which each ask it, and `prepare`, which makes it.

/// The simulated plant, validated.
#[derive(Debug, Clone, PartialEq)]
pub enum PlantChoice {
    /// The double integrator (13) directly (Sec. II).
    DoubleIntegrator,
    /// The AIAUV (37) with constant thruster forces, one per thruster.
    Aiauv {
        /// Thruster forces (N).
        thrust: Vec<f64>,
        /// Joint torque limits (N·m) at which the plant saturates the command, if any.
        torque_limit: Option<Vec<f64>>,
        /// The ocean current the vehicle moves in (none: still water). The controller's model
        /// does not know it: to the H∞ design it is a disturbance.
        current: Option<aiauv_model::Current>,
    },
}
