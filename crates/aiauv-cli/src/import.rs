//! `aiauv import urdf`: a scenario whose vehicle is read from a URDF (links as cylinders along x,
//! revolute joints about y or z, thrusters as frames; see [`aiauv_model::urdf_import`]) and whose
//! other sections come from a template scenario, fitted to the vehicle's number of joints.

use crate::scenario_file::{emit_or_write, load, read_scenario_file};
use aiauv_model::urdf_import::{Imported, from_urdf};
use aiauv_model::{JointAxis, Vehicle};
use aiauv_sim::{PerJoint, ScalarOrMatrix, Scenario, ThrusterSpec, VehicleSpec};
use anyhow::{Result, bail};
use clap::Subcommand;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `v` with `n` entries: cut, or padded with its last entry (0 when empty).
fn resized(v: &[f64], n: usize) -> Vec<f64> {
    let last = v.last().copied().unwrap_or(0.0);
    (0..n).map(|i| v.get(i).copied().unwrap_or(last)).collect()
}

fn per_joint(v: &PerJoint, n: usize) -> PerJoint {
    match v {
        PerJoint::Scalar(s) => PerJoint::Scalar(*s),
        PerJoint::Vector(v) => PerJoint::Vector(resized(v, n)),
    }
}

/// One value if all are equal, else the list.
fn compact(v: &[f64]) -> PerJoint {
    match v.first() {
        Some(&x) if v.iter().all(|y| *y == x) => PerJoint::Scalar(x),
        _ => PerJoint::Vector(v.to_vec()),
    }
}

/// The scenario's vehicle section of `v`: the centres of gravity must sit at `(L/2, 0, cg_z)` and
/// the centres of buoyancy at the link centres (what a scenario can say).
fn vehicle_spec(v: &Vehicle) -> Result<VehicleSpec> {
    for (i, l) in v.links.iter().enumerate() {
        let centre = 0.5 * l.length;
        if (l.cg.x - centre).abs() > 1e-12 * l.length || l.cg.y != 0.0 {
            bail!(
                "link {}: its centre of gravity ({}, {}, {}) m is not on the link's centre line at \
                 x = L/2 = {centre} m; a scenario places it at (L/2, 0, cg_z)",
                i + 1,
                l.cg.x,
                l.cg.y,
                l.cg.z
            );
        }
    }
    let radii: Vec<f64> = v.links.iter().map(|l| l.radius).collect();
    let cg_z: Vec<f64> = v.links.iter().map(|l| l.cg.z).collect();
    Ok(VehicleSpec {
        link_lengths: v.links.iter().map(|l| l.length).collect(),
        joint_axes: v
            .axes
            .iter()
            .map(|a| JointAxis::name(*a).to_string())
            .collect(),
        link_radius: compact(&radii),
        link_masses: v.links.iter().map(|l| l.mass).collect(),
        link_volumes: None,
        cg_z: compact(&cg_z),
        hydro: v.hydro,
        thrusters: v
            .thrusters
            .iter()
            .map(|t| ThrusterSpec {
                link: t.link + 1,
                position: [t.position.x, t.position.y, t.position.z],
                direction: [t.direction.x, t.direction.y, t.direction.z],
                max_force: t.max_force,
            })
            .collect(),
    })
}

/// A scenario of the URDF's vehicle, every other section from `like` (resized to the vehicle's
/// joints when their number differs: per-joint lists cut or padded with their last value, the
/// collision pairs every non-adjacent pair, a ξ(0) or ξ_0 resized per half), the joint limits
/// and torque limits from the URDF where it gives them for every joint. Returns the scenario and
/// notes on what was read approximately.
///
/// # Errors
/// A URDF outside the model (with its line and column), or a scenario that does not validate.
pub fn scenario_from_urdf(
    text: &str,
    file: &str,
    like: &Scenario,
    max_thrust: Option<f64>,
) -> Result<(Scenario, Vec<String>)> {
    let Imported {
        name,
        vehicle,
        joint_limits,
        torque_limits,
        mut notes,
    } = from_urdf(text, like.vehicle.hydro, max_thrust)
        .map_err(|e| anyhow::anyhow!("{file}:{e}"))?;
    let n = vehicle.joints();
    let n_like = like.vehicle.joint_axes.len();
    let mut s = like.clone();
    s.name = name;
    s.description = format!("{} (the vehicle imported from {file})", like.description);
    s.vehicle = vehicle_spec(&vehicle)?;
    if n != n_like {
        resize_joints(&mut s, n, n_like, &mut notes)?;
    }
    if s.plant.thrust.len() != vehicle.thrusters.len() {
        s.plant.thrust.clear();
    }
    if let Some(lim) = joint_limits.iter().copied().collect::<Option<Vec<f64>>>() {
        let margin = match (&s.barriers.q_lim, &s.barriers.physical_limit) {
            (PerJoint::Scalar(q), PerJoint::Scalar(p)) if q > p => q - p,
            _ => 0.1,
        };
        let poles: Vec<f64> = lim.iter().map(|l| l + margin).collect();
        s.barriers.physical_limit = compact(&lim);
        s.barriers.q_lim = compact(&poles);
    }
    if let Some(t) = torque_limits.iter().copied().collect::<Option<Vec<f64>>>() {
        s.plant.torque_limit = Some(compact(&t));
    }
    if let Err(e) = aiauv_sim::prepare(&s) {
        bail!(
            "the scenario of the imported vehicle (template {:?}) is not valid: {e}",
            like.name
        );
    }
    Ok((s, notes))
}

