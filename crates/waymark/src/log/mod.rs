//! Logs of a run that robotics tools open, and their readers for `waymark replay`:
//! a rosbag2 bag ([`bag`], ROS 2 types in [`ros`], topics in [`topics`]) or the CSV log
//! ([`csv_log`]) for robots without ROS. [`read`] turns either back into the readings the
//! navigator received; [`replay`] runs them through it.

pub mod bag;
pub mod cdr_read;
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

/// A log of one format, written on the thread that owns it.
enum FormatWriter {
    Bag(Box<bag::BagWriter>),
    Csv(Box<csv_log::CsvLogWriter>),
}

/// One thing to log, handed to the writer thread.
enum Item {
    Reading(Reading),
    Tick(LogTick),
    Event(EventLine),
}

impl FormatWriter {
    fn write(&mut self, item: &Item) -> Result<(), LogError> {
        match (self, item) {
            (Self::Bag(b), Item::Reading(r)) => b.reading(r),
            (Self::Bag(b), Item::Tick(t)) => b.tick(t),
            (Self::Bag(b), Item::Event(e)) => b.event(e),
            (Self::Csv(c), Item::Reading(r)) => c.reading(r),
            (Self::Csv(c), Item::Tick(t)) => c.tick(t),
            (Self::Csv(_), Item::Event(_)) => Ok(()),
        }
    }

    fn finish(self) -> Result<(), LogError> {
        match self {
            Self::Bag(b) => b.finish(),
            Self::Csv(c) => c.finish(),
        }
    }
}

/// Items handed over at a time, and batches in flight at most (memory stays bounded: the run
/// waits for the writer rather than queue without end).
const BATCH: usize = 512;
const BATCHES_IN_FLIGHT: usize = 64;

/// A log being written: the run hands its items over in batches, and one thread of its own
/// encodes and writes them in order (so the bytes are the same as written inline), the way
/// rosbag2's recorder keeps writing off the robot's control loop.
pub struct LogWriter {
    batch: Vec<Item>,
    sender: Option<std::sync::mpsc::SyncSender<Vec<Item>>>,
    worker: Option<std::thread::JoinHandle<Result<(), LogError>>>,
}

impl LogWriter {
    /// Starts a log of `format` at `path` (the file or folder is claimed before this returns).
    pub fn create(format: LogFormat, path: &Path, prepared: &Prepared) -> Result<Self, LogError> {
        let mut writer = match format {
            LogFormat::Rosbag2 => FormatWriter::Bag(Box::new(bag::BagWriter::create(path, prepared)?)),
            LogFormat::Csv => FormatWriter::Csv(Box::new(csv_log::CsvLogWriter::create(path)?)),
        };
        let (sender, receiver) = std::sync::mpsc::sync_channel::<Vec<Item>>(BATCHES_IN_FLIGHT);
        let worker = std::thread::Builder::new()
            .name("waymark-log".into())
            .spawn(move || {
                for batch in receiver {
                    for item in &batch {
                        writer.write(item)?;
                    }
                }
                writer.finish()
            })
            .map_err(|e| LogError::Io { path: path.to_path_buf(), error: e })?;
        Ok(Self { batch: Vec::with_capacity(BATCH), sender: Some(sender), worker: Some(worker) })
    }

    fn push(&mut self, item: Item) {
        self.batch.push(item);
        if self.batch.len() >= BATCH {
            self.hand_over();
        }
    }

    fn hand_over(&mut self) {
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        // A writer that failed has stopped listening; its error comes out of `finish`.
        if self.sender.as_ref().is_some_and(|s| s.send(batch).is_err()) {
            self.sender = None;
        }
    }

    pub fn reading(&mut self, reading: &Reading) {
        self.push(Item::Reading(*reading));
    }

    pub fn tick(&mut self, tick: &LogTick) {
        self.push(Item::Tick(*tick));
    }

    pub fn event(&mut self, event: &EventLine) {
        self.push(Item::Event(event.clone()));
    }

    /// Hands over what is left, waits for the writer, and reports its first error.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.hand_over();
        self.sender = None;
        match self.worker.take().map(|w| w.join()) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(LogError::Refused("the log writer stopped unexpectedly".into())),
            None => Ok(()),
        }
    }
}

/// Hands a run's readings, ticks and events to a log, and nothing else.
struct LogOnly {
    log: LogWriter,
}

impl crate::runner::RunSink for LogOnly {
    fn row(&mut self, _row: &crate::record::TrajectoryRow) {}
    fn event(&mut self, event: EventLine) {
        self.log.event(&event);
    }
    fn reading(&mut self, reading: &Reading) {
        self.log.reading(reading);
    }
    fn tick(&mut self, tick: &LogTick) {
        self.log.tick(tick);
    }
}

/// Runs `prepared` writing only its log (`format` at `path`), and returns its summary.
pub fn run_logged(prepared: &Prepared, format: LogFormat, path: &Path) -> Result<crate::Summary, LogError> {
    let mut sink = LogOnly { log: LogWriter::create(format, path, prepared)? };
    let options = crate::RunOptions {
        trajectory: false,
        events: true,
        histograms_at_us: None,
        log: true,
        frames_every_us: None,
    };
    let (summary, _) = crate::runner::run_into(prepared, options, &mut sink, None);
    sink.log.finish().map(|()| summary)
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
