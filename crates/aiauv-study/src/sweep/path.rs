//! Scenario fields addressed by path: `plant.inertia_estimate`, `goal.q_desired[3]`,
//! `obstacles[0].shape.radius`.
//!
//! A path is applied to the scenario's TOML tree (the same tree a scenario file is), so every
//! field a scenario file can hold can be swept, and the scenario's own reader (unknown keys
//! refused) decides what exists.

use std::fmt;
use toml::Value;

/// One step of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table key.
    Key(String),
    /// An array element (0-based).
    Index(usize),
}

/// A parsed path into a scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    text: String,
    segments: Vec<Segment>,
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

fn key_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '-'
}

impl FieldPath {
    /// Parses `key(.key | [index])*`.
    ///
    /// # Errors
    /// A message saying where the path is malformed.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut segments = Vec::new();
        let mut rest = text;
        let bad = |why: &str| {
            Err(format!(
                "{text:?} is not a field path ({why}); write e.g. plant.inertia_estimate or goal.q_desired[3]"
            ))
        };
        loop {
            let end = rest.find(|c: char| !key_char(c)).unwrap_or(rest.len());
            if end == 0 {
                return bad("a key is empty");
            }
            segments.push(Segment::Key(rest[..end].to_string()));
            rest = &rest[end..];
            while let Some(r) = rest.strip_prefix('[') {
                let Some(close) = r.find(']') else {
                    return bad("a '[' is not closed");
                };
                let Ok(i) = r[..close].parse::<usize>() else {
                    return bad("an index is not a non-negative integer");
                };
                segments.push(Segment::Index(i));
                rest = &r[close + 1..];
            }
            if rest.is_empty() {
                break;
            }
            match rest.strip_prefix('.') {
                Some(r) => rest = r,
                None => return bad("expected '.' or '[' after a key"),
            }
        }
        Ok(Self {
            text: text.to_string(),
            segments,
        })
    }

    /// Its steps, from the root (at least one; the first is a key).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The first key (`obstacles` for `obstacles[0].shape.radius`).
    pub fn root(&self) -> &str {
        match &self.segments[0] {
            Segment::Key(k) => k,
            Segment::Index(_) => unreachable!("a path starts with a key"),
        }
    }

    /// The value at this path in `tree`, if there is one.
    pub fn get<'a>(&self, tree: &'a Value) -> Option<&'a Value> {
        self.segments.iter().try_fold(tree, |v, s| match s {
            Segment::Key(k) => v.as_table()?.get(k),
            Segment::Index(i) => v.as_array()?.get(*i),
        })
    }

    /// Sets the value at this path in `tree` to `value`. Missing keys are created (an optional
    /// section such as `filter` comes into being; the scenario's reader then judges the keys). A
    /// number indexed as an array is first spread over `n_joints` elements (a per-joint scalar
    /// becomes one value per joint). Where the tree holds an integer, an integral number is
    /// stored as an integer.
    ///
    /// # Errors
    /// A message naming the path: an index out of range, an index into something that is not
    /// an array, a key into something that is not a table, a fraction into an integer field.
    pub fn set(&self, tree: &mut Value, value: Value, n_joints: usize) -> Result<(), String> {
        let mut at = tree;
        let mut walked = String::new();
        for (k, seg) in self.segments.iter().enumerate() {
            let last = k + 1 == self.segments.len();
            let next_is_index = matches!(self.segments.get(k + 1), Some(Segment::Index(_)));
            match seg {
                Segment::Key(key) => {
                    if !walked.is_empty() {
                        walked.push('.');
                    }
                    walked.push_str(key);
                    let Some(table) = at.as_table_mut() else {
                        return Err(format!(
                            "{}: {walked:?} is inside a value that is not a table",
                            self.text
                        ));
                    };
                    if !table.contains_key(key) {
                        let fresh = if last {
                            value.clone()
                        } else if next_is_index {
                            return Err(format!(
                                "{}: {walked} is not set in the base scenario, so it has no elements to index",
                                self.text
                            ));
                        } else {
                            Value::Table(toml::Table::new())
                        };
                        table.insert(key.clone(), fresh);
                    }
                    at = table.get_mut(key).expect("present");
                }
                Segment::Index(i) => {
                    if let Some(x) = as_number(at).filter(|_| n_joints > 0) {
                        *at = Value::Array(vec![x; n_joints]);
                    }
                    if !at.is_array() {
                        return Err(format!(
                            "{}: {walked} is not an array (it is {}), so [{i}] does not exist",
                            self.text,
                            kind(at)
                        ));
                    }
                    let array = at.as_array_mut().expect("an array");
                    let len = array.len();
                    let Some(el) = array.get_mut(*i) else {
                        return Err(format!(
                            "{}: index {i} is out of range: {walked} has {len} elements (0..={})",
                            self.text,
                            len.saturating_sub(1)
                        ));
                    };
                    walked.push_str(&format!("[{i}]"));
                    at = el;
                }
            }
            if last {
                *at = coerce(at, value, &self.text)?;
                return Ok(());
            }
        }
        unreachable!("a path has at least one segment")
    }
}

fn as_number(v: &Value) -> Option<Value> {
    matches!(v, Value::Float(_) | Value::Integer(_)).then(|| v.clone())
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// `new` in the type of `old` where numbers are concerned.
fn coerce(old: &Value, new: Value, path: &str) -> Result<Value, String> {
    match (old, new) {
        (Value::Integer(_), Value::Float(f)) => {
            if f.fract() == 0.0 && f.abs() < 9.0e15 {
                Ok(Value::Integer(f as i64))
            } else {
                Err(format!(
                    "{path} is an integer field, but {f} is not an integer; sweep it with choice or grid of integers"
                ))
            }
        }
        (Value::Float(_), Value::Integer(i)) => Ok(Value::Float(i as f64)),
        (_, v) => Ok(v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_and_refuse_malformed_text() {
        let p = FieldPath::parse("obstacles[0].shape.radius").unwrap();
        assert_eq!(
            p.segments,
            vec![
                Segment::Key("obstacles".into()),
                Segment::Index(0),
                Segment::Key("shape".into()),
                Segment::Key("radius".into())
            ]
        );
        for bad in ["", "a..b", "a[", "a[x]", "a[-1]", ".a", "a b", "a]"] {
            assert!(FieldPath::parse(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn set_spreads_a_scalar_indexes_and_keeps_integers() {
        let mut v: Value = toml::from_str("a = 2.0\nn = 5\nb = [1.0, 2.0]").unwrap();
        FieldPath::parse("a[1]")
            .unwrap()
            .set(&mut v, Value::Float(7.0), 3)
            .unwrap();
        assert_eq!(
            v["a"],
            toml::from_str::<Value>("x = [2.0, 7.0, 2.0]").unwrap()["x"]
        );
        FieldPath::parse("n")
            .unwrap()
            .set(&mut v, Value::Float(8.0), 3)
            .unwrap();
        assert_eq!(v["n"], Value::Integer(8));
        let e = FieldPath::parse("n")
            .unwrap()
            .set(&mut v, Value::Float(8.5), 3)
            .unwrap_err();
        assert!(e.contains("integer field"), "{e}");
        let e = FieldPath::parse("b[2]")
            .unwrap()
            .set(&mut v, Value::Float(1.0), 3)
            .unwrap_err();
        assert!(
            e.contains("index 2 is out of range: b has 2 elements"),
            "{e}"
        );
        FieldPath::parse("c.d")
            .unwrap()
            .set(&mut v, Value::Float(1.0), 3)
            .unwrap();
        assert_eq!(v["c"]["d"], Value::Float(1.0));
    }
}
