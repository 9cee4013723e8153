//! The aggregate of a sweep: how often each outcome held, quantiles of the measures, and for
//! every swept parameter where along it convergence and the HJI certificate hold.

use super::dist::Dist;
use super::row::{Cell, Kind, Layout, OUTCOMES, Row, at};
use super::study::Study;
use super::table::number;
use aiauv_sim::outcome::RunStatus;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Order statistics of one measure over the runs that have it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Quantiles {
    /// Runs with a finite value.
    pub n: usize,
    /// Smallest.
    pub min: f64,
    /// 5 %.
    pub p05: f64,
    /// 25 %.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75 %.
    pub p75: f64,
    /// 95 %.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

/// Shares (0..1) of the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rates {
    /// Reached the final time.
    pub completed: f64,
    /// Completed with `‖q̃(t_end)‖ < 1e-2` rad.
    pub converged: f64,
    /// Both derived HJI inequalities at every sample.
    pub hji_held: f64,
    /// No contact, every clearance positive.
    pub collision_free: f64,
    /// Converged, HJI held and collision-free.
    pub all_three: f64,
    /// The ξ(0) search found no admissible point.
    pub search_failed: f64,
}

/// A stretch of a numeric parameter (runs sorted by it) over which an outcome is the same.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stretch {
    /// Smallest value of the stretch.
    pub from: f64,
    /// Largest.
    pub to: f64,
    /// Whether the outcome held.
    pub held: bool,
    /// Runs in it.
    pub runs: usize,
}

/// The outcomes at one value of a choice or grid parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AtValue {
    /// The value.
    pub value: String,
    /// Runs.
    pub runs: usize,
    /// Shares of the runs.
    pub rates: Rates,
    /// Median settle time (1e-2) of the runs that settled.
    pub median_settle: Option<f64>,
}

/// What one swept parameter did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamReport {
    /// Path.
    pub path: String,
    /// Converged, along the parameter (numeric parameters).
    pub converged: Vec<Stretch>,
    /// HJI held, along the parameter (numeric parameters).
    pub hji_held: Vec<Stretch>,
    /// Per value (choice and grid parameters).
    pub values: Vec<AtValue>,
}

/// The aggregate of a sweep (`aggregate.json`). Nothing in it depends on the machine: wall
/// times are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Aggregate {
    /// Study name.
    pub study: String,
    /// What it asks.
    pub description: String,
    /// Study hash.
    pub study_hash: String,
    /// Runs.
    pub runs: usize,
    /// Runs per status.
    pub status: BTreeMap<String, usize>,
    /// Runs per stop reason.
    pub stops: BTreeMap<String, usize>,
    /// Shares.
    pub rates: Rates,
    /// Quantiles of every numeric outcome.
    pub quantiles: BTreeMap<String, Quantiles>,
    /// Per swept parameter.
    pub params: Vec<ParamReport>,
    /// The outcome the report plots against every parameter (`[report] outcome`).
    pub report_outcome: String,
}

/// Linear interpolation between order statistics (`p` in 0..1) of a sorted slice.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 < sorted.len() {
        sorted[i] + f * (sorted[i + 1] - sorted[i])
    } else {
        sorted[i]
    }
}

/// The quantiles of the finite values.
pub fn quantiles(values: impl Iterator<Item = f64>) -> Option<Quantiles> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(Quantiles {
        n: v.len(),
        min: v[0],
        p05: quantile(&v, 0.05),
        p25: quantile(&v, 0.25),
        p50: quantile(&v, 0.5),
        p75: quantile(&v, 0.75),
        p95: quantile(&v, 0.95),
        max: v[v.len() - 1],
    })
}

fn rates(layout: &Layout, rows: &[&Row]) -> Rates {
    let n = rows.len().max(1) as f64;
    let flag = |r: &Row, off: usize| r.0[layout.outcome(off)].flag() == Some(true);
    let share = |f: &dyn Fn(&Row) -> bool| rows.iter().filter(|r| f(r)).count() as f64 / n;
    let status = |r: &Row, s: RunStatus| r.0[layout.outcome(at::STATUS)].text() == Some(s.as_str());
    Rates {
        completed: share(&|r| status(r, RunStatus::Completed)),
        converged: share(&|r| flag(r, at::CONVERGED)),
        hji_held: share(&|r| flag(r, at::HJI)),
        collision_free: share(&|r| flag(r, at::COLLISION_FREE)),
        all_three: share(&|r| {
            flag(r, at::CONVERGED) && flag(r, at::HJI) && flag(r, at::COLLISION_FREE)
        }),
        search_failed: share(&|r| status(r, RunStatus::SearchFailed)),
    }
}

