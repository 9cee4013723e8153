//! Every problem of a scenario file at once, each with its line, column and field.
//!
//! Three passes: the TOML syntax (every error the parser recovers from); the structure (unknown
//! keys, wrong types: each offending entry is reported, blanked out, and the file read again, so
//! one bad key does not hide the next); then the values ([`crate::prepare`]), whose field paths
//! are located in the file. It runs `prepare`, so it sits above both `spec` and `prepare`; the
//! locating of fields it shares with [`crate::Scenario::from_toml`] is `spec::locate`.
//!
//! ```
//! let text = aiauv_sim::Scenario::paper_case2()
//!     .to_toml()
//!     .replace("gamma = 1.2", "gamma = 1.0")
//!     .replace("t_end = 30.0", "t_end = \"long\"");
//! let problems = aiauv_sim::diagnose(&text).unwrap_err();
//! // A wrong type hides nothing: the values are checked too.
//! let fields: Vec<&str> = problems.iter().map(|p| p.field.as_str()).collect();
//! assert_eq!(fields, ["controller.gamma", "simulation.t_end"]);
//! assert!(problems[0].to_string().starts_with("87:1: controller.gamma: gamma = 1 is too small"));
//! ```

use crate::spec::locate::{Entry, entry_at, entry_of, line_col, span_of, walk_table};
use crate::{Scenario, ScenarioError};
use std::fmt;
use std::ops::Range;
use toml::de::DeTable;

/// One problem of a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line (0: the field is not in the file; its default is at fault).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// Dotted path of the field (empty when the problem is the file's syntax outside any key).
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "(default) ")?;
        } else {
            write!(f, "{}:{}: ", self.line, self.column)?;
        }
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        write!(f, "{}", self.message)
    }
}

/// The message of a TOML error without its excerpt of the file (we print line and column).
fn message_of(e: &toml::de::Error) -> String {
    e.message().trim().replace('\n', " ")
}

/// Reads a scenario file; on failure, every problem with its line, column and field.
///
/// # Errors
/// The list of problems, in file order (problems of defaulted fields last).
pub fn diagnose(text: &str) -> Result<Scenario, Vec<Diagnostic>> {
    let (doc, errors) = DeTable::parse_recoverable(text);
    let mut entries = Vec::new();
    walk_table(text, doc.get_ref(), "", &mut entries);
    let at = |span: Option<Range<usize>>, field: Option<&str>| -> (usize, usize, String) {
        let e = match (field, &span) {
            (Some(f), _) => entry_of(&entries, f),
            (None, Some(s)) => entry_at(&entries, s, false),
            (None, None) => None,
        };
        let offset = span.map(|s| s.start).or(e.map(|e| e.key.start));
        let (line, column) = match (field, e, offset) {
            (Some(_), Some(e), _) => line_col(text, e.key.start),
            (Some(_), None, _) | (None, _, None) => (0, 0),
            (None, _, Some(o)) => line_col(text, o),
        };
        let name = field.map(str::to_string).or(e.map(|e| e.path.clone()));
        (line, column, name.unwrap_or_default())
    };
    let mut out: Vec<Diagnostic> = Vec::new();
    if !errors.is_empty() {
        for e in &errors {
            let (line, column, _) = at(e.span(), None);
            out.push(Diagnostic {
                line,
                column,
                field: String::new(),
                message: message_of(e),
            });
        }
        return Err(out);
    }
    let scenario = structure(text, &entries, &at, &mut out);
    if let Some(s) = &scenario
        && let Err(e) = crate::prepare(s)
    {
        let problems = match e {
            ScenarioError::Invalid(p) => p,
            other => vec![crate::FieldProblem {
                field: String::new(),
                message: other.to_string(),
            }],
        };
        for p in problems {
            let (line, column, _) = at(None, Some(&p.field));
            out.push(Diagnostic {
                line,
                column,
                field: p.field,
                message: p.message,
            });
        }
    }
    out.sort_by_key(|d| (d.line == 0, d.line, d.column));
    match scenario {
        Some(s) if out.is_empty() => Ok(s),
        _ => Err(out),
    }
}

type Locate<'a> = dyn Fn(Option<Range<usize>>, Option<&str>) -> (usize, usize, String) + 'a;

