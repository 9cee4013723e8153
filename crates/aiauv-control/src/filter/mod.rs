//! The safety filter: the input nearest the game's `u*` for which every barrier satisfies a
//! second-order control barrier function condition, within the joint torque limits, for every
//! plant in the model error it is told.
//!
//! After (41) the joints obey `q̈ = v + w`, `v = u + w_inj + q̈_d` (w_inj: an injected
//! disturbance the controller knows, q̈_d the reference's feed-forward), `w` the model mismatch,
//! bounded by `w̄` per joint. For a margin `h` (≥ 0 admissible) with `ḧ = a_h q̈ + c_h`, the
//! exponential CBF condition of relative degree two,
//!
//! ```text
//! ḧ + (α₁ + α₂) ḣ + α₁ α₂ h ≥ |a_h|ᵀ w̄,
//! ```
//!
//! is affine in `u`: `a_h u ≥ |a_h|ᵀ w̄ − c_h − a_h (w_inj + q̈_d) − (α₁ + α₂) ḣ − α₁ α₂ h`.
//! The barriers (this stage): each joint's physical limits, `h = L_i ∓ q_i`; each self-collision
//! pair of (50), `h = clearance − d_safe`, a function of `q` only (both links move with the base,
//! a distance is invariant under it): with `p_a`, `p_b` the closest points held on their links,
//! `n = (p_b − p_a)/d`, `ḣ = n·(v_b − v_a)`, `ḧ = n·(a_b − a_a) + ‖(I − nnᵀ)(v_b − v_a)‖²/d`. The
//! torque limits enter through the affine map of (41), `τ = S v + τ₀`: `|τ_i| ≤ τ_max,i`.
//!
//! Each (obstacle, link) pair, `h = clearance − d_safe`, in the world: the link's point `p`
//! (sphere centre, or the closest point of the capsule's axis, held on the link) at
//! `p_w = P + R p_b`, the obstacle's closest point `c` moving with the obstacle's measured velocity
//! `v_o` (its acceleration taken as zero: only the present is known). With the base twist
//! `(v, ω)` and its acceleration `ν̇_b = A q̈ + a` (the base rows of (37) with the controller's
//! estimates, `ν̇_b = −M̂_bb⁻¹ (M̂_bq q̈ + n̂_b)`),
//!
//! ```text
//! p̈_w = R (v̇ + ω×v + ω̇×p_b + ω×(ω×p_b) + 2 ω×ṗ_b + p̈_b),   ṗ_b = J_p q̇,  p̈_b = J_p q̈ + J̇_p q̇,
//! ḣ = n·(ṗ_w − v_o),   ḧ = n·p̈_w + ‖(I − nnᵀ)(ṗ_w − v_o)‖² / d,
//! ```
//!
//! `n` the unit normal from `c` to `p`, `d = |p − c|` (a half-space: `n` its normal, no turning
//! term).
//!
//! Capsules: a closest point inside its segment is not a material point; it slides along the
//! axis as the bodies move, and ḧ of the distance is smaller than that of the two points held
//! (by `gᵀH⁻¹g`, see `sliding`): with `r = r₀ + Σ_k σ_k G_k` over the parameters free inside
//! their segments (`G_k` the signed axis), `Π = I − nnᵀ`, `H_kl = (ΠG_k)·(ΠG_l)/d` and
//! `g_k = (Πṙ)·G_k/d + n·Ġ_k`,
//!
//! ```text
//! ḧ = n·r̈ + ‖Π ṙ‖²/d − gᵀ H⁻¹ g.
//! ```
//!
//! Held points alone overstate ḧ by up to metres per second squared, and the filter then lets a
//! capsule link drift into a pipe or ball it believes it is turning away from.
//!
//! The model error ([`Uncertainty`], the module `robust`): the true inertia a factor `μ` of the
//! controller's and the drag a factor `δ`, each within a range, a thrust error and a remaining
//! bound `w̄`. The realised acceleration is then `θ` times the model's plus a bias (`θ = 1/μ`),
//! and each row is built to hold at every corner of the box — one row a barrier, exact over it.
//!
//! ψ₁ = ḣ + α₁h must start ≥ 0 (forward invariance of the second-order condition): a row that
//! starts with `h > 0` but approaching too fast for `α₁` gets its own `α₁ = −ḣ/h` (at most
//! [`FilterConfig::max_alpha`]), counted in [`FilterReport::raised_alpha`]; a row that starts with
//! `h < 0` is outside its safe set ([`FilterReport::outside`]). α is set per class: contacts
//! ([`FilterConfig::alpha`]) and joint limits ([`FilterConfig::limit_alpha`]).
//!
//! Beside the worst case, a disturbance observer ([`FilterConfig::observer`], the module
//! `observer`) estimates the realised acceleration error online, with a bound from its gain and
//! a bound on the error's rate; each row keeps the weaker of its worst-case form and the
//! observed one, so the margin is not the worst case all the time.
//!
//! The program (the module `program`):
//!
//! ```text
//! minimise ½‖u − u*‖² + ½ w_δ ‖δ‖² + Σ_{k relaxed} (ρ_c(k) s_k + ½ s_k²)
//! subject to   a_h u + t_h δ + s_k ≥ b_h,   |τ(u, δ)| ≤ τ_max,   |τ_thr,0 + δ| ≤ F,   s ≥ 0,
//! ```
//!
//! `δ` the thrusters' forces beyond the nominal `τ_thr,0` when they are inputs too
//! ([`ThrusterInputs`]; absent otherwise): an obstacle row sees them through the base's response
//! `ν̇_b = A q̈ + a + E δ`, `E = M̂_bb⁻¹ B_b`, a torque row through `T` of (41). Torque and thrust
//! bounds are hard (what the plant can apply); a barrier row that cannot hold gets a slack of its
//! own, with priorities (contacts `ρ` = 1e6 before joint limits 1e4), so one row that cannot hold
//! never weakens another. When no row is active, `u = u*` exactly.

