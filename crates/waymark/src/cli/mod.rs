//! Parsing the command line and running its commands.

mod run;
mod sweep;

use anyhow::Context as _;
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{Override, Prepared, Scenario};

/// How a command failed: bad input (exit 2) or anything else (exit 1).
pub enum Failure {
    BadInput(anyhow::Error),
    Other(anyhow::Error),
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

#[derive(Parser)]
#[command(name = "waymark", version, about = "Magnet-guided AGV navigation: simulate, compare and sweep")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One closed-loop run; with no SCENARIO, the built-in paper laboratory run (Sect. 4.1).
    Run(RunArgs),
    /// The same run once per estimator mode, same seed, with overlaid plots.
    Compare(CommonArgs),
    /// Monte Carlo over seeds, on all cores, with a progress bar on a terminal.
    Sweep(sweep::SweepArgs),
}

#[derive(Args)]
struct CommonArgs {
    /// Scenario file (TOML); the built-in paper laboratory run when omitted.
    scenario: Option<PathBuf>,
    /// Output directory [default: out/<scenario name>/].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of the simulated noise (overrides the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Set a scenario key by dotted path, e.g. sensors.imu.gyro_bias_dps=0.1 (repeatable).
    #[arg(long = "set", value_name = "KEY=V")]
    set: Vec<String>,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Estimator mode: encoder, encoder+imu or encoder+imu+hall.
    #[arg(long)]
    estimator: Option<String>,
    /// Plot the VFH+ histograms (primary, binary, masked) at this time, s (the paper's Fig. 9).
    #[arg(long, value_name = "T")]
    histograms_at: Option<f64>,
}

pub fn main() -> Result<(), Failure> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version are successes; anything else is bad input (exit 2).
            let bad = e.use_stderr();
            let _ = e.print();
            return if bad {
                Err(Failure::BadInput(anyhow::anyhow!("invalid command line")))
            } else {
                Ok(())
            };
        }
    };
    match cli.command {
        Command::Run(args) => {
            let extra = args.estimator.map(|m| format!("estimator.mode=\"{m}\""));
            let scenario = load(&args.common, extra)?;
            run::run(scenario, args.common.out, args.histograms_at)
        }
        Command::Compare(args) => {
            let scenario = load(&args, None)?;
            run::compare(scenario, args.out)
        }
        Command::Sweep(args) => sweep::sweep(args),
    }
}

/// The scenario named on the command line (or the built-in one), with `--seed`, `--set` and
/// `extra` applied and every check passed.
fn load(args: &CommonArgs, extra: Option<String>) -> Result<Prepared, Failure> {
    let mut overrides = Vec::new();
    for text in args.set.iter().cloned().chain(args.seed.map(|s| format!("seed={s}"))).chain(extra) {
        let o = Override::parse(&text)
            .ok_or_else(|| Failure::BadInput(anyhow::anyhow!("--set {text}: expected KEY=VALUE")))?;
        overrides.push(o);
    }
    let scenario: Scenario = match &args.scenario {
        Some(path) => waymark::load_file(path, &overrides),
        None => waymark::load_str(PAPER_LAB_TOML, PAPER_LAB, &overrides),
    }
    .map_err(|e| Failure::BadInput(e.into()))?;
    Prepared::new(scenario).map_err(|e| Failure::BadInput(anyhow::anyhow!(e)))
}

/// `--out`, or `out/<scenario name>/`.
fn out_dir(out: Option<PathBuf>, prepared: &Prepared) -> PathBuf {
    out.unwrap_or_else(|| Path::new("out").join(&prepared.scenario.name))
}

fn create(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))
}
