//! The trajectory's columns of a scenario, their names checked unique and the output's size
//! within the simulation's bounds.

use super::problems::Problems;
use super::{PlantChoice, invalid, simulation};
use crate::record::Columns;
use crate::spec::Scenario;
use crate::{ScenarioError, World};
use aiauv_control::{BarrierWeights, Reference};
use h2hinf::GameController;

/// The output's column names checked unique, and its size within the simulation's bounds (the
/// written file adds the scene columns: every link frame and the tip, every obstacle).
pub(super) fn output_size(
    s: &Scenario,
    columns: &Columns,
    links: usize,
    world: &World,
    p: &mut Problems,
) -> Result<simulation::Estimate, ScenarioError> {
    columns.check_unique().map_err(|name| {
        let why = format!("the output column {name:?} would appear twice; rename an obstacle");
        invalid("obstacles", why)
    })?;
    let scene = 3 * (links + 1) + 3 * world.obstacles().len();
    let estimate = simulation::resources(&s.simulation, columns.len() + scene, p);
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid(std::mem::take(&mut p.0)));
    }
    Ok(estimate)
}

/// The trajectory's columns: every group the run has, the state alone with
/// `simulation.columns = "state"`, and the measured joints with imperfect sensors.
pub(super) fn columns(
    s: &Scenario,
    game: &GameController<BarrierWeights>,
    world: &World,
    (plant, reference): (&PlantChoice, &Reference),
    (filter, station, tip): (
        Option<&aiauv_control::FilterConfig>,
        Option<&aiauv_control::station::StationConfig>,
        bool,
    ),
    hardware: Option<&crate::closed_loop::Hardware>,
) -> Columns {
    let columns = Columns::new(
        game.weights(),
        &world.names(),
        plant,
        reference,
        filter.is_some(),
        match (station, filter.and_then(|f| f.thrusters.as_ref())) {
            (Some(st), _) => st.max_force.len(),
            (None, Some(t)) => t.max_force.len(),
            (None, None) => 0,
        },
        (station.is_some(), tip),
    );
    let columns = match s.simulation.columns {
        crate::ColumnSet::All => columns,
        crate::ColumnSet::State => columns.state(),
    };
    let measured = hardware.is_some_and(|h| !h.sensors.is_ideal());
    if measured {
        columns.with_measured()
    } else {
        columns
    }
}
