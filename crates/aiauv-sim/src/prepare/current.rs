//! The `[current]` section: the ocean current of the plant, validated and drawn.

use super::problems::{Bound, Problems, num};
use crate::spec::{PlantModel, Scenario};
use aiauv_model::current::{Current, GaussMarkov, MAX_NODES};
use nalgebra::Vector3;

/// The fastest current a scenario may set (m/s): far beyond any ocean current, and small enough
/// that the drag it gives stays finite.
pub(crate) const MAX_CURRENT: f64 = 100.0;

/// Nodes of the Gauss–Markov grid per time constant by default.
pub(crate) const NODES_PER_TIME_CONSTANT: f64 = 20.0;

/// The current of a scenario (`None`: still water), its problems recorded.
pub(super) fn current(s: &Scenario, p: &mut Problems) -> Option<Current> {
    let c = s.current.as_ref()?;
    let before = p.0.len();
    if s.plant.model != PlantModel::Aiauv {
        p.push(
            "current",
            "applies to the AIAUV plant (plant.model = \"aiauv\"): the double integrator has no hydrodynamics",
        );
    }
    p.all_in(
        "current.velocity",
        &c.velocity,
        Bound::AbsUpTo(MAX_CURRENT),
        "m/s",
    );
    if let Some(why) = Bound::AbsUpTo(1e4).refuses(c.reference_z, " m") {
        p.push(
            "current.reference_z",
            format!("= {} m {why}", num(c.reference_z)),
        );
    }
    p.all_in("current.gradient", &c.gradient, Bound::AbsUpTo(10.0), "1/s");
    let mut gm = None;
    if let Some(g) = &c.gauss_markov {
        p.all_in(
            "current.gauss_markov.sigma",
            &g.sigma,
            Bound::NonNegativeUpTo(MAX_CURRENT),
            "m/s",
        );
        let t_ok = Bound::PositiveUpTo(1e6).refuses(g.time_constant, " s");
        if let Some(why) = &t_ok {
            p.push(
                "current.gauss_markov.time_constant",
                format!("= {} s {why}", num(g.time_constant)),
            );
        }
        let step = g.step.unwrap_or(g.time_constant / NODES_PER_TIME_CONSTANT);
        if let (Some(h), None) = (g.step, &t_ok) {
            let most = 0.25 * g.time_constant;
            if let Some(why) = Bound::PositiveUpTo(most).refuses(h, " s") {
                p.push(
                    "current.gauss_markov.step",
                    format!(
                        "= {} s {why} (a quarter of current.gauss_markov.time_constant: the grid must resolve the process)",
                        num(h)
                    ),
                );
            }
        }
        let t_end = s.simulation.t_end;
        if t_ok.is_none() && step > 0.0 && t_end > 0.0 && t_end.is_finite() {
            let nodes = t_end / step + 3.0;
            if !(nodes <= MAX_NODES as f64) {
                p.push(
                    "current.gauss_markov.step",
                    format!(
                        "= {} s needs {} grid nodes over simulation.t_end = {} s; at most {MAX_NODES} (a larger step or time constant)",
                        num(step),
                        num(nodes.ceil()),
                        num(t_end)
                    ),
                );
            }
        }
        if p.0.len() == before {
            match GaussMarkov::generate(g.sigma, g.time_constant, step, t_end, g.seed) {
                Ok(x) => gm = Some(x),
                Err(e) => p.push("current.gauss_markov", e.to_string()),
            }
        }
    }
    (p.0.len() == before).then(|| Current {
        velocity: Vector3::from(c.velocity),
        reference_z: c.reference_z,
        gradient: c.gradient,
        gauss_markov: gm,
    })
}