/// Runs sorted by `value`, grouped into stretches where `held` is the same.
fn stretches(mut points: Vec<(f64, bool)>) -> Vec<Stretch> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<Stretch> = Vec::new();
    for (v, h) in points {
        match out.last_mut() {
            Some(s) if s.held == h => {
                s.to = v;
                s.runs += 1;
            }
            _ => out.push(Stretch {
                from: v,
                to: v,
                held: h,
                runs: 1,
            }),
        }
    }
    out
}

fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    (!v.is_empty()).then(|| quantile(v, 0.5))
}

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::F(Some(f)) => number(*f),
        Cell::T(Some(t)) => t.clone(),
        Cell::U(u) => u.to_string(),
        _ => String::new(),
    }
}

fn param_report(study: &Study, layout: &Layout, rows: &[Row], k: usize) -> ParamReport {
    let j = layout.params + k;
    let p = &study.params[k];
    let flag = |r: &Row, off: usize| r.0[layout.outcome(off)].flag() == Some(true);
    // Stretches along a drawn numeric parameter; a grid's values have their own table.
    let numeric = layout.columns[j].kind == Kind::F64 && !matches!(p.dist, Dist::Grid(_));
    let along = |off: usize| {
        if !numeric {
            return Vec::new();
        }
        stretches(
            rows.iter()
                .filter_map(|r| r.0[j].number().map(|v| (v, flag(r, off))))
                .collect(),
        )
    };
    let values = match &p.dist {
        Dist::Choice(_) | Dist::Grid(_) => {
            let mut groups: Vec<(String, Vec<&Row>)> = Vec::new();
            for r in rows {
                let v = cell_text(&r.0[j]);
                match groups.iter_mut().find(|(g, _)| *g == v) {
                    Some((_, rs)) => rs.push(r),
                    None => groups.push((v, vec![r])),
                }
            }
            groups
                .into_iter()
                .map(|(value, rs)| AtValue {
                    value,
                    runs: rs.len(),
                    rates: rates(layout, &rs),
                    median_settle: median(
                        &mut rs
                            .iter()
                            .filter_map(|r| r.0[layout.outcome(at::SETTLE)].number())
                            .collect::<Vec<_>>(),
                    ),
                })
                .collect()
        }
        _ => Vec::new(),
    };
    ParamReport {
        path: p.path.to_string(),
        converged: along(at::CONVERGED),
        hji_held: along(at::HJI),
        values,
    }
}

