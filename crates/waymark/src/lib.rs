//! # waymark
//!
//! Scenario in, run out: the library behind the `waymark` command line, usable from other front
//! ends. [`scenario`] reads and checks TOML scenarios; [`runner`] joins the simulator
//! (`waymark-sim`) and the navigator (`waymark-core`) tick by tick; [`metrics`] and [`record`]
//! measure and keep what happened; [`output`] and [`plots`] write it as JSON, CSV and PNG/SVG.
//! Only this crate sees both sides.

pub mod consistency;
pub mod delivery;
pub mod event_line;
pub mod excess;
pub mod fuzz;
pub mod log;
pub mod metrics;
pub mod outdir;
pub mod output;
pub mod plots;
pub mod record;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod sweep;

pub use metrics::Summary;
pub use runner::{run, HistogramSnapshot, RunOptions, RunOutput};
pub use scenario::{load_file, load_str, Override, Prepared, Scenario, ScenarioError};
