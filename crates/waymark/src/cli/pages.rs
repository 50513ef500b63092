//! The plots and `report.html` of a run, a compare, a replay and a sweep.

use super::stream::Kept;
use anyhow::Context as _;
use std::path::Path;
use waymark::outdir::OwnedDir;
use waymark::plots::{self, Series};
use waymark::report::{self, Animation, PageScene, Report};
use waymark::{HistogramSnapshot, Prepared};

/// A run's plots, in the order the page shows them, with their captions.
pub const RUN_PLOTS: [(&str, &str); 5] = [
    ("trajectory", "Fig. 11: route, truth and estimate on the floor"),
    ("deviation", "Fig. 12: deviation from the reference (from the route while avoiding)"),
    ("velocity", "Fig. 13: linear and angular velocity"),
    ("error", "Fig. 14: tracking and estimation error"),
    ("histograms", "Fig. 9: VFH+ histograms at the moment asked for"),
];

/// The title every plot and page of a run carries.
pub fn run_title(prepared: &Prepared) -> String {
    format!("{} ({}, seed {})", prepared.scenario.name, prepared.mode.name(), prepared.scenario.seed)
}

/// Writes one run's plots and its `report.html` into `sub` of `out`.
pub fn run_pages(
    out: &mut OwnedDir,
    sub: &str,
    prepared: &Prepared,
    kept: Kept,
    histograms: Option<&HistogramSnapshot>,
    summary: &waymark::Summary,
) -> anyhow::Result<()> {
    let dir = out.root().join(sub);
    let title = run_title(prepared);
    let series = [Series { label: prepared.mode.name(), rows: &kept.rows }];
    let scene = super::run::scene(prepared);
    out.record(plots::trajectory(&dir, "trajectory", &title, &scene, &series)?);
    out.record(plots::time_plots(&dir, &title, &kept.rows, &kept.timeline)?);
    if let Some(snapshot) = histograms {
        out.record(plots::histograms(&dir, &title, snapshot)?);
    }
    let animation = (!kept.frames.is_empty()).then(|| Animation {
        scene: PageScene::of(prepared),
        frame_period_s: report::frame_period_us(prepared.scenario.max_time_s) as f64 * 1e-6,
        frames: kept.frames,
    });
    let page = Report {
        title: title.clone(),
        subtitle: format!("outcome {}, simulated {:.2} s", summary.outcome.name(), summary.sim_time_s),
        summaries: vec![("summary.json".into(), serde_json::to_value(summary)?)],
        plots: report::plots_in(&dir, &RUN_PLOTS),
        animation,
        crossings: kept.timeline.crossings,
    };
    write_page(out, sub, &page)
}

/// Writes `report.html` into `sub` of `out`.
pub fn write_page(out: &mut OwnedDir, sub: &str, page: &Report) -> anyhow::Result<()> {
    let relative = if sub.is_empty() { "report.html".to_string() } else { format!("{sub}/report.html") };
    out.write(&relative, &report::html(page))
        .with_context(|| format!("cannot write {}", out.root().join(&relative).display()))
}

/// The plots of `dir` among `stems`, for a page.
pub fn plots_of(dir: &Path, stems: &[(&str, &str)]) -> Vec<report::Plot> {
    report::plots_in(dir, stems)
}
