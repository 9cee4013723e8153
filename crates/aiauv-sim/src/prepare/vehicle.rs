//! The vehicle section and the plant section of a scenario.

use super::problems::{Bound, Problems};
use crate::PlantChoice;
use crate::spec::{PlantModel, Scenario};
use aiauv_model::{JointAxis, Link, Thruster, Vehicle};
use nalgebra::Vector3;

/// The joint axes, each parsed (problems recorded).
pub(super) fn joint_axes(s: &Scenario, p: &mut Problems) -> Vec<JointAxis> {
    s.vehicle
        .joint_axes
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            let field = format!("vehicle.joint_axes[{i}]");
            JointAxis::parse(&field, a)
                .map_err(|e| p.push(field, e.to_string()))
                .ok()
        })
        .collect()
}

/// The plant and the controller's estimates of it.
pub(super) fn plant(
    s: &Scenario,
    vehicle: Option<&Vehicle>,
    current: Option<aiauv_model::Current>,
    p: &mut Problems,
) -> PlantChoice {
    let pl = &s.plant;
    p.positive("plant.inertia_estimate", pl.inertia_estimate);
    if !(pl.drag_estimate >= 0.0 && pl.drag_estimate.is_finite()) {
        p.push(
            "plant.drag_estimate",
            format!("= {} must be a finite number ≥ 0", pl.drag_estimate),
        );
    }
    let m = vehicle.map_or(0, |v| v.thrusters.len());
    if let Some(v) = vehicle {
        if !pl.thrust.is_empty() && pl.thrust.len() != m {
            p.push(
                "plant.thrust",
                format!(
                    "has {} entries; the vehicle has {m} thrusters (or leave it empty)",
                    pl.thrust.len()
                ),
            );
        }
        for (k, f) in pl.thrust.iter().enumerate() {
            if let Some(t) = v.thrusters.get(k)
                && !(f.abs() <= t.max_force)
            {
                p.push(
                    format!("plant.thrust[{k}]"),
                    format!("= {f} N exceeds the thruster's limit of {} N", t.max_force),
                );
            }
        }
    }
    let n = vehicle.map_or(0, |v| v.joints());
    let torque_limit = pl.torque_limit.as_ref().map(|l| {
        let v = p.per_joint_in("plant.torque_limit", l, n, Bound::PositiveOrNone, "N·m");
        if pl.model != PlantModel::Aiauv {
            p.push(
                "plant.torque_limit",
                "applies to the AIAUV plant (plant.model = \"aiauv\"): the double integrator has no torques",
            );
        }
        v
    });
    match pl.model {
        PlantModel::DoubleIntegrator => PlantChoice::DoubleIntegrator,
        PlantModel::Aiauv => PlantChoice::Aiauv {
            thrust: if pl.thrust.len() == m {
                pl.thrust.clone()
            } else {
                vec![0.0; m]
            },
            torque_limit,
            current,
        },
    }
}

/// A thruster of the spec (its link 1-based there, 0-based here).
fn thruster(t: &crate::spec::ThrusterSpec) -> Thruster {
    Thruster {
        link: t.link.wrapping_sub(1),
        position: Vector3::from(t.position),
        direction: Vector3::from(t.direction),
        max_force: t.max_force,
    }
}

/// The largest link length, radius and centre-of-gravity offset (m) a vehicle may have: far
/// beyond any vehicle, and small enough that the squares and products of the dynamics stay finite.
pub const MAX_SIZE: f64 = 1000.0;

/// The largest link mass (kg); as [`MAX_SIZE`], far beyond any vehicle.
pub const MAX_MASS: f64 = 1e6;

