//! Where a field is in a scenario file: its entries (path, key and value byte ranges) and the
//! line and column of an offset, for `aiauv_sim::diagnose` and [`crate::Scenario::from_toml`].

use std::ops::Range;
use toml::de::{DeTable, DeValue};

/// An entry of the file: its path, and the byte ranges of its key and value.
#[derive(Debug, Clone)]
pub struct Entry {
    /// The dotted path of the field (`filter.clearance`, `obstacles[1].shape.radius`).
    pub path: String,
    /// The byte range of its key.
    pub key: Range<usize>,
    /// The byte range of its value.
    pub value: Range<usize>,
    /// A `key = value` on its own (which can be blanked out), not a `[table]` header or an
    /// element of an array.
    pub inline: bool,
}

/// Appends every entry of the table `t` (whose path is `prefix`) and of everything under it.
pub fn walk_table(text: &str, t: &DeTable<'_>, prefix: &str, out: &mut Vec<Entry>) {
    for (k, v) in t.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        let (key, value) = (k.span(), v.span());
        let inline = key.end <= value.start
            && text
                .get(key.end..value.start)
                .is_some_and(|between| between.trim() == "=");
        out.push(Entry {
            path: path.clone(),
            key,
            value,
            inline,
        });
        walk_value(text, v.get_ref(), &path, out);
    }
}

/// Appends the entries under the value `v` at `path` (a table's or an array's elements).
pub fn walk_value(text: &str, v: &DeValue<'_>, path: &str, out: &mut Vec<Entry>) {
    match v {
        DeValue::Table(t) => walk_table(text, t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push(Entry {
                    path: p.clone(),
                    key: e.span(),
                    value: e.span(),
                    inline: false,
                });
                walk_value(text, e.get_ref(), &p, out);
            }
        }
        _ => {}
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map_or(at, |i| at - i - 1) + 1;
    (line, col)
}

/// The bytes of the whole entry, key and value.
pub fn span_of(e: &Entry) -> Range<usize> {
    e.key.start.min(e.value.start)..e.key.end.max(e.value.end)
}

/// The deepest entry whose key or value holds `span` (an inline one only, if `inline`).
pub fn entry_at<'a>(entries: &'a [Entry], span: &Range<usize>, inline: bool) -> Option<&'a Entry> {
    entries
        .iter()
        .filter(|e| e.inline || !inline)
        .filter(|e| {
            let r = span_of(e);
            r.start <= span.start && span.end <= r.end.max(r.start + 1)
        })
        .min_by_key(|e| span_of(e).len())
}

/// The entry of a field path, or of its nearest enclosing field in the file.
pub fn entry_of<'a>(entries: &'a [Entry], field: &str) -> Option<&'a Entry> {
    let mut f = field.to_string();
    loop {
        if let Some(e) = entries.iter().find(|e| e.path == f) {
            return Some(e);
        }
        let cut = f.rfind(['.', '['])?;
        f.truncate(cut);
    }
}

/// The path of the field at a TOML error, if it can be told (for [`crate::Scenario::from_toml`]).
pub fn field_at(text: &str, e: &toml::de::Error) -> Option<String> {
    let (doc, _) = DeTable::parse_recoverable(text);
    let mut entries = Vec::new();
    walk_table(text, doc.get_ref(), "", &mut entries);
    entry_at(&entries, &e.span()?, false).map(|e| e.path.clone())
}
