//! `waymark run` and `waymark compare`.

use super::pages;
use super::stream::{Kept, RunFiles};
use super::{own, Failure, Printer};
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use waymark::log::{LogError, LogFormat, LogWriter};
use waymark::outdir::OwnedDir;
use waymark::plots::{self, Scene, Series};
use waymark::{output, runner, Prepared, RunOptions};
use waymark_core::navigator::EstimatorMode;

const ALL: RunOptions =
    RunOptions { trajectory: true, events: true, histograms_at_us: None, log: false, frames_every_us: None };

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
    let options = RunOptions { histograms_at_us, log: writer.is_some(), ..with_frames(&prepared) };
    let (summary, kept, histograms) = stream_run(&prepared, options, &mut out, "", writer)?;
    if let (None, Some(t)) = (&histograms, histograms_at_s) {
        print.line(&format!("no VFH+ histograms at t = {t} s: avoidance is off, or the run ended before"));
    }
    pages::run_pages(&mut out, "", &prepared, kept, histograms.as_ref(), &summary)?;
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

/// Everything kept, and the report's animation frames.
fn with_frames(prepared: &Prepared) -> RunOptions {
    RunOptions {
        frames_every_us: Some(waymark::report::frame_period_us(prepared.scenario.max_time_s)),
        ..ALL
    }
}

/// The overlay plots of `compare`, and each mode's plots.
const COMPARE_PLOTS: [(&str, &str); 2] = [
    ("compare_trajectory", "The three estimators' true paths on the floor"),
    ("compare_error", "Tracking and estimation error by estimator"),
];

pub fn compare(prepared: Prepared, dir: &Path, print: Printer) -> Result<(), Failure> {
    let mut out = own(dir)?;
    let mut runs = Vec::new();
    for mode in EstimatorMode::ALL {
        let p = prepared.clone().with_mode(mode);
        let (summary, kept, _) = stream_run(&p, with_frames(&p), &mut out, mode.name(), None)?;
        let rows = kept.rows.clone();
        pages::run_pages(&mut out, mode.name(), &p, kept, None, &summary)?;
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
    let mut figures = pages::plots_of(dir, &COMPARE_PLOTS);
    for (mode, _, _) in &runs {
        let captions: Vec<(String, String)> = pages::RUN_PLOTS[..4]
            .iter()
            .map(|(stem, caption)| (format!("{}/{stem}", mode.name()), format!("{}: {caption}", mode.name())))
            .collect();
        let stems: Vec<(&str, &str)> = captions.iter().map(|(s, c)| (s.as_str(), c.as_str())).collect();
        figures.extend(pages::plots_of(dir, &stems));
    }
    let page = waymark::report::Report {
        title,
        subtitle: "each estimator's own page, with its animation, is report.html in its folder".into(),
        summaries: runs
            .iter()
            .map(|(m, s, _)| Ok((m.name().to_string(), serde_json::to_value(s)?)))
            .collect::<anyhow::Result<_>>()?,
        plots: figures,
        animation: None,
        crossings: Vec::new(),
    };
    pages::write_page(&mut out, "", &page)?;
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&format!("wrote {}", dir.display()));
    print.json(&runs.iter().map(|(_, s, _)| s).collect::<Vec<_>>());
    Ok(())
}

/// A run's summary, what it kept for its plots and report, and the histograms asked for.
type Streamed = (waymark::Summary, Kept, Option<waymark::HistogramSnapshot>);

/// One run streamed into `out` (under `sub`).
fn stream_run(
    prepared: &Prepared,
    options: RunOptions,
    out: &mut OwnedDir,
    sub: &str,
    log: Option<LogWriter>,
) -> anyhow::Result<Streamed> {
    let dir = out.root().join(sub);
    let mut files =
        RunFiles::create(&dir).with_context(|| format!("cannot write in {}", dir.display()))?.with_log(log);
    let (summary, histograms) =
        runner::run_into(prepared, options, &mut files, Some(super::interrupt_flag()));
    let kept = files.finish(out, sub).with_context(|| format!("cannot write in {}", dir.display()))?;
    Ok((summary, kept, histograms))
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
    Scene::of(prepared)
}

/// The one-line summary of a run: how it ended, and its figures.
fn summary_line(s: &waymark::Summary) -> String {
    let clearance = s.min_clearance_m.map_or("-".to_string(), |c| format!("{c:.3} m"));
    // `stopped` says why, in the name summary.json gives it.
    let reason = s
        .stop_reason
        .and_then(|r| serde_json::to_value(r).ok())
        .and_then(|v| v.as_str().map(|r| format!(" ({r})")))
        .unwrap_or_default();
    format!(
        "{:<17} outcome={}{reason} reached_goal={} collided={} min_clearance={} final_error={:.4} m cross_track_rmse={:.4} m estimation_rmse={:.4} m magnets {}/{}/{} t={:.2} s",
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
