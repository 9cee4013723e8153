//! The closest approaches of a run: every collision pair's and the least of all (with the
//! located contact of a run that stopped on one), every obstacle's, and ξ's.

use super::{ObstacleClearance, argmin, extreme};
use crate::record::{Trajectory, scalar};
use crate::{Prepared, Simulated};
use std::collections::BTreeMap;

/// Per pair: smallest clearance; overall: the smallest, its pair and time.
fn pair_clearances(
    tr: &Trajectory,
    prep: &Prepared,
) -> (BTreeMap<String, f64>, (f64, String, f64)) {
    let t = tr.series(0);
    let derived = tr.layout.derived;
    let mut per_pair = BTreeMap::new();
    // Not recorded (a state layout): no value per pair, and no minimum.
    let none = if derived.is_some() {
        f64::INFINITY
    } else {
        f64::NAN
    };
    let mut best = (none, String::new(), f64::NAN);
    for (k, p) in prep.weights().model.collision.pairs().iter().enumerate() {
        let name = pair_key(p);
        let Some((r, v)) = derived.map(|d| argmin(tr, d.pair(k))) else {
            per_pair.insert(name, f64::NAN);
            continue;
        };
        if v < best.0 {
            best = (v, name.clone(), t.get(r).copied().unwrap_or(f64::NAN));
        }
        per_pair.insert(name, v);
    }
    (per_pair, best)
}

/// Per obstacle: closest approach, when, which link.
fn obstacle_clearances(tr: &Trajectory, prep: &Prepared) -> BTreeMap<String, ObstacleClearance> {
    let t = tr.series(0);
    let mut out = BTreeMap::new();
    for (o, ob) in prep.world.obstacles().iter().enumerate() {
        let Some(d) = tr.layout.derived else {
            let none = ObstacleClearance {
                min_clearance: f64::NAN,
                time: f64::NAN,
                link: 0,
            };
            out.insert(ob.name.clone(), none);
            continue;
        };
        let (r, v) = argmin(tr, d.obstacle(o));
        out.insert(
            ob.name.clone(),
            ObstacleClearance {
                min_clearance: v,
                time: t.get(r).copied().unwrap_or(f64::NAN),
                link: if tr.is_empty() {
                    0
                } else {
                    tr.row(r)[d.obstacle_link(o)] as usize
                },
            },
        );
    }
    out
}

/// The contact that stopped the run, if one did: its time, its clearance (≤ 0) and, for a
/// pair of links, the pair's name; an obstacle's closest approach is set to it.
fn contact_clearance(
    prep: &Prepared,
    out: &Simulated,
    obstacles: &mut BTreeMap<String, ObstacleClearance>,
) -> Option<(f64, f64, Option<String>)> {
    let (tc, c) = out.contact?;
    let Some(crate::SimError::BarrierCrossed {
        robot: true,
        margin,
        ..
    }) = &out.failure
    else {
        return None;
    };
    if let Some(k) = margin.pair() {
        let p = prep.weights().model.collision.pairs().get(k)?;
        return Some((tc, c, Some(pair_key(p))));
    }
    let (obstacle, link) = margin.obstacle()?;
    let name = &prep.world.obstacles().get(obstacle)?.name;
    if let Some(o) = obstacles.get_mut(name)
        && (c < o.min_clearance || o.min_clearance.is_nan())
    {
        *o = ObstacleClearance {
            min_clearance: c,
            time: tc,
            link: link + 1,
        };
    }
    Some((tc, c, None))
}

/// The summary's key of a collision pair: `1-9` for links 1 and 9.
fn pair_key(p: &aiauv_model::LinkPair) -> String {
    format!("{}-{}", p.i + 1, p.j + 1)
}

/// The least pair clearance at ξ over the samples (NaN without the derived columns).
pub(super) fn xi_min_clearance(tr: &Trajectory) -> f64 {
    tr.layout.derived.map_or(f64::NAN, |d| {
        extreme(tr, d.clearance_min + scalar::XI_CLEARANCE_MIN, false)
    })
}

/// Every pair's closest approach, the closest of all (with the located contact of a run that
/// stopped on one, where it is closer than the samples), every obstacle's, and the contact.
#[allow(clippy::type_complexity)]
pub(super) fn clearances(
    prep: &Prepared,
    out: &Simulated,
) -> (
    BTreeMap<String, f64>,
    (f64, String, f64),
    BTreeMap<String, ObstacleClearance>,
    Option<(f64, f64, Option<String>)>,
) {
    let tr = &out.trajectory;
    let (per_pair, (mut min_c, mut min_pair, mut min_t)) = pair_clearances(tr, prep);
    let mut obstacles = obstacle_clearances(tr, prep);
    let contact = contact_clearance(prep, out, &mut obstacles);
    if let Some((tc, c, Some(pair))) = &contact
        && (*c < min_c || min_c.is_nan())
    {
        (min_c, min_pair, min_t) = (*c, pair.clone(), *tc);
    }
    (per_pair, (min_c, min_pair, min_t), obstacles, contact)
}