/// The aggregate of `rows` (every run of `study`, in order).
pub fn aggregate(study: &Study, layout: &Layout, rows: &[Row]) -> Aggregate {
    let all: Vec<&Row> = rows.iter().collect();
    let mut status = BTreeMap::new();
    let mut stops = BTreeMap::new();
    for r in rows {
        if let Some(s) = r.0[layout.outcome(at::STATUS)].text() {
            *status.entry(s.to_string()).or_insert(0) += 1;
        }
        if let Some(s) = r.0[layout.outcome(at::STOP)].text() {
            *stops.entry(s.to_string()).or_insert(0) += 1;
        }
    }
    let quantiles = OUTCOMES
        .iter()
        .filter_map(|name| {
            let j = layout.index(name)?;
            let q = quantiles(rows.iter().filter_map(|r| r.0[j].number()))?;
            Some((name.to_string(), q))
        })
        .collect();
    Aggregate {
        study: study.spec.name.clone(),
        description: study.spec.description.clone(),
        study_hash: study.hash.clone(),
        runs: rows.len(),
        status,
        stops,
        rates: rates(layout, &all),
        quantiles,
        params: (0..study.params.len())
            .map(|k| param_report(study, layout, rows, k))
            .collect(),
        report_outcome: study.spec.report.outcome.clone(),
    }
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn g(x: f64) -> String {
    format!("{x:.4}")
}

fn stretch_text(s: &[Stretch]) -> String {
    s.iter()
        .map(|s| {
            let runs = if s.runs == 1 { "run" } else { "runs" };
            let verb = if s.held { "held" } else { "lost" };
            if s.from == s.to {
                format!("{verb} at {} ({} {runs})", g(s.from), s.runs)
            } else {
                format!("{verb} on [{}, {}] ({} {runs})", g(s.from), g(s.to), s.runs)
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

impl Aggregate {
    /// The aggregate as a Markdown report.
    pub fn markdown(&self) -> String {
        let mut s = format!("# Sweep {}: {} runs\n\n", self.study, self.runs);
        if !self.description.is_empty() {
            let _ = writeln!(s, "{}\n", self.description);
        }
        let _ = writeln!(s, "Study hash `{}`.\n", self.study_hash);
        let r = &self.rates;
        s.push_str("| completed | converged | HJI held | collision-free | all three | search failed |\n|---|---|---|---|---|---|\n");
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |\n",
            pct(r.completed),
            pct(r.converged),
            pct(r.hji_held),
            pct(r.collision_free),
            pct(r.all_three),
            pct(r.search_failed)
        );
        let counts = |m: &BTreeMap<String, usize>| {
            m.iter()
                .map(|(k, v)| format!("{k} {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(s, "Status: {}.", counts(&self.status));
        if !self.stops.is_empty() {
            let _ = writeln!(s, "Stops: {}.", counts(&self.stops));
        }
        s.push_str("\n| outcome | n | min | 5 % | 25 % | median | 75 % | 95 % | max |\n|---|---|---|---|---|---|---|---|---|\n");
        for (name, q) in &self.quantiles {
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} |",
                q.n,
                g(q.min),
                g(q.p05),
                g(q.p25),
                g(q.p50),
                g(q.p75),
                g(q.p95),
                g(q.max)
            );
        }
        for p in &self.params {
            let _ = writeln!(s, "\n## {}\n", p.path);
            if !p.converged.is_empty() {
                let _ = writeln!(s, "- converged: {}", stretch_text(&p.converged));
                let _ = writeln!(s, "- HJI certificate: {}", stretch_text(&p.hji_held));
            }
            if !p.values.is_empty() {
                s.push_str("\n| value | runs | converged | HJI held | collision-free | search failed | median settle (s) |\n|---|---|---|---|---|---|---|\n");
                for v in &p.values {
                    let _ = writeln!(
                        s,
                        "| {} | {} | {} | {} | {} | {} | {} |",
                        v.value,
                        v.runs,
                        pct(v.rates.converged),
                        pct(v.rates.hji_held),
                        pct(v.rates.collision_free),
                        pct(v.rates.search_failed),
                        v.median_settle.map_or("–".into(), g)
                    );
                }
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_and_skip_non_finite() {
        let q = quantiles([4.0, f64::NAN, 1.0, 3.0, 2.0, f64::INFINITY].into_iter()).unwrap();
        assert_eq!((q.n, q.min, q.p50, q.max), (4, 1.0, 2.5, 4.0));
        assert!((q.p25 - 1.75).abs() < 1e-12);
        assert!(quantiles(std::iter::empty()).is_none());
    }

    #[test]
    fn a_stretch_of_one_value_reads_as_a_point() {
        let s = stretches(vec![(0.1, true), (0.2, true), (0.3, false)]);
        assert_eq!(
            stretch_text(&s),
            "held on [0.1000, 0.2000] (2 runs); lost at 0.3000 (1 run)"
        );
    }

    #[test]
    fn stretches_group_runs_by_outcome_along_a_parameter() {
        let s = stretches(vec![(0.3, true), (0.1, false), (0.2, false), (0.5, true)]);
        assert_eq!(s.len(), 2);
        assert_eq!(
            (s[0].from, s[0].to, s[0].held, s[0].runs),
            (0.1, 0.2, false, 2)
        );
        assert_eq!((s[1].from, s[1].to, s[1].held), (0.3, 0.5, true));
    }
}
