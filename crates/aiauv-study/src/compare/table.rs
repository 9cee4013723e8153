//! What each method achieved over the scenes: shares with their Wilson 95 % intervals, and the
//! medians and extremes of what the runs measured.

use super::{AvoidMethod, CompareRun};
use serde::Serialize;

/// `z` of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// A share of the runs with its Wilson score interval (95 %).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Share {
    /// Runs with the property.
    pub count: usize,
    /// Runs.
    pub of: usize,
    /// `count / of` (0 when there are no runs).
    pub value: f64,
    /// Lower end of the 95 % interval.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Share {
    /// `count` of `of`, with the Wilson score interval (Wilson 1927; without continuity
    /// correction): the centre `(p + z²/2n) / (1 + z²/n)`, the half-width
    /// `z √(p(1 − p)/n + z²/4n²) / (1 + z²/n)`. It stays within [0, 1] and is not empty at 0 or
    /// `n` successes, where the normal interval is.
    pub fn wilson(count: usize, of: usize) -> Self {
        if of == 0 {
            return Self {
                count,
                of,
                value: 0.0,
                low: 0.0,
                high: 1.0,
            };
        }
        let n = of as f64;
        let p = count as f64 / n;
        let z2 = Z95 * Z95;
        let d = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / d;
        let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / d;
        Self {
            count,
            of,
            value: p,
            low: (centre - half).max(0.0),
            high: (centre + half).min(1.0),
        }
    }

    /// `97.5 % [93.1, 99.1]`.
    pub fn percent(&self) -> String {
        format!(
            "{:.1} % [{:.1}, {:.1}]",
            100.0 * self.value,
            100.0 * self.low,
            100.0 * self.high
        )
    }
}

/// What one method achieved over the scenes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodRow {
    /// Method.
    pub method: AvoidMethod,
    /// Scenes run.
    pub scenes: usize,
    /// Safe: ran to the end, no contact, no joint past its barrier, the margin kept, never
    /// saturated.
    pub safe: Share,
    /// No contact.
    pub collision_free: Share,
    /// Closest approach ≥ d_safe − 1 mm.
    pub kept_margin: Share,
    /// No joint past its barrier.
    pub joints_within: Share,
    /// The plant never clipped a command.
    pub unsaturated: Share,
    /// No contact and never saturated (the filter's target).
    pub collision_free_unsaturated: Share,
    /// ‖q̃(t_end)‖ < 1e-2 rad.
    pub converged: Share,
    /// No contact, never saturated, and converged.
    pub all_three: Share,
    /// Median closest approach (m).
    pub median_clearance: Option<f64>,
    /// Worst closest approach (m).
    pub worst_clearance: Option<f64>,
    /// Median settle time of the runs that settled (s).
    pub median_settle: Option<f64>,
    /// Median `∫‖u‖²`.
    pub median_effort: Option<f64>,
    /// Median peak torque (N·m).
    pub median_peak_torque: Option<f64>,
    /// Median and largest base drift in position (m).
    pub median_base_drift: Option<f64>,
    /// Largest.
    pub max_base_drift: Option<f64>,
    /// Median and largest base drift in attitude (rad).
    pub median_attitude_drift: Option<f64>,
    /// Largest.
    pub max_attitude_drift: Option<f64>,
    /// Median wall time per run (s).
    pub median_wall_time_s: f64,
}

/// The median of the values (none when there are none).
fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

