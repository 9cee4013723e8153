//! The page's station-keeping and tip-task parts: the hold position and the tip's path and
//! target in the scene, the base drift and tip error curves.

use super::{PanelData, RefLine, Series, r6, rounded3};
use aiauv_sim::{Prepared, Trajectory};
use serde::Serialize;

/// What the scene draws of station-keeping and the tip task.
#[derive(Debug, Serialize)]
pub(super) struct InterventionData {
    /// The base's hold position (world, m), with station-keeping.
    hold: Option<[f64; 3]>,
    /// The tip's path: its start and the waypoints (world, m).
    path: Option<Vec<[f64; 3]>>,
    /// The tip's target at each kept sample (world, m).
    target: Option<Vec<[f64; 3]>>,
}

impl InterventionData {
    /// `None` without station-keeping and tip task.
    pub(super) fn new(prep: &Prepared, tr: &Trajectory, idx: &[usize]) -> Option<Self> {
        if prep.station.is_none() && prep.tip.is_none() {
            return None;
        }
        let target = tr.layout.tip.map(|j| {
            idx.iter()
                .map(|&i| {
                    let r = &tr.row(i)[j..j + 3];
                    rounded3([r[0], r[1], r[2]])
                })
                .collect()
        });
        Some(Self {
            hold: prep.station.as_ref().map(|s| s.hold_position),
            path: prep.tip.as_ref().map(|t| t.path.clone()),
            target,
        })
    }
}

/// The base drift and tip error panels.
pub(super) fn panels(prep: &Prepared, tr: &Trajectory, idx: &[usize]) -> Vec<PanelData> {
    let pick = |j: usize, scale: f64| -> Vec<Option<f64>> {
        idx.iter().map(|&i| r6(scale * tr.row(i)[j])).collect()
    };
    let mut out = Vec::new();
    if let Some(j) = tr.layout.station {
        out.push(PanelData {
            id: "base_drift".into(),
            title: "Station-keeping: base drift from the hold pose".into(),
            ylabel: "m, °".into(),
            scale: "linear",
            symlog_scale: 0.0,
            y_range: None,
            marker: None,
            series: vec![
                Series {
                    label: "‖p − p_h‖ [m]".into(),
                    values: pick(j, 1.0),
                    dash: false,
                },
                Series {
                    label: "attitude error [°]".into(),
                    values: pick(j + 1, 180.0 / std::f64::consts::PI),
                    dash: true,
                },
            ],
            refs: vec![RefLine {
                value: 0.0,
                label: "0".into(),
            }],
            note: Some("dashed: the angle of Q_h⁻¹ Q in degrees".into()),
        });
    }
    if let Some(j) = tr.layout.tip {
        let tol = prep.tip_tolerance;
        out.push(PanelData {
            id: "tip_error".into(),
            title: "Tip task: distance from the target and from the goal".into(),
            ylabel: "m".into(),
            scale: "linear",
            symlog_scale: 0.0,
            y_range: None,
            marker: None,
            series: vec![
                Series {
                    label: "‖tip − target(t)‖".into(),
                    values: pick(j + 3, 1.0),
                    dash: false,
                },
                Series {
                    label: "‖tip − goal‖".into(),
                    values: pick(j + 4, 1.0),
                    dash: true,
                },
            ],
            refs: vec![RefLine {
                value: tol,
                label: format!("tolerance {tol} m"),
            }],
            note: Some("the tip at the measured joints and base pose".into()),
        });
    }
    out
}
