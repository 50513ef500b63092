//! `waymark sweep`: Monte Carlo over seeds, per estimator mode and swept value, on all cores.

use super::{bad, own, path_component, Failure, ModeArg, Printer};
use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use waymark::sweep::{run_seeds, runs_csv_header, runs_csv_rows, summarise, SweepSummary};
use waymark::{plots, Override, Prepared};
use waymark_core::navigator::EstimatorMode;

#[derive(Args)]
#[command(group(clap::ArgGroup::new("which_seeds").required(true).args(["runs", "seeds"])))]
pub struct SweepArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Seeds 1..=N (one of --runs and --seeds is required).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    runs: Option<u64>,
    /// Seeds A..B, inclusive (one of --runs and --seeds is required).
    #[arg(long, value_name = "A..B")]
    seeds: Option<String>,
    /// Output folder [default: out/<scenario name>/sweep]; the command replaces the files it
    /// wrote there last time and leaves every other file alone.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads, at least 1 [default: all cores].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Estimator mode [default: the scenario's estimator.mode].
    #[arg(long, value_enum, value_name = "MODE", conflicts_with = "all_modes")]
    estimator: Option<ModeArg>,
    /// Every estimator mode, side by side.
    #[arg(long)]
    all_modes: bool,
    /// Sweep a scenario key over values, e.g. sensors.imu.gyro_bias_dps=0,0.03,0.1 (repeatable:
    /// several form their Cartesian product).
    #[arg(long = "set", value_name = "KEY=V1,V2,...")]
    set: Vec<String>,
}

fn seeds(args: &SweepArgs) -> Result<Vec<u64>, Failure> {
    match (&args.runs, &args.seeds) {
        (Some(n), None) if *n > 0 => Ok((1..=*n).collect()),
        (None, Some(range)) => {
            let (a, b) =
                range.split_once("..").ok_or_else(|| bad(format!("--seeds {range}: expected A..B")))?;
            let (a, b): (u64, u64) = (
                a.trim().parse().map_err(|_| bad(format!("--seeds {range}: A is not a whole number")))?,
                b.trim().parse().map_err(|_| bad(format!("--seeds {range}: B is not a whole number")))?,
            );
            if a > b {
                return Err(bad(format!("--seeds {range}: A must not exceed B")));
            }
            Ok((a..=b).collect())
        }
        _ => Err(bad("sweep needs --runs N (N > 0) or --seeds A..B".into())),
    }
}

/// One combination: the mode, the swept (key, value) pairs, the prepared scenario.
struct Combination {
    mode: EstimatorMode,
    values: Vec<(String, String)>,
    prepared: Prepared,
}

impl Combination {
    fn dir(&self, root: &Path, nested: bool) -> PathBuf {
        if !nested {
            return root.to_path_buf();
        }
        let mut dir = root.join(self.mode.name());
        for (k, v) in &self.values {
            // One component each, whatever the value holds (`/`, `..`): never out of --out.
            dir = dir.join(path_component(&format!("{k}={v}")));
        }
        dir
    }

    fn rerun_flags(&self) -> String {
        let mut flags = format!(" --estimator {}", self.mode.name());
        for (k, v) in &self.values {
            flags.push_str(&format!(" --set {k}={v}"));
        }
        flags
    }
}

/// Splits `KEY=V1,V2` into the key and its values (an array value `[..]` is kept whole).
fn swept(text: &str) -> Result<(String, Vec<String>), Failure> {
    let o = Override::parse(text).ok_or_else(|| bad(format!("--set {text}: expected KEY=V1,V2,...")))?;
    let values = if o.value.starts_with('[') {
        vec![o.value.clone()]
    } else {
        o.value.split(',').map(|v| v.trim().to_string()).collect()
    };
    if values.iter().any(|v| v.is_empty()) {
        return Err(bad(format!("--set {text}: an empty value")));
    }
    Ok((o.key, values))
}

fn combinations(args: &SweepArgs) -> Result<Vec<Combination>, Failure> {
    let sets = args.set.iter().map(|s| swept(s)).collect::<Result<Vec<_>, _>>()?;
    let mut products: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for (key, values) in &sets {
        products = products
            .iter()
            .flat_map(|p| values.iter().map(move |v| [p.clone(), vec![(key.clone(), v.clone())]].concat()))
            .collect();
    }
    let base = waymark::load_file(&args.scenario, &[]).map_err(|e| Failure::BadInput(e.into()))?;
    // The mode names to run: every mode, the one asked for, or the scenario's own.
    let modes: Vec<String> = if args.all_modes {
        EstimatorMode::ALL.into_iter().map(|m| m.name().to_string()).collect()
    } else {
        vec![args.estimator.map_or_else(|| base.estimator.mode.clone(), |m| m.mode().name().to_string())]
    };
    let mut out = Vec::new();
    for mode_name in &modes {
        for values in &products {
            let mut overrides: Vec<Override> =
                values.iter().map(|(k, v)| Override { key: k.clone(), value: v.clone() }).collect();
            overrides.push(Override { key: "estimator.mode".into(), value: format!("\"{mode_name}\"") });
            let scenario =
                waymark::load_file(&args.scenario, &overrides).map_err(|e| Failure::BadInput(e.into()))?;
            let prepared = Prepared::new(scenario).map_err(|e| bad(e.to_string()))?;
            out.push(Combination { mode: prepared.mode, values: values.clone(), prepared });
        }
    }
    Ok(out)
}

