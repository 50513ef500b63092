//! `waymark sweep`: Monte Carlo over seeds, per estimator mode and swept value, on all cores.

use super::{bad, own, path_component, Failure, ModeArg, Printer};
use anyhow::Context as _;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use waymark::sweep::{run_seeds, Accumulator, RunsCsv, SweepSummary};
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
    /// Afterwards, run again the N worst seeds of each combination (collisions first, then the
    /// largest final error) and write each as a bag, in <combination>/logs/seed-<S>/.
    #[arg(long, value_name = "N", default_value_t = 0)]
    log_worst: usize,
}

/// The most runs `--log-worst` logs per combination.
const MAX_LOGGED: usize = 100;

/// The most runs one sweep may ask for (seeds × combinations).
const MAX_RUNS: u128 = 1_000_000_000;
/// Seeds run (in parallel) between two writes of `runs.csv`: memory is O(this), not O(runs).
const CHUNK: u64 = 4096;

fn seeds(args: &SweepArgs) -> Result<std::ops::RangeInclusive<u64>, Failure> {
    match (&args.runs, &args.seeds) {
        (Some(n), None) if *n > 0 => Ok(1..=*n),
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
            Ok(a..=b)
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

    fn label(&self) -> String {
        std::iter::once(self.mode.name().to_string())
            .chain(self.values.iter().map(|(k, v)| format!("{k}={v}")))
            .collect::<Vec<_>>()
            .join(" ")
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

/// The swept keys with their values, and the mode names, with nothing built yet.
struct Plan {
    sets: Vec<(String, Vec<String>)>,
    modes: Vec<String>,
}

impl Plan {
    fn new(args: &SweepArgs, base_mode: &str) -> Result<Self, Failure> {
        let sets = args.set.iter().map(|s| swept(s)).collect::<Result<Vec<_>, _>>()?;
        let modes: Vec<String> = if args.all_modes {
            EstimatorMode::ALL.into_iter().map(|m| m.name().to_string()).collect()
        } else {
            vec![args.estimator.map_or_else(|| base_mode.to_string(), |m| m.mode().name().to_string())]
        };
        Ok(Self { sets, modes })
    }

    /// Combinations, counted without building them (saturating: 40 keys of 2 values is 2⁴⁰).
    fn count(&self) -> u128 {
        self.sets.iter().fold(self.modes.len() as u128, |n, (_, v)| n.saturating_mul(v.len() as u128))
    }

    /// Combination `index` (modes outermost, then each key in order, the last fastest).
    fn values(&self, mut index: u128) -> (String, Vec<(String, String)>) {
        let mut values = Vec::with_capacity(self.sets.len());
        for (key, options) in self.sets.iter().rev() {
            let n = options.len() as u128;
            values.push((key.clone(), options[(index % n) as usize].clone()));
            index /= n;
        }
        values.reverse();
        (self.modes[(index as usize).min(self.modes.len() - 1)].clone(), values)
    }
}

fn combination(
    args: &SweepArgs,
    mode_name: &str,
    values: Vec<(String, String)>,
) -> Result<Combination, Failure> {
    let mut overrides: Vec<Override> =
        values.iter().map(|(k, v)| Override { key: k.clone(), value: v.clone() }).collect();
    overrides.push(Override { key: "estimator.mode".into(), value: format!("\"{mode_name}\"") });
    let prepared = waymark::load_file(&args.scenario, &overrides).map_err(|e| Failure::BadInput(e.into()))?;
    Ok(Combination { mode: prepared.mode, values, prepared })
}

pub fn sweep(args: SweepArgs, print: Printer) -> Result<(), Failure> {
    let seeds = seeds(&args)?;
    if args.log_worst > MAX_LOGGED {
        return Err(bad(format!("--log-worst {}: at most {MAX_LOGGED} logs a combination", args.log_worst)));
    }
    let base = waymark::load_file(&args.scenario, &[]).map_err(|e| Failure::BadInput(e.into()))?;
    let plan = Plan::new(&args, base.scenario.estimator.mode.name())?;
    let combos = plan.count();
    let per_combo = (*seeds.end() - *seeds.start()) as u128 + 1;
    if combos.saturating_mul(per_combo) > MAX_RUNS {
        return Err(bad(format!(
            "at most {MAX_RUNS} runs a sweep: {per_combo} seeds × {combos} combinations asked for"
        )));
    }
    // Every combination is checked before the first run, one at a time (nothing is kept).
    for index in 0..combos {
        let (mode, values) = plan.values(index);
        combination(&args, &mode, values)?;
    }
    let nested = args.all_modes || !args.set.is_empty();
    let name = base.scenario.name.clone();
    let root = args.out.clone().unwrap_or_else(|| Path::new("out").join(path_component(&name)).join("sweep"));
    let mut out = own(&root)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = args.jobs {
        pool = pool.num_threads(jobs as usize);
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let bar = ProgressBar::new((per_combo * combos) as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let keys: Vec<String> = plan.sets.iter().map(|(k, _)| k.clone()).collect();
    let csv_path = root.join(".runs.csv.partial");
    let file =
        std::fs::File::create(&csv_path).with_context(|| format!("cannot write {}", csv_path.display()))?;
    let mut csv = RunsCsv::new(std::io::BufWriter::new(file), &keys).context("cannot write runs.csv")?;
    let mut failures: Vec<String> = Vec::new();
    let mut accumulators: Vec<(String, Accumulator)> = Vec::new();
    let mut figures: Vec<serde_json::Value> = Vec::new();
    for index in 0..combos {
        let (mode, values) = plan.values(index);
        let combo = combination(&args, &mode, values)?;
        let mut acc = Accumulator::keeping_worst(args.log_worst);
        let mut first = *seeds.start();
        loop {
            let last = first.saturating_add(CHUNK - 1).min(*seeds.end());
            let results = pool.install(|| run_seeds(&combo.prepared, first..=last, &|| bar.inc(1)));
            let ok: Vec<waymark::Summary> = results
                .into_iter()
                .filter_map(|r| r.map_err(|e| failures.push(format!("{}: {e}", combo.label()))).ok())
                .collect();
            let value_texts: Vec<String> = combo.values.iter().map(|(_, v)| v.clone()).collect();
            csv.rows(combo.mode.name(), &value_texts, &ok).context("cannot write runs.csv")?;
            ok.iter().for_each(|s| acc.add(s));
            if super::interrupt_flag().load(std::sync::atomic::Ordering::Relaxed) {
                bar.finish_and_clear();
                drop(csv);
                let _ = std::fs::remove_file(&csv_path);
                return Err(Failure::Interrupted);
            }
            if last == *seeds.end() {
                break;
            }
            first = last + 1;
        }
        let summary = acc.summary(&name, combo.mode.name());
        let relative = combo.dir(Path::new(""), nested).join("sweep.json");
        let json = serde_json::to_string_pretty(&summary).context("cannot serialise sweep.json")? + "\n";
        out.write(&relative.to_string_lossy(), &json)
            .with_context(|| format!("cannot write {}", root.join(&relative).display()))?;
        report(print, &combo.label(), &summary, &args.scenario, &combo.rerun_flags());
        for seed in acc.worst_seeds(args.log_worst) {
            let relative = combo.dir(Path::new(""), nested).join("logs").join(format!("seed-{seed}"));
            let bag = root.join(&relative);
            let mut prepared = combo.prepared.clone();
            prepared.scenario.seed = seed;
            waymark::log::run_logged(&prepared, waymark::log::LogFormat::Rosbag2, &bag)
                .with_context(|| format!("cannot log seed {seed} in {}", bag.display()))?;
            out.record(["metadata.yaml", waymark::log::bag::MCAP_NAME].map(|f| bag.join(f)));
            print.line(&format!("  logged seed {seed}: {}", bag.display()));
        }
        figures.push(serde_json::json!({ "combination": combo.label(), "sweep": summary }));
        accumulators.push((combo.label(), acc));
    }
    bar.finish_and_clear();
    csv.finish().and_then(|mut w| std::io::Write::flush(&mut w)).context("cannot write runs.csv")?;
    out.adopt(&csv_path, "runs.csv").context("cannot write runs.csv")?;
    let curves: Vec<(String, &[f64], &[f64])> = accumulators
        .iter()
        .map(|(label, acc)| {
            let (final_error, cross_track) = acc.curves();
            (label.clone(), final_error, cross_track)
        })
        .collect();
    out.record(plots::sweep_distributions(&root, &name, &curves).map_err(anyhow::Error::from)?);
    let page = waymark::report::Report {
        title: format!("{name}: sweep"),
        subtitle: format!("{} combinations; runs.csv holds one row a run", figures.len()),
        summaries: figures
            .iter()
            .map(|f| (f["combination"].as_str().unwrap_or_default().to_string(), f["sweep"].clone()))
            .collect(),
        plots: super::pages::plots_of(
            &root,
            &[("distribution", "Final error and cross-track RMSE over the runs")],
        ),
        animation: None,
        crossings: Vec::new(),
    };
    super::pages::write_page(&mut out, "", &page)?;
    out.finish().with_context(|| format!("cannot finish {}", root.display()))?;
    print.line(&format!("wrote {}", root.display()));
    print.json(&figures);
    if !failures.is_empty() {
        return Err(Failure::Other(anyhow::anyhow!(
            "{} runs failed:\n{}",
            failures.len(),
            failures.join("\n")
        )));
    }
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
