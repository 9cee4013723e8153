//! The table of a sweep: a column layout fixed by the study, one row per run.

use super::study::{Sample, Study};
use aiauv_sim::outcome::{RunStatus, StopKind};
use aiauv_sim::{RunError, RunOutput, SimError};
use serde::{Deserialize, Serialize};
use toml::Value;

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Unsigned integer, never missing.
    U64,
    /// Number, may be missing.
    F64,
    /// Boolean, may be missing.
    Bool,
    /// Text, may be missing.
    Text,
}

/// One column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Header.
    pub name: String,
    /// Type.
    pub kind: Kind,
}

/// One value. Numbers are kept as their bits in a journal (exact round trip).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Cell {
    /// An unsigned integer.
    U(u64),
    /// A number, or missing.
    F(#[serde(with = "bits")] Option<f64>),
    /// A boolean, or missing.
    B(Option<bool>),
    /// A text, or missing.
    T(Option<String>),
}

mod bits {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        v.map(f64::to_bits).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<u64>::deserialize(d)?.map(f64::from_bits))
    }
}

impl Cell {
    /// The number in a `U` or `F` cell.
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::U(u) => Some(*u as f64),
            Cell::F(f) => *f,
            _ => None,
        }
    }
    /// The boolean of a `B` cell.
    pub fn flag(&self) -> Option<bool> {
        match self {
            Cell::B(b) => *b,
            _ => None,
        }
    }
    /// The text of a `T` cell.
    pub fn text(&self) -> Option<&str> {
        match self {
            Cell::T(t) => t.as_deref(),
            _ => None,
        }
    }
}

/// One run: a cell per column of the layout.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row(pub Vec<Cell>);

impl Row {
    /// The run index (column 0).
    pub fn run(&self) -> u64 {
        match self.0[0] {
            Cell::U(r) => r,
            _ => unreachable!("column 0 is the run index"),
        }
    }

    /// Every cell but the wall time: the part of a row that does not depend on the machine.
    pub fn identity(&self) -> &[Cell] {
        &self.0[..self.0.len() - 1]
    }
}

/// The outcome columns after the parameters, in order (all but the last two numeric ones are
/// listed in [`OUTCOMES`]).
const OUTCOME_COLUMNS: [(&str, Kind); 24] = [
    ("status", Kind::Text),
    ("stop", Kind::Text),
    ("reason", Kind::Text),
    ("t_final", Kind::F64),
    ("final_error", Kind::F64),
    ("converged", Kind::Bool),
    ("settle_time_1e-2", Kind::F64),
    ("settle_time_1e-3", Kind::F64),
    ("min_clearance", Kind::F64),
    ("min_clearance_pair", Kind::Text),
    ("min_obstacle_clearance", Kind::F64),
    ("collision_free", Kind::Bool),
    ("hji_held", Kind::Bool),
    ("hji_printed_held", Kind::Bool),
    ("hji1_min", Kind::F64),
    ("hji2_max", Kind::F64),
    ("physical_limits_respected", Kind::Bool),
    ("max_abs_q", Kind::F64),
    ("effort", Kind::F64),
    ("peak_torque", Kind::F64),
    ("l2_gain", Kind::F64),
    ("xi_search_distance", Kind::F64),
    ("steps", Kind::U64),
    ("wall_time_s", Kind::F64),
];

/// The numeric outcomes a report can plot against the parameters.
pub const OUTCOMES: [&str; 13] = [
    "t_final",
    "final_error",
    "settle_time_1e-2",
    "settle_time_1e-3",
    "min_clearance",
    "min_obstacle_clearance",
    "hji1_min",
    "hji2_max",
    "max_abs_q",
    "effort",
    "peak_torque",
    "l2_gain",
    "xi_search_distance",
];

/// Index of an outcome column by its name in [`OUTCOME_COLUMNS`] (a constant table, so a
/// misspelt name fails every test).
const fn outcome(name: &str) -> usize {
    let mut k = 0;
    while k < OUTCOME_COLUMNS.len() {
        if eq(OUTCOME_COLUMNS[k].0.as_bytes(), name.as_bytes()) {
            return k;
        }
        k += 1;
    }
    panic!("not an outcome column")
}

const fn eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Offsets of the outcome columns within the outcome block.
pub mod at {
    use super::outcome;
    /// `status`.
    pub const STATUS: usize = outcome("status");
    /// `stop`.
    pub const STOP: usize = outcome("stop");
    /// `reason`.
    pub const REASON: usize = outcome("reason");
    /// `converged`.
    pub const CONVERGED: usize = outcome("converged");
    /// `settle_time_1e-2`.
    pub const SETTLE: usize = outcome("settle_time_1e-2");
    /// `min_clearance`.
    pub const MIN_CLEARANCE: usize = outcome("min_clearance");
    /// `min_obstacle_clearance`.
    pub const MIN_OBSTACLE: usize = outcome("min_obstacle_clearance");
    /// `collision_free`.
    pub const COLLISION_FREE: usize = outcome("collision_free");
    /// `hji_held`.
    pub const HJI: usize = outcome("hji_held");
    /// `wall_time_s`.
    pub const WALL: usize = outcome("wall_time_s");
}

/// The columns of a study's table: `run`, `cell`, `replicate`, one per parameter (numeric or
/// text), `scene_obstacles` with `[scenes]`, then the outcomes, `wall_time_s` last.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Every column.
    pub columns: Vec<Column>,
    /// The first parameter column.
    pub params: usize,
    /// Parameters.
    pub n_params: usize,
    /// `scene_obstacles`, with `[scenes]`.
    pub scene: Option<usize>,
    /// The first outcome column (`status`).
    pub outcomes: usize,
}

