//! A run's files written as it goes: `trajectory.csv` and `events.jsonl` streamed to temporary
//! files in the output folder (renamed into place when the run ends), and a decimated copy of
//! the rows for the plots, so that memory does not grow with the run's length.

use std::fs::File;
use std::io::{self, BufWriter, Write as _};
use std::path::{Path, PathBuf};
use waymark::outdir::OwnedDir;
use waymark::output::{events_jsonl_line, trajectory_csv_row, TRAJECTORY_HEADER};
use waymark::record::{EventRecord, TrajectoryRow};
use waymark::runner::RunSink;

/// Rows kept for the plots at the most (a decimated run; every row is in `trajectory.csv`).
const PLOT_ROWS: u64 = 20_000;

pub struct RunFiles {
    dir: PathBuf,
    trajectory: BufWriter<File>,
    events: BufWriter<File>,
    line: String,
    stride: u64,
    seen: u64,
    last: Option<TrajectoryRow>,
    /// The rows the plots read.
    pub kept: Vec<TrajectoryRow>,
    error: Option<io::Error>,
}

fn partial(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.partial"))
}

impl RunFiles {
    /// Starts the two streams in `dir` for a run of at most `ticks` rows.
    pub fn create(dir: &Path, ticks: u64) -> io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let mut trajectory = BufWriter::new(File::create(partial(dir, "trajectory.csv"))?);
        writeln!(trajectory, "{TRAJECTORY_HEADER}")?;
        let events = BufWriter::new(File::create(partial(dir, "events.jsonl"))?);
        Ok(Self {
            dir: dir.to_path_buf(),
            trajectory,
            events,
            line: String::new(),
            stride: ticks.div_ceil(PLOT_ROWS).max(1),
            seen: 0,
            last: None,
            kept: Vec::new(),
            error: None,
        })
    }

    fn write(&mut self, to_trajectory: bool) {
        let out = if to_trajectory { &mut self.trajectory } else { &mut self.events };
        if let Err(e) = out.write_all(self.line.as_bytes()) {
            self.error.get_or_insert(e);
        }
        self.line.clear();
    }

    /// Flushes both streams and moves them into place in `out` (under `sub`).
    pub fn finish(mut self, out: &mut OwnedDir, sub: &str) -> io::Result<Vec<TrajectoryRow>> {
        if let Some(e) = self.error.take() {
            return Err(e);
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
        Ok(self.kept)
    }
}

impl RunSink for RunFiles {
    fn row(&mut self, row: &TrajectoryRow) {
        trajectory_csv_row(&mut self.line, row);
        self.write(true);
        if self.seen % self.stride == 0 {
            self.kept.push(*row);
        }
        self.seen += 1;
        self.last = Some(*row);
    }

    fn event(&mut self, event: EventRecord) {
        events_jsonl_line(&mut self.line, &event);
        self.write(false);
    }
}