/// The table rows from the runs: one per method that ran, in table order.
pub fn aggregate(runs: &[CompareRun]) -> Vec<MethodRow> {
    AvoidMethod::ALL
        .iter()
        .filter_map(|&method| {
            let r: Vec<&CompareRun> = runs.iter().filter(|r| r.method == method).collect();
            if r.is_empty() {
                return None;
            }
            let share = |f: &dyn Fn(&CompareRun) -> bool| {
                Share::wilson(r.iter().filter(|x| f(x)).count(), r.len())
            };
            let col = |f: &dyn Fn(&CompareRun) -> Option<f64>| -> Vec<f64> {
                r.iter().filter_map(|x| f(x)).collect()
            };
            let max = |v: Vec<f64>| v.into_iter().reduce(f64::max);
            Some(MethodRow {
                method,
                scenes: r.len(),
                safe: share(&|x| x.safe),
                collision_free: share(&|x| x.collision_free),
                kept_margin: share(&|x| x.kept_margin),
                joints_within: share(&|x| x.joints_within),
                unsaturated: share(&|x| !x.saturated),
                collision_free_unsaturated: share(&|x| x.collision_free && !x.saturated),
                converged: share(&|x| x.converged),
                all_three: share(&|x| x.collision_free && !x.saturated && x.converged),
                median_clearance: median(col(&|x| x.min_clearance)),
                worst_clearance: col(&|x| x.min_clearance).into_iter().reduce(f64::min),
                median_settle: median(col(&|x| x.settle_time)),
                median_effort: median(col(&|x| x.effort)),
                median_peak_torque: median(col(&|x| x.peak_torque)),
                median_base_drift: median(col(&|x| x.base_drift)),
                max_base_drift: max(col(&|x| x.base_drift)),
                median_attitude_drift: median(col(&|x| x.base_attitude_drift)),
                max_attitude_drift: max(col(&|x| x.base_attitude_drift)),
                median_wall_time_s: median(col(&|x| Some(x.wall_time_s))).unwrap_or(0.0),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Newcombe (1998), "Two-sided confidence intervals for the single proportion", Stat. Med.
    /// 17, Table II, method 3 (the score interval without continuity correction).
    #[test]
    fn wilson_intervals_match_newcombes_table() {
        for (k, n, lo, hi) in [
            (81, 263, 0.2553, 0.3662),
            (15, 148, 0.0624, 0.1605),
            (0, 20, 0.0, 0.1611),
            (1, 29, 0.0061, 0.1718),
        ] {
            let s = Share::wilson(k, n);
            assert!(
                (s.low - lo).abs() < 6e-5 && (s.high - hi).abs() < 6e-5,
                "{k}/{n}: [{}, {}]",
                s.low,
                s.high
            );
        }
        let all = Share::wilson(20, 20);
        assert!(all.high == 1.0 && (all.low - (1.0 - 0.1611)).abs() < 6e-5);
        assert_eq!(Share::wilson(1, 2).percent(), "50.0 % [9.5, 90.5]");
    }
}

/// Two methods on the same scenes: how many scenes each keeps safe that the other does not
/// (the discordant pairs of McNemar's test), and the scenes both ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Paired {
    /// The first method.
    pub a: AvoidMethod,
    /// The second method.
    pub b: AvoidMethod,
    /// Scenes both methods ran.
    pub scenes: usize,
    /// Safe with `a`, not with `b`.
    pub only_a: usize,
    /// Safe with `b`, not with `a`.
    pub only_b: usize,
    /// Safe with both.
    pub both: usize,
}

impl Paired {
    /// The exact two-sided p-value of McNemar's test on the discordant scenes: under the null
    /// hypothesis each of the `only_a + only_b` scenes goes either way with probability 1/2, and
    /// the p-value is twice the binomial tail of the smaller count (at most 1).
    pub fn p_value(&self) -> f64 {
        let n = self.only_a + self.only_b;
        if n == 0 {
            return 1.0;
        }
        let k = self.only_a.min(self.only_b);
        // Σ_{i ≤ k} C(n, i) / 2ⁿ, by the ratio of consecutive terms (no factorials).
        let mut term = 0.5f64.powi(n as i32);
        let mut tail = term;
        for i in 0..k {
            term *= (n - i) as f64 / (i + 1) as f64;
            tail += term;
        }
        (2.0 * tail).min(1.0)
    }
}

/// The paired comparison of `a` and `b` on the scenes both ran.
///
/// ```
/// use aiauv_study::compare::{AvoidMethod, paired};
/// let p = paired(&[], AvoidMethod::Robust, AvoidMethod::Filter);
/// assert_eq!((p.scenes, p.only_a, p.only_b), (0, 0, 0));
/// assert_eq!(p.p_value(), 1.0);
/// ```
pub fn paired(runs: &[CompareRun], a: AvoidMethod, b: AvoidMethod) -> Paired {
    use std::collections::BTreeMap;
    let mut by_scene: BTreeMap<u64, [Option<bool>; 2]> = BTreeMap::new();
    for r in runs {
        let slot = if r.method == a {
            0
        } else if r.method == b {
            1
        } else {
            continue;
        };
        by_scene.entry(r.scene).or_default()[slot] = Some(r.safe);
    }
    let mut p = Paired {
        a,
        b,
        scenes: 0,
        only_a: 0,
        only_b: 0,
        both: 0,
    };
    for v in by_scene.values() {
        if let [Some(x), Some(y)] = *v {
            p.scenes += 1;
            match (x, y) {
                (true, true) => p.both += 1,
                (true, false) => p.only_a += 1,
                (false, true) => p.only_b += 1,
                (false, false) => {}
            }
        }
    }
    p
}

/// The pairs a comparison reports: each robust method against the filter it makes robust (the
/// observer against the worst case alone), the
/// filter against the paper's weights, the thrusters against the joints alone.
pub const PAIRS: [(AvoidMethod, AvoidMethod); 5] = [
    (AvoidMethod::RobustThrusters, AvoidMethod::FilterThrusters),
    (
        AvoidMethod::RobustObserverThrusters,
        AvoidMethod::RobustThrusters,
    ),
    (AvoidMethod::Robust, AvoidMethod::FilterBaseline),
    (AvoidMethod::RobustThrusters, AvoidMethod::Robust),
    (AvoidMethod::Filter, AvoidMethod::Paper),
];
