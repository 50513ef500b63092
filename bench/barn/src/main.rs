//! `barn`: the BARN benchmark's worlds (`../shared/benchmarks/barn/`) through Waymark, over
//! seeds, on all cores; scored as the benchmark's README says ([`score`]); a table
//! (`summary.md`, `summary.json`, `runs.csv`) and a picture (`barn.svg`, `barn.png`) of success
//! and score by passage margin and by world number, beside the DWA baseline's figures.

mod score;

use anyhow::{bail, Context, Result};
use clap::Parser;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use waymark::event_line::EventLine;
use waymark::plots::bars::{bar_panels, BarPanel, BarSeries};
use waymark::record::TrajectoryRow;
use waymark::runner::{run_into, RunSink};
use waymark::{load_file, Override, RunOptions};
use waymark_core::events::StopReason;

/// The robot's radius plus the safety distance in the converted worlds, m (README).
const RADIUS_AND_SAFETY_M: f64 = 0.37;
/// Worlds whose passage margin is at least this count as wide (issue #9's split), m.
const WIDE_MARGIN_M: f64 = 0.08;
/// The DWA baseline's worlds: 0, 6, …, 294.
const DWA_STEP: u32 = 6;
/// The challenge's published DWA figures on its 50 worlds (README).
const DWA_SUCCESS: f64 = 0.88;
const DWA_COLLISIONS: f64 = 0.048;

#[derive(Parser)]
#[command(about = "Runs the BARN worlds through Waymark and scores them")]
struct Args {
    /// The benchmark folder (worlds/, meta.csv)
    #[arg(long, default_value_os_t = default_benchmark())]
    benchmark: PathBuf,
    /// Seeds 1..=N of every world
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Output folder
    #[arg(long, default_value = "out/barn")]
    out: PathBuf,
    /// Worker threads [default: all cores]
    #[arg(long)]
    jobs: Option<usize>,
    /// Set a scenario key in every world, as `waymark run --set` (repeatable)
    #[arg(long = "set", value_name = "KEY=V")]
    set: Vec<String>,
}

fn default_benchmark() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/benchmarks/barn")
}

/// One world of `meta.csv`.
#[derive(Clone, Copy, Debug)]
struct World {
    number: u32,
    optimal_s: f64,
    /// The widest disc's radius less radius and safety distance; +∞ where no row closes it.
    margin_m: f64,
}

/// One scored run (a line of `runs.csv`).
#[derive(Clone, Debug, Serialize)]
struct Scored {
    world: u32,
    seed: u64,
    passage_margin_m: Option<f64>,
    outcome: &'static str,
    stop_reason: Option<StopReason>,
    success: bool,
    time_s: Option<f64>,
    score: f64,
    collided: bool,
    min_clearance_m: Option<f64>,
    sim_time_s: f64,
    /// Where the run ended: the true distance to the goal, m.
    final_position_error_m: f64,
}

/// Figures over a set of runs.
#[derive(Clone, Debug, Default, Serialize)]
struct Figures {
    runs: usize,
    success: f64,
    collisions: f64,
    stopped: f64,
    timed_out: f64,
    score: f64,
}

impl Figures {
    fn of<'a>(runs: impl Iterator<Item = &'a Scored>) -> Self {
        let runs: Vec<&Scored> = runs.collect();
        let n = runs.len().max(1) as f64;
        let rate = |f: &dyn Fn(&Scored) -> bool| runs.iter().filter(|r| f(r)).count() as f64 / n;
        Self {
            runs: runs.len(),
            success: rate(&|r| r.success),
            collisions: rate(&|r| r.collided),
            stopped: rate(&|r| r.outcome == "stopped"),
            timed_out: rate(&|r| r.outcome == "timed_out"),
            score: runs.iter().map(|r| r.score).sum::<f64>() / n,
        }
    }
}

/// The rows of one run, folded into the clock as they stream.
struct ClockSink(score::Clock);

impl RunSink for ClockSink {
    fn row(&mut self, row: &TrajectoryRow) {
        self.0.observe(row.t_s, row.true_x_m, row.true_y_m);
    }
    fn event(&mut self, _event: EventLine) {}
}

