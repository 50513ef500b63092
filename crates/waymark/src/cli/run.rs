//! `waymark run` and `waymark compare`.

use super::{own, Failure, Printer};
use anyhow::Context as _;
use std::path::Path;
use waymark::outdir::OwnedDir;
use waymark::plots::{self, Scene, Series};
use waymark::{output, runner, Prepared, RunOptions, RunOutput};
use waymark_core::navigator::EstimatorMode;

const ALL: RunOptions = RunOptions { trajectory: true, events: true, histograms_at_us: None };

pub fn run(
    prepared: Prepared,
    dir: &Path,
    histograms_at_s: Option<f64>,
    print: Printer,
) -> Result<(), Failure> {
    let mut out = own(dir)?;
    let histograms_at_us = histograms_at_s.map(|t| (t * 1e6).round() as u64);
    let result = runner::run(&prepared, RunOptions { histograms_at_us, ..ALL });
    write_run(&mut out, "", &result)?;
    let title =
        format!("{} ({}, seed {})", prepared.scenario.name, prepared.mode.name(), prepared.scenario.seed);
    let series = [Series { label: prepared.mode.name(), rows: &result.trajectory }];
    out.record(
        plots::trajectory(dir, "trajectory", &title, &scene(&prepared), &series)
            .map_err(anyhow::Error::from)?,
    );
    out.record(plots::time_plots(dir, &title, &result.trajectory).map_err(anyhow::Error::from)?);
    match (&result.histograms, histograms_at_s) {
        (Some(snapshot), _) => out.record(plots::histograms(dir, snapshot).map_err(anyhow::Error::from)?),
        (None, Some(t)) => {
            print.line(&format!("no VFH+ histograms at t = {t} s: avoidance is off, or the run ended before"))
        }
        (None, None) => {}
    }
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&summary_line(&result));
    print.line(&format!("wrote {}", dir.display()));
    print.json(&result.summary);
    Ok(())
}

pub fn compare(prepared: Prepared, dir: &Path, print: Printer) -> Result<(), Failure> {
    let mut out = own(dir)?;
    let runs: Vec<(EstimatorMode, RunOutput)> = EstimatorMode::ALL
        .into_iter()
        .map(|mode| {
            let p = prepared.clone().with_mode(mode);
            (mode, runner::run(&p, ALL))
        })
        .collect();
    for (mode, r) in &runs {
        write_run(&mut out, mode.name(), r)?;
        print.line(&summary_line(r));
    }
    let series: Vec<Series> =
        runs.iter().map(|(m, r)| Series { label: m.name(), rows: &r.trajectory }).collect();
    let title = format!("{} (seed {}): three estimators", prepared.scenario.name, prepared.scenario.seed);
    out.record(
        plots::trajectory(dir, "compare_trajectory", &title, &scene(&prepared), &series)
            .map_err(anyhow::Error::from)?,
    );
    out.record(plots::compare_errors(dir, &title, &series).map_err(anyhow::Error::from)?);
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&format!("wrote {}", dir.display()));
    print.json(&runs.iter().map(|(_, r)| &r.summary).collect::<Vec<_>>());
    Ok(())
}

fn scene(prepared: &Prepared) -> Scene<'_> {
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

fn write_run(out: &mut OwnedDir, sub: &str, result: &RunOutput) -> anyhow::Result<()> {
    let files = [
        ("summary.json", output::summary_json(&result.summary)),
        ("trajectory.csv", output::trajectory_csv(&result.trajectory)),
        ("events.jsonl", output::events_jsonl(&result.events)),
    ];
    for (name, text) in files {
        let relative = if sub.is_empty() { name.to_string() } else { format!("{sub}/{name}") };
        out.write(&relative, &text)
            .with_context(|| format!("cannot write {}", out.root().join(&relative).display()))?;
    }
    Ok(())
}

/// The one-line summary of a run: how it ended, and its figures.
fn summary_line(result: &RunOutput) -> String {
    let s = &result.summary;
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