/// Values of every field of the built-in scenarios, as TOML text: what stands in for a value of
/// the wrong type while the rest of the file is read.
fn stand_ins() -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for (_, make) in crate::BUILTINS {
        let text = make().to_toml();
        let (doc, _) = DeTable::parse_recoverable(&text);
        let mut entries = Vec::new();
        walk_table(&text, doc.get_ref(), "", &mut entries);
        for e in entries.into_iter().filter(|e| e.inline) {
            if !out.iter().any(|(p, _)| *p == e.path) {
                out.push((e.path, text[e.value.clone()].to_string()));
            }
        }
    }
    out
}

/// The structural pass: reads the file, and on each error reports it, then removes the
/// offending entry (an unknown key) or gives it a stand-in value (a wrong type), and reads
/// again. The file keeps its lines, so each problem is located where the user wrote it. `None`
/// when it could not be read whole.
fn structure(
    text: &str,
    entries: &[Entry],
    at: &Locate<'_>,
    out: &mut Vec<Diagnostic>,
) -> Option<Scenario> {
    let mut buf = text.to_string();
    let mut current = entries.to_vec();
    let mut fills: Option<Vec<(String, String)>> = None;
    for _ in 0..256 {
        let e = match toml::from_str::<Scenario>(&buf) {
            Ok(s) => return Some(s),
            Err(e) => e,
        };
        let entry = e.span().and_then(|s| entry_at(&current, &s, true)).cloned();
        let (line, column, field) = match (&entry, e.span()) {
            (Some(en), Some(s)) => {
                let (l, c) = line_col(&buf, s.start);
                (l, c, en.path.clone())
            }
            _ => at(e.span(), None),
        };
        out.push(Diagnostic {
            line,
            column,
            field,
            message: message_of(&e),
        });
        let entry = entry?;
        let message = message_of(&e);
        if message.starts_with("missing field") {
            return None;
        }
        let fill = fills
            .get_or_insert_with(stand_ins)
            .iter()
            .find(|(p, _)| *p == entry.path)
            .map(|(_, v)| v.clone());
        match fill {
            Some(v) if !message.starts_with("unknown field") => {
                buf.replace_range(entry.value.clone(), &v);
            }
            _ => {
                let r = span_of(&entry);
                if buf[r.clone()].trim().is_empty() {
                    return None;
                }
                let blank: String = buf[r.clone()]
                    .chars()
                    .map(|c| if c == '\n' { '\n' } else { ' ' })
                    .collect();
                buf.replace_range(r, &blank);
            }
        }
        let (doc, errors) = DeTable::parse_recoverable(&buf);
        if !errors.is_empty() {
            return None;
        }
        current.clear();
        walk_table(&buf, doc.get_ref(), "", &mut current);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_structural_and_value_problem_is_reported_with_its_line() {
        let text = Scenario::paper_case2()
            .to_toml()
            .replace("gamma = 1.2", "gamma = 1.0\ngama = 2.0")
            .replace("t_end = 30.0", "t_end = \"long\"")
            .replace("rtol = 0.000000001", "rtol = -1.0");
        let line_of = |needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
        let d = diagnose(&text).unwrap_err();
        let find = |field: &str| d.iter().find(|x| x.field == field).cloned();
        let gama = find("controller.gama").expect("unknown key reported");
        assert_eq!(gama.line, line_of("gama"));
        assert!(gama.message.contains("unknown field"), "{gama}");
        let t_end = find("simulation.t_end").expect("type error reported");
        assert_eq!(t_end.line, line_of("t_end"));
        assert_eq!(t_end.column, 9, "at the value");
        // The value pass runs once the structure reads: the rest is checked too.
        let gamma = find("controller.gamma").expect("value problem reported");
        assert_eq!(gamma.line, line_of("gamma = 1.0"));
        let rtol = find("simulation.rtol").expect("value problem reported");
        assert_eq!(rtol.line, line_of("rtol"));
        assert_eq!(d.len(), 4, "{d:#?}");
    }

    #[test]
    fn syntax_errors_are_all_reported() {
        let text = Scenario::paper_case1()
            .to_toml()
            .replace("t_end = 30.0", "t_end = 30.0.0")
            .replace("rtol = 0.000000001", "rtol = = 1");
        let d = diagnose(&text).unwrap_err();
        assert!(d.len() >= 2, "{d:#?}");
        assert!(d.iter().all(|x| x.line > 0), "{d:#?}");
    }

    #[test]
    fn a_valid_file_reads_back() {
        for (_, make) in crate::BUILTINS {
            let s = make();
            assert_eq!(diagnose(&s.to_toml()).unwrap(), s);
        }
    }
}
