//! Monte Carlo sweeps: one scenario over many seeds, per estimator mode and per value of any
//! swept keys, run on all cores, summarised as `sweep.json` (CONTRACT.md) and `runs.csv`.
//!
//! Determinism: every run depends only on its scenario and seed, and results are gathered in seed
//! order, so the outputs are the same bytes whatever the number of threads.
//! Percentiles interpolate linearly between order statistics (numpy's default): for sorted
//! x_0..x_(n−1), p ∈ [0, 100] sits at rank h = (n − 1)·p/100 and the value is
//! x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋).

use crate::metrics::{round, Summary};
use crate::{run, Prepared, RunOptions};
use rayon::prelude::*;
use serde::Serialize;

/// `{ mean, p50, p95, max }` of an error figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorStats {
    pub mean: f64,
    pub p50: f64,
    pub p95: f64,
    pub max: f64,
}

/// `{ mean, p5, p50, min }` of the clearance.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ClearanceStats {
    pub mean: f64,
    pub p5: f64,
    pub p50: f64,
    pub min: f64,
}

/// One seed to rerun, with why it is interesting.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorstRun {
    pub seed: u64,
    pub final_position_error_m: f64,
    pub reached_goal: bool,
    pub collided: bool,
}

/// `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepSummary {
    pub scenario: String,
    pub estimator: String,
    pub runs: usize,
    pub arrived_rate: f64,
    pub reached_goal_rate: f64,
    pub collisions: usize,
    /// Runs per outcome (`arrived`, `collided`, `timed_out`, …), in name order.
    pub outcomes: std::collections::BTreeMap<String, usize>,
    pub final_position_error_m: Option<ErrorStats>,
    pub cross_track_rmse_m: Option<ErrorStats>,
    pub estimation_rmse_m: Option<ErrorStats>,
    pub nees_position_mean: Option<ErrorStats>,
    pub nees_heading_mean: Option<ErrorStats>,
    pub nis_mean: Option<ErrorStats>,
    pub max_excess_deviation_m: Option<ErrorStats>,
    pub min_clearance_m: Option<ClearanceStats>,
    /// The five runs with the largest final error (collisions first), to rerun with
    /// `waymark run SCENARIO --seed N`.
    pub worst: Vec<WorstRun>,
}

/// The p-th percentile of `sorted` (ascending), numpy's linear interpolation.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p / 100.0;
    let low = h.floor() as usize;
    let high = (low + 1).min(sorted.len() - 1);
    sorted[low] + (h - low as f64) * (sorted[high] - sorted[low])
}

