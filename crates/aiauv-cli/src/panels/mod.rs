//! The one catalogue of a run's panels: what each panel of `figures/case.png` and of the HTML
//! report shows (curves, reference lines, notes), built once from the trajectory's layout.
//! [`crate::figures`] renders it to PNG and SVG (adding the zoomed copies), and
//! [`crate::report`] decimates it into the page's data.

mod catalogue;
mod zoom;

pub use catalogue::catalogue;
pub use zoom::{clearance_zoom, transient_zoom};

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// One value per sample.
    pub values: Vec<f64>,
    /// Dashed (drawn over a solid curve it may coincide with).
    pub dashed: bool,
    /// Colour index into the palette.
    pub colour: usize,
}

/// A horizontal reference line.
#[derive(Debug, Clone)]
pub struct RefLine {
    /// Value on the panel's axis (before any transform).
    pub value: f64,
    /// Label drawn on the line.
    pub label: String,
}

/// One panel: a set of curves against time.
#[derive(Debug, Clone)]
pub struct Panel {
    /// What the panel is (`errors`, `clearance`, …): the report's element id and sort key.
    pub id: &'static str,
    /// Panel title (wrapped when long).
    pub title: String,
    /// Y-axis label, with its unit.
    pub ylabel: String,
    /// The curves.
    pub series: Vec<Curve>,
    /// Symmetric log axis `sign(v) log10(1 + |v| / SYMLOG_SCALE)` (values spanning many decades
    /// of both signs, where small excursions across zero matter); ticks are labelled with the
    /// values.
    pub symlog: bool,
    /// Reference lines.
    pub refs: Vec<RefLine>,
    /// Time window (the whole run when `None`).
    pub window: Option<(f64, f64)>,
    /// A line under the title (what is dashed, what coincides).
    pub note: Option<String>,
    /// A fixed y range (a zoomed band: curves are cut at its edges).
    pub ylim: Option<(f64, f64)>,
    /// A point to mark, with its label (the closest approach).
    pub marker: Option<(f64, f64, String)>,
    /// Whether a static figure adds a copy zoomed on what follows an initial spike (inputs and
    /// torques, whose t ≈ 0 spike would flatten the rest).
    pub zoom_after_transient: bool,
}

impl Panel {
    /// A panel of `series` with no reference line, note or zoom.
    pub fn new(
        id: &'static str,
        title: impl Into<String>,
        ylabel: impl Into<String>,
        series: Vec<Curve>,
    ) -> Self {
        Self {
            id,
            title: title.into(),
            ylabel: ylabel.into(),
            series,
            symlog: false,
            refs: Vec::new(),
            window: None,
            note: None,
            ylim: None,
            marker: None,
            zoom_after_transient: false,
        }
    }
}

/// What the panels mark beside the curves.
#[derive(Debug, Clone, Default)]
pub struct Marks {
    /// The clearance the run must keep (m), and what asks for it.
    pub clearance: Option<(f64, String)>,
    /// Physical joint limits (rad).
    pub physical_limit: Vec<f64>,
    /// Joint torque limits (N·m).
    pub torque_limit: Option<Vec<f64>>,
    /// Each thruster's largest force (N).
    pub max_force: Vec<f64>,
    /// When and what the run hit.
    pub contact: Option<(f64, String)>,
    /// The tip task's tolerance (m), with a tip task.
    pub tip_tolerance: Option<f64>,
}

/// Linear scale of the symmetric log axis.
pub const SYMLOG_SCALE: f64 = 1e-6;

/// The symmetric log transform of the HJI panel.
pub fn symlog(v: f64) -> f64 {
    v.signum() * (1.0 + v.abs() / SYMLOG_SCALE).log10()
}

fn curve(label: String, values: Vec<f64>, colour: usize) -> Curve {
    Curve {
        label,
        values,
        dashed: false,
        colour,
    }
}

fn dashed(c: Curve) -> Curve {
    Curve { dashed: true, ..c }
}

/// The value every limit has, if they are all the same.
fn same_value(limits: &[f64]) -> Option<f64> {
    let first = *limits.first()?;
    limits
        .iter()
        .all(|l| (l - first).abs() < 1e-12)
        .then_some(first)
}

fn plus_minus(v: f64, what: &str) -> Vec<RefLine> {
    vec![
        RefLine {
            value: v,
            label: format!("+{what}"),
        },
        RefLine {
            value: -v,
            label: format!("−{what}"),
        },
    ]
}

fn zero() -> RefLine {
    RefLine {
        value: 0.0,
        label: String::new(),
    }
}

/// Largest distance between `a` and `b` on the symmetric log axis (decades; NaN-free samples).
fn relative_gap_symlog(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (symlog(*x) - symlog(*y)).abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::zoom::after_transient;
    use super::*;

    #[test]
    fn finds_the_transient() {
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.01).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| -16.0 * (-20.0 * t).exp() + 0.3 * (t * 2.0).sin())
            .collect();
        let c = vec![curve(String::new(), v, 0)];
        let tz = after_transient(&t, &c).expect("a spike");
        assert!(tz > 0.0 && tz < 0.5, "{tz}");
        let calm = vec![curve(String::new(), t.iter().map(|t| t.sin()).collect(), 0)];
        assert!(after_transient(&t, &calm).is_none());
    }

    #[test]
    fn every_panel_of_a_filtered_run_is_there_once() {
        let mut s = aiauv_sim::Scenario::builtin("obstacle-pipe-filter").expect("a built-in");
        s.simulation.t_end = 0.2;
        let out = aiauv_sim::run(&s).expect("runs");
        let p = catalogue(&out.trajectory, &s.goal.q_desired, &Marks::default());
        let ids: Vec<&str> = p.iter().map(|p| p.id).collect();
        for want in [
            "errors",
            "angles",
            "u",
            "tau",
            "attitude",
            "clearance",
            "hji",
            "filter",
            "filter_rows",
        ] {
            assert_eq!(ids.iter().filter(|i| **i == want).count(), 1, "{ids:?}");
        }
        let n_samples = out.trajectory.len();
        assert!(
            p.iter()
                .all(|p| p.series.iter().all(|c| c.values.len() == n_samples)),
            "every curve has one value per sample"
        );
    }
}
