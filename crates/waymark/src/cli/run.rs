//! `waymark run` and `waymark compare`.

use super::{create, out_dir, Failure};
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use waymark::plots::{self, Scene, Series};
use waymark::{output, runner, Prepared, RunOptions, RunOutput};
use waymark_core::navigator::EstimatorMode;

const ALL: RunOptions = RunOptions { trajectory: true, events: true, histograms_at_us: None };

pub fn run(prepared: Prepared, out: Option<PathBuf>, histograms_at_s: Option<f64>) -> Result<(), Failure> {
    let dir = out_dir(out, &prepared);
    let histograms_at_us = histograms_at_s.map(|t| (t * 1e6).round() as u64);
    let result = runner::run(&prepared, RunOptions { histograms_at_us, ..ALL });
    write_run(&dir, &result)?;
    let title =
        format!("{} ({}, seed {})", prepared.scenario.name, prepared.mode.name(), prepared.scenario.seed);
    plots::trajectory(
        &dir,
        "trajectory",
        &title,
        &scene(&prepared),
        &[Series { label: prepared.mode.name(), rows: &result.trajectory }],
    )
    .map_err(anyhow::Error::from)?;
    plots::time_plots(&dir, &title, &result.trajectory).map_err(anyhow::Error::from)?;
    match (&result.histograms, histograms_at_s) {
        (Some(snapshot), _) => plots::histograms(&dir, snapshot).map_err(anyhow::Error::from)?,
        (None, Some(t)) => {
            say(&format!("no VFH+ histograms at t = {t} s: avoidance is off, or the run ended before"))
        }
        (None, None) => {}
    }
    print_line(&result);
    say(&format!("wrote {}", dir.display()));
    Ok(())
}

pub fn compare(prepared: Prepared, out: Option<PathBuf>) -> Result<(), Failure> {
    let dir = out_dir(out, &prepared);
    let runs: Vec<(EstimatorMode, RunOutput)> = EstimatorMode::ALL
        .into_iter()
        .map(|mode| {
            let p = prepared.clone().with_mode(mode);
            (mode, runner::run(&p, ALL))
        })
        .collect();
    for (mode, r) in &runs {
        write_run(&dir.join(mode.name()), r)?;
        print_line(r);
    }
    let series: Vec<Series> =
        runs.iter().map(|(m, r)| Series { label: m.name(), rows: &r.trajectory }).collect();
    let title = format!("{} (seed {}): three estimators", prepared.scenario.name, prepared.scenario.seed);
    plots::trajectory(&dir, "compare_trajectory", &title, &scene(&prepared), &series)
        .map_err(anyhow::Error::from)?;
    plots::compare_errors(&dir, &title, &series).map_err(anyhow::Error::from)?;
    say(&format!("wrote {}", dir.display()));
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

fn write_run(dir: &Path, result: &RunOutput) -> anyhow::Result<()> {
    create(dir)?;
    let files = [
        ("summary.json", output::summary_json(&result.summary)),
        ("trajectory.csv", output::trajectory_csv(&result.trajectory)),
        ("events.jsonl", output::events_jsonl(&result.events)),
    ];
    for (name, text) in files {
        output::write(dir, name, &text)
            .with_context(|| format!("cannot write {}", dir.join(name).display()))?;
    }
    Ok(())
}

fn print_line(result: &RunOutput) {
    let s = &result.summary;
    say(&format!(
        "{:<17} arrived={} reached_goal={} final_error={:.4} m cross_track_rmse={:.4} m estimation_rmse={:.4} m magnets {}/{}/{} t={:.2} s",
        s.estimator, s.arrived, s.reached_goal, s.final_position_error_m, s.cross_track.rmse_m, s.estimation.rmse_m,
        s.magnets.crossed, s.magnets.detected, s.magnets.accepted, s.sim_time_s
    ));
}

/// One line to stdout; a closed pipe (`waymark compare | head -1`) is not an error.
pub(super) fn say(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{line}");
}
