//! The page's station-keeping and tip-task parts: the hold position and the tip's path and
//! target in the scene (their curves are in the panel catalogue, `crate::panels`).

use super::rounded3;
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
        let target = tr.layout.tip.map(|tc| {
            idx.iter()
                .map(|&i| {
                    let r = &tr.row(i)[tc.target..tc.target + 3];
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
