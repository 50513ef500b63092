//! # waymark-core
//!
//! The algorithms of the Waymark navigation stack, one stage per module. `#![no_std]`, no
//! allocation, no I/O, no clock and no randomness: every function takes what it needs and returns
//! what it computed, so the same code runs on a robot's controller and inside the simulator.
//!
//! Conventions: SI units named in every field; radians; REP-103 frames (x forward, y left,
//! heading counter-clockwise from +x); every angle is wrapped to (−π, π] by [`angle::wrap_angle`].
//! Time is an integer stamp in microseconds ([`Stamp`]).
//!
//! | stage | module |
//! | --- | --- |
//! | angles and poses | [`angle`], [`geometry`] |
//! | differential drive | [`kinematics`] |
//! | route and speed profile | [`route`], [`profile`], [`reference`](mod@reference) |
//! | Lyapunov tracker | [`tracker`] |
//! | Hall bar | [`hall`] |
//! | estimator | [`ekf`] |
//! | one control step | [`navigator`], its [`events`] |
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod angle;
pub mod ekf;
pub mod events;
pub mod geometry;
pub mod hall;
pub mod kinematics;
pub mod navigator;
pub mod profile;
pub mod reference;
pub mod route;
pub mod tracker;
pub mod vfh;

/// A reading's or a command's time: microseconds on the robot's monotonic clock.
pub type Stamp = u64;

/// Seconds between two stamps (`later` − `earlier`), negative if `later` is earlier.
pub fn seconds_between(earlier: Stamp, later: Stamp) -> f64 {
    if later >= earlier {
        (later - earlier) as f64 * 1e-6
    } else {
        -((earlier - later) as f64 * 1e-6)
    }
}
