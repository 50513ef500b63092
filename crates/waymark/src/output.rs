//! Writing a run: `summary.json`, `trajectory.csv`, `events.jsonl`. Every number is formatted
//! the same way on every machine, and no file holds a wall-clock time, a host name or a date.

use crate::metrics::Summary;
use crate::record::{EventRecord, TrajectoryRow};
use std::fmt::Write as _;
use std::io;
use std::path::Path;
use waymark_core::angle::rad_to_deg;

/// The header of `trajectory.csv`: units in every column name.
pub const TRAJECTORY_HEADER: &str = "t_s,true_x_m,true_y_m,true_heading_deg,est_x_m,est_y_m,est_heading_deg,\
est_x_std_m,est_y_std_m,est_heading_std_deg,gyro_bias_est_dps,ref_x_m,ref_y_m,ref_heading_deg,ref_v_mps,\
ref_omega_dps,cmd_v_mps,cmd_omega_dps,cmd_left_mps,cmd_right_mps,true_v_mps,true_omega_dps,err_along_m,\
err_lateral_m,err_heading_deg,cross_track_m,estimation_error_m";

pub fn summary_json(summary: &Summary) -> String {
    // Serialising plain structs of numbers, strings and booleans cannot fail.
    let mut text = serde_json::to_string_pretty(summary).unwrap_or_default();
    text.push('\n');
    text
}

pub fn trajectory_csv(rows: &[TrajectoryRow]) -> String {
    let mut out = String::with_capacity(rows.len() * 260 + 400);
    out.push_str(TRAJECTORY_HEADER);
    out.push('\n');
    for r in rows {
        trajectory_csv_row(&mut out, r);
    }
    out
}

/// One line of `trajectory.csv`, appended to `out`.
pub fn trajectory_csv_row(out: &mut String, r: &TrajectoryRow) {
    let deg = rad_to_deg;
    let cells = [
        r.true_x_m,
        r.true_y_m,
        deg(r.true_heading_rad),
        r.est_x_m,
        r.est_y_m,
        deg(r.est_heading_rad),
        r.est_x_std_m,
        r.est_y_std_m,
        deg(r.est_heading_std_rad),
        deg(r.gyro_bias_est_radps),
        r.ref_x_m,
        r.ref_y_m,
        deg(r.ref_heading_rad),
        r.ref_v_mps,
        deg(r.ref_omega_radps),
        r.cmd_v_mps,
        deg(r.cmd_omega_radps),
        r.cmd_left_mps,
        r.cmd_right_mps,
        r.true_v_mps,
        deg(r.true_omega_radps),
        r.err_along_m,
        r.err_lateral_m,
        deg(r.err_heading_rad),
        r.cross_track_m,
        r.estimation_error_m,
    ];
    let _ = write!(out, "{:.2}", r.t_s);
    for c in cells {
        let _ = write!(out, ",{c:.6}");
    }
    out.push('\n');
}

/// One line of `events.jsonl`, appended to `out`.
pub fn events_jsonl_line(out: &mut String, e: &EventRecord) {
    out.push_str(&e.json.to_string());
    out.push('\n');
}

pub fn events_jsonl(events: &[EventRecord]) -> String {
    let mut out = String::new();
    for e in events {
        events_jsonl_line(&mut out, e);
    }
    out
}

/// Writes `contents` to `dir/name`, creating `dir`.
pub fn write(dir: &Path, name: &str, contents: &str) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join(name), contents)
}