mod apply;
mod base;
mod braking;
mod build;
mod observe;
mod observer;
mod program;
mod robust;
mod row_build;
mod screen;
mod telemetry;

pub use crate::filter_inputs::{BaseMotion, ErrorTerms, FilterState, RowTerms, TorqueMap};
pub use base::{base_acceleration, model_error_terms, thrust_torque_map};
pub use observer::{DisturbanceObserver, ObserverConfig, SAMPLE_INTERVAL};
pub use program::POOL;
pub use robust::Uncertainty;

use crate::margins::MarginId;
use program::Program;

/// The classes of slack, each with its exact-penalty weight and a shared fall-back slack, in
/// order of priority: contacts, joint limits, torques (soft torques only).
pub const SLACK_CLASSES: usize = 3;

/// Settings of the safety filter.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterConfig {
    /// `α₁`, `α₂` (1/s) of the exponential CBF condition of the contact rows (pairs, obstacles).
    pub alpha: [f64; 2],
    /// `α₁`, `α₂` (1/s) of the joint-limit rows.
    pub limit_alpha: [f64; 2],
    /// The largest `α₁` (1/s) a row may be given to start with `ψ₁ ≥ 0`.
    pub max_alpha: f64,
    /// `d_safe` (m): the clearance every pair keeps.
    pub clearance: f64,
    /// `w̄` per joint (rad/s²): the bound on the model mismatch beyond [`Self::uncertainty`].
    pub w_bar: Vec<f64>,
    /// The model error the rows hold for (exact by default).
    pub uncertainty: Uncertainty,
    /// A disturbance observer beside the worst case (module `observer`): each row keeps the
    /// weaker of its worst-case form and the form with the observed error and its bound;
    /// `None`: the worst case alone.
    pub observer: Option<ObserverConfig>,
    /// Physical joint limits `L_i` (rad): `|q_i| ≤ L_i`.
    pub physical_limit: Vec<f64>,
    /// Joint torque limits (N·m), for a controller that drives torques.
    pub torque_limit: Option<Vec<f64>>,
    /// Torque limits as hard rows (the plant cannot exceed them); `false`: relaxed last, at the
    /// weight `slack_weights[2]`.
    pub hard_torque: bool,
    /// Braking rows (module `braking`): each closing row also keeps its braking distance at
    /// this fraction `β ∈ (0, 1]` of the deceleration its inputs can give within the torque and
    /// thrust limits, for the worst plant of [`Self::uncertainty`]; `None`: the exponential
    /// condition alone.
    pub braking: Option<f64>,
    /// Exact-penalty weights `ρ` of a row's slack, by class: contacts, joint limits, torques
    /// (each larger than the multipliers its rows need, and ordered by priority).
    pub slack_weights: [f64; SLACK_CLASSES],
    /// The thrusters as inputs of the filter too, if given: their forces may depart from the
    /// nominal ones, within their limits, where the joints alone cannot keep a row.
    pub thrusters: Option<ThrusterInputs>,
    /// The most QP iterations one call may spend on all its solves (the hard program's, warm
    /// attempts included, and the relaxed one's); a call that would need more holds the last
    /// call's inputs and says so ([`FilterReport::held`]). The first call is not bounded (it
    /// checks `ψ₁(0)` of every row and has nothing to hold). `None`: unbounded (each relaxed
    /// solve at most 300 iterations).
    pub max_qp_iterations: Option<usize>,
}

