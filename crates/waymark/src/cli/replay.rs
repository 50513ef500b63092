//! `waymark replay LOG [--scenario FILE] [--out DIR]`.

use super::stream::RunFiles;
use super::{bad, own, single_overrides, Failure, Printer};
use anyhow::Context as _;
use clap::Args;
use std::path::PathBuf;
use waymark::log::read::{read, Recording};
use waymark::log::replay::{replay as replay_log, CommandRow};
use waymark::log::LogError;
use waymark::plots::{self, Series};

#[derive(Args)]
pub struct ReplayArgs {
    /// The log: a bag folder, its .mcap file, or a CSV log.
    log: PathBuf,
    /// The scenario (robot, map, route, navigator settings) [default: the one attached to the
    /// bag; a CSV log needs this].
    #[arg(long, value_name = "FILE")]
    scenario: Option<PathBuf>,
    /// Output folder [default: out/<scenario name>/replay].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Set a scenario key by dotted path, as for `run` (repeatable): to replay with other
    /// navigator settings.
    #[arg(long = "set", value_name = "KEY=V")]
    set: Vec<String>,
}

fn scenario_of(args: &ReplayArgs, rec: &Recording) -> Result<waymark::Prepared, Failure> {
    let overrides = single_overrides(&args.set)?;
    let prepared = match (&args.scenario, &rec.scenario) {
        (Some(path), _) => waymark::load_file(path, &overrides),
        (None, Some(text)) => {
            let label = format!("{} (attached scenario.toml)", args.log.display());
            waymark::load_str(text, &label, &overrides)
        }
        (None, None) => {
            return Err(bad(format!(
                "{}: no scenario is attached to this log; give one with --scenario FILE",
                args.log.display()
            )))
        }
    };
    prepared.map_err(|e| Failure::BadInput(e.into()))
}

pub fn replay(args: ReplayArgs, print: Printer) -> Result<(), Failure> {
    let rec = read(&args.log).map_err(|e| match e {
        LogError::Io { .. }
        | LogError::Refused(_)
        | LogError::Mcap(_)
        | LogError::Cdr(_)
        | LogError::Csv(_) => Failure::BadInput(
            anyhow::Error::from(e).context(format!("cannot read the log {}", args.log.display())),
        ),
    })?;
    if rec.first_stamp().is_none() {
        return Err(bad(format!("{}: a log with readings (it holds none)", args.log.display())));
    }
    let prepared = scenario_of(&args, &rec)?;
    let span = rec.last_stamp().unwrap_or(0) - rec.first_stamp().unwrap_or(0);
    let ticks = span / prepared.dt_us.max(1) + 1;
    if ticks as f64 > waymark::scenario::bounds::MAX_TICKS {
        return Err(bad(format!(
            "{}: a log of at most {:e} control periods ({} s of dt_s), this one spans {:.1} s",
            args.log.display(),
            waymark::scenario::bounds::MAX_TICKS,
            prepared.scenario.dt_s,
            span as f64 * 1e-6
        )));
    }
    let dir = super::out_dir(&args.out, &prepared, "replay");
    let mut out = own(&dir)?;
    let mut files = RunFiles::create(&dir).with_context(|| format!("cannot write in {}", dir.display()))?;
    let commands_partial = dir.join(".commands.csv.partial");
    let file = std::fs::File::create(&commands_partial)
        .with_context(|| format!("cannot write {}", commands_partial.display()))?;
    let mut commands = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let mut command_error = None;
    let mut write_command = |row: &CommandRow| {
        if let Err(e) = commands.serialize(row) {
            command_error.get_or_insert(e);
        }
    };
    let summary = replay_log(&prepared, &rec, &mut files, &mut write_command);
    if let Some(e) = command_error {
        return Err(anyhow::Error::from(e).context("cannot write commands.csv").into());
    }
    commands.flush().context("cannot write commands.csv")?;
    drop(commands);
    out.adopt(&commands_partial, "commands.csv").context("cannot write commands.csv")?;
    let kept = files.finish(&mut out, "")?;
    let title = format!("{} (replay of {})", prepared.scenario.name, args.log.display());
    if summary.truth.is_some() {
        let series = [Series { label: prepared.mode.name(), rows: &kept.rows }];
        let scene = super::run::scene(&prepared);
        out.record(
            plots::trajectory(&dir, "trajectory", &title, &scene, &series).map_err(anyhow::Error::from)?,
        );
        out.record(plots::time_plots(&dir, &title, &kept.rows, &kept.timeline).map_err(anyhow::Error::from)?);
    }
    let page = waymark::report::Report {
        title,
        subtitle: format!("{} readings over {:.2} s", summary.readings, summary.duration_s),
        summaries: vec![(
            "summary.json".into(),
            serde_json::to_value(&summary).context("cannot serialise summary.json")?,
        )],
        plots: super::pages::plots_of(&dir, &super::pages::RUN_PLOTS),
        animation: None,
        crossings: kept.timeline.crossings,
    };
    super::pages::write_page(&mut out, "", &page)?;
    let json = serde_json::to_string_pretty(&summary).context("cannot serialise summary.json")? + "\n";
    out.write("summary.json", &json).context("cannot write summary.json")?;
    out.finish().with_context(|| format!("cannot finish {}", dir.display()))?;
    print.line(&format!(
        "replayed {} ({} readings, {:.2} s): final mode {}, magnets {}/{} accepted, {}",
        args.log.display(),
        summary.readings,
        summary.duration_s,
        summary.final_mode,
        summary.magnets_accepted,
        summary.magnets_detected,
        summary.truth.map_or("no ground truth in the log".to_string(), |t| format!(
            "estimation rmse {:.4} m against the log's ground truth",
            t.estimation.rmse_m
        ))
    ));
    print.line(&format!("wrote {}", dir.display()));
    print.json(&summary);
    Ok(())
}
