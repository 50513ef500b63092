//! The topics of a Waymark bag, their ROS 2 types and frames (REP-103 axes, REP-105 frames
//! `map` → `odom` → `base_link`, REP-117 ranges, REP-145 sensor conventions). The table in
//! `docs/logs.md` lists the same.

use super::ros::level;
use crate::event_line::EventBody;
use waymark_core::events::StopReason;

/// One topic: its name and ROS 2 type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topic {
    pub name: String,
    pub ty: &'static str,
}

impl Topic {
    fn new(name: &str, ty: &'static str) -> Self {
        Self { name: name.to_string(), ty }
    }

    /// rosbag2's `offered_qos_profiles`: `/tf_static` is latched (durability 1, transient
    /// local), the rest volatile (2); all reliable, keep last, no deadline or lifespan.
    pub fn qos(&self) -> String {
        let durability = if self.name == "/tf_static" { 1 } else { 2 };
        let forever = "\n    sec: 9223372036\n    nsec: 854775807";
        format!(
            "- history: 3\n  depth: 0\n  reliability: 1\n  durability: {durability}\n  deadline:{forever}\n  lifespan:{forever}\n  liveliness: 1\n  liveliness_lease_duration:{forever}\n  avoid_ros_namespace_conventions: false"
        )
    }
}

pub const JOINT_STATES: usize = 0;
pub const IMU: usize = 1;
pub const HALL_BAR: usize = 2;
pub const ESTIMATE: usize = 3;
pub const GROUND_TRUTH: usize = 4;
pub const CMD_VEL: usize = 5;
pub const TF: usize = 6;
pub const TF_STATIC: usize = 7;
pub const ROUTE: usize = 8;
pub const MARKERS: usize = 9;
pub const ROSOUT: usize = 10;
/// Sonar i is topic `SONAR_FIRST + i`.
pub const SONAR_FIRST: usize = 11;

pub const BASE_LINK: &str = "base_link";
pub const ODOM: &str = "odom";
pub const MAP: &str = "map";
/// The true robot's frame (a child of `map`), for drawing truth beside the estimate.
pub const GROUND_TRUTH_FRAME: &str = "ground_truth";
pub const HALL_BAR_FRAME: &str = "hall_bar";
pub const LEFT_WHEEL: &str = "left_wheel_joint";
pub const RIGHT_WHEEL: &str = "right_wheel_joint";

/// Sonar i's topic, `/sonar/sNN`.
pub fn sonar_topic(i: u8) -> String {
    format!("/sonar/s{i:02}")
}

/// Sonar i's frame, `sonar_NN`.
pub fn sonar_frame(i: u8) -> String {
    format!("sonar_{i:02}")
}

/// The sonar index of a frame or topic name ending in its two digits.
pub fn sonar_index(name: &str) -> Option<u8> {
    let digits = name.get(name.len().checked_sub(2)?..)?;
    let prefix_ok = name.starts_with("sonar_") || name.starts_with("/sonar/s");
    prefix_ok.then(|| digits.parse().ok()).flatten()
}

/// Every topic, in the order of the indices above.
pub fn all(sonars: usize) -> Vec<Topic> {
    let mut out = vec![
        Topic::new("/joint_states", "sensor_msgs/msg/JointState"),
        Topic::new("/imu", "sensor_msgs/msg/Imu"),
        Topic::new("/hall_bar", "std_msgs/msg/UInt32"),
        Topic::new("/odometry/filtered", "nav_msgs/msg/Odometry"),
        Topic::new("/ground_truth/odom", "nav_msgs/msg/Odometry"),
        Topic::new("/cmd_vel", "geometry_msgs/msg/TwistStamped"),
        Topic::new("/tf", "tf2_msgs/msg/TFMessage"),
        Topic::new("/tf_static", "tf2_msgs/msg/TFMessage"),
        Topic::new("/route", "nav_msgs/msg/Path"),
        Topic::new("/markers", "visualization_msgs/msg/MarkerArray"),
        Topic::new("/rosout", "rcl_interfaces/msg/Log"),
    ];
    out.extend((0..sonars).map(|i| Topic::new(&sonar_topic(i as u8), "sensor_msgs/msg/Range")));
    out
}

/// The `/rosout` level of an event: ERROR for a stop the robot cannot resume from by itself
/// and for a collision, WARN for what was not used or slowed the robot, INFO otherwise.
pub fn level(event: &EventBody) -> u8 {
    use crate::metrics::Outcome;
    match event {
        EventBody::Stopped { reason } => match reason {
            StopReason::Paused | StopReason::Aborted | StopReason::Blocked => level::WARN,
            _ => level::ERROR,
        },
        EventBody::RunEnded { outcome: Outcome::Collided } => level::ERROR,
        EventBody::RunEnded { outcome: Outcome::Arrived } => level::INFO,
        EventBody::RunEnded { .. } => level::WARN,
        EventBody::ReadingDropped { .. }
        | EventBody::MagnetRejected { .. }
        | EventBody::HeadingFixSkipped { .. }
        | EventBody::Slowed { .. }
        | EventBody::FaultDetected { .. }
        | EventBody::GaveUp { .. } => level::WARN,
        _ => level::INFO,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sonar_names_read_back() {
        assert_eq!(sonar_index(&sonar_topic(7)), Some(7));
        assert_eq!(sonar_index(&sonar_frame(11)), Some(11));
        assert_eq!(sonar_index("/imu"), None);
        assert_eq!(sonar_index("sonar_x1"), None);
        assert_eq!(all(12).len(), SONAR_FIRST + 12);
        assert_eq!(all(12)[SONAR_FIRST + 3].name, "/sonar/s03");
    }
}
