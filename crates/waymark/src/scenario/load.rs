//! Reading a scenario: TOML text → `--set` overrides → checks → [`Scenario`].
//!
//! Every error names the file, the key's dotted path and its line:column, and what was
//! expected. Nothing is run or written before a scenario has passed every check.

use super::locate::{line_column, non_finite, span_of};
use super::{Prepared, Scenario};
use std::fmt;
use std::path::Path;
use toml_edit::{DocumentMut, ImDocument, Item, TableLike, Value};

/// The paper's laboratory run (Sect. 4.1), built in: `waymark run` with no scenario runs it.
pub const PAPER_LAB_TOML: &str = include_str!("../../../../scenarios/paper-lab.toml");
/// The label the built-in scenario's errors carry.
pub const PAPER_LAB: &str = "<built-in paper-lab>";

/// A bad scenario: where, which key, and what was expected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ScenarioError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub key: String,
    pub expected: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let key = if self.key.is_empty() { String::new() } else { format!(" `{}`:", self.key) };
        // Line 0: no place in a file (a file that cannot be read, a value from a flag).
        if self.line == 0 {
            return write!(f, "{}:{} {}", self.file, key, self.expected);
        }
        write!(f, "{}:{}:{}:{} {}", self.file, self.line, self.column, key, self.expected)
    }
}

/// The most a scenario file may hold, bytes (the largest shipped is under 10 kB).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// A `--set KEY=VALUE` given on the command line.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    pub key: String,
    pub value: String,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(text: &str) -> Option<Self> {
        let (key, value) = text.split_once('=')?;
        let key = key.trim();
        (!key.is_empty()).then(|| Self { key: key.to_string(), value: value.trim().to_string() })
    }
}

/// Reads, checks and builds the scenario at `path`, with `overrides` applied.
pub fn load_file(path: &Path, overrides: &[Override]) -> Result<Prepared, ScenarioError> {
    let file = path.display().to_string();
    let refuse = |expected: String| ScenarioError {
        file: file.clone(),
        line: 0,
        column: 0,
        key: String::new(),
        expected,
    };
    let text = read_bounded(path).map_err(refuse)?;
    load_str(&text, &file, overrides)
}

/// The file's text, if it is a regular file of at most [`MAX_FILE_BYTES`] in UTF-8.
fn read_bounded(path: &Path) -> Result<String, String> {
    use std::io::Read as _;
    let file = std::fs::File::open(path).map_err(|e| format!("a readable scenario file ({e})"))?;
    let meta = file.metadata().map_err(|e| format!("a readable scenario file ({e})"))?;
    if !meta.is_file() {
        return Err("a scenario file (this is not a regular file)".into());
    }
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("a readable scenario file ({e})"))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!("a scenario file of at most {} MiB", MAX_FILE_BYTES >> 20));
    }
    String::from_utf8(bytes).map_err(|_| "a scenario file in UTF-8".into())
}

/// Parses, checks and builds the scenario `text` (labelled `file` in errors), with `overrides`
/// applied: one pass (text → document → `--set` values → typed [`Scenario`] → checks → built
/// [`Prepared`]), every error placed in the file or at its flag.
pub fn load_str(text: &str, file: &str, overrides: &[Override]) -> Result<Prepared, ScenarioError> {
    let at = |text: &str, key: &str, span: Option<std::ops::Range<usize>>, expected: String| {
        // A value that came from a flag is reported at the flag, not at a line of the file.
        if let Some(o) = overrides.iter().find(|o| bracketed(&o.key) == key) {
            let file = format!("--set {}={}", o.key, o.value);
            return ScenarioError { file, line: 0, column: 0, key: key.to_string(), expected };
        }
        let (line, column) = span.map_or((1, 1), |s| line_column(text, s.start));
        ScenarioError { file: file.to_string(), line, column, key: key.to_string(), expected }
    };
    let text =
        apply_overrides(text, overrides).map_err(|(key, span, expected)| at(text, &key, span, expected))?;
    let doc = ImDocument::parse(text.clone())
        .map_err(|e| at(&text, "", e.span(), format!("valid TOML: {}", e.message())))?;
    if let Some((key, span)) = non_finite(&doc) {
        return Err(at(
            &text,
            &key,
            Some(span),
            "a finite number of at most 1e12 in magnitude (NaN, ±inf and denormals are refused)".into(),
        ));
    }
    let scenario: Scenario =
        serde_path_to_error::deserialize(toml::Deserializer::new(&text)).map_err(|e| {
            let key = e.path().to_string().trim_start_matches('.').to_string();
            let key = if key == "?" { String::new() } else { key };
            let inner = e.into_inner();
            let span = inner.span().or_else(|| span_of(&doc, &key));
            at(&text, &key, span, in_words(inner.message().trim()))
        })?;
    let prepared = Prepared::new(scenario).map_err(|e| {
        let key = e.key();
        at(&text, &key, span_of(&doc, &key), e.expected())
    })?;
    Ok(Prepared { source: text, ..prepared })
}

