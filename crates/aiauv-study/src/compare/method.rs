//! The avoidance methods a comparison runs, each with the settings it adds to a scene (the
//! filter's, the potential field's, the MPC's), and their defaults.

use aiauv_sim::{FilterSpec, MpcSpec, PotentialSpec, Scenario};
use serde::{Deserialize, Serialize};

/// A way to avoid obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AvoidMethod {
    /// No barrier weights (β = 0), no filter.
    Baseline,
    /// The paper: barrier weights, ξ(0) from the t = 0 search.
    Paper,
    /// The barrier weights with ξ(0) searched on the predicted run (slow).
    Predicted,
    /// The paper's loop with the safety filter.
    Filter,
    /// No barrier weights, with the safety filter.
    FilterBaseline,
    /// No barrier weights, with the safety filter steering the thrusters too.
    FilterThrusters,
    /// `filter-baseline` with rows robust to the model error it is told (`[filter.uncertainty]`)
    /// and braking rows.
    Robust,
    /// `filter-thrusters` with rows robust to the model error it is told and braking rows.
    RobustThrusters,
    /// `robust-thrusters` with a disturbance observer beside the worst case
    /// (`[filter.observer]`, [`default_observer`] unless told otherwise).
    RobustObserverThrusters,
    /// No barrier weights (β = 0), no filter, the artificial potential field of Khatib (1986)
    /// added to `u*` (`[potential]`), its `ρ` measured from the filter's clearance.
    PotentialField,
    /// No barrier weights (β = 0), no filter, the linear MPC with obstacle constraints modifying
    /// `u*` (`[mpc]`), keeping the filter's clearance.
    Mpc,
}

/// The potential field's gain `η` unless told otherwise (`--apf-gain`): the best of the grid
/// searched on the tuning seed 1 (README).
pub const DEFAULT_APF_GAIN: f64 = 1e-4;

/// The potential field's influence distance `ρ₀` (m) unless told otherwise (`--apf-range`).
pub const DEFAULT_APF_RANGE: f64 = 0.2;

/// The observer's gain `K` (1/s) unless told otherwise (`--observer-gain`): chosen on the
/// tuning seed 1 (README).
pub const DEFAULT_OBSERVER_GAIN: f64 = 50.0;

/// The observer's rate bound `ρ` unless told otherwise (`--observer-rate`): chosen on seed 1.
pub const DEFAULT_OBSERVER_RATE: f64 = 5.0;

/// The observer of `robust-observer-thrusters` with the defaults.
pub fn default_observer() -> aiauv_sim::ObserverSpec {
    aiauv_sim::ObserverSpec {
        gain: DEFAULT_OBSERVER_GAIN,
        rate_bound: DEFAULT_OBSERVER_RATE,
    }
}

/// The MPC's horizon `N` (steps) unless told otherwise (`--mpc-horizon`): the best of the grid
/// searched on the tuning seed 1 (README).
pub const DEFAULT_MPC_HORIZON: usize = 10;

/// The MPC's step `Δt` (s) unless told otherwise (`--mpc-dt`).
pub const DEFAULT_MPC_DT: f64 = 0.02;

/// The MPC's discount `γ` unless told otherwise (`--mpc-discount`).
pub const DEFAULT_MPC_DISCOUNT: f64 = 0.8;

/// The controller rate (Hz) of the `mpc` method: the MPC is a sampled-data controller, called
/// every 10 ms with its command held in between (`simulation.controller_rate`); the other methods
/// run the continuous loop.
pub const MPC_CONTROLLER_RATE: f64 = 100.0;

/// The MPC of `compare` with the defaults.
pub fn default_mpc() -> MpcSpec {
    MpcSpec {
        discount: DEFAULT_MPC_DISCOUNT,
        ..MpcSpec::new(DEFAULT_MPC_HORIZON, DEFAULT_MPC_DT)
    }
}

/// The potential field of `compare` with the defaults.
pub fn default_potential() -> PotentialSpec {
    PotentialSpec {
        gain: DEFAULT_APF_GAIN,
        range: DEFAULT_APF_RANGE,
        clearance: 0.0,
    }
}