pub fn sweep(args: SweepArgs, print: Printer) -> Result<(), Failure> {
    let seeds = seeds(&args)?;
    let combos = combinations(&args)?;
    let nested = args.all_modes || !args.set.is_empty();
    let name = combos.first().map(|c| c.prepared.scenario.name.clone()).unwrap_or_default();
    let root = args.out.clone().unwrap_or_else(|| Path::new("out").join(path_component(&name)).join("sweep"));
    let mut out = own(&root)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = args.jobs {
        pool = pool.num_threads(jobs as usize);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let bar = ProgressBar::new((seeds.len() * combos.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let results: Vec<Vec<waymark::Summary>> =
        pool.install(|| combos.iter().map(|c| run_seeds(&c.prepared, &seeds, &|| bar.inc(1))).collect());
    bar.finish_and_clear();

    let keys: Vec<String> =
        args.set.iter().filter_map(|s| s.split_once('=').map(|(k, _)| k.trim().to_string())).collect();
    let mut csv = runs_csv_header(&keys);
    let mut summaries: Vec<(String, SweepSummary, Vec<waymark::Summary>)> = Vec::new();
    for (combo, runs) in combos.iter().zip(results) {
        let summary = summarise(&name, combo.mode.name(), &runs);
        let relative = combo.dir(Path::new(""), nested).join("sweep.json");
        let json = serde_json::to_string_pretty(&summary).context("cannot serialise sweep.json")? + "\n";
        out.write(&relative.to_string_lossy(), &json)
            .with_context(|| format!("cannot write {}", root.join(&relative).display()))?;
        let values: Vec<String> = combo.values.iter().map(|(_, v)| v.clone()).collect();
        runs_csv_rows(&mut csv, combo.mode.name(), &values, &runs);
        let label = std::iter::once(combo.mode.name().to_string())
            .chain(combo.values.iter().map(|(k, v)| format!("{k}={v}")))
            .collect::<Vec<_>>()
            .join(" ");
        report(print, &label, &summary, &args.scenario, &combo.rerun_flags());
        summaries.push((label, summary, runs));
    }
    out.write("runs.csv", &csv).context("cannot write runs.csv")?;
    let curves: Vec<(String, Vec<f64>, Vec<f64>)> = summaries
        .iter()
        .map(|(label, _, runs)| {
            (
                label.clone(),
                runs.iter().map(|s| s.final_position_error_m).collect(),
                runs.iter().map(|s| s.cross_track.rmse_m).collect(),
            )
        })
        .collect();
    out.record(plots::sweep_distributions(&root, &name, &curves).map_err(anyhow::Error::from)?);
    out.finish().with_context(|| format!("cannot finish {}", root.display()))?;
    print.line(&format!("wrote {}", root.display()));
    let figures: Vec<serde_json::Value> = summaries
        .iter()
        .map(|(label, summary, _)| serde_json::json!({ "combination": label, "sweep": summary }))
        .collect();
    print.json(&figures);
    Ok(())
}

fn report(print: Printer, label: &str, s: &SweepSummary, scenario: &Path, flags: &str) {
    let p = |e: &Option<waymark::sweep::ErrorStats>| {
        e.as_ref().map_or("-".to_string(), |e| format!("p50 {:.4} p95 {:.4} max {:.4}", e.p50, e.p95, e.max))
    };
    print.line(&format!(
        "{label}: {} runs, arrived {:.1} %, reached goal {:.1} %, collisions {}; final error {}",
        s.runs,
        100.0 * s.arrived_rate,
        100.0 * s.reached_goal_rate,
        s.collisions,
        p(&s.final_position_error_m)
    ));
    if let Some(w) = s.worst.first() {
        print.line(&format!(
            "  worst: seed {} (final error {:.4} m): waymark run {} --seed {}{flags}",
            w.seed,
            w.final_position_error_m,
            scenario.display(),
            w.seed
        ));
    }
}