impl Layout {
    /// The layout of `study`.
    pub fn of(study: &Study) -> Self {
        let col = |name: &str, kind| Column {
            name: name.into(),
            kind,
        };
        let mut columns = vec![
            col("run", Kind::U64),
            col("cell", Kind::U64),
            col("replicate", Kind::U64),
        ];
        let params = columns.len();
        for p in &study.params {
            let kind = if p.dist.numeric() {
                Kind::F64
            } else {
                Kind::Text
            };
            columns.push(col(&p.path.to_string(), kind));
        }
        let scene = study.spec.scenes.as_ref().map(|_| {
            columns.push(col("scene_obstacles", Kind::Text));
            columns.len() - 1
        });
        let outcomes = columns.len();
        columns.extend(OUTCOME_COLUMNS.iter().map(|(n, k)| col(n, *k)));
        Self {
            columns,
            params,
            n_params: study.params.len(),
            scene,
            outcomes,
        }
    }

    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// Index of an outcome column (an offset of [`at`]).
    pub fn outcome(&self, offset: usize) -> usize {
        self.outcomes + offset
    }
}

fn param_cell(v: &Value, numeric: bool) -> Cell {
    match v {
        Value::Float(f) if numeric => Cell::F(Some(*f)),
        Value::Integer(i) if numeric => Cell::F(Some(*i as f64)),
        Value::String(s) => Cell::T(Some(s.clone())),
        other => Cell::T(Some(other.to_string())),
    }
}

/// The outcome cells of a run that produced nothing: its status and reason, the rest missing.
fn failed_outcomes(cells: &mut Vec<Cell>, status: RunStatus, reason: &str, wall: f64) {
    for (k, (_, kind)) in OUTCOME_COLUMNS.iter().enumerate() {
        cells.push(match (k, kind) {
            (at::STATUS, _) => Cell::T(Some(status.as_str().into())),
            (at::REASON, _) => Cell::T(Some(reason.into())),
            (at::WALL, _) => Cell::F(Some(wall)),
            (_, Kind::U64) => Cell::U(0),
            (_, Kind::F64) => Cell::F(None),
            (_, Kind::Bool) => Cell::B(None),
            (_, Kind::Text) => Cell::T(None),
        });
    }
}

/// The leading cells of a run: its index, cell, replicate, values, scene.
fn sample_cells(layout: &Layout, sample: &Sample) -> Vec<Cell> {
    let mut cells = vec![
        Cell::U(sample.run),
        Cell::U(sample.cell),
        Cell::U(sample.replicate),
    ];
    for (k, v) in sample.values.iter().enumerate() {
        cells.push(param_cell(
            v,
            layout.columns[layout.params + k].kind == Kind::F64,
        ));
    }
    if layout.scene.is_some() {
        let names: Vec<&str> = sample
            .scenario
            .obstacles
            .iter()
            .map(|o| o.name.as_str())
            .collect();
        cells.push(Cell::T(Some(names.join(" "))));
    }
    cells
}

/// The row of a run that ended without a result (a panic in the simulator): `status` and
/// `reason` say why.
pub fn failed_row(
    layout: &Layout,
    sample: &Sample,
    status: RunStatus,
    reason: &str,
    wall: f64,
) -> Row {
    let mut cells = sample_cells(layout, sample);
    failed_outcomes(&mut cells, status, reason, wall);
    Row(cells)
}

/// The row of one run: the sample's values and what the run gave (or why it gave nothing).
pub fn row(
    layout: &Layout,
    sample: &Sample,
    result: &Result<RunOutput, RunError>,
    wall: f64,
) -> Row {
    let mut cells = sample_cells(layout, sample);
    let text = |s: &str| Cell::T(Some(s.to_string()));
    let f = |v: f64| Cell::F(Some(v));
    let b = |v: bool| Cell::B(Some(v));
    match result {
        Err(e) => {
            let status = match e {
                RunError::Search(_) => RunStatus::SearchFailed,
                _ => RunStatus::Invalid,
            };
            failed_outcomes(&mut cells, status, &e.to_string(), wall);
        }
        Ok(out) => {
            let s = &out.summary;
            let obstacle = s
                .obstacles
                .values()
                .map(|o| o.min_clearance)
                .reduce(f64::min);
            let contact = out.failure.as_ref().map(SimError::kind) == Some(StopKind::Contact);
            let completed = out.failure.is_none();
            cells.extend([
                text(if completed {
                    RunStatus::Completed.as_str()
                } else {
                    RunStatus::Stopped.as_str()
                }),
                Cell::T(out.failure.as_ref().map(|f| f.kind().as_str().to_string())),
                Cell::T(out.failure.as_ref().map(|f| f.to_string())),
                f(s.t_final),
                f(s.final_error_norm),
                b(completed && s.final_error_norm < 1e-2),
                Cell::F(s.settle_time_1e_2),
                Cell::F(s.settle_time_1e_3),
                f(s.min_clearance),
                text(&s.min_clearance_pair),
                Cell::F(obstacle),
                b(!contact && s.min_clearance > 0.0 && obstacle.is_none_or(|o| o > 0.0)),
                b(s.hji_held),
                b(s.hji_printed_held),
                f(s.hji1_min),
                f(s.hji2_max),
                b(s.physical_limits_respected),
                f(s.max_abs_q),
                f(s.control_effort),
                Cell::F(s.max_abs_tau),
                f(s.l2_gain_estimate),
                f(s.xi_search_distance),
                Cell::U(s.solver.stats.accepted as u64),
                f(wall),
            ]);
        }
    }
    Row(cells)
}
