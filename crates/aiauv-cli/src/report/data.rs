//! The data of a report page, from a run: what the scene needs (vehicle, obstacles, decimated
//! joint angles and base poses), the curves, the contact, the summary with units.

mod contact;
mod intervention;
mod summary;

use super::decimate;
use aiauv_model::LinkShape;
use aiauv_model::geometry::Motion;
use aiauv_sim::record::Run;
use aiauv_sim::{Prepared, Scenario, SimError, Trajectory};
pub use contact::figure_marks;
use contact::{contact, nearest_sample};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::Value;
pub use summary::summary_rows;

/// Samples kept for the animation and the curves (plus the clearances' extremes).
pub const TARGET_SAMPLES: usize = 1000;

/// Everything a page shows.
#[derive(Debug, Serialize)]
pub struct ReportData {
    /// Name, status, stop reason.
    pub meta: Meta,
    vehicle: VehicleData,
    obstacles: Vec<ObstacleData>,
    /// `q_d` of a setpoint (the ghost), when not tracking.
    goal: Vec<f64>,
    samples: Samples,
    panels: Vec<PanelData>,
    contact: Option<ContactData>,
    /// The hold position and the tip's path and target, with station-keeping or a tip task.
    intervention: Option<intervention::InterventionData>,
    /// `(key, value as in summary.json, unit)`.
    pub summary: Vec<SummaryRow>,
    toml: String,
}

/// The head of the page.
#[derive(Debug, Serialize)]
pub struct Meta {
    /// Scenario name.
    pub scenario: String,
    description: String,
    status: String,
    /// Why the run stopped early.
    stop_reason: Option<String>,
    t_final: f64,
    samples_total: usize,
    samples_kept: usize,
}

#[derive(Debug, Serialize)]
struct Thruster {
    link: usize,
    position: [f64; 3],
    direction: [f64; 3],
}

#[derive(Debug, Serialize)]
struct VehicleData {
    lengths: Vec<f64>,
    radii: Vec<f64>,
    axes: Vec<&'static str>,
    /// `sphere` (radius L/2 about the link centre) or `capsule` (the link axis, radius r).
    shape: &'static str,
    thrusters: Vec<Thruster>,
    /// Physical joint limits (rad).
    physical_limit: Vec<f64>,
}

#[derive(Debug, Serialize)]
struct ObstacleData {
    name: String,
    kind: &'static str,
    radius: f64,
    /// Capsule: `b − a`; half-space: the outward normal.
    axis: [f64; 3],
    /// Reference point at each kept sample (centre, capsule end `a`, point of the plane).
    positions: Vec<[f64; 3]>,
    moving: bool,
}

#[derive(Debug, Serialize)]
struct Samples {
    t: Vec<f64>,
    /// Joint angles, one row per kept sample.
    q: Vec<Vec<f64>>,
    /// `q_d(t)` when tracking.
    q_desired: Option<Vec<Vec<f64>>>,
    /// `[x, y, z, qw, qx, qy, qz]` of the base; absent on the double integrator (base at the origin).
    base: Option<Vec<[f64; 7]>>,
}

#[derive(Debug, Serialize)]
struct Series {
    label: String,
    values: Vec<Option<f64>>,
    dash: bool,
}

#[derive(Debug, Serialize)]
struct RefLine {
    value: f64,
    label: String,
}

#[derive(Debug, Serialize)]
struct PanelData {
    id: String,
    title: String,
    ylabel: String,
    /// `linear`, or `symlog`: `sign(v) log10(1 + |v| / symlog_scale)` (linear within
    /// ±`symlog_scale`, logarithmic beyond).
    scale: &'static str,
    symlog_scale: f64,
    series: Vec<Series>,
    refs: Vec<RefLine>,
    note: Option<String>,
    /// A fixed y range `[low, high]` (a zoomed band; curves are cut at its edges).
    #[serde(skip_serializing_if = "Option::is_none")]
    y_range: Option<[f64; 2]>,
    /// A point to mark `[t, value]` and its label (the closest approach).
    #[serde(skip_serializing_if = "Option::is_none")]
    marker: Option<(f64, f64, String)>,
}

