//! World presets: the water, the sensors and the actuators a scenario runs with unless it says
//! otherwise (`aiauv run --world ocean`, `aiauv compare --world ocean`).
//!
//! [`WorldPreset::Ocean`] is the one place the values of the realistic world are set
//! (docs/world.md gives their sources): a 0.2 m/s current with Gauss–Markov gusts, the sensors of
//! an intervention AUV (encoders, an INS/DVL/USBL-like base source, a 10 Hz imaging sonar whose
//! detections a tracker fuses), a 10 ms computation delay, thruster and joint-torque lags, and
//! the controller at 200 Hz (the held loop with `held_integrator = "rk4"`). A scenario's own
//! `[current]`, `[hardware]` and `[perception]` sections, and its `simulation.controller_rate`
//! (with its held integrator), override the preset's, section by section.

use crate::{
    CurrentSpec, GaussMarkovSpec, HardwareSpec, HeldIntegratorKind, PerceptionSpec, Scenario,
    VelocitySource,
};

/// The world a scenario is run in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WorldPreset {
    /// The scenario as written (still water, ideal instruments, unless it says otherwise).
    #[default]
    Still,
    /// The ocean: current, sensors, delay, actuator lags, obstacles seen through the tracker.
    Ocean,
    /// The ocean with the obstacles' truth handed to the controller (no `[perception]`): to
    /// compare with [`WorldPreset::Ocean`].
    OceanTold,
}

/// The controller rate of the ocean (Hz).
pub const OCEAN_CONTROLLER_RATE: f64 = 200.0;

impl WorldPreset {
    /// Every preset.
    pub const ALL: [WorldPreset; 3] = [
        WorldPreset::Still,
        WorldPreset::Ocean,
        WorldPreset::OceanTold,
    ];

    /// Its name (`still`, `ocean`, `ocean-told`).
    pub fn name(self) -> &'static str {
        match self {
            WorldPreset::Still => "still",
            WorldPreset::Ocean => "ocean",
            WorldPreset::OceanTold => "ocean-told",
        }
    }

    /// The preset of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|w| w.name() == name)
    }

    /// The scenario in this world: each of `[current]`, `[hardware]`, `[perception]` and
    /// `simulation.controller_rate` the scenario leaves unset is the preset's (a rate set here
    /// comes with `held_integrator = "rk4"`); what it sets stays. [`WorldPreset::Still`]
    /// returns it unchanged.
    pub fn apply(self, s: &Scenario) -> Scenario {
        let mut s = s.clone();
        if self == WorldPreset::Still {
            return s;
        }
        s.current.get_or_insert_with(ocean_current);
        s.hardware.get_or_insert_with(ocean_hardware);
        if self == WorldPreset::Ocean {
            s.perception.get_or_insert_with(ocean_perception);
        }
        if s.simulation.controller_rate.is_none() {
            // A scenario that was not sampled-data chose no held integrator: the fixed RK4
            // step (its count per period from held_tolerance), what keeps the ocean's run
            // within a few times the still-water one.
            s.simulation.controller_rate = Some(OCEAN_CONTROLLER_RATE);
            s.simulation.held_integrator = HeldIntegratorKind::Rk4;
        }
        s
    }

    /// [`WorldPreset::apply`], with the seeds of the current's gusts, the sensors and the
    /// detections replaced by `seed` (one draw of the world per scene of a comparison).
    pub fn apply_seeded(self, s: &Scenario, seed: u64) -> Scenario {
        let mut s = self.apply(s);
        if self == WorldPreset::Still {
            return s;
        }
        if let Some(g) = s.current.as_mut().and_then(|c| c.gauss_markov.as_mut()) {
            g.seed = seed;
        }
        if let Some(h) = s.hardware.as_mut() {
            h.seed = seed;
        }
        if let Some(p) = s.perception.as_mut() {
            p.seed = seed;
        }
        s
    }
}

impl std::fmt::Display for WorldPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for WorldPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_name(s).ok_or_else(|| {
            let names: Vec<_> = Self::ALL.iter().map(|w| w.name()).collect();
            format!("no world {s:?}; worlds: {}", names.join(", "))
        })
    }
}

/// The ocean's current: 0.2 m/s across the arm's plane (world y) with Gauss–Markov gusts of
/// σ = 0.05 m/s per horizontal axis, time constant 10 s (Fossen 2021, Sec. 10.3).
pub fn ocean_current() -> CurrentSpec {
    CurrentSpec {
        velocity: [0.0, 0.2, 0.0],
        reference_z: 0.0,
        gradient: [0.0, 0.0],
        gauss_markov: Some(GaussMarkovSpec {
            sigma: [0.05, 0.05, 0.0],
            time_constant: 10.0,
            seed: 1,
            step: None,
        }),
    }
}

/// The ocean's sensors and actuators: a 16-bit absolute encoder (resolution 2π/2¹⁶ rad) with
/// 1e-4 rad of noise, joint rates measured to 1e-3 rad/s, the base's pose and twist from the
/// navigation solution of an INS aided by DVL and USBL at 50 Hz with 20 ms latency (0.01 m,
/// 1e-3 rad, 1e-3 m/s, 1e-3 rad/s; the raw USBL fix, at 1–10 Hz and ≥ 0.1 s late, is what the
/// INS filter removes the lag of), 10 ms of computation delay, a joint-torque bandwidth of 0.02 s and thrusters
/// with a 0.1 s time constant.
pub fn ocean_hardware() -> HardwareSpec {
    HardwareSpec {
        seed: 1,
        encoder_resolution: std::f64::consts::TAU / 65_536.0,
        encoder_noise: 1e-4,
        joint_velocity: VelocitySource::Measured,
        joint_velocity_noise: 1e-3,
        base_position_noise: 0.01,
        base_attitude_noise: 1e-3,
        base_velocity_noise: 1e-3,
        base_rate_noise: 1e-3,
        base_rate: Some(50.0),
        base_latency: 0.02,
        computation_delay: 0.01,
        torque_time_constant: 0.02,
        thruster_time_constant: 0.1,
        thruster_rate_limit: None,
    }
}

/// The ocean's obstacle perception: an imaging sonar at 10 Hz, 0.01 m of noise per axis, 0.1 s
/// latency, one detection in twenty lost, 5 m of range; the tracker's prior speed 0.3 m/s (the
/// scenes' obstacles move at up to 0.25 m/s), inflation 3σ, at most 0.1 m; the scene watched
/// for 2 s before the task starts.
pub fn ocean_perception() -> PerceptionSpec {
    PerceptionSpec {
        seed: 1,
        rate: 10.0,
        position_noise: 0.01,
        latency: 0.1,
        dropout: 0.05,
        range: Some(5.0),
        process_noise: 1e-4,
        initial_speed_sigma: 0.3,
        k_sigma: 3.0,
        max_inflation: 0.1,
        warm_up: 2.0,
    }
}
