//! `[simulation]`: the integrator and its tolerances, the disturbance injected, the controller's
//! rate (a sampled-data loop) with its ξ and held-input integrators, the output's columns and
//! the bounds on a run's output, memory and wall time.

use serde::{Deserialize, Serialize};

/// Integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
    /// Fixed-step classical Runge–Kutta.
    Rk4,
}

/// Disturbance injected into the double integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceMode {
    /// `w = w*` of eq. (12) (the paper's case 1).
    WorstCase,
    /// `w = 0`.
    None,
}

/// Integration and output settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Final time (s).
    pub t_end: f64,
    /// Output sample interval (s).
    pub dt_out: f64,
    /// `dopri5` (adaptive) or `rk4` (fixed step).
    pub integrator: IntegratorKind,
    /// Relative tolerance (dopri5).
    pub rtol: f64,
    /// Absolute tolerance (dopri5).
    pub atol: f64,
    /// Step (s) of rk4.
    pub rk4_step: f64,
    /// Maximum number of accepted steps.
    pub max_steps: usize,
    /// A run stops as diverged when any state component exceeds this in magnitude.
    pub divergence_limit: f64,
    /// Injected disturbance.
    pub disturbance: DisturbanceMode,
    /// Controller rate (Hz) of a sampled-data run: the controller is called every
    /// `1 / controller_rate` s and its command held in between (zero-order hold). None: the
    /// continuous loop, ξ and the plant in one error-controlled ODE (the paper's figures).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller_rate: Option<f64>,
    /// How a sampled-data controller advances ξ over one period (the measurement held):
    /// `adaptive` (the default: Heun–Euler with error control), or fixed steps `euler`, `heun`,
    /// `rk4`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub xi_integrator: XiIntegratorKind,
    /// Steps per period of a fixed-step ξ integrator (default 1), or the most substeps a period
    /// of the adaptive one (default 100 000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub xi_substeps: Option<usize>,
    /// Relative tolerance of the adaptive ξ integrator.
    #[serde(default = "xi_tol", skip_serializing_if = "is_xi_tol")]
    pub xi_tolerance: f64,
    /// A sampled-data controller that always commands: when the game fails (ξ on a pole of the
    /// weights) it applies the braking nominal `u = −k q̇` with this `k` (1/s), filtered, and
    /// when the ξ step runs out of substeps it keeps the partial step (none: the run stops).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<f64>,
    /// How a sampled-data run integrates the plant over one period, the command held:
    /// `adaptive` (the default: `integrator`, restarted at every call) or `rk4` (a few fixed
    /// RK4 steps a period, `held_steps` of them or as many as `held_tolerance` asks).
    #[serde(default, skip_serializing_if = "is_default_held")]
    pub held_integrator: HeldIntegratorKind,
    /// RK4 steps per period of `held_integrator = "rk4"` (none: chosen from `held_tolerance`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_steps: Option<usize>,
    /// Error target of `held_integrator = "rk4"` over one period: the steps per period are
    /// the fewest whose estimated error is `|e_i| ≤ held_tolerance (1 + |y_i|)` in every state
    /// component.
    #[serde(default = "held_tol", skip_serializing_if = "is_held_tol")]
    pub held_tolerance: f64,
    /// Largest `trajectory.csv` (MB) a run may write: a run whose estimate (samples × columns ×
    /// ≈ 21 bytes) exceeds it is refused before it starts.
    #[serde(
        default = "default_max_output_mb",
        skip_serializing_if = "is_default_max_output_mb"
    )]
    pub max_output_mb: f64,
    /// Largest memory (MB) the samples of a run may take (estimated as samples × columns × 16
    /// bytes: the samples and one copy of them); a run past it is refused before it starts.
    #[serde(
        default = "default_max_memory_mb",
        skip_serializing_if = "is_default_max_memory_mb"
    )]
    pub max_memory_mb: f64,
    /// Wall-clock budget (s) of the simulation of one run: past it the run stops with the
    /// typed stop `time-budget` and keeps what it computed (none: no budget). A study's guard
    /// against a parameter combination that makes every step slow; the result then depends on
    /// the machine.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wall_seconds: Option<f64>,
    /// What a sample records: `all` (every column, each sample evaluating the closed loop once
    /// more) or `state` (the state alone, read off the integrator's dense output).
    #[serde(default, skip_serializing_if = "is_all_columns")]
    pub columns: ColumnSet,
}

