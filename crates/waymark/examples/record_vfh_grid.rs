//! Records the VFH+ grid of the paper-obstacles run while the robot passes the box, as the
//! fixture of the VFH+ benchmark (`crates/waymark-core/benches/fixtures/`).
//!
//! `cargo run --release -p waymark --example record_vfh_grid [T_S [SCENARIO]]` (default 6 s,
//! `paper-obstacles`) prints the fixture: a header line `x_m y_m heading_rad speed_mps`, then one
//! `i j certainty` line a cell (world cell indices: the cell spans [i, i + 1)·cell_m in x).

use waymark::{run, RunOptions};

fn main() -> anyhow::Result<()> {
    let t_s: f64 = std::env::args().nth(1).map(|a| a.parse()).transpose()?.unwrap_or(6.0);
    let path = match std::env::args().nth(2) {
        Some(scenario) => std::path::PathBuf::from(scenario),
        None => std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml"),
    };
    let prepared = waymark::load_file(&path, &[])?;
    let options = RunOptions {
        trajectory: false,
        events: false,
        histograms_at_us: Some((t_s * 1e6) as u64),
        log: false,
        frames_every_us: None,
    };
    let snapshot =
        run(&prepared, options).histograms.ok_or_else(|| anyhow::anyhow!("no VFH+ state at {t_s} s"))?;
    println!(
        "{} {} {} {}",
        snapshot.x_m,
        snapshot.y_m,
        snapshot.heading_deg.to_radians(),
        snapshot.speed_mps
    );
    for (i, j, c) in snapshot.grid {
        println!("{i} {j} {c}");
    }
    Ok(())
}
