//! Finding a dotted key path (`route.segments[2].arc_radius_m`) in a parsed TOML document, so
//! that every error can name its line and column. A key that is missing is placed at the
//! nearest enclosing table or value that exists.

use std::ops::Range;
use toml_edit::{ImDocument, Item, Table, Value};

#[derive(Clone, Copy)]
enum Node<'a> {
    Table(&'a Table),
    Item(&'a Item),
    Value(&'a Value),
}

#[derive(Debug, PartialEq)]
enum Step<'p> {
    Key(&'p str),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Step::Key(key));
        }
        while let Some((index, tail)) = rest.split_once(']') {
            if let Ok(i) = index.parse() {
                out.push(Step::Index(i));
            }
            rest = tail.strip_prefix('[').unwrap_or(tail);
        }
    }
    out
}

impl<'a> Node<'a> {
    fn span(self) -> Option<Range<usize>> {
        match self {
            Node::Table(t) => t.span(),
            Node::Item(i) => i.span(),
            Node::Value(v) => v.span(),
        }
    }

    fn child(self, step: &Step<'_>) -> Option<Node<'a>> {
        match (self, step) {
            (Node::Table(t), Step::Key(k)) => t.get(k).map(Node::Item),
            (Node::Item(Item::Table(t)), Step::Key(k)) => t.get(k).map(Node::Item),
            (Node::Item(Item::Value(v)), _) => Node::Value(v).child(step),
            (Node::Item(Item::ArrayOfTables(a)), Step::Index(i)) => a.get(*i).map(Node::Table),
            (Node::Value(Value::InlineTable(t)), Step::Key(k)) => t.get(k).map(Node::Value),
            (Node::Value(Value::Array(a)), Step::Index(i)) => a.get(*i).map(Node::Value),
            _ => None,
        }
    }
}

/// The byte range of the value at `path`, or of its nearest existing ancestor.
pub fn span_of(doc: &ImDocument<String>, path: &str) -> Option<Range<usize>> {
    let mut node = Node::Table(doc.as_table());
    let mut best = None;
    for step in steps(path) {
        match node.child(&step) {
            Some(next) => {
                node = next;
                best = node.span().or(best);
            }
            None => break,
        }
    }
    best
}

/// 1-based line and column of byte `offset` in `text` (past any blanks a span starts with).
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let offset = offset + text[offset..].len() - text[offset..].trim_start_matches([' ', '\t']).len();
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// The largest magnitude a number in a scenario may have: far beyond every physical bound
/// (`bounds.rs`), so that no arithmetic on inputs overflows before those bounds are checked.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// Whether a float is one a scenario may hold: finite, not subnormal (a denormal passes as
/// "> 0" and then underflows to NaN), and within [`MAX_MAGNITUDE`].
pub fn acceptable(v: f64) -> bool {
    v.is_finite() && !v.is_subnormal() && v.abs() <= MAX_MAGNITUDE
}

/// The first float of the document that is not [`acceptable`], with its dotted path.
pub fn non_finite(doc: &ImDocument<String>) -> Option<(String, Range<usize>)> {
    fn walk_value(v: &Value, path: String) -> Option<(String, Range<usize>)> {
        match v {
            Value::Float(f) if !acceptable(*f.value()) => Some((path, f.span().unwrap_or(0..0))),
            Value::Integer(i) if (*i.value() as f64).abs() > MAX_MAGNITUDE && !path.ends_with("seed") => {
                Some((path, i.span().unwrap_or(0..0)))
            }
            Value::Array(a) => a.iter().enumerate().find_map(|(i, v)| walk_value(v, format!("{path}[{i}]"))),
            Value::InlineTable(t) => t.iter().find_map(|(k, v)| walk_value(v, join(&path, k))),
            _ => None,
        }
    }
    fn walk_table(t: &Table, path: &str) -> Option<(String, Range<usize>)> {
        t.iter().find_map(|(k, item)| walk_item(item, join(path, k)))
    }
    fn walk_item(item: &Item, path: String) -> Option<(String, Range<usize>)> {
        match item {
            Item::Value(v) => walk_value(v, path),
            Item::Table(t) => walk_table(t, &path),
            Item::ArrayOfTables(a) => {
                a.iter().enumerate().find_map(|(i, t)| walk_table(t, &format!("{path}[{i}]")))
            }
            Item::None => None,
        }
    }
    fn join(path: &str, key: &str) -> String {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    }
    walk_table(doc.as_table(), "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_in_tables_inline_tables_and_arrays() {
        let text = "a = 1\n[route]\nsegments = [\n  { line_m = 2.0 },\n  { arc_radius_m = -1.0 },\n]\n[[obstacles]]\ncircle = { x_m = 1, y_m = nan, radius_m = 1 }\n";
        let doc = ImDocument::parse(text.to_string()).unwrap();
        let span = span_of(&doc, "route.segments[1].arc_radius_m").unwrap();
        assert_eq!(line_column(text, span.start), (5, 20));
        assert_eq!(&text[span], "-1.0");
        let (path, span) = non_finite(&doc).unwrap();
        assert_eq!(path, "obstacles[0].circle.y_m");
        assert_eq!(line_column(text, span.start), (8, 27));
        // A missing key lands on its nearest ancestor.
        let span = span_of(&doc, "route.segments[0].turn_deg").unwrap();
        assert_eq!(line_column(text, span.start).0, 4);
    }
}