fn read_meta(path: &Path) -> Result<BTreeMap<u32, World>> {
    let mut reader = csv::Reader::from_path(path).with_context(|| format!("{}", path.display()))?;
    let mut worlds = BTreeMap::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}:{}", path.display(), line + 2))?;
        let field = |i: usize| record.get(i).unwrap_or("").trim().to_string();
        let parse = |i: usize| -> Result<f64> {
            field(i)
                .parse::<f64>()
                .with_context(|| format!("{}:{}: column {}", path.display(), line + 2, i + 1))
        };
        let number: u32 =
            field(0).parse().with_context(|| format!("{}:{}: world", path.display(), line + 2))?;
        let widest = parse(3)?;
        worlds.insert(number, World { number, optimal_s: parse(2)?, margin_m: widest - RADIUS_AND_SAFETY_M });
    }
    Ok(worlds)
}

fn run_one(args: &Args, world: &World, seed: u64, overrides: &[Override]) -> Result<Scored> {
    let path = args.benchmark.join("worlds").join(format!("barn-{}.toml", world.number));
    let mut all = overrides.to_vec();
    all.push(Override { key: "seed".into(), value: seed.to_string() });
    let prepared = load_file(&path, &all).map_err(|e| anyhow::anyhow!("{e}"))?;
    let start = prepared.route.start_pose().position();
    let goal = prepared.route.end_pose().position();
    let mut sink = ClockSink(score::Clock::new((start.x_m, start.y_m), (goal.x_m, goal.y_m)));
    let options = RunOptions { trajectory: true, ..RunOptions::default() };
    let (summary, _) = run_into(&prepared, options, &mut sink, None);
    let collided_at = summary.collided.then_some(summary.sim_time_s);
    let time_s = sink.0.time_to_success_s(collided_at);
    Ok(Scored {
        world: world.number,
        seed,
        passage_margin_m: world.margin_m.is_finite().then_some(world.margin_m),
        outcome: summary.outcome.name(),
        stop_reason: summary.stop_reason,
        success: time_s.is_some(),
        time_s,
        score: score::score(time_s, world.optimal_s),
        collided: summary.collided,
        min_clearance_m: summary.min_clearance_m,
        sim_time_s: summary.sim_time_s,
        final_position_error_m: summary.final_position_error_m,
    })
}

fn main() -> Result<()> {
    let args = Args::parse();
    let meta = read_meta(&args.benchmark.join("meta.csv"))?;
    if meta.is_empty() || args.seeds == 0 {
        bail!("nothing to run: {} worlds, {} seeds", meta.len(), args.seeds);
    }
    let overrides: Vec<Override> = args
        .set
        .iter()
        .map(|s| Override::parse(s).with_context(|| format!("--set {s}: expected KEY=VALUE")))
        .collect::<Result<_>>()?;
    if let Some(jobs) = args.jobs {
        rayon::ThreadPoolBuilder::new().num_threads(jobs.max(1)).build_global()?;
    }
    let jobs: Vec<(World, u64)> =
        meta.values().flat_map(|w| (1..=args.seeds).map(move |s| (*w, s))).collect();
    let mut runs: Vec<Scored> =
        jobs.par_iter().map(|(w, s)| run_one(&args, w, *s, &overrides)).collect::<Result<_>>()?;
    runs.sort_by_key(|r| (r.world, r.seed));
    std::fs::create_dir_all(&args.out)?;
    let mut csv = csv::Writer::from_path(args.out.join("runs.csv"))?;
    for r in &runs {
        csv.serialize(r)?;
    }
    csv.flush()?;
    let report = Report::of(&runs);
    std::fs::write(args.out.join("summary.json"), serde_json::to_string_pretty(&report)? + "\n")?;
    std::fs::write(args.out.join("summary.md"), report.markdown())?;
    picture(&args.out, &runs).map_err(|e| anyhow::anyhow!("{e}"))?;
    print!("{}", report.markdown());
    println!("wrote {}", args.out.display());
    Ok(())
}

/// `summary.json`: the figures over all worlds, the wide ones and DWA's, and the failures.
#[derive(Serialize)]
struct Report {
    all: Figures,
    wide: Figures,
    dwa_worlds: Figures,
    /// Runs of each failure class (`collided`, `stopped (blocked)`, `timed_out`, …), as
    /// world/seed.
    failures: BTreeMap<String, Vec<String>>,
}

