//! A run's files written as it goes: `trajectory.csv` and `events.jsonl` streamed to temporary
//! files in the output folder (renamed into place when the run ends), and a decimated copy of
//! the rows for the plots (every n-th row for the paths on the floor, and each time column's
//! extremes of what the time plots draw), so that memory does not grow with the run's length.

use std::fs::File;
use std::io::{self, BufWriter, Write as _};
use std::path::{Path, PathBuf};
use waymark::event_line::{to_jsonl, EventLine};
use waymark::log::{LogTick, LogWriter};
use waymark::outdir::OwnedDir;
use waymark::plots::decimate::RowKeeper;
use waymark::plots::marks::Timeline;
use waymark::record::TrajectoryRow;
use waymark::report::frames::Frame;
use waymark::runner::RunSink;
use waymark_core::navigator::Reading;

/// Rows kept for the paths on the floor: between this and twice this many, evenly spaced, the
/// stride doubling as the run goes (every row is in `trajectory.csv`).
const PLOT_ROWS: u64 = 20_000;
/// Time columns whose extremes are kept for the time plots: between this and twice this many,
/// whatever the run's length (more than a plot has pixel columns).
const PLOT_COLUMNS: u64 = 2_000;

/// What a run keeps for its plots and report.
pub struct Kept {
    /// Rows in time order: every n-th, and each time column's extremes of what is plotted.
    pub rows: Vec<TrajectoryRow>,
    pub timeline: Timeline,
    pub frames: Vec<Frame>,
}

pub struct RunFiles {
    dir: PathBuf,
    trajectory: csv::Writer<BufWriter<File>>,
    events: BufWriter<File>,
    stride: u64,
    seen: u64,
    last: Option<TrajectoryRow>,
    /// The rows the plots read.
    pub kept: Vec<TrajectoryRow>,
    extremes: RowKeeper,
    /// The avoidance intervals and magnet crossings.
    timeline: Timeline,
    /// The report's animation frames.
    frames: Vec<Frame>,
    error: Option<io::Error>,
    /// The run's log (`run --log`), if asked for.
    log: Option<LogWriter>,
}

fn partial(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.partial"))
}

impl RunFiles {
    /// Starts the two streams in `dir`.
    pub fn create(dir: &Path) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let trajectory =
            csv::Writer::from_writer(BufWriter::new(File::create(partial(dir, "trajectory.csv"))?));
        let events = BufWriter::new(File::create(partial(dir, "events.jsonl"))?);
        Ok(Self {
            dir: dir.to_path_buf(),
            trajectory,
            events,
            stride: 1,
            seen: 0,
            last: None,
            kept: Vec::new(),
            extremes: RowKeeper::new(&waymark::plots::PLOTTED, PLOT_COLUMNS),
            timeline: Timeline::default(),
            frames: Vec::new(),
            error: None,
            log: None,
        })
    }

    /// Also writes the run to `log` as it goes.
    pub fn with_log(mut self, log: Option<LogWriter>) -> Self {
        self.log = log;
        self
    }

    /// Flushes both streams and moves them into place in `out` (under `sub`).
    /// Gives what the plots and the report read.
    pub fn finish(mut self, out: &mut OwnedDir, sub: &str) -> anyhow::Result<Kept> {
        if let Some(e) = self.error.take() {
            return Err(e.into());
        }
        if let Some(log) = self.log.take() {
            log.finish().map_err(|e| anyhow::Error::from(e).context("cannot write the log"))?;
        }
        if let Some(last) = self.last.filter(|_| (self.seen - 1) % self.stride != 0) {
            self.kept.push(last);
        }
        self.trajectory.flush()?;
        self.events.flush()?;
        for name in ["trajectory.csv", "events.jsonl"] {
            let relative = if sub.is_empty() { name.to_string() } else { format!("{sub}/{name}") };
            out.adopt(&partial(&self.dir, name), &relative)?;
        }
        let mut rows = self.kept;
        rows.extend(self.extremes.finish());
        rows.sort_by_key(|r| r.t_us);
        rows.dedup_by_key(|r| r.t_us);
        Ok(Kept { rows, timeline: self.timeline.finish(), frames: self.frames })
    }
}

impl RunSink for RunFiles {
    fn row(&mut self, row: &TrajectoryRow) {
        if let Err(e) = self.trajectory.serialize(row) {
            self.error.get_or_insert(e.into());
        }
        if self.seen % self.stride == 0 {
            self.kept.push(*row);
            if self.kept.len() as u64 > 2 * PLOT_ROWS {
                // Every other kept row is every (2·stride)-th row: the stride doubles.
                let mut index = 0;
                self.kept.retain(|_| {
                    index += 1;
                    index % 2 == 1
                });
                self.stride *= 2;
            }
        }
        self.extremes.push(row);
        self.timeline.observe_row(row);
        self.seen += 1;
        self.last = Some(*row);
    }

    fn event(&mut self, event: EventLine) {
        self.timeline.observe_event(&event);
        if let Err(e) = self.events.write_all(to_jsonl(&event).as_bytes()) {
            self.error.get_or_insert(e);
        }
        if let Some(log) = self.log.as_mut() {
            log.event(&event);
        }
    }

    fn reading(&mut self, reading: &Reading) {
        if let Some(log) = self.log.as_mut() {
            log.reading(reading);
        }
    }

    fn frame(&mut self, frame: &Frame) {
        self.frames.push(frame.clone());
    }

    fn tick(&mut self, tick: &LogTick) {
        if let Some(log) = self.log.as_mut() {
            log.tick(tick);
        }
    }
}
