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
use std::fmt::Write as _;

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
    pub final_position_error_m: Option<ErrorStats>,
    pub cross_track_rmse_m: Option<ErrorStats>,
    pub estimation_rmse_m: Option<ErrorStats>,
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

/// The summary of runs (in seed order).
pub fn summarise(scenario: &str, estimator: &str, runs: &[Summary]) -> SweepSummary {
    let n = runs.len().max(1) as f64;
    let mut worst: Vec<&Summary> = runs.iter().collect();
    worst.sort_by(|a, b| {
        b.collided.cmp(&a.collided).then(b.final_position_error_m.total_cmp(&a.final_position_error_m))
    });
    SweepSummary {
        scenario: scenario.to_string(),
        estimator: estimator.to_string(),
        runs: runs.len(),
        arrived_rate: round(runs.iter().filter(|s| s.arrived).count() as f64 / n),
        reached_goal_rate: round(runs.iter().filter(|s| s.reached_goal).count() as f64 / n),
        collisions: runs.iter().filter(|s| s.collided).count(),
        final_position_error_m: error_stats(runs.iter().map(|s| s.final_position_error_m)),
        cross_track_rmse_m: error_stats(runs.iter().map(|s| s.cross_track.rmse_m)),
        estimation_rmse_m: error_stats(runs.iter().map(|s| s.estimation.rmse_m)),
        min_clearance_m: clearance_stats(runs.iter().filter_map(|s| s.min_clearance_m)),
        worst: worst
            .iter()
            .take(5)
            .map(|s| WorstRun {
                seed: s.seed,
                final_position_error_m: s.final_position_error_m,
                reached_goal: s.reached_goal,
                collided: s.collided,
            })
            .collect(),
    }
}

/// Runs `prepared` once per seed on the current rayon pool, results in seed order; `tick` is
/// called once per finished run (for a progress bar).
pub fn run_seeds(prepared: &Prepared, seeds: &[u64], tick: &(dyn Fn() + Sync)) -> Vec<Summary> {
    seeds
        .par_iter()
        .map(|&seed| {
            let mut p = prepared.clone();
            p.scenario.seed = seed;
            let summary = run(&p, RunOptions::default()).summary;
            tick();
            summary
        })
        .collect()
}

/// The header of `runs.csv`, with a column for the mode and one per swept key.
pub fn runs_csv_header(swept_keys: &[String]) -> String {
    let mut h = String::from("mode");
    for k in swept_keys {
        let _ = write!(h, ",{k}");
    }
    h.push_str(",seed,arrived,reached_goal,collided,sim_time_s,final_position_error_m,cross_track_rmse_m,cross_track_max_m,estimation_rmse_m,estimation_max_m,final_estimation_error_m,heading_rmse_deg,magnets_crossed,magnets_detected,magnets_accepted,magnets_heading_fixes,min_clearance_m,route_length_m,driven_length_m\n");
    h
}

/// One `runs.csv` row per run.
pub fn runs_csv_rows(out: &mut String, mode: &str, values: &[String], runs: &[Summary]) {
    for s in runs {
        out.push_str(mode);
        for v in values {
            let _ = write!(out, ",{v}");
        }
        let clearance = s.min_clearance_m.map_or(String::new(), |c| c.to_string());
        let _ = writeln!(
            out,
            ",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.seed,
            s.arrived,
            s.reached_goal,
            s.collided,
            s.sim_time_s,
            s.final_position_error_m,
            s.cross_track.rmse_m,
            s.cross_track.max_m,
            s.estimation.rmse_m,
            s.estimation.max_m,
            s.estimation.final_m,
            s.estimation.heading_rmse_deg,
            s.magnets.crossed,
            s.magnets.detected,
            s.magnets.accepted,
            s.magnets.heading_fixes,
            clearance,
            s.route_length_m,
            s.driven_length_m
        );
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
