//! `waymark init [FILE]`: a commented scenario holding every key with its default.
//!
//! The values come from the loader's defaults (core's one table), the explanations from
//! `docs/scenarios.md` (built in); the route is small, with magnets, and runs to arrival.

use super::{bad, Failure, Printer};
use anyhow::Context as _;
use std::path::Path;
use toml_edit::{DocumentMut, Item, Table};
use waymark::scenario::keys::{documented_keys, KeyDoc, SCENARIO_DOCS, STARTER_TOML};

const HEADER: &str = "# Written by `waymark init`: every scenario key with its default, explained as in\n\
# docs/scenarios.md. Units are SI and named in every key (angles in degrees); frames follow\n\
# REP-103 (x forward, y left, heading counter-clockwise). Keys marked required have no default;\n\
# [sensors.*] error keys are the simulated hardware's truth, never read by the estimator.\n";

pub fn init(file: &Path, print: Printer) -> Result<(), Failure> {
    if file.exists() {
        return Err(bad(format!("{}: exists already (init never overwrites a file)", file.display())));
    }
    let text = commented_scenario().map_err(|e| Failure::Other(anyhow::anyhow!(e)))?;
    std::fs::write(file, text).with_context(|| format!("cannot write {}", file.display()))?;
    print
        .line(&format!("wrote {}: check it with `waymark check`, run it with `waymark run`", file.display()));
    print.json(&serde_json::json!({ "file": file.display().to_string() }));
    Ok(())
}

/// The scenario text `init` writes.
pub fn commented_scenario() -> Result<String, String> {
    let scenario = waymark::load_str(STARTER_TOML, "<init>", &[]).map_err(|e| e.to_string())?;
    let mut doc: DocumentMut = toml_edit::ser::to_document(&scenario.scenario).map_err(|e| e.to_string())?;
    let docs = documented_keys(SCENARIO_DOCS)?;
    expand(doc.as_table_mut(), 0);
    comment_table(doc.as_table_mut(), "", &docs);
    Ok(format!("{HEADER}{doc}"))
}

/// The serialiser writes every struct inline: the top level's (and `[sensors]`'s) become
/// standard tables, and lists of tables (segments, magnets) take a line an item.
fn expand(table: &mut Table, depth: usize) {
    let keys: Vec<String> = table.iter().map(|(k, _)| k.to_string()).collect();
    let inside_sensors = table.is_implicit();
    for key in keys {
        let Some(item) = table.get_mut(&key) else { continue };
        if let Some(array) = item.as_array_mut() {
            if array.iter().any(|v| v.is_inline_table()) {
                for v in array.iter_mut() {
                    v.decor_mut().set_prefix("\n  ");
                }
                array.set_trailing("\n");
                array.set_trailing_comma(true);
            }
        }
        let inline = item.as_inline_table().cloned();
        if let Some(inline) = inline.filter(|_| depth == 0 || depth == 1 && inside_sensors) {
            let mut sub = inline.into_table();
            let nested = key == "sensors";
            if nested {
                sub.set_implicit(true);
            }
            expand(&mut sub, depth + 1);
            *item = Item::Table(sub);
        }
    }
}

fn meaning_of<'d>(docs: &'d [KeyDoc], key: &str) -> Option<&'d KeyDoc> {
    let group = key.split_once('.').map(|(top, _)| format!("{top}.*"));
    let list = format!("[[{key}]]");
    docs.iter()
        .find(|d| d.key == key || d.key == list)
        .or_else(|| docs.iter().find(|d| Some(&d.key) == group.as_ref()))
}

/// Puts each key's explanation on the line above it (once for the keys of one row).
fn comment_table(table: &mut Table, prefix: &str, docs: &[KeyDoc]) {
    let keys: Vec<String> = table.iter().map(|(k, _)| k.to_string()).collect();
    let mut last_note = String::new();
    for key in keys {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match table.get_mut(&key) {
            Some(Item::Table(sub)) => comment_table(sub, &path, docs),
            Some(Item::Value(_)) | Some(Item::ArrayOfTables(_)) => {
                let Some(doc) = meaning_of(docs, &path) else { continue };
                let mut note = doc.meaning.clone();
                if doc.default == "required" {
                    note = if note.is_empty() { "required".into() } else { format!("required: {note}") };
                }
                if note.is_empty() || note == last_note {
                    continue;
                }
                last_note.clone_from(&note);
                if let Some(mut k) = table.key_mut(&key) {
                    k.leaf_decor_mut().set_prefix(format!("# {note}\n"));
                }
            }
            _ => {}
        }
    }
}