impl PanelData {
    /// A panel of the catalogue at the kept samples `idx`.
    fn of(p: &crate::panels::Panel, idx: &[usize]) -> Self {
        PanelData {
            id: p.id.into(),
            title: p.title.clone(),
            ylabel: p.ylabel.clone(),
            scale: if p.symlog { "symlog" } else { "linear" },
            symlog_scale: if p.symlog {
                crate::panels::SYMLOG_SCALE
            } else {
                0.0
            },
            series: p
                .series
                .iter()
                .map(|c| Series {
                    label: c.label.clone(),
                    values: idx.iter().map(|&i| r6(c.values[i])).collect(),
                    dash: c.dashed,
                })
                .collect(),
            refs: p
                .refs
                .iter()
                .map(|r| RefLine {
                    value: r.value,
                    label: r.label.clone(),
                })
                .collect(),
            note: p.note.clone(),
            y_range: p.ylim.map(|(lo, hi)| [lo, hi]),
            marker: p.marker.clone(),
        }
    }
}

#[derive(Debug, Serialize)]
struct ContactData {
    t: f64,
    label: String,
    /// Where, in the world (m).
    point: Option<[f64; 3]>,
    /// Links involved (0-based), drawn red from `t` on.
    links: Vec<usize>,
}

/// One line of the summary table.
#[derive(Debug, Serialize)]
pub struct SummaryRow {
    /// Dotted path into summary.json.
    pub key: String,
    /// The value, as written there.
    pub value: Value,
    /// Unit (empty when dimensionless or not known).
    pub unit: String,
    /// What it means, from summary.json's `notes` (empty when the name says it).
    pub note: String,
}

/// Six significant digits (enough for a curve, a third of the JSON).
fn r6(v: f64) -> Option<f64> {
    v.is_finite()
        .then(|| format!("{v:.5e}").parse().unwrap_or(v))
}

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn rounded3(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| r6(x).unwrap_or(0.0))
}

impl ReportData {
    /// The data of the page of a run of `s` (`prep` its prepared form, `tr` its trajectory,
    /// `summary` its summary.json value).
    pub fn new(
        s: &Scenario,
        prep: &Prepared,
        tr: &Trajectory,
        summary: &Value,
        failure: Option<&SimError>,
    ) -> Self {
        let c = &tr.layout;
        let t_all = tr.series(0);
        let contact = contact(prep, tr, &t_all, failure);
        let extra: Vec<usize> = contact
            .iter()
            .map(|k| nearest_sample(&t_all, k.t))
            .collect();
        let idx = decimate::select(
            tr.len(),
            TARGET_SAMPLES,
            &decimate::clearance_series(tr),
            &extra,
        );
        let rows = |j: Run| -> Vec<Vec<f64>> {
            idx.iter()
                .map(|&i| {
                    j.of(tr.row(i))
                        .iter()
                        .map(|v| r6(*v).unwrap_or(0.0))
                        .collect()
                })
                .collect()
        };
        let t: Vec<f64> = idx.iter().map(|&i| t_all[i]).collect();
        let goal = prep.q_d0();
        let samples = Samples {
            t: t.clone(),
            q: rows(c.q),
            q_desired: c.q_desired.map(rows),
            base: c.base.map(|b| {
                idx.iter()
                    .map(|&i| {
                        let r = tr.row(i);
                        let (p, q) = (b.position_in(r), b.quaternion_in(r));
                        [p[0], p[1], p[2], q[0], q[1], q[2], q[3]].map(|v| r6(v).unwrap_or(0.0))
                    })
                    .collect()
            }),
        };
        let obstacles = obstacle_data(prep, &t);
        let panels = panels(prep, tr, failure, &goal, &t_all, &idx);
        let vehicle = VehicleData::of(prep);
        let status = summary
            .get("status")
            .and_then(Value::as_str)
            .unwrap_or(if failure.is_some() {
                "stopped"
            } else {
                "completed"
            })
            .to_string();
        ReportData {
            meta: Meta {
                scenario: s.name.clone(),
                description: s.description.clone(),
                status,
                stop_reason: failure.map(|f| f.to_string()),
                t_final: t_all.last().copied().unwrap_or(0.0),
                samples_total: tr.len(),
                samples_kept: idx.len(),
            },
            vehicle,
            obstacles,
            goal,
            samples,
            panels,
            contact,
            intervention: intervention::InterventionData::new(prep, tr, &idx),
            summary: summary_rows(summary),
            toml: s.to_toml(),
        }
    }
}