/// The template's per-joint values for `n` joints instead of its `n_like`: cut or padded with
/// their last value, the collision pairs every non-adjacent pair (a note says so).
fn resize_joints(s: &mut Scenario, n: usize, n_like: usize, notes: &mut Vec<String>) -> Result<()> {
    notes.push(format!(
        "the template has {n_like} joints, the URDF {n}: its per-joint values were cut or padded \
         with their last value, the collision pairs are every non-adjacent pair"
    ));
    let g = &mut s.goal;
    g.q_initial = resized(&g.q_initial, n);
    g.q_desired = resized(&g.q_desired, n);
    g.qdot_initial = per_joint(&g.qdot_initial, n);
    g.trajectory = None;
    let b = &mut s.barriers;
    b.collision_pairs = (1..=n + 1)
        .flat_map(|i| (i + 2..=n + 1).map(move |j| [i, j]))
        .collect();
    b.obstacle_links = None;
    b.q_lim = per_joint(&b.q_lim, n);
    b.physical_limit = per_joint(&b.physical_limit, n);
    let w = &mut s.weights;
    for f in [
        &mut w.alpha,
        &mut w.beta_l,
        &mut w.beta_c,
        &mut w.beta_o,
        &mut w.q212,
        &mut w.q222,
    ] {
        *f = per_joint(f, n);
    }
    if let ScalarOrMatrix::Matrix(_) = w.q1 {
        w.q1 = ScalarOrMatrix::Scalar(1.0);
        notes.push("weights.q1 was a matrix for the template's joints: set to 1 (I)".into());
    }
    if s.controller.r1.len() != 2 || s.controller.r2.len() != 2 {
        bail!(
            "the template's controller.r1 / r2 are full matrices for {n_like} joints: use a template with 2×2 ones"
        );
    }
    let halves = |v: &Vec<f64>| {
        let (a, b) = v.split_at(v.len() / 2);
        [resized(a, n), resized(b, n)].concat()
    };
    s.xi.initial = s.xi.initial.as_ref().map(halves);
    s.xi.search_from = s.xi.search_from.as_ref().map(halves);
    s.plant.torque_limit = s.plant.torque_limit.as_ref().map(|t| per_joint(t, n));
    if let Some(f) = &mut s.filter {
        f.w_bar = per_joint(&f.w_bar, n);
    }
    Ok(())
}

#[derive(Subcommand)]
pub(crate) enum ImportKind {
    /// A scenario whose vehicle is read from a URDF (a chain of cylinders along x, revolute
    /// joints about y or z, thruster frames), the rest from a template scenario; prints its TOML.
    Urdf {
        /// The URDF file.
        file: PathBuf,
        /// The template for every section but the vehicle (built-in name or TOML file).
        #[arg(long, default_value = "paper-case2")]
        like: String,
        /// The thrust limit (N) of thruster frames that carry none.
        #[arg(long)]
        max_thrust: Option<f64>,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// `aiauv import urdf`: the scenario's TOML on standard output or in `out`, the notes on stderr.
pub(crate) fn urdf_command(
    file: &Path,
    like: &str,
    max_thrust: Option<f64>,
    out: Option<&Path>,
) -> Result<ExitCode> {
    let text = read_scenario_file(file)?;
    let template = load(like)?;
    let shown = file.display().to_string();
    let (s, notes) = scenario_from_urdf(&text, &shown, &template, max_thrust)?;
    for n in &notes {
        eprintln!("{shown}: note: {n}");
    }
    let toml = aiauv_sim::commented(&s.to_toml());
    emit_or_write(&toml, out)?;
    Ok(ExitCode::SUCCESS)
}