impl Prepared {
    /// The scenario as it runs: its TOML with `--set` values, the seed (where TOML's integers
    /// hold it) and the estimator mode applied. What a log attaches, so that a replay of it needs
    /// no other file.
    pub fn effective_toml(&self) -> String {
        let Ok(mut doc) = self.source.parse::<DocumentMut>() else {
            return self.source.clone();
        };
        if let Ok(seed) = i64::try_from(self.scenario.seed) {
            doc["seed"] = toml_edit::value(seed);
        }
        if doc.get("estimator").is_none() {
            doc["estimator"] = toml_edit::table();
        }
        doc["estimator"]["mode"] = toml_edit::value(self.mode.name());
        doc.to_string()
    }
}

/// `route.segments.0.line_m` as errors name it: `route.segments[0].line_m`.
fn bracketed(key: &str) -> String {
    let mut out = String::new();
    for part in key.split('.') {
        if part.parse::<usize>().is_ok() {
            out.push_str(&format!("[{part}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part);
        }
    }
    out
}

type OverrideError = (String, Option<std::ops::Range<usize>>, String);

fn apply_overrides(text: &str, overrides: &[Override]) -> Result<String, OverrideError> {
    if overrides.is_empty() {
        return Ok(text.to_string());
    }
    let mut doc: DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| {
        (String::new(), e.span(), format!("valid TOML: {}", e.message()))
    })?;
    for o in overrides {
        let parts: Vec<&str> = o.key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err((bracketed(&o.key), None, "KEY=VALUE with a dotted KEY".into()));
        }
        set_in_table(doc.as_table_mut(), &parts, parse_value(&o.value))
            .map_err(|why| (bracketed(&o.key), None, why))?;
    }
    Ok(doc.to_string())
}

/// Sets `value` at `parts` below `table`, creating missing tables; list items by index.
fn set_in_table(table: &mut dyn TableLike, parts: &[&str], value: Value) -> Result<(), String> {
    let (part, rest) = (parts[0], &parts[1..]);
    if rest.is_empty() {
        table.insert(part, Item::Value(value));
        return Ok(());
    }
    if table.get(part).is_none() {
        table.insert(part, Item::Table(toml_edit::Table::new()));
    }
    match table.get_mut(part) {
        Some(Item::Value(Value::Array(list))) => set_in_list(list, rest, value),
        Some(Item::ArrayOfTables(list)) => {
            let count = list.len();
            let item = index(rest[0], count).and_then(|i| list.get_mut(i).ok_or_else(|| beyond(i, count)))?;
            if rest.len() == 1 {
                return Err(format!("`{}` is a table: set one of its keys", rest[0]));
            }
            set_in_table(item, &rest[1..], value)
        }
        Some(item) => match item.as_table_like_mut() {
            Some(sub) => set_in_table(sub, rest, value),
            None => Err(format!("`{part}` holds a value, not a table or a list")),
        },
        None => Err(format!("`{part}` cannot be made a table")),
    }
}

/// Sets `value` at `parts` below the list item `parts[0]`.
fn set_in_list(list: &mut toml_edit::Array, parts: &[&str], value: Value) -> Result<(), String> {
    let count = list.len();
    let i = index(parts[0], count)?;
    if parts.len() == 1 {
        list.replace(i, value);
        return Ok(());
    }
    match list.get_mut(i) {
        Some(Value::InlineTable(table)) => set_in_table(table, &parts[1..], value),
        Some(Value::Array(inner)) => set_in_list(inner, &parts[1..], value),
        _ => Err(format!("item {i} holds a value, not a table or a list")),
    }
}

fn index(part: &str, count: usize) -> Result<usize, String> {
    let i: usize = part.parse().map_err(|_| {
        format!("`{part}`: a list item is chosen by its index, 0 to {}", count.saturating_sub(1))
    })?;
    if i >= count {
        return Err(beyond(i, count));
    }
    Ok(i)
}

fn beyond(i: usize, count: usize) -> String {
    format!("index {i} is beyond the list's {count} items (0 to {})", count.saturating_sub(1))
}

/// Serde's words for types, as a user reads them.
pub(crate) fn in_words(message: &str) -> String {
    let mut out = message.to_string();
    for (rust, words) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected u32", "expected a whole number ≥ 0"),
        ("expected u8", "expected a whole number ≥ 0"),
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected i64", "expected a whole number"),
        ("expected a boolean", "expected true or false"),
        ("expected a string", "expected text in quotes"),
        ("expected a sequence", "expected a list [..]"),
    ] {
        out = out.replace(rust, words);
    }
    out
}

/// A `--set` value as TOML (number, boolean, array, inline table), else as a string.
fn parse_value(text: &str) -> Value {
    text.parse::<Value>().unwrap_or_else(|_| Value::from(text))
}
