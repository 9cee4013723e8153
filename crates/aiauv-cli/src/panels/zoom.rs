//! Zoomed panels: the clearances near the margin, and a panel after its initial transient.

use super::{Curve, Panel};

/// The clearance panel zoomed on the band where the closest approach and the configured clearance
/// lie ([`crate::layout::clearance_band`]), the closest approach marked; `None` when the full
/// panel shows them already.
pub fn clearance_zoom(t: &[f64], full: &Panel, clearance: Option<f64>) -> Option<Panel> {
    let values: Vec<&[f64]> = full.series.iter().map(|c| c.values.as_slice()).collect();
    let (lo, hi) = crate::layout::clearance_band(&values, clearance)?;
    let (mut at, mut closest, mut which) = (0.0, f64::INFINITY, "");
    for c in &full.series {
        for (k, v) in c.values.iter().enumerate() {
            if *v < closest {
                (at, closest, which) = (t[k], *v, c.label.as_str());
            }
        }
    }
    let mut p = full.clone();
    p.id = "clearance_zoom";
    p.title = format!("{} near contact (zoomed: {lo:.3} to {hi:.3} m)", full.title);
    p.ylim = Some((lo, hi));
    p.note = Some(format!(
        "closest approach {closest:.4} m ({which}, t = {at:.2} s); curves leave the band at its top"
    ));
    p.marker = Some((at, closest, format!("{closest:.4} m")));
    Some(p)
}

/// The start of the calm after an initial spike of `series`: with `late` the largest value after
/// the first tenth of the run, the first time after which every value stays within 1.5 `late`,
/// when the overall peak exceeds 4 `late` (a spike that flattens the rest) and the calm covers at
/// least half of the run; `None` when there is no such spike.
pub fn after_transient(t: &[f64], series: &[Curve]) -> Option<f64> {
    if t.len() < 4 {
        return None;
    }
    let env: Vec<f64> = (0..t.len())
        .map(|k| {
            series
                .iter()
                .map(|c| c.values.get(k).copied().unwrap_or(0.0).abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
        })
        .collect();
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let peak = env.iter().copied().fold(0.0, f64::max);
    let tenth = t.partition_point(|x| *x < t0 + 0.1 * (t1 - t0));
    let late = env[tenth..].iter().copied().fold(0.0, f64::max);
    if !(peak > 4.0 * late) {
        return None;
    }
    let k = env
        .iter()
        .rposition(|v| *v > 1.5 * late)
        .map_or(0, |k| k + 1);
    let k = k.min(t.len() - 1);
    (t1 - t[k] >= 0.5 * (t1 - t0)).then_some(t[k])
}

/// `p` zoomed on what follows its initial spike, if it has one ([`after_transient`]).
pub fn transient_zoom(t: &[f64], p: &Panel) -> Option<Panel> {
    let tz = after_transient(t, &p.series)?;
    let mut z = p.clone();
    z.title = format!("{} after the initial transient (t ≥ {tz:.2} s)", p.title);
    z.window = Some((tz, t.last().copied().unwrap_or(tz)));
    z.zoom_after_transient = false;
    Some(z)
}
