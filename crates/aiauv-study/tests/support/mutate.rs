//! Mutations of TOML trees (the built-in scenarios, the study files), as proptest strategies:
//! shared by the property tests (`tests/fuzz_scenarios.rs`, `tests/fuzz_studies.rs`) and the
//! long-session driver (`examples/fuzz_scenarios.rs`).

use proptest::prelude::*;
use proptest::sample::Index;
use toml::Value;

/// One edit of a scenario's TOML tree.
#[derive(Debug, Clone)]
pub enum Edit {
    Delete,
    Number(f64),
    Integer(i64),
    Text(&'static str),
    Bool,
    EmptyArray,
    EmptyTable,
    Truncate,
    Extend(usize),
    /// The array repeated to 10 000 entries.
    Huge,
    /// A copy of the first obstacle (same name) appended.
    DuplicateObstacle,
}

pub fn edit() -> impl Strategy<Value = Edit> {
    let numbers = prop::sample::select(vec![
        0.0,
        -0.0,
        -1.0,
        1.0,
        0.5,
        1e-300,
        5e-324,
        1e300,
        -1e300,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e9,
        std::f64::consts::FRAC_PI_2,
    ]);
    prop_oneof![
        3 => Just(Edit::Delete),
        4 => numbers.prop_map(Edit::Number),
        1 => prop::sample::select(vec![0i64, -1, 1, i64::MAX, i64::MIN, 1 << 40]).prop_map(Edit::Integer),
        1 => prop::sample::select(vec!["", "x", "sphere", "aiauv", "nan"]).prop_map(Edit::Text),
        1 => Just(Edit::Bool),
        1 => Just(Edit::EmptyArray),
        1 => Just(Edit::EmptyTable),
        2 => Just(Edit::Truncate),
        2 => (1usize..40).prop_map(Edit::Extend),
        1 => Just(Edit::Huge),
        1 => Just(Edit::DuplicateObstacle),
    ]
}

/// Paths of every value of the tree (tables and arrays included), as key/index steps.
fn paths(v: &Value, at: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                at.push(Step::Key(k.clone()));
                out.push(at.clone());
                paths(x, at, out);
                at.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                at.push(Step::Index(i));
                out.push(at.clone());
                paths(x, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match (s, cur) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn apply(root: &mut Value, path: &[Step], e: &Edit) {
    if let Edit::DuplicateObstacle = e {
        if let Some(Value::Array(a)) = root.get_mut("obstacles")
            && let Some(first) = a.first().cloned()
        {
            a.push(first);
        }
        return;
    }
    if let Edit::Delete = e {
        let Some((last, parent)) = path.split_last() else {
            return;
        };
        match (get_mut(root, parent), last) {
            (Some(Value::Table(t)), Step::Key(k)) => {
                t.remove(k);
            }
            (Some(Value::Array(a)), Step::Index(i)) if *i < a.len() => {
                a.remove(*i);
            }
            _ => {}
        }
        return;
    }
    let Some(v) = get_mut(root, path) else { return };
    match e {
        Edit::Number(x) => *v = Value::Float(*x),
        Edit::Integer(x) => *v = Value::Integer(*x),
        Edit::Text(s) => *v = Value::String((*s).into()),
        Edit::Bool => *v = Value::Boolean(true),
        Edit::EmptyArray => *v = Value::Array(Vec::new()),
        Edit::EmptyTable => *v = Value::Table(Default::default()),
        Edit::Truncate => {
            if let Value::Array(a) = v {
                a.truncate(a.len() / 2);
            }
        }
        Edit::Extend(k) => {
            if let Value::Array(a) = v
                && let Some(x) = a.last().cloned()
            {
                a.extend(std::iter::repeat_n(x, *k));
            }
        }
        Edit::Huge => {
            if let Value::Array(a) = v
                && let Some(x) = a.last().cloned()
            {
                a.resize(10_000, x);
            }
        }
        Edit::Delete | Edit::DuplicateObstacle => {}
    }
}

pub fn mutated(builtin: usize, edits: &[(Index, Edit)]) -> Option<String> {
    let (_, make) = aiauv_sim::BUILTINS[builtin % aiauv_sim::BUILTINS.len()];
    mutated_text(&make().to_toml(), edits)
}

/// Any TOML text (a scenario, a study file) with `edits` applied to its tree.
pub fn mutated_text(text: &str, edits: &[(Index, Edit)]) -> Option<String> {
    let mut root: Value = toml::from_str(text).ok()?;
    for (target, e) in edits {
        let mut all = Vec::new();
        paths(&root, &mut Vec::new(), &mut all);
        if all.is_empty() {
            break;
        }
        let path = all[target.index(all.len())].clone();
        apply(&mut root, &path, e);
    }
    toml::to_string(&root).ok()
}

/// A built-in (by index) and up to three edits of it.
pub fn scenario_edits(
    builtins: impl Strategy<Value = usize>,
) -> impl Strategy<Value = (usize, Vec<(Index, Edit)>)> {
    (
        builtins,
        prop::collection::vec((any::<Index>(), edit()), 1..4),
    )
}

/// The edits of [`edit`], and field paths and distribution names put where a study has text
/// (a `path`, a `base`, a choice), so that paths into every kind of field are tried.
pub fn study_edit() -> impl Strategy<Value = Edit> {
    let texts = prop::sample::select(vec![
        "goal.q_desired[3]",
        "goal.q_desired[99]",
        "goal.q_desired",
        "vehicle.link_lengths[0]",
        "vehicle.hydro.cdc",
        "obstacles[0].shape.radius",
        "weights.beta_c[2]",
        "filter.clearance",
        "simulation.max_steps",
        "simulation",
        "plant.inertia_estimate.x",
        "name",
        "obstacle-pipe",
        "capsule",
        "paper-case1",
    ]);
    prop_oneof![4 => edit(), 1 => texts.prop_map(Edit::Text)]
}
