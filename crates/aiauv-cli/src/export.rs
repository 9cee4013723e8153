//! `aiauv export`: the vehicle as URDF and MJCF, and our dynamics at random states for cross-checking
//! against other tools.

use crate::scenario_file::{emit, emit_or_write, load};
use aiauv_model::{Dynamics, Effects, Vehicle};
use anyhow::Result;
use clap::Subcommand;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;

/// The scenario's joint limits, torque limits, barrier shape and obstacles, for the URDF and MJCF
/// exports.
pub fn options(p: &aiauv_sim::Prepared) -> aiauv_model::urdf::ExportOptions {
    aiauv_model::urdf::ExportOptions {
        joint_limits: p.physical_limit.clone(),
        torque_limits: match &p.plant {
            aiauv_sim::PlantChoice::Aiauv { torque_limit, .. } => torque_limit.clone(),
            aiauv_sim::PlantChoice::DoubleIntegrator => None,
        },
        shape: p.weights().model.collision.shape(),
        obstacles: p.world.obstacles().to_vec(),
    }
}

/// One state with our mass matrix and forward dynamics there.
#[derive(Serialize)]
pub struct Sample {
    /// Base position.
    pub p: [f64; 3],
    /// Base attitude, scalar first.
    pub quat: [f64; 4],
    /// Joint angles.
    pub q: Vec<f64>,
    /// Generalised velocity.
    pub zeta: Vec<f64>,
    /// Generalised force.
    pub tau: Vec<f64>,
    /// Mass matrix, row-major.
    pub mass_matrix: Vec<f64>,
    /// `ζ̇ = M⁻¹(τ - Cζ - Dζ - g)`.
    pub zeta_dot: Vec<f64>,
}

/// Our dynamics of `vehicle` at `count` pseudo-random states (seeded), rigid limit or full model.
pub fn dynamics_samples(
    mut vehicle: Vehicle,
    count: usize,
    seed: u64,
    rigid: bool,
) -> Result<Vec<Sample>> {
    if rigid {
        vehicle.effects = Effects::RIGID;
    }
    let mut d = Dynamics::new(vehicle)?;
    let (n, dof) = (d.n(), d.dof());
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        | 1;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let quat = aiauv_model::quaternion::normalised(&[r(), r(), r(), r()]);
        let p = [r(), r(), r()];
        let q: Vec<f64> = (0..n).map(|_| 1.5 * r()).collect();
        let zeta: Vec<f64> = (0..dof).map(|_| r()).collect();
        let tau: Vec<f64> = (0..dof).map(|_| 20.0 * r()).collect();
        d.evaluate(&quat, &q, &zeta);
        let mut zeta_dot = vec![0.0; dof];
        d.forward(&tau, &mut zeta_dot)?;
        out.push(Sample {
            p,
            quat,
            q,
            zeta,
            tau,
            mass_matrix: d.m().to_vec(),
            zeta_dot,
        });
    }
    Ok(out)
}

/// A state given on the command line (`--at`): every field optional (the origin, upright, the
/// joints at zero, at rest, no force).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct State {
    p: Option<[f64; 3]>,
    quat: Option<[f64; 4]>,
    q: Option<Vec<f64>>,
    zeta: Option<Vec<f64>>,
    tau: Option<Vec<f64>>,
}

/// Our dynamics of `vehicle` at the state `json` (a [`State`]).
///
/// # Errors
/// A state that is not valid JSON, or whose vectors have the wrong length.
pub fn dynamics_at(mut vehicle: Vehicle, json: &str, rigid: bool) -> Result<Sample> {
    let st: State = serde_json::from_str(json)
        .map_err(|e| anyhow::anyhow!("--at: {e}; give e.g. {{\"q\": [...], \"zeta\": [...]}}"))?;
    if rigid {
        vehicle.effects = Effects::RIGID;
    }
    let mut d = Dynamics::new(vehicle)?;
    let (n, dof) = (d.n(), d.dof());
    let sized = |name: &str, v: Option<Vec<f64>>, len: usize| -> Result<Vec<f64>> {
        let v = v.unwrap_or_else(|| vec![0.0; len]);
        anyhow::ensure!(
            v.len() == len,
            "--at: {name} has {} entries; this vehicle needs {len}",
            v.len()
        );
        Ok(v)
    };
    let q = sized("q", st.q, n)?;
    let zeta = sized("zeta", st.zeta, dof)?;
    let tau = sized("tau", st.tau, dof)?;
    let quat = st.quat.unwrap_or([1.0, 0.0, 0.0, 0.0]);
    d.evaluate(&quat, &q, &zeta);
    let mut zeta_dot = vec![0.0; dof];
    d.forward(&tau, &mut zeta_dot)?;
    Ok(Sample {
        p: st.p.unwrap_or_default(),
        quat,
        q,
        zeta,
        tau,
        mass_matrix: d.m().to_vec(),
        zeta_dot,
    })
}

#[derive(Subcommand)]
pub(crate) enum ExportKind {
    /// The rigid part of the vehicle as URDF (load it with a free-flyer root joint).
    Urdf {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The rigid part of the vehicle as MJCF for MuJoCo (free joint at the base, joint limits,
    /// barrier shapes as geoms, torque and thrust motors).
    Mjcf {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Our mass matrix and forward dynamics at random states, as JSON (for cross-checks).
    DynamicsSamples {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Number of states.
        #[arg(long, default_value_t = 50)]
        count: usize,
        /// Seed of the states.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Rigid limit: no added mass, drag or restoring forces.
        #[arg(long)]
        rigid: bool,
        /// One given state instead, as JSON: `{"quat": [w, x, y, z], "q": [...], "zeta": [...],
        /// "tau": [...]}` (each optional: upright, joints at zero, at rest, no force).
        #[arg(long)]
        at: Option<String>,
    },
}

pub(crate) fn command(what: ExportKind) -> Result<ExitCode> {
    match what {
        ExportKind::Urdf { scenario, out } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let text = aiauv_model::urdf::to_urdf_with(&p.vehicle, &s.name, &options(&p));
            emit_or_write(&text, out.as_deref())?;
        }
        ExportKind::Mjcf { scenario, out } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let text = aiauv_model::mjcf::to_mjcf(&p.vehicle, &s.name, &options(&p));
            emit_or_write(&text, out.as_deref())?;
        }
        ExportKind::DynamicsSamples {
            scenario,
            count,
            seed,
            rigid,
            at,
        } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let samples = match at {
                Some(state) => vec![dynamics_at(p.vehicle, &state, rigid)?],
                None => dynamics_samples(p.vehicle, count, seed, rigid)?,
            };
            emit(&format!("{}\n", serde_json::to_string(&samples)?))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