fn sorted(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn error_stats(values: impl Iterator<Item = f64>) -> Option<ErrorStats> {
    let v = sorted(values);
    (!v.is_empty()).then(|| ErrorStats {
        mean: round(mean(&v)),
        p50: round(percentile(&v, 50.0)),
        p95: round(percentile(&v, 95.0)),
        max: round(v[v.len() - 1]),
    })
}

fn clearance_stats(values: impl Iterator<Item = f64>) -> Option<ClearanceStats> {
    let v = sorted(values);
    (!v.is_empty()).then(|| ClearanceStats {
        mean: round(mean(&v)),
        p5: round(percentile(&v, 5.0)),
        p50: round(percentile(&v, 50.0)),
        min: round(v[0]),
    })
}

/// The few numbers each run contributes to a sweep's statistics (about 64 bytes a run, so
/// that a sweep of 10⁶ runs keeps 64 MB, not its summaries), the counts, and the five worst runs.
#[derive(Clone, Debug, Default)]
pub struct Accumulator {
    runs: usize,
    arrived: usize,
    reached: usize,
    collisions: usize,
    outcomes: std::collections::BTreeMap<&'static str, usize>,
    final_error: Vec<f64>,
    cross_track: Vec<f64>,
    estimation: Vec<f64>,
    /// Each run's mean position NEES, heading NEES and NIS (NaN where null).
    consistency: Vec<[f64; 3]>,
    clearance: Vec<f64>,
    /// Each run's excess detour, where it has one.
    excess: Vec<f64>,
    worst: Vec<WorstRun>,
    /// Worst runs kept beyond the five `sweep.json` lists (for `--log-worst`).
    keep_worst: usize,
}

/// The worst runs `sweep.json` lists.
const WORST_LISTED: usize = 5;

/// Worse first: collisions, then the larger final error, then the smaller seed.
fn worse(a: &WorstRun, b: &WorstRun) -> std::cmp::Ordering {
    b.collided
        .cmp(&a.collided)
        .then(b.final_position_error_m.total_cmp(&a.final_position_error_m))
        .then(a.seed.cmp(&b.seed))
}

impl Accumulator {
    /// Adds one run (in seed order).
    pub fn add(&mut self, s: &Summary) {
        self.runs += 1;
        self.arrived += s.arrived as usize;
        self.reached += s.reached_goal as usize;
        self.collisions += s.collided as usize;
        *self.outcomes.entry(s.outcome.name()).or_default() += 1;
        self.final_error.push(s.final_position_error_m);
        self.cross_track.push(s.cross_track.rmse_m);
        self.estimation.push(s.estimation.rmse_m);
        let c = s.consistency;
        let or_nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
        self.consistency.push([c.nees_position_mean, c.nees_heading_mean, c.nis_mean].map(or_nan));
        if let Some(c) = s.min_clearance_m {
            self.clearance.push(c);
        }
        if let Some(e) = s.avoidance.max_excess_deviation_m {
            self.excess.push(e);
        }
        self.worst.push(WorstRun {
            seed: s.seed,
            final_position_error_m: s.final_position_error_m,
            reached_goal: s.reached_goal,
            collided: s.collided,
        });
        self.worst.sort_by(worse);
        self.worst.truncate(self.keep_worst.max(WORST_LISTED));
    }

    /// An accumulator that keeps the `n` worst runs (at least the five `sweep.json` lists).
    pub fn keeping_worst(n: usize) -> Self {
        Self { keep_worst: n, ..Self::default() }
    }

    /// The seeds of the `n` worst runs, worst first (collisions, then the largest final error).
    pub fn worst_seeds(&self, n: usize) -> Vec<u64> {
        self.worst.iter().take(n).map(|w| w.seed).collect()
    }

    /// The final errors and cross-track RMSEs, in seed order (for the distribution plots).
    pub fn curves(&self) -> (&[f64], &[f64]) {
        (&self.final_error, &self.cross_track)
    }

    /// Figure `k` of every run's consistency (null ones left out).
    fn consistency_of(&self, k: usize) -> impl Iterator<Item = f64> + '_ {
        self.consistency.iter().map(move |c| c[k]).filter(|x| x.is_finite())
    }

    /// `sweep.json`.
    pub fn summary(&self, scenario: &str, estimator: &str) -> SweepSummary {
        let n = self.runs.max(1) as f64;
        SweepSummary {
            scenario: scenario.to_string(),
            estimator: estimator.to_string(),
            runs: self.runs,
            arrived_rate: round(self.arrived as f64 / n),
            reached_goal_rate: round(self.reached as f64 / n),
            collisions: self.collisions,
            outcomes: self.outcomes.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            final_position_error_m: error_stats(self.final_error.iter().copied()),
            cross_track_rmse_m: error_stats(self.cross_track.iter().copied()),
            estimation_rmse_m: error_stats(self.estimation.iter().copied()),
            nees_position_mean: error_stats(self.consistency_of(0)),
            nees_heading_mean: error_stats(self.consistency_of(1)),
            nis_mean: error_stats(self.consistency_of(2)),
            max_excess_deviation_m: error_stats(self.excess.iter().copied()),
            min_clearance_m: clearance_stats(self.clearance.iter().copied()),
            worst: self.worst.iter().take(WORST_LISTED).cloned().collect(),
        }
    }
}

/// The summary of runs (in seed order).
pub fn summarise(scenario: &str, estimator: &str, runs: &[Summary]) -> SweepSummary {
    let mut acc = Accumulator::default();
    for s in runs {
        acc.add(s);
    }
    acc.summary(scenario, estimator)
}

/// Runs `prepared` once per seed of `seeds` on the current rayon pool, results in seed order;
/// `tick` is called once per finished run (for a progress bar). A run that panics is caught at
/// its boundary and returned as that seed's error, so one bad combination cannot take a sweep
/// down.
pub fn run_seeds(
    prepared: &Prepared,
    seeds: std::ops::RangeInclusive<u64>,
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<Summary, String>> {
    seeds
        .into_par_iter()
        .map(|seed| {
            let mut p = prepared.clone();
            p.scenario.seed = seed;
            let result =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&p, RunOptions::default())));
            tick();
            result.map(|r| r.summary).map_err(|panic| {
                let message = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a panic".into());
                format!("seed {seed}: {message}")
            })
        })
        .collect()
}

