//! How the cost of a closed-loop tick grows with the work: ticks per second against the number
//! of obstacles (0, 10, 100, 1000) and against the route's length, on one core.
//!
//! `cargo run --release -p waymark --example scaling [OUT_DIR]` prints a Markdown table and
//! writes `scaling.png` to OUT_DIR (default `out/scaling`). Obstacles are posts scattered off the
//! route (at least 1.5 m from it), so every run drives the same path with sonars and VFH+ on.
//! Wall-clock timing is what this measures; it is a measurement, not a test.

use plotters::prelude::*;
use std::time::Instant;
use waymark::scenario::PAPER_LAB_TOML;
use waymark::{run, Override, Prepared, RunOptions};

fn scenario(obstacles: usize, straight_m: f64) -> anyhow::Result<Prepared> {
    let mut text = PAPER_LAB_TOML.replace("enabled = false", "enabled = true");
    // A straight route of the given length, goal at its end, no magnets needed beyond the map's.
    let segments_start = text.find("segments = [").ok_or_else(|| anyhow::anyhow!("no segments"))?;
    let segments_end =
        segments_start + text[segments_start..].find("]\n").ok_or_else(|| anyhow::anyhow!("no ]"))? + 2;
    text.replace_range(
        segments_start..segments_end,
        &format!("segments = [ {{ line_m = {straight_m} }} ]\n"),
    );
    text = text
        .replace("goal = { x_m = 4.5, y_m = 3.0 }", &format!("goal = {{ x_m = {straight_m}, y_m = 0.0 }}"));
    text = text.replace("max_time_s = 90.0", &format!("max_time_s = {}", straight_m / 0.2 + 30.0));
    // Posts on a deterministic scatter over the route's span, at least 1.5 m off the route.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut placed = 0;
    while placed < obstacles {
        let x = -5.0 + next() * (straight_m + 10.0);
        let y = -15.0 + next() * 30.0;
        if y.abs() < 1.5 {
            continue;
        }
        text.push_str(&format!(
            "\n[[obstacles]]\ncircle = {{ x_m = {x:.3}, y_m = {y:.3}, radius_m = 0.1 }}\n"
        ));
        placed += 1;
    }
    Ok(waymark::load_str(&text, "scaling", &[Override { key: "seed".into(), value: "1".into() }])?)
}

fn ticks_per_second(p: &Prepared) -> (f64, u64) {
    let ticks = (run(p, RunOptions::default()).summary.sim_time_s / 0.01).round() as u64 + 1;
    let repeats = (2_000_000 / ticks).clamp(3, 200);
    let start = Instant::now();
    for _ in 0..repeats {
        std::hint::black_box(run(p, RunOptions::default()));
    }
    (ticks as f64 * repeats as f64 / start.elapsed().as_secs_f64(), ticks)
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "out/scaling".into());
    std::fs::create_dir_all(&out)?;
    let mut by_obstacles = Vec::new();
    println!("| obstacles | route | ticks | ticks/s |\n| --- | --- | --- | --- |");
    for n in [0, 10, 100, 1000] {
        let (rate, ticks) = ticks_per_second(&scenario(n, 10.0)?);
        println!("| {n} | 10 m | {ticks} | {:.0} |", rate);
        by_obstacles.push((n as f64, rate));
    }
    let mut by_length = Vec::new();
    for length in [5.0, 10.0, 20.0, 40.0] {
        let (rate, ticks) = ticks_per_second(&scenario(100, length)?);
        println!("| 100 | {length} m | {ticks} | {:.0} |", rate);
        by_length.push((length, rate));
    }
    waymark::plots::register_font();
    let path = std::path::Path::new(&out).join("scaling.png");
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (1000, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(500);
    let top = by_obstacles.iter().chain(&by_length).map(|p| p.1).fold(0.0, f64::max) * 1.15;
    let mut a = ChartBuilder::on(&left)
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .caption("ticks/s vs obstacles (10 m route)", ("sans-serif", 18))
        .build_cartesian_2d((1f64..2000f64).log_scale(), 0.0..top)?;
    a.configure_mesh().x_desc("obstacles (0 drawn at 1)").y_desc("ticks/s").draw()?;
    a.draw_series(LineSeries::new(by_obstacles.iter().map(|&(n, r)| (n.max(1.0), r)), BLUE.stroke_width(2)))?;
    a.draw_series(by_obstacles.iter().map(|&(n, r)| Circle::new((n.max(1.0), r), 4, BLUE.filled())))?;
    let mut b = ChartBuilder::on(&right)
        .margin(15)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .caption("ticks/s vs route length (100 obstacles)", ("sans-serif", 18))
        .build_cartesian_2d(0.0..45.0, 0.0..top)?;
    b.configure_mesh().x_desc("route length (m)").y_desc("ticks/s").draw()?;
    b.draw_series(LineSeries::new(by_length.iter().copied(), RED.stroke_width(2)))?;
    b.draw_series(by_length.iter().map(|&(l, r)| Circle::new((l, r), 4, RED.filled())))?;
    root.present()?;
    drop((a, b, left, right, root));
    std::fs::write(&path, waymark::plots::render::png(&svg, 1.0).map_err(anyhow::Error::msg)?)?;
    println!("wrote {}", path.display());
    Ok(())
}
