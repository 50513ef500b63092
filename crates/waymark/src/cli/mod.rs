//! Parsing the command line and running its commands.

mod init;
mod pages;
mod replay;
mod run;
mod stream;
mod sweep;

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use waymark::outdir::{OutDirError, OwnedDir};
use waymark::scenario::{PAPER_LAB, PAPER_LAB_TOML};
use waymark::{Override, Prepared};
use waymark_core::navigator::EstimatorMode;

/// How a command failed: bad input (exit 2), interrupted (SIGINT, exit 130) or anything else
/// (exit 1).
pub enum Failure {
    BadInput(anyhow::Error),
    Interrupted,
    Other(anyhow::Error),
}

/// Set by SIGINT: runs stop at their next tick and write what they have, saying so.
pub fn interrupt_flag() -> &'static std::sync::atomic::AtomicBool {
    static FLAG: std::sync::OnceLock<std::sync::Arc<std::sync::atomic::AtomicBool>> =
        std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        // Without the handler SIGINT ends the process, which leaves no summary: still safe.
        let _ = signal_hook::flag::register(signal_hook::consts::SIGINT, std::sync::Arc::clone(&flag));
        flag
    })
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(e)
    }
}

impl From<OutDirError> for Failure {
    fn from(e: OutDirError) -> Self {
        match e {
            OutDirError::NotAFolder(_) => Failure::BadInput(e.into()),
            OutDirError::Io { .. } => Failure::Other(e.into()),
        }
    }
}

fn bad(message: String) -> Failure {
    Failure::BadInput(anyhow::anyhow!(message))
}

#[derive(Parser)]
#[command(
    name = "waymark",
    version,
    about = "Magnet-guided AGV navigation: simulate, compare and sweep",
    after_help = "Exit status: 0 when the command completed (whatever the robot did), 2 for bad input, 1 otherwise."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print nothing on stdout but what --json asks for.
    #[arg(long, global = true)]
    quiet: bool,
    /// Print the summary (run, compare) or the sweep's figures as JSON on stdout.
    #[arg(long, global = true)]
    json: bool,
}

#[derive(Subcommand)]
enum Command {
    /// One closed-loop run; with no SCENARIO, the built-in paper laboratory run (Sect. 4.1).
    Run(RunArgs),
    /// The same run once per estimator mode, same seed, with overlaid plots.
    Compare(CommonArgs),
    /// Monte Carlo over seeds, on all cores, with a progress bar on a terminal.
    Sweep(sweep::SweepArgs),
    /// Validate a scenario only: exit 0, or 2 with the message; writes nothing.
    Check(CheckArgs),
    /// Write a commented scenario holding every key with its unit and default.
    Init(InitArgs),
    /// A recorded log (a rosbag2 bag or the CSV log) through the navigator.
    Replay(replay::ReplayArgs),
}

/// An estimator mode, as written in scenarios and on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    /// Wheel odometry alone.
    #[value(name = "encoder")]
    Encoder,
    /// Wheel travel with the gyro's heading, gyro bias estimated.
    #[value(name = "encoder+imu")]
    EncoderImu,
    /// The above, corrected at every magnet the Hall bar crosses.
    #[value(name = "encoder+imu+hall")]
    EncoderImuHall,
}

impl ModeArg {
    pub fn mode(self) -> EstimatorMode {
        match self {
            Self::Encoder => EstimatorMode::Encoder,
            Self::EncoderImu => EstimatorMode::EncoderImu,
            Self::EncoderImuHall => EstimatorMode::EncoderImuHall,
        }
    }
}

#[derive(Args)]
struct CommonArgs {
    /// Scenario file (TOML) [default: the built-in paper laboratory run].
    scenario: Option<PathBuf>,
    /// Output folder [default: out/<scenario name>/<command>]; the command replaces the files
    /// it wrote there last time and leaves every other file alone.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Seed of the simulated noise [default: the scenario's `seed`].
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Set a scenario key by dotted path, list items by index: sensors.imu.gyro_bias_dps=0.1,
    /// route.segments.0.line_m=2.5 (repeatable; lists of values belong to `sweep`).
    #[arg(long = "set", value_name = "KEY=V")]
    set: Vec<String>,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    common: CommonArgs,
    /// Estimator mode [default: the scenario's estimator.mode].
    #[arg(long, value_enum, value_name = "MODE")]
    estimator: Option<ModeArg>,
    /// Also plot the VFH+ histograms (primary, binary, masked) at this time, s (Fig. 9).
    #[arg(long, value_name = "T")]
    histograms_at: Option<f64>,
    /// Also write the run as a log at this path: a rosbag2 bag folder (replaced if it is an
    /// earlier bag), or one CSV file with --log-format csv.
    #[arg(long, value_name = "BAG")]
    log: Option<PathBuf>,
    /// The log's format.
    #[arg(long, value_enum, default_value = "rosbag2", requires = "log")]
    log_format: LogFormatArg,
}

/// The formats of `--log`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LogFormatArg {
    /// A rosbag2 bag folder: metadata.yaml and one .mcap (CDR, ROS 2 types).
    Rosbag2,
    /// One CSV file of readings, commands and true poses (docs/logs.md).
    Csv,
}

impl LogFormatArg {
    pub fn format(self) -> waymark::log::LogFormat {
        match self {
            Self::Rosbag2 => waymark::log::LogFormat::Rosbag2,
            Self::Csv => waymark::log::LogFormat::Csv,
        }
    }
}

