//! `waymark run` and `waymark compare`.

use super::stream::RunFiles;
use super::{own, Failure, Printer};
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use waymark::log::{LogError, LogFormat, LogWriter};
use waymark::outdir::OwnedDir;
use waymark::plots::{self, Scene, Series};
use waymark::{output, runner, Prepared, RunOptions};
use waymark_core::navigator::EstimatorMode;

const ALL: RunOptions = RunOptions { trajectory: true, events: true, histograms_at_us: None, log: false };

pub fn run(
    prepared: Prepared,
    dir: &Path,
    histograms_at_s: Option<f64>,
    log: Option<(LogFormat, PathBuf)>,
    print: Printer,
) -> Result<(), Failure> {
    let writer = match &log {
        Some((format, path)) => Some(LogWriter::create(*format, path, &prepared).map_err(|e| match e {
            LogError::Refused(_) => Failure::BadInput(anyhow::Error::from(e).context("--log")),
            _ => Failure::Other(anyhow::Error::from(e).context("--log")),
        })?),
        None => None,
    };
    let mut out = own(dir)?;
    let histograms_at_us = histograms_at_s.map(|t| (t * 1e6).round() as u64);
    let options = RunOptions { histograms_at_us, log: writer.is_some(), ..ALL };
    let (summary, rows, histograms) = stream_run(&prepared, options, &mut out, "", writer)?;
    let title =
        format!("{} ({}, seed {})", prepared.scenario.name, prepared.mode.name(), prepared.scenario.seed);
    let series = [Series { label: prepared.mode.name(), rows: &rows }];
    out.record(
        plots::trajectory(dir, "trajectory", &title, &scene(&prepared), &series)
            .map_err(anyhow::Error::from)?,
    );
    out.record(plots::time_plots(dir, &title, &rows).map_err(anyhow::Error::from)?);
    match (&histograms, histograms_at_s) {
        (Some(snapshot), _) => out.record(plots::histograms(dir, snapshot).map_err(anyhow::Error::from)?),
        (None, Some(t)) => {
            print.line(&format!("no VFH+ histograms at t = {t} s: avoidance is off, or the run ended before"))
        }
        (None, None) => {}
    }
    // summary.json last: a folder holding one holds every other file of the run.
    write_summary(&mut out, "", &summary)?;
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&summary_line(&summary));
    print.line(&format!("wrote {}", dir.display()));
    if let Some((_, path)) = &log {
        print.line(&format!("logged {}", path.display()));
    }
    print.json(&summary);
    interrupted(&summary)
}

pub fn compare(prepared: Prepared, dir: &Path, print: Printer) -> Result<(), Failure> {
    let mut out = own(dir)?;
    let mut runs = Vec::new();
    for mode in EstimatorMode::ALL {
        let p = prepared.clone().with_mode(mode);
        let (summary, rows, _) = stream_run(&p, ALL, &mut out, mode.name(), None)?;
        write_summary(&mut out, mode.name(), &summary)?;
        print.line(&summary_line(&summary));
        interrupted(&summary)?;
        runs.push((mode, summary, rows));
    }
    let series: Vec<Series> = runs.iter().map(|(m, _, rows)| Series { label: m.name(), rows }).collect();
    let title = format!("{} (seed {}): three estimators", prepared.scenario.name, prepared.scenario.seed);
    out.record(
        plots::trajectory(dir, "compare_trajectory", &title, &scene(&prepared), &series)
            .map_err(anyhow::Error::from)?,
    );
    out.record(plots::compare_errors(dir, &title, &series).map_err(anyhow::Error::from)?);
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&format!("wrote {}", dir.display()));
    print.json(&runs.iter().map(|(_, s, _)| s).collect::<Vec<_>>());
    Ok(())
}

/// A run's summary, the rows kept for its plots, and the histograms asked for.
type Streamed = (waymark::Summary, Vec<waymark::record::TrajectoryRow>, Option<waymark::HistogramSnapshot>);

/// One run streamed into `out` (under `sub`).
fn stream_run(
    prepared: &Prepared,
    options: RunOptions,
    out: &mut OwnedDir,
    sub: &str,
    log: Option<LogWriter>,
) -> anyhow::Result<Streamed> {
    let dir = out.root().join(sub);
    let s = &prepared.scenario;
    let ticks = (s.max_time_s / s.dt_s).ceil() as u64 + 1;
    let mut files = RunFiles::create(&dir, ticks)
        .with_context(|| format!("cannot write in {}", dir.display()))?
        .with_log(log);
    let (summary, histograms) =
        runner::run_into(prepared, options, &mut files, Some(super::interrupt_flag()));
    let rows = files.finish(out, sub).with_context(|| format!("cannot write in {}", dir.display()))?;
    Ok((summary, rows, histograms))
}

fn write_summary(out: &mut OwnedDir, sub: &str, summary: &waymark::Summary) -> anyhow::Result<()> {
    let relative = if sub.is_empty() { "summary.json".to_string() } else { format!("{sub}/summary.json") };
    out.write(&relative, &output::summary_json(summary))
        .with_context(|| format!("cannot write {}", out.root().join(&relative).display()))
}

/// An interrupted run has written its files and a summary saying so; the command exits 130.
fn interrupted(summary: &waymark::Summary) -> Result<(), Failure> {
    match summary.outcome {
        waymark::metrics::Outcome::Interrupted => Err(Failure::Interrupted),
        _ => Ok(()),
    }
}

pub(crate) fn scene(prepared: &Prepared) -> Scene<'_> {
    let magnets = prepared
        .scenario
        .map
        .magnets
        .iter()
        .zip(&prepared.magnets)
        .map(|(m, p)| (m.name.clone(), *p))
        .collect();
    let obstacles = prepared.world.obstacles().iter().map(plots::outline).collect();
    Scene { route: &prepared.route, magnets, obstacles }
}

/// The one-line summary of a run: how it ended, and its figures.
fn summary_line(s: &waymark::Summary) -> String {
    let clearance = s.min_clearance_m.map_or("-".to_string(), |c| format!("{c:.3} m"));
    format!(
        "{:<17} outcome={} reached_goal={} collided={} min_clearance={} final_error={:.4} m cross_track_rmse={:.4} m estimation_rmse={:.4} m magnets {}/{}/{} t={:.2} s",
        s.estimator,
        s.outcome.name(),
        s.reached_goal,
        s.collided,
        clearance,
        s.final_position_error_m,
        s.cross_track.rmse_m,
        s.estimation.rmse_m,
        s.magnets.crossed,
        s.magnets.detected,
        s.magnets.accepted,
        s.sim_time_s
    )
}