/// The thrusters as inputs of the filter: `τ_thr = τ_thr,0 + δ`, `|τ_thr| ≤ max_force`, at the
/// cost `½ weight ‖δ‖²` beside `½‖u − u*‖²`. A floating base with no thrust cannot move its centre
/// of mass: a link near it barely moves when the joints do, and only the thrusters can take it
/// away from an obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterInputs {
    /// Each thruster's largest force (N).
    pub max_force: Vec<f64>,
    /// Weight of `‖δ‖²` ((rad/s²)²/N²): 0.01 makes 50 N cost what 5 rad/s² of joint
    /// acceleration costs.
    pub weight: f64,
}

impl ThrusterInputs {
    /// The default weight of `‖δ‖²` ((rad/s²)²/N²).
    pub const DEFAULT_WEIGHT: f64 = 0.01;
}

impl FilterConfig {
    /// The default `α₁, α₂` (1/s) of every row class.
    pub const DEFAULT_ALPHA: [f64; 2] = [5.0, 5.0];
    /// The default largest `α₁` a row may be given at the start (1/s).
    pub const DEFAULT_MAX_ALPHA: f64 = 50.0;
    /// The default clearance `d_safe` (m).
    pub const DEFAULT_CLEARANCE: f64 = 0.02;
    /// The default slack weights `ρ` by class: contacts, joint limits, torques.
    pub const DEFAULT_SLACK_WEIGHTS: [f64; SLACK_CLASSES] = [1e6, 1e4, 1e2];
    /// Whether the torque limits are hard rows by default.
    pub const DEFAULT_HARD_TORQUE: bool = true;

    /// The defaults for `n` joints within `limit`: `α = (5, 5)` 1/s for every class, at most
    /// 50 1/s to start within a row's set, `d_safe` = 0.02 m, the exact model, `w̄ = 0`, hard
    /// torque limits, `ρ = (1e6, 1e4, 1e2)` (the `DEFAULT_*` constants: the scenario's `[filter]`
    /// and the command line read the same ones).
    pub fn new(limit: Vec<f64>) -> Self {
        Self {
            alpha: Self::DEFAULT_ALPHA,
            limit_alpha: Self::DEFAULT_ALPHA,
            max_alpha: Self::DEFAULT_MAX_ALPHA,
            clearance: Self::DEFAULT_CLEARANCE,
            w_bar: vec![0.0; limit.len()],
            uncertainty: Uncertainty::default(),
            observer: None,
            physical_limit: limit,
            torque_limit: None,
            hard_torque: Self::DEFAULT_HARD_TORQUE,
            braking: None,
            slack_weights: Self::DEFAULT_SLACK_WEIGHTS,
            thrusters: None,
            max_qp_iterations: None,
        }
    }
}

/// What a row of the program stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// A barrier margin: a pair, or a joint's upper (`upper = true`) or lower limit.
    Barrier {
        /// The margin.
        id: MarginId,
        /// For a joint: its upper limit.
        upper: bool,
    },
    /// A joint's torque limit, upper or lower.
    Torque {
        /// Joint (0-based).
        joint: usize,
        /// The upper limit.
        upper: bool,
    },
    /// A thruster's force limit, upper or lower (always kept: no slack).
    Thrust {
        /// Thruster (0-based).
        thruster: usize,
        /// The upper limit.
        upper: bool,
    },
}

impl RowKind {
    /// The `(α₁, α₂)` of (53) a barrier row starts from: a joint's limit α, every other row's
    /// the contact α.
    fn alpha(&self, cfg: &FilterConfig) -> [f64; 2] {
        match self {
            RowKind::Barrier { id, .. } if id.is_joint_limit() => cfg.limit_alpha,
            _ => cfg.alpha,
        }
    }
}