#[derive(Args)]
struct CheckArgs {
    /// Scenario file (TOML).
    scenario: PathBuf,
    /// Set a scenario key by dotted path, as for `run` (repeatable).
    #[arg(long = "set", value_name = "KEY=V")]
    set: Vec<String>,
}

#[derive(Args)]
struct InitArgs {
    /// Where to write it [default: scenario.toml]; an existing file is not overwritten.
    file: Option<PathBuf>,
}

/// What a command prints: its lines unless `--quiet`, JSON with `--json` (which silences the
/// lines, so that stdout is the JSON alone).
#[derive(Clone, Copy)]
pub struct Printer {
    quiet: bool,
    json: bool,
}

impl Printer {
    /// A line for a person.
    pub fn line(&self, line: &str) {
        if !self.quiet && !self.json {
            say(line);
        }
    }

    /// The JSON document, when asked for.
    pub fn json(&self, value: &impl serde::Serialize) {
        if self.json {
            if let Ok(text) = serde_json::to_string_pretty(value) {
                say(&text);
            }
        }
    }
}

/// One line to stdout; a closed pipe (`waymark compare | head -1`) is not an error.
fn say(line: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stdout(), "{line}");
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
    let print = Printer { quiet: cli.quiet, json: cli.json };
    interrupt_flag();
    match cli.command {
        Command::Run(args) => {
            if args.histograms_at.is_some_and(|t| !(t.is_finite() && t >= 0.0)) {
                return Err(bad("--histograms-at: expected a time ≥ 0 in seconds".into()));
            }
            let mut prepared = load(&args.common, true)?;
            if let Some(mode) = args.estimator {
                prepared = prepared.with_mode(mode.mode());
            }
            let dir = out_dir(&args.common.out, &prepared, "run");
            let log = args.log.map(|path| (args.log_format.format(), path));
            run::run(prepared, &dir, args.histograms_at, log, print)
        }
        Command::Compare(args) => {
            let prepared = load(&args, true)?;
            let dir = out_dir(&args.out, &prepared, "compare");
            run::compare(prepared, &dir, print)
        }
        Command::Sweep(args) => sweep::sweep(args, print),
        Command::Check(args) => check(&args, print),
        Command::Init(args) => init::init(args.file.as_deref().unwrap_or(Path::new("scenario.toml")), print),
        Command::Replay(args) => replay::replay(args, print),
    }
}

/// `--set` values for one run: single values, with a clear word for a list.
pub(crate) fn single_overrides(set: &[String]) -> Result<Vec<Override>, Failure> {
    let mut overrides = Vec::new();
    for text in set {
        let o = Override::parse(text).ok_or_else(|| bad(format!("--set {text}: expected KEY=VALUE")))?;
        let is_toml_list = o.value.starts_with('[') || o.value.starts_with('{') || o.value.starts_with('"');
        if o.value.contains(',') && !is_toml_list {
            return Err(bad(format!(
                "--set {text}: a single value (lists of values to try belong to `waymark sweep`)"
            )));
        }
        overrides.push(o);
    }
    Ok(overrides)
}

/// The scenario named on the command line (or the built-in one when `builtin` allows), with
/// `--seed` and `--set` applied and every check passed.
fn load(args: &CommonArgs, builtin: bool) -> Result<Prepared, Failure> {
    let overrides = single_overrides(&args.set)?;
    let mut prepared = match &args.scenario {
        Some(path) => waymark::load_file(path, &overrides),
        None if builtin => waymark::load_str(PAPER_LAB_TOML, PAPER_LAB, &overrides),
        None => return Err(bad("a scenario file is needed".into())),
    }
    .map_err(|e| Failure::BadInput(e.into()))?;
    // Any u64 is a seed: set on the built scenario, not through TOML (whose integers are i64).
    if let Some(seed) = args.seed {
        prepared.scenario.seed = seed;
    }
    Ok(prepared)
}

fn check(args: &CheckArgs, print: Printer) -> Result<(), Failure> {
    let common =
        CommonArgs { scenario: Some(args.scenario.clone()), out: None, seed: None, set: args.set.clone() };
    let prepared = load(&common, false)?;
    let s = &prepared.scenario;
    print.line(&format!(
        "{}: ok ({}: {} segments, {:.3} m, {} magnets, {} obstacles, estimator {})",
        args.scenario.display(),
        s.name,
        s.route.segments.len(),
        prepared.route.length_m(),
        s.map.magnets.len(),
        s.obstacles.len(),
        prepared.mode.name()
    ));
    print.json(&serde_json::json!({ "file": args.scenario.display().to_string(), "valid": true }));
    Ok(())
}

/// `--out`, or `out/<scenario name>/<command>`.
pub(crate) fn out_dir(out: &Option<PathBuf>, prepared: &Prepared, command: &str) -> PathBuf {
    out.clone()
        .unwrap_or_else(|| Path::new("out").join(path_component(&prepared.scenario.name)).join(command))
}

/// A name as one safe path component: letters, digits and `. _ - + =` kept, any other
/// character `_`; never empty, `.` or `..` (CONTRACT.md: the name never climbs out of
/// `out/`).
pub fn path_component(name: &str) -> String {
    let safe: String = name
        .chars()
        .take(100)
        .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-' | '+' | '=') { c } else { '_' })
        .collect();
    if safe.is_empty() || safe.chars().all(|c| c == '.') {
        "scenario".into()
    } else {
        safe
    }
}

/// Opens the command's output folder.
fn own(dir: &Path) -> Result<OwnedDir, Failure> {
    Ok(OwnedDir::open(dir)?)
}