/// The columns of a trajectory ([`SimulationSpec::columns`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColumnSet {
    /// Every column: the state, the controller's u* and the disturbance w at the sample, the
    /// clearances, the certificate, torques, filter, thrust, station and tip columns. Each sample
    /// costs one more evaluation of the closed loop (its right-hand side) and the certificate.
    #[default]
    All,
    /// `t`, `q`, `q̇`, `ξ`, on the AIAUV the base pose, a tracked trajectory's `q_desired` (and
    /// the measured joints of `[hardware]` sensors): what the integrator holds, at no
    /// evaluation. The summary's entries made from the other columns are null; the contact
    /// monitor still stops a run at a contact, and the figures and the report show the state.
    State,
}

impl ColumnSet {
    /// Every set.
    pub const ALL: [ColumnSet; 2] = [ColumnSet::All, ColumnSet::State];

    /// Its name in a scenario file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ColumnSet::All => "all",
            ColumnSet::State => "state",
        }
    }
}

impl std::fmt::Display for ColumnSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ColumnSet {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|c| c.name()).collect();
                format!("no column set {s:?}; sets: {}", names.join(", "))
            })
    }
}

/// Whether `c` is every column (the default, which a written file leaves out).
#[doc(hidden)]
pub fn is_all_columns(c: &ColumnSet) -> bool {
    *c == ColumnSet::default()
}

/// Default of [`SimulationSpec::max_output_mb`].
pub const DEFAULT_MAX_OUTPUT_MB: f64 = 1000.0;
/// Default of [`SimulationSpec::max_memory_mb`].
pub const DEFAULT_MAX_MEMORY_MB: f64 = 4000.0;

fn default_max_output_mb() -> f64 {
    DEFAULT_MAX_OUTPUT_MB
}

fn is_default_max_output_mb(v: &f64) -> bool {
    *v == DEFAULT_MAX_OUTPUT_MB
}

fn default_max_memory_mb() -> f64 {
    DEFAULT_MAX_MEMORY_MB
}

fn is_default_max_memory_mb(v: &f64) -> bool {
    *v == DEFAULT_MAX_MEMORY_MB
}

/// The method of [`SimulationSpec::held_integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeldIntegratorKind {
    /// `simulation.integrator` restarted at every controller call.
    #[default]
    Adaptive,
    /// Fixed RK4 steps per period, the first evaluation of the next period skipped at its end.
    Rk4,
}

fn is_default_held(k: &HeldIntegratorKind) -> bool {
    *k == HeldIntegratorKind::default()
}

/// Default of [`SimulationSpec::held_tolerance`].
pub const DEFAULT_HELD_TOLERANCE: f64 = 1e-8;

fn held_tol() -> f64 {
    DEFAULT_HELD_TOLERANCE
}

fn is_held_tol(v: &f64) -> bool {
    *v == DEFAULT_HELD_TOLERANCE
}

/// The method of [`SimulationSpec::xi_integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum XiIntegratorKind {
    /// Explicit Euler (first order).
    Euler,
    /// Heun (second order).
    Heun,
    /// Heun with an embedded Euler error estimate and adaptive substeps.
    #[default]
    Adaptive,
    /// Classical Runge–Kutta (fourth order).
    Rk4,
}

fn is_default(k: &XiIntegratorKind) -> bool {
    *k == XiIntegratorKind::default()
}

fn xi_tol() -> f64 {
    1e-6
}

fn is_xi_tol(v: &f64) -> bool {
    *v == 1e-6
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            t_end: 30.0,
            dt_out: 0.01,
            integrator: IntegratorKind::Dopri5,
            rtol: 1e-9,
            atol: 1e-9,
            rk4_step: 1e-3,
            max_steps: 1_000_000,
            divergence_limit: 1e4,
            disturbance: DisturbanceMode::WorstCase,
            controller_rate: None,
            xi_integrator: XiIntegratorKind::Adaptive,
            xi_substeps: None,
            xi_tolerance: 1e-6,
            fallback: None,
            held_integrator: HeldIntegratorKind::Adaptive,
            held_steps: None,
            held_tolerance: DEFAULT_HELD_TOLERANCE,
            max_output_mb: DEFAULT_MAX_OUTPUT_MB,
            max_memory_mb: DEFAULT_MAX_MEMORY_MB,
            max_wall_seconds: None,
            columns: ColumnSet::All,
        }
    }
}