/// One line of `runs.csv` after its mode and swept-key columns: the one type of its columns.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunRow {
    pub seed: u64,
    pub outcome: &'static str,
    /// For `stopped`, the reason; else empty.
    pub stop_reason: Option<waymark_core::events::StopReason>,
    pub arrived: bool,
    pub reached_goal: bool,
    pub collided: bool,
    pub sim_time_s: f64,
    pub final_position_error_m: f64,
    pub cross_track_rmse_m: f64,
    pub cross_track_max_m: f64,
    pub estimation_rmse_m: f64,
    pub estimation_max_m: f64,
    pub final_estimation_error_m: f64,
    pub driven_since_last_fix_m: f64,
    pub heading_rmse_deg: f64,
    pub magnets_crossed: u32,
    pub magnets_detected: u32,
    pub magnets_accepted: u32,
    pub magnets_heading_fixes: u32,
    pub min_clearance_m: Option<f64>,
    pub route_length_m: f64,
    pub driven_length_m: f64,
    pub nees_position_mean: Option<f64>,
    pub nees_heading_mean: Option<f64>,
    pub nis_mean: Option<f64>,
    pub max_excess_deviation_m: Option<f64>,
    /// `summary.json`'s `faults_detected` in one cell: `kind@t_s`, or `kind[sensor]@t_s` for a
    /// range sensor, separated by spaces, in order.
    pub faults_detected: String,
}

/// `faults_detected` as one `runs.csv` cell (see [`RunRow::faults_detected`]).
fn faults_cell(faults: &[crate::metrics::FaultDetected]) -> String {
    let name = |f: &crate::metrics::FaultDetected| {
        serde_json::to_value(f.kind).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default()
    };
    faults
        .iter()
        .map(|f| match f.sensor {
            Some(i) => format!("{}[{i}]@{}", name(f), f.t_s),
            None => format!("{}@{}", name(f), f.t_s),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

impl From<&Summary> for RunRow {
    fn from(s: &Summary) -> Self {
        Self {
            seed: s.seed,
            outcome: s.outcome.name(),
            stop_reason: s.stop_reason,
            arrived: s.arrived,
            reached_goal: s.reached_goal,
            collided: s.collided,
            sim_time_s: s.sim_time_s,
            final_position_error_m: s.final_position_error_m,
            cross_track_rmse_m: s.cross_track.rmse_m,
            cross_track_max_m: s.cross_track.max_m,
            estimation_rmse_m: s.estimation.rmse_m,
            estimation_max_m: s.estimation.max_m,
            final_estimation_error_m: s.estimation.final_m,
            driven_since_last_fix_m: s.estimation.driven_since_last_fix_m,
            heading_rmse_deg: s.estimation.heading_rmse_deg,
            magnets_crossed: s.magnets.crossed,
            magnets_detected: s.magnets.detected,
            magnets_accepted: s.magnets.accepted,
            magnets_heading_fixes: s.magnets.heading_fixes,
            min_clearance_m: s.min_clearance_m,
            route_length_m: s.route_length_m,
            driven_length_m: s.driven_length_m,
            nees_position_mean: s.consistency.nees_position_mean,
            nees_heading_mean: s.consistency.nees_heading_mean,
            nis_mean: s.consistency.nis_mean,
            max_excess_deviation_m: s.avoidance.max_excess_deviation_m,
            faults_detected: faults_cell(&s.faults_detected),
        }
    }
}

/// The column names serde gives a row type (from one serialised sample).
fn column_names<T: Serialize>(sample: &T) -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // A plain struct into memory: serialising it cannot fail.
    let _ = w.serialize(sample);
    let bytes = w.into_inner().unwrap_or_default();
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    reader.headers().map(|h| h.iter().map(str::to_string).collect()).unwrap_or_default()
}

/// `runs.csv` as it is written: a column for the mode, one per swept key, then [`RunRow`]'s.
pub struct RunsCsv<W: std::io::Write> {
    writer: csv::Writer<W>,
}

impl<W: std::io::Write> RunsCsv<W> {
    /// Starts the file, header first.
    pub fn new(out: W, swept_keys: &[String]) -> csv::Result<Self> {
        let mut writer = csv::WriterBuilder::new().has_headers(false).from_writer(out);
        let mut header = vec!["mode".to_string()];
        header.extend(swept_keys.iter().cloned());
        header.extend(column_names(&RunRow::default()));
        writer.write_record(&header)?;
        Ok(Self { writer })
    }

    /// One row per run, under `mode` and the swept `values`.
    pub fn rows(&mut self, mode: &str, values: &[String], runs: &[Summary]) -> csv::Result<()> {
        for s in runs {
            self.writer.serialize((mode, values, RunRow::from(s)))?;
        }
        Ok(())
    }

    /// Flushes and hands back the output.
    pub fn finish(self) -> std::io::Result<W> {
        self.writer.into_inner().map_err(|e| e.into_error())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_match_numpy_by_hand() {
        // numpy.percentile([1, 2, 3, 4, 10], [5, 50, 95]) = [1.2, 3.0, 8.8]
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        assert!((percentile(&v, 5.0) - 1.2).abs() < 1e-12);
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert!((percentile(&v, 95.0) - 8.8).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 95.0), 7.0);
    }
}