/// The obstacles as the page draws them: kind, radius, axis, and the reference point at every
/// kept sample (once when the obstacle does not move).
fn obstacle_data(prep: &Prepared, t: &[f64]) -> Vec<ObstacleData> {
    prep.world
        .obstacles()
        .iter()
        .map(|o| {
            let moving = o.motion != Motion::Static;
            let positions = if moving {
                t.iter()
                    .map(|&ti| rounded3(v3(&o.at(ti).reference_point())))
                    .collect()
            } else {
                vec![v3(&o.shape.reference_point())]
            };
            ObstacleData {
                name: o.name.clone(),
                kind: o.shape.kind().name(),
                radius: o.shape.radius(),
                axis: v3(&o.shape.axis()),
                positions,
                moving,
            }
        })
        .collect()
}

/// The case figure's panels (one catalogue) at the kept samples, the clearances followed by their
/// zoom on the closest approach, in the order a reader of a collision-avoidance run looks for them.
fn panels(
    prep: &Prepared,
    tr: &Trajectory,
    failure: Option<&SimError>,
    goal: &[f64],
    t_all: &[f64],
    idx: &[usize],
) -> Vec<PanelData> {
    // Curves: the case figure's panels (one catalogue), decimated; the clearances followed
    // by their zoom on the closest approach.
    let marks = figure_marks(prep, tr, failure);
    let mut panels = Vec::new();
    for p in crate::panels::catalogue(tr, goal, &marks) {
        let zoom = if p.id == "clearance" {
            crate::panels::clearance_zoom(t_all, &p, marks.clearance.as_ref().map(|c| c.0))
        } else {
            None
        };
        panels.push(PanelData::of(&p, idx));
        panels.extend(zoom.map(|z| PanelData::of(&z, idx)));
    }
    // What a reader of a collision-avoidance run looks for first.
    let order = [
        "clearance",
        "clearance_zoom",
        "errors",
        "hji",
        "u",
        "tau",
        "thrust",
        "filter",
        "filter_rows",
        "angles",
        "attitude",
        "base_drift",
        "base_attitude_error",
        "tip_error",
    ];
    panels.sort_by_key(|p| order.iter().position(|o| *o == p.id).unwrap_or(order.len()));
    panels
}

impl VehicleData {
    /// The vehicle's links, joints, link shape, thrusters and joint limits.
    fn of(prep: &Prepared) -> Self {
        let v = &prep.vehicle;
        VehicleData {
            lengths: v.links.iter().map(|l| l.length).collect(),
            radii: v.links.iter().map(|l| l.radius).collect(),
            axes: v.axes.iter().map(|a| a.name()).collect(),
            shape: match prep.weights().model.collision.shape() {
                LinkShape::Sphere => "sphere",
                LinkShape::Capsule => "capsule",
            },
            thrusters: v
                .thrusters
                .iter()
                .map(|th| Thruster {
                    link: th.link,
                    position: v3(&th.position),
                    direction: v3(&th.direction),
                })
                .collect(),
            physical_limit: prep.physical_limit.clone(),
        }
    }
}