/// The outcome of the last [`SafetyFilter::apply`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterReport {
    /// Rows active at the optimum.
    pub active_rows: usize,
    /// `‖u − u*‖`.
    pub change: f64,
    /// The largest slack of each class (contacts, limits, torques): how far its rows were
    /// relaxed.
    pub slack: [f64; SLACK_CLASSES],
    /// `‖δ‖` (N): how far the thrusters depart from their nominal forces.
    pub thrust_change: f64,
    /// Rows relaxed (a slack > 0).
    pub relaxed_rows: usize,
    /// Whether a slack shared by a whole class was needed (more rows could not hold than have
    /// slacks of their own, [`POOL`]).
    pub shared_slack: bool,
    /// Rows given a larger `α₁` at the first call so that `ψ₁(0) ≥ 0`.
    pub raised_alpha: usize,
    /// Barrier rows with `h < 0` now: outside their safe set (by more than 1e-9).
    pub outside: usize,
    /// Rows closer than their braking distance (`h_b < 0`, with [`FilterConfig::braking`]):
    /// outside the set the filter can keep within the limits.
    pub beyond_braking: usize,
    /// Closing rows whose inputs cannot decelerate them at all within the limits (capacity ≤ 0).
    pub no_capacity: usize,
    /// Rows whose observer form was weaker than their worst case, and kept
    /// ([`FilterConfig::observer`]).
    pub observed_rows: usize,
    /// Whether the call ran out of its QP budget ([`FilterConfig::max_qp_iterations`]) and held
    /// the last call's inputs instead of a solution of this call's program.
    pub held: bool,
}

/// Slack classes.
const CONTACT: u8 = 0;
const LIMIT: u8 = 1;
const TORQUE: u8 = 2;

/// What a filter is built with and never changes: its configuration, sizes, rows and the cost.
#[derive(Debug, Clone)]
struct Description {
    cfg: FilterConfig,
    n: usize,
    /// Thrusters among the inputs (0 without [`FilterConfig::thrusters`]).
    m: usize,
    /// The program's rows, in order.
    kinds: Vec<RowKind>,
    class: Vec<u8>,
    /// The cost's diagonal `H` over the inputs `(u, δ)`.
    h: Vec<f64>,
}

/// The safety filter: its description (built once, [`SafetyFilter::new`]) and what it carries
/// from call to call, with the workspace of a call. Allocates only in [`SafetyFilter::new`].
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    desc: Description,
    program: Program,
    /// `α₁` of each row (raised at the first call where `ψ₁(0) < 0`).
    alpha1: Vec<f64>,
    started: bool,
    f: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    jq: Vec<f64>,
    /// Each barrier row's geometry and its condition's gains at the last call, `j_q` apart
    /// (rows × n).
    geometry: Vec<crate::margins::RowGeometry>,
    gains: Vec<[f64; 2]>,
    braking: braking::Braking,
    no_capacity: usize,
    joints: Vec<f64>,
    u: Vec<f64>,
    thrust: Vec<f64>,
    report: FilterReport,
    /// The distance screen (module `screen`), on by default.
    screening: bool,
    /// Each (obstacle, link) row's screen at this call (with `|j_b|` for `j_b`).
    screens: Vec<crate::margins::Screen>,
    /// Each screened row's `k₀h + k₁ḣ + κ_held − s̄` (its bounds) and the size of those terms.
    fixed: Vec<(f64, f64)>,
    /// What bounds the chain's velocities at this call, per link.
    rates: crate::margins::LinkRates,
    /// `‖p_b − o_{i+1}‖` (bounded) of each screened row (rows × n).
    levers: Vec<f64>,
    /// Rows the screen left out of the program at this call (void rows).
    deferred: Vec<usize>,
    /// `ā`: a bound of the realised acceleration over the model error (dof).
    abar: Vec<f64>,
    /// Whether each row is deferred at this call.
    is_deferred: Vec<bool>,
    /// The rows given to the program (those not deferred), and each row's place among them.
    live: Vec<usize>,
    place: Vec<usize>,
    /// The program over the live rows: `g`, `b`, classes.
    g_live: Vec<f64>,
    b_live: Vec<f64>,
    class_live: Vec<u8>,
    /// The warm start (rows, in the numbering of [`SafetyFilter::rows`]).
    guess: Vec<usize>,
    /// Each row's multiplier and slack at the last solution (0 for rows left out).
    lambda: Vec<f64>,
    slack: Vec<f64>,
    /// Rows built at the last call.
    built: usize,
    /// Solves of the program at the last call.
    solves: usize,
    /// The disturbance observer, with [`FilterConfig::observer`].
    observer: Option<DisturbanceObserver>,
    /// The observer's scratch: `ζ`, `ζ̇̂` of the command, `ε` of the call, `E` (dof each).
    obs_zeta: Vec<f64>,
    obs_pred: Vec<f64>,
    obs_bound: Vec<f64>,
    obs_initial: Vec<f64>,
    /// Whether the observer measures the base (the rows see it: obstacle rows).
    obs_base: bool,
    /// The last call's input and thrust change (the observer rows' `y₀`).
    u_prev: Vec<f64>,
    thrust_prev: Vec<f64>,
    /// Rows whose observer form was kept at this call.
    observed: usize,
}