impl Report {
    fn of(runs: &[Scored]) -> Self {
        let wide = |r: &&Scored| r.passage_margin_m.is_none_or(|m| m >= WIDE_MARGIN_M);
        let dwa = |r: &&Scored| r.world % DWA_STEP == 0;
        let mut failures: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for r in runs.iter().filter(|r| !r.success) {
            let reason = r.stop_reason.and_then(|s| serde_json::to_value(s).ok());
            let class = match reason.as_ref().and_then(|v| v.as_str()) {
                Some(reason) => format!("{} ({reason})", r.outcome),
                None if r.outcome == "arrived" => "arrived too late".to_string(),
                None => r.outcome.to_string(),
            };
            failures.entry(class).or_default().push(format!("{}/{}", r.world, r.seed));
        }
        Self {
            all: Figures::of(runs.iter()),
            wide: Figures::of(runs.iter().filter(wide)),
            dwa_worlds: Figures::of(runs.iter().filter(dwa)),
            failures,
        }
    }

    fn markdown(&self) -> String {
        let row = |name: &str, f: &Figures| {
            format!(
                "| {name} | {} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.3} |\n",
                f.runs,
                100.0 * f.success,
                100.0 * f.collisions,
                100.0 * f.stopped,
                100.0 * f.timed_out,
                f.score
            )
        };
        let mut md = String::from(
            "| worlds | runs | success | contacts | stopped | timed out | score (2·OT) |\n|---|---|---|---|---|---|---|\n",
        );
        md += &row("all 150", &self.all);
        md += &row(&format!("passage margin ≥ {WIDE_MARGIN_M} m"), &self.wide);
        md += &row("DWA's 50 (0, 6, …, 294)", &self.dwa_worlds);
        md += &format!(
            "| DWA baseline (LiDAR, its 50 worlds, 10 runs each) | 500 | {:.1} % | {:.1} % | | | 0.158-0.169 (4·OT) |\n",
            100.0 * DWA_SUCCESS,
            100.0 * DWA_COLLISIONS
        );
        md += "\nFailures (world/seed):\n\n";
        for (class, list) in &self.failures {
            md += &format!("- {class} ({}): {}\n", list.len(), list.join(", "));
        }
        md
    }
}

/// `barn.svg`/`.png`: success and score by passage margin (0.02 m bins; open worlds last) and by
/// world number.
fn picture(out: &Path, runs: &[Scored]) -> Result<(), waymark::plots::PlotError> {
    const BIN_M: f64 = 0.02;
    const OPEN_AT: f64 = 0.2;
    let mut bins: BTreeMap<i64, Vec<&Scored>> = BTreeMap::new();
    let mut worlds: BTreeMap<u32, Vec<&Scored>> = BTreeMap::new();
    for r in runs {
        let margin = r.passage_margin_m.unwrap_or(OPEN_AT).min(OPEN_AT);
        bins.entry((margin / BIN_M).floor() as i64).or_default().push(r);
        worlds.entry(r.world).or_default().push(r);
    }
    let rates = |groups: Vec<(f64, Vec<&Scored>)>, f: fn(&Figures) -> f64| {
        groups.into_iter().map(|(x, g)| (x, f(&Figures::of(g.into_iter())))).collect::<Vec<_>>()
    };
    let by_bin = || bins.iter().map(|(k, g)| ((*k as f64 + 0.5) * BIN_M, g.clone())).collect::<Vec<_>>();
    let by_world = || worlds.iter().map(|(w, g)| (*w as f64, g.clone())).collect::<Vec<_>>();
    let panel = |x_title: &str, y_title: &str, y_max: f64, width: f64, bars: Vec<(f64, f64)>| BarPanel {
        x_title: x_title.into(),
        y_title: y_title.into(),
        y_range: (0.0, y_max),
        group_width: width,
        series: vec![BarSeries { label: "Waymark".into(), bars }],
    };
    let margin_title = "passage margin beyond radius + safety distance (m; 0.2: open)";
    bar_panels(
        out,
        "barn",
        "BARN, 150 worlds: success and score",
        &[
            panel(margin_title, "success", 1.0, BIN_M, rates(by_bin(), |f| f.success)),
            panel(margin_title, "score", 0.5, BIN_M, rates(by_bin(), |f| f.score)),
            panel("world number", "success", 1.0, 2.0, rates(by_world(), |f| f.success)),
            panel("world number", "score", 0.5, 2.0, rates(by_world(), |f| f.score)),
        ],
    )
    .map(|_| ())
}
