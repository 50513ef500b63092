//! The entry points of the coverage-guided fuzz targets (`fuzz/`, `cargo fuzz`), kept in the
//! library so that `cargo test` replays every committed corpus through the very same code
//! (`tests/fuzz_corpus.rs`) without a fuzzing toolchain. Each takes arbitrary bytes and panics
//! only on a property the project promises (docs/reliability.md):
//!
//! - [`loader`]: text → a validated, built scenario, or a clean error; what is accepted runs (a
//!   few hundred ticks) without panic and with finite figures.
//! - [`hall_decoder`]: a bar of any width and patterns in any order → offsets within the bar's
//!   span, crossings whose stamps lie in order.
//! - [`navigator`]: readings of any kind, stamp and value → never a panic, never a non-finite or
//!   over-limit wheel command, never a non-finite estimate.
//! - [`log_reader`]: bytes → a recording or a clean error; a short recording replays.

use crate::log::read::{read_csv, read_mcap};
use crate::scenario::Prepared;
use std::path::Path;
use std::sync::OnceLock;
use waymark_core::events::{Event, EventSink};
use waymark_core::hall::{BarGeometry, CrossingDetector, CrossingStep, MAX_BAR_SENSORS};
use waymark_core::navigator::{Navigator, Reading};
use waymark_core::Stamp;

/// Ticks a fuzzed scenario or log may run (bounded so one input costs milliseconds).
const MAX_FUZZ_TICKS: u64 = 300;

/// Reads fixed-size values off the front of the input; zeros once it runs out.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        let n = N.min(self.0.len());
        out[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// The scenario text: loaded and built, or refused; what is accepted runs a few ticks.
pub fn loader(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(mut prepared) = crate::load_str(&text, "fuzz.toml", &[]) else {
        return;
    };
    prepared.scenario.max_time_s =
        prepared.scenario.max_time_s.min(MAX_FUZZ_TICKS as f64 * prepared.scenario.dt_s);
    let out = crate::run(&prepared, crate::RunOptions { events: true, ..crate::RunOptions::default() });
    let s = &out.summary;
    let figures = [
        s.sim_time_s,
        s.final_position_error_m,
        s.cross_track.rmse_m,
        s.estimation.rmse_m,
        s.driven_length_m,
    ];
    assert!(figures.iter().all(|x| x.is_finite()), "non-finite figure in {s:?}");
}

/// A bar of any width and pitch, fed patterns at any stamps.
pub fn hall_decoder(data: &[u8]) {
    let mut b = Bytes(data);
    let count = b.u8() % (MAX_BAR_SENSORS + 1);
    let pitch_m = f64::from(b.u16()) * 1e-5;
    let bar = BarGeometry { count, pitch_m, mount_forward_m: 0.0 };
    let mut detector = CrossingDetector::default();
    let mut stamp: Stamp = 0;
    while !b.is_empty() {
        // Stamps mostly forward, sometimes back: patterns in any order.
        let step = b.u16();
        stamp = if step & 1 == 0 {
            stamp.saturating_add(u64::from(step))
        } else {
            stamp.saturating_sub(u64::from(step))
        };
        let pattern = b.u32();
        if let Ok(d) = bar.pattern_offset(pattern) {
            assert!(d.is_finite() && d.abs() <= bar.half_span_m() + 1e-12, "offset {d} outside the bar");
        }
        if let CrossingStep::Exited(c) = detector.step(&bar, stamp, pattern) {
            assert!(c.first_stamp <= c.last_stamp, "crossing ends before it starts: {c:?}");
            assert!((c.first_stamp..=c.last_stamp).contains(&c.mid_stamp()));
            assert!(c.garbled <= c.patterns);
            assert!(!c.offset_m.is_finite() || c.offset_m.abs() <= bar.half_span_m() + 1e-12, "{c:?}");
        }
    }
}

fn obstacle_run() -> Option<&'static Prepared> {
    static PREPARED: OnceLock<Option<Prepared>> = OnceLock::new();
    PREPARED
        .get_or_init(|| {
            let text = include_str!("../../../scenarios/paper-obstacles.toml");
            crate::load_str(text, "paper-obstacles.toml", &[]).ok()
        })
        .as_ref()
}

struct Discard;

impl EventSink for Discard {
    fn emit(&mut self, _stamp: Stamp, _event: Event) {}
}

/// Readings of any kind, stamp and value, then control steps: the commands stay finite and
/// within the robot's limits, and the estimate finite.
pub fn navigator(data: &[u8]) {
    let Some(p) = obstacle_run() else { return };
    let mut navigator = Navigator::new(p.navigator, &p.route, p.profile, &p.magnets);
    let limits = p.navigator.drive;
    let mut b = Bytes(data);
    let mut now: Stamp = 0;
    while !b.is_empty() {
        let kind = b.u8();
        // The reading's stamp: near the clock, either side of it.
        let offset = u64::from(b.u16());
        let stamp = if kind & 0x80 == 0 { now.saturating_add(offset) } else { now.saturating_sub(offset) };
        let reading = match kind % 6 {
            0 => Some(Reading::Gyro { stamp, yaw_rate_radps: b.f64() }),
            1 => Some(Reading::Encoders { stamp, left_ticks: b.i64(), right_ticks: b.i64() }),
            2 => Some(Reading::HallBar { stamp, pattern: b.u32() }),
            3 => Some(Reading::Range { stamp, sensor: b.u8(), range_m: b.f64() }),
            4 => {
                now = now.saturating_add(u64::from(b.u32()));
                None
            }
            _ => None,
        };
        match reading {
            Some(r) => navigator.handle(r, &mut Discard),
            None => {
                let step = navigator.control(now, &mut Discard);
                let w = step.wheels;
                let limit = limits.max_wheel_speed_mps * (1.0 + 1e-9);
                assert!(w.left_mps.is_finite() && w.right_mps.is_finite(), "non-finite command {w:?}");
                assert!(w.left_mps.abs() <= limit && w.right_mps.abs() <= limit, "over the limit {w:?}");
                assert!(
                    step.twist.omega_radps.abs() <= limits.max_turn_rate_radps * (1.0 + 1e-9),
                    "{step:?}"
                );
                assert!(navigator.estimate().pose().is_finite(), "non-finite estimate");
            }
        }
    }
}

/// Bytes as a log (an MCAP file, or the CSV log): a recording or a clean error; a short
/// recording replays through the paper-obstacles navigator.
pub fn log_reader(data: &[u8]) {
    let path = Path::new("fuzz.log");
    let recording = if data.starts_with(b"\x89MCAP") { read_mcap(data, path) } else { read_csv(data, path) };
    let Ok(recording) = recording else { return };
    let (Some(first), Some(last), Some(p)) =
        (recording.first_stamp(), recording.last_stamp(), obstacle_run())
    else {
        return;
    };
    if (last - first) / p.dt_us.max(1) > MAX_FUZZ_TICKS {
        return;
    }
    struct Nothing;
    impl crate::runner::RunSink for Nothing {
        fn row(&mut self, _row: &crate::record::TrajectoryRow) {}
        fn event(&mut self, _event: crate::event_line::EventLine) {}
    }
    let summary = crate::log::replay::replay(p, &recording, &mut Nothing, &mut |_| {});
    assert!(summary.duration_s.is_finite());
}