/// The `[vehicle.hydro]` coefficients: ρ in (0, 1e5] kg/m³ and g in (0, 1e3] m/s², every other one
/// in [0, 1e3], each named with its unit.
fn hydro(h: &aiauv_model::Hydro, p: &mut Problems) {
    // Beyond any water or coefficient, and far from where the forces overflow.
    let coefficient = Bound::NonNegativeUpTo(1e3);
    for (name, v, bound, unit) in [
        ("rho", h.rho, Bound::PositiveUpTo(1e5), "kg/m³"),
        ("gravity", h.gravity, Bound::PositiveUpTo(1e3), "m/s²"),
        ("ca", h.ca, coefficient, ""),
        ("alpha", h.alpha, coefficient, ""),
        ("cd1", h.cd1, coefficient, ""),
        ("cd4", h.cd4, coefficient, ""),
        ("cdc", h.cdc, coefficient, ""),
        ("cdl", h.cdl, coefficient, ""),
        ("beta", h.beta, coefficient, ""),
        ("gamma", h.gamma, coefficient, ""),
        ("v_ref", h.v_ref, Bound::NonNegativeUpTo(1e3), "m/s"),
    ] {
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        if let Some(why) = bound.refuses(v, &unit) {
            let v = super::problems::num(v);
            p.push(
                format!("vehicle.hydro.{name}"),
                format!("= {v}{unit} {why}"),
            );
        }
    }
}

/// The vehicle of a scenario, or `None` with the problems recorded.
pub(super) fn build_vehicle(
    v: &crate::spec::VehicleSpec,
    axes: &[JointAxis],
    p: &mut Problems,
) -> Option<Vehicle> {
    let links = v.link_lengths.len();
    let before = p.0.len();
    let size = Bound::PositiveUpTo(MAX_SIZE);
    p.all_in("vehicle.link_lengths", &v.link_lengths, size, "m");
    p.all_in(
        "vehicle.link_masses",
        &v.link_masses,
        Bound::PositiveUpTo(MAX_MASS),
        "kg",
    );
    if let Some(vol) = &v.link_volumes {
        p.all_in(
            "vehicle.link_volumes",
            vol,
            Bound::PositiveUpTo(MAX_SIZE),
            "m³",
        );
    }
    let radius = p.per_joint_in("vehicle.link_radius", &v.link_radius, links, size, "m");
    let cg_z = p.per_joint_in(
        "vehicle.cg_z",
        &v.cg_z,
        links,
        Bound::AbsUpTo(MAX_SIZE),
        "m",
    );
    hydro(&v.hydro, p);
    if v.link_masses.len() != links {
        p.push(
            "vehicle.link_masses",
            format!(
                "has {} entries; the vehicle has {links} links",
                v.link_masses.len()
            ),
        );
    }
    let volumes = match &v.link_volumes {
        Some(vol) if vol.len() != links => {
            p.push(
                "vehicle.link_volumes",
                format!("has {} entries; the vehicle has {links} links", vol.len()),
            );
            None
        }
        other => other.clone(),
    };
    if p.0.len() > before || axes.len() + 1 != links {
        return None;
    }
    let hydro = v.hydro;
    let vehicle = Vehicle {
        links: (0..links)
            .map(|i| {
                let l = v.link_lengths[i];
                Link {
                    length: l,
                    radius: radius[i],
                    mass: v.link_masses[i],
                    volume: volumes
                        .as_ref()
                        .map_or(v.link_masses[i] / hydro.rho, |vol| vol[i]),
                    cg: Vector3::new(0.5 * l, 0.0, cg_z[i]),
                    cb: Vector3::new(0.5 * l, 0.0, 0.0),
                }
            })
            .collect(),
        axes: axes.to_vec(),
        hydro,
        thrusters: v.thrusters.iter().map(thruster).collect(),
        effects: aiauv_model::Effects::ALL,
    };
    validated(vehicle, p)
}

/// The vehicle if the model accepts it; its refusal recorded with the field otherwise.
fn validated(vehicle: Vehicle, p: &mut Problems) -> Option<Vehicle> {
    let Err(e) = vehicle.validate() else {
        return Some(vehicle);
    };
    match &e {
        aiauv_model::ModelError::NotPositive { field, value } => {
            p.push(
                field.clone(),
                format!("= {value} must be a finite number > 0"),
            );
        }
        aiauv_model::ModelError::Negative { field, value } => {
            p.push(
                field.clone(),
                format!("= {value} must be a finite number ≥ 0"),
            );
        }
        _ => p.push("vehicle", e.to_string()),
    }
    None
}
