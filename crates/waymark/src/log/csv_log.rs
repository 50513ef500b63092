//! The CSV log: one file, one row per reading, command or true pose, for robots without ROS
//! and for pandas. Columns (`docs/logs.md`): `stamp_us` (integer µs), `kind`, then the fields of
//! that kind, the others empty:
//!
//! | kind | fields |
//! | --- | --- |
//! | `encoders` | `left_ticks`, `right_ticks` (cumulative counts) |
//! | `gyro` | `yaw_rate_radps` |
//! | `hall_bar` | `pattern` (bit i: sensor i, bit 0 rightmost) |
//! | `range` | `sensor`, `range_m` (REP-117: `inf`, `-inf`, `NaN`) |
//! | `cmd_vel` | `v_mps`, `omega_radps` |
//! | `ground_truth` | `x_m`, `y_m`, `heading_rad`, `v_mps`, `omega_radps` |
//!
//! Numbers are written as the shortest decimal that reads back as the same binary value, so a
//! replay sees exactly what the navigator saw.

use super::{LogError, LogTick};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use waymark_core::navigator::Reading;

/// What a row holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Encoders,
    Gyro,
    HallBar,
    Range,
    CmdVel,
    GroundTruth,
}

/// One row of the CSV log: the one type of its columns, written and read.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CsvLogRow {
    pub stamp_us: u64,
    pub kind: Kind,
    pub sensor: Option<u8>,
    pub left_ticks: Option<i64>,
    pub right_ticks: Option<i64>,
    pub yaw_rate_radps: Option<f64>,
    pub pattern: Option<u32>,
    pub range_m: Option<f64>,
    pub x_m: Option<f64>,
    pub y_m: Option<f64>,
    pub heading_rad: Option<f64>,
    pub v_mps: Option<f64>,
    pub omega_radps: Option<f64>,
}

impl CsvLogRow {
    fn new(stamp_us: u64, kind: Kind) -> Self {
        Self {
            stamp_us,
            kind,
            sensor: None,
            left_ticks: None,
            right_ticks: None,
            yaw_rate_radps: None,
            pattern: None,
            range_m: None,
            x_m: None,
            y_m: None,
            heading_rad: None,
            v_mps: None,
            omega_radps: None,
        }
    }

    /// The row of a reading.
    pub fn of_reading(reading: &Reading) -> Self {
        match *reading {
            Reading::Encoders { stamp, left_ticks, right_ticks } => Self {
                left_ticks: Some(left_ticks),
                right_ticks: Some(right_ticks),
                ..Self::new(stamp, Kind::Encoders)
            },
            Reading::Gyro { stamp, yaw_rate_radps } => {
                Self { yaw_rate_radps: Some(yaw_rate_radps), ..Self::new(stamp, Kind::Gyro) }
            }
            Reading::HallBar { stamp, pattern } => {
                Self { pattern: Some(pattern), ..Self::new(stamp, Kind::HallBar) }
            }
            Reading::Range { stamp, sensor, range_m } => {
                Self { sensor: Some(sensor), range_m: Some(range_m), ..Self::new(stamp, Kind::Range) }
            }
        }
    }
}

/// Writes the CSV log as the run goes (to a temporary file, renamed into place at the end).
pub struct CsvLogWriter {
    path: PathBuf,
    partial: PathBuf,
    writer: csv::Writer<BufWriter<File>>,
}

impl CsvLogWriter {
    /// Starts the log at `path` (a file; an existing folder there is refused).
    pub fn create(path: &Path) -> Result<Self, LogError> {
        if path.is_dir() {
            return Err(LogError::Refused(format!(
                "{}: a file for the CSV log (this is a folder)",
                path.display()
            )));
        }
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let partial = path.with_file_name(format!(".{name}.partial"));
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|e| LogError::Io { path: parent.to_path_buf(), error: e })?;
        }
        let file = File::create(&partial).map_err(|e| LogError::Io { path: partial.clone(), error: e })?;
        Ok(Self { path: path.to_path_buf(), partial, writer: csv::Writer::from_writer(BufWriter::new(file)) })
    }

    pub fn reading(&mut self, reading: &Reading) -> Result<(), LogError> {
        Ok(self.writer.serialize(CsvLogRow::of_reading(reading))?)
    }

    pub fn tick(&mut self, t: &LogTick) -> Result<(), LogError> {
        let cmd = CsvLogRow {
            v_mps: Some(t.cmd_v_mps),
            omega_radps: Some(t.cmd_omega_radps),
            ..CsvLogRow::new(t.stamp, Kind::CmdVel)
        };
        self.writer.serialize(cmd)?;
        let truth = CsvLogRow {
            x_m: Some(t.truth.x_m),
            y_m: Some(t.truth.y_m),
            heading_rad: Some(t.truth.heading_rad),
            v_mps: Some(t.true_v_mps),
            omega_radps: Some(t.true_omega_radps),
            ..CsvLogRow::new(t.stamp, Kind::GroundTruth)
        };
        Ok(self.writer.serialize(truth)?)
    }

    pub fn finish(self) -> Result<(), LogError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |e: std::io::Error| LogError::Io { path, error: e }
        };
        let mut inner = self
            .writer
            .into_inner()
            .map_err(|e| LogError::Io { path: self.partial.clone(), error: e.into_error() })?;
        std::io::Write::flush(&mut inner).map_err(io(&self.partial))?;
        drop(inner);
        std::fs::rename(&self.partial, &self.path).map_err(io(&self.path))
    }
}
