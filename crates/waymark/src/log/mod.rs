//! Logs of a run that robotics tools open, and their readers for `waymark replay`:
//! a rosbag2 bag ([`bag`], ROS 2 types in [`ros`], topics in [`topics`]) or the CSV log
//! ([`csv_log`]) for robots without ROS. [`read`] turns either back into the readings the
//! navigator received; [`replay`] runs them through it.

pub mod bag;
pub mod csv_log;
pub mod frames;
mod metadata;
pub mod read;
pub mod replay;
pub mod ros;
mod scene;
pub mod topics;

use crate::event_line::EventLine;
use crate::scenario::Prepared;
use std::path::{Path, PathBuf};
use waymark_core::geometry::Pose;
use waymark_core::navigator::Reading;
use waymark_core::Stamp;

/// Why a log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{0}")]
    Refused(String),
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("CDR: {0}")]
    Cdr(#[from] cdr::Error),
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
}

/// One control tick as a log records it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogTick {
    pub stamp: Stamp,
    pub estimate: Pose,
    /// The estimate's covariance of (x, y, heading): m², m·rad, rad².
    pub covariance: [[f64; 3]; 3],
    pub est_v_mps: f64,
    pub est_omega_radps: f64,
    pub truth: Pose,
    pub true_v_mps: f64,
    pub true_omega_radps: f64,
    pub cmd_v_mps: f64,
    pub cmd_omega_radps: f64,
}

/// The log formats `run --log` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogFormat {
    /// A rosbag2 bag folder with one MCAP file.
    Rosbag2,
    /// One CSV file in the documented log format.
    Csv,
}

/// A log being written.
#[allow(clippy::large_enum_variant)] // one a run: the CSV writer's buffer is not worth a box
pub enum LogWriter {
    Bag(Box<bag::BagWriter>),
    Csv(csv_log::CsvLogWriter),
}

impl LogWriter {
    /// Starts a log of `format` at `path`.
    pub fn create(format: LogFormat, path: &Path, prepared: &Prepared) -> Result<Self, LogError> {
        Ok(match format {
            LogFormat::Rosbag2 => Self::Bag(Box::new(bag::BagWriter::create(path, prepared)?)),
            LogFormat::Csv => Self::Csv(csv_log::CsvLogWriter::create(path)?),
        })
    }

    pub fn reading(&mut self, reading: &Reading) -> Result<(), LogError> {
        match self {
            Self::Bag(b) => b.reading(reading),
            Self::Csv(c) => c.reading(reading),
        }
    }

    pub fn tick(&mut self, tick: &LogTick) -> Result<(), LogError> {
        match self {
            Self::Bag(b) => b.tick(tick),
            Self::Csv(c) => c.tick(tick),
        }
    }

    pub fn event(&mut self, event: &EventLine) -> Result<(), LogError> {
        match self {
            Self::Bag(b) => b.event(event),
            Self::Csv(_) => Ok(()),
        }
    }

    pub fn finish(self) -> Result<(), LogError> {
        match self {
            Self::Bag(b) => b.finish(),
            Self::Csv(c) => c.finish(),
        }
    }
}

/// Hands a run's readings, ticks and events to a log, and nothing else.
struct LogOnly {
    log: LogWriter,
    error: Option<LogError>,
}

impl LogOnly {
    fn keep(&mut self, result: Result<(), LogError>) {
        if let (Err(e), None) = (result, &self.error) {
            self.error = Some(e);
        }
    }
}

impl crate::runner::RunSink for LogOnly {
    fn row(&mut self, _row: &crate::record::TrajectoryRow) {}
    fn event(&mut self, event: EventLine) {
        let r = self.log.event(&event);
        self.keep(r);
    }
    fn reading(&mut self, reading: &Reading) {
        let r = self.log.reading(reading);
        self.keep(r);
    }
    fn tick(&mut self, tick: &LogTick) {
        let r = self.log.tick(tick);
        self.keep(r);
    }
}

/// Runs `prepared` writing only its log (`format` at `path`), and returns its summary.
pub fn run_logged(prepared: &Prepared, format: LogFormat, path: &Path) -> Result<crate::Summary, LogError> {
    let mut sink = LogOnly { log: LogWriter::create(format, path, prepared)?, error: None };
    let options = crate::RunOptions { trajectory: false, events: true, histograms_at_us: None, log: true };
    let (summary, _) = crate::runner::run_into(prepared, options, &mut sink, None);
    match sink.error {
        Some(e) => Err(e),
        None => sink.log.finish().map(|()| summary),
    }
}

/// Makes `dir` a folder for a log: created if missing; refused if it is not a folder or holds
/// anything but the files named in `own` (an earlier log's, which are then replaced).
pub fn claim_folder(dir: &Path, own: &[&str]) -> Result<(), LogError> {
    let io = |e: std::io::Error| LogError::Io { path: dir.to_path_buf(), error: e };
    match std::fs::symlink_metadata(dir) {
        Ok(m) if !m.is_dir() => {
            Err(LogError::Refused(format!("{}: a folder for the bag (this is not a folder)", dir.display())))
        }
        Ok(_) => {
            for entry in std::fs::read_dir(dir).map_err(io)? {
                let name = entry.map_err(io)?.file_name();
                let name = name.to_string_lossy();
                let partial = name.starts_with('.') && name.ends_with(".partial");
                if !own.contains(&name.as_ref()) && !partial {
                    return Err(LogError::Refused(format!(
                        "{}: a new folder or an earlier bag (it holds {name}, which is not a bag's file)",
                        dir.display()
                    )));
                }
            }
            Ok(())
        }
        Err(_) => std::fs::create_dir_all(dir).map_err(io),
    }
}