impl AvoidMethod {
    /// Every method, in table order.
    pub const ALL: [AvoidMethod; 11] = [
        AvoidMethod::Baseline,
        AvoidMethod::Paper,
        AvoidMethod::Predicted,
        AvoidMethod::Filter,
        AvoidMethod::FilterBaseline,
        AvoidMethod::FilterThrusters,
        AvoidMethod::Robust,
        AvoidMethod::RobustThrusters,
        AvoidMethod::RobustObserverThrusters,
        AvoidMethod::PotentialField,
        AvoidMethod::Mpc,
    ];

    /// Whether the method runs a safety filter on the game's command (`filter*`, `robust*`).
    pub fn is_filtered(self) -> bool {
        matches!(
            self,
            AvoidMethod::Filter
                | AvoidMethod::FilterBaseline
                | AvoidMethod::FilterThrusters
                | AvoidMethod::Robust
                | AvoidMethod::RobustThrusters
                | AvoidMethod::RobustObserverThrusters
        )
    }

    /// The method of a name in tables.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            AvoidMethod::Baseline => "baseline",
            AvoidMethod::Paper => "paper",
            AvoidMethod::Predicted => "predicted",
            AvoidMethod::Filter => "filter",
            AvoidMethod::FilterBaseline => "filter-baseline",
            AvoidMethod::FilterThrusters => "filter-thrusters",
            AvoidMethod::Robust => "robust",
            AvoidMethod::RobustThrusters => "robust-thrusters",
            AvoidMethod::RobustObserverThrusters => "robust-observer-thrusters",
            AvoidMethod::PotentialField => "potential-field",
            AvoidMethod::Mpc => "mpc",
        }
    }

    /// The scene as this method runs it, with `filter` for the filtered methods and the
    /// potential field of [`default_potential`] and the MPC of [`default_mpc`].
    pub fn apply(self, scene: &Scenario, filter: &FilterSpec) -> Scenario {
        self.apply_with(scene, filter, &default_potential(), &default_mpc())
    }

    /// The scene as this method runs it, with `filter` for the filtered methods and `potential`
    /// for the potential field (its clearance replaced by the filter's: `ρ` is measured from
    /// `d_safe`, the clearance every method is scored against) and `mpc` for the MPC (its
    /// clearance replaced by the filter's likewise).
    pub fn apply_with(
        self,
        scene: &Scenario,
        filter: &FilterSpec,
        potential: &PotentialSpec,
        mpc: &MpcSpec,
    ) -> Scenario {
        let mut s = match self {
            AvoidMethod::Baseline
            | AvoidMethod::PotentialField
            | AvoidMethod::Mpc
            | AvoidMethod::FilterBaseline
            | AvoidMethod::FilterThrusters
            | AvoidMethod::Robust
            | AvoidMethod::RobustThrusters
            | AvoidMethod::RobustObserverThrusters => scene.baseline(),
            _ => scene.clone(),
        };
        s.xi.predict_horizon = None;
        match self {
            AvoidMethod::Predicted => {
                s.xi.predict_horizon = Some(s.simulation.t_end);
                s.xi.predict_clearance = filter.clearance;
                s.xi.search_max_evaluations = 200;
            }
            AvoidMethod::Filter | AvoidMethod::FilterBaseline | AvoidMethod::FilterThrusters => {
                s.filter = Some(FilterSpec {
                    thrusters: self == AvoidMethod::FilterThrusters,
                    uncertainty: aiauv_sim::UncertaintySpec::default(),
                    braking: None,
                    observer: None,
                    ..filter.clone()
                });
            }
            AvoidMethod::Robust | AvoidMethod::RobustThrusters => {
                s.filter = Some(FilterSpec {
                    thrusters: self == AvoidMethod::RobustThrusters,
                    observer: None,
                    ..filter.clone()
                });
            }
            AvoidMethod::RobustObserverThrusters => {
                s.filter = Some(FilterSpec {
                    thrusters: true,
                    observer: Some(filter.observer.unwrap_or_else(default_observer)),
                    ..filter.clone()
                });
            }
            AvoidMethod::PotentialField => {
                s.potential = Some(PotentialSpec {
                    clearance: filter.clearance,
                    ..potential.clone()
                });
            }
            AvoidMethod::Mpc => {
                s.mpc = Some(MpcSpec {
                    clearance: filter.clearance,
                    ..mpc.clone()
                });
                s.simulation.controller_rate = Some(MPC_CONTROLLER_RATE);
            }
            _ => {}
        }
        s
    }
}
