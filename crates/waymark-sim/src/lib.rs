//! # waymark-sim
//!
//! The simulated world: the true robot with its motors, and models of each sensor with its
//! errors and faults, all seeded so that a run is reproducible from its seed, byte for byte.
//!
//! It uses `waymark-core`'s geometry and kinematics (the same exact-arc motion), never its
//! estimator, tracker or avoidance, so the simulator cannot agree with the algorithms by
//! construction. Its readings are its own types; the `waymark` runner hands them to the
//! navigator. Time is an integer tick count; each sensor samples on an integer schedule.

pub mod encoders;
pub mod faults;
pub mod hall_bar;
pub mod imu;
pub mod noise;
pub mod placement;
pub mod robot;
pub mod schedule;
pub mod sonar;
pub mod world;

pub use robot::{MotorModel, TrueRobot};
