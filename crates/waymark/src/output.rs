//! Writing a run: `summary.json`, `trajectory.csv`, `events.jsonl`. Every number is formatted
//! the same way on every machine, and no file holds a wall-clock time, a host name or a date.

use crate::event_line::EventLine;
use crate::metrics::Summary;
use crate::record::TrajectoryRow;
use std::io;
use std::path::Path;

pub fn summary_json(summary: &Summary) -> String {
    // Serialising plain structs of numbers, strings and booleans cannot fail.
    let mut text = serde_json::to_string_pretty(summary).unwrap_or_default();
    text.push('\n');
    text
}

/// `trajectory.csv` of `rows`, header first.
pub fn trajectory_csv(rows: &[TrajectoryRow]) -> String {
    let mut out = csv::Writer::from_writer(Vec::with_capacity(rows.len() * 260 + 400));
    for r in rows {
        // Rows of numbers and plain strings into memory: serialising them cannot fail.
        let _ = out.serialize(r);
    }
    String::from_utf8(out.into_inner().unwrap_or_default()).unwrap_or_default()
}

/// `events.jsonl` of `events`.
pub fn events_jsonl(events: &[EventLine]) -> String {
    events.iter().map(crate::event_line::to_jsonl).collect()
}

/// Writes `contents` to `dir/name`, creating `dir`.
pub fn write(dir: &Path, name: &str, contents: &str) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join(name), contents)
}
