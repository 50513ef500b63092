//! The messages built from the scenario (frames of the sensors, the route, the markers) and
//! from one tick (the estimate and the truth as `nav_msgs/Odometry`).

use super::frames::transform;
use super::ros::{
    marker, ColorRgba, Covariance6, Header, Marker, MarkerArray, Odometry, Path, Pose as RosPose,
    PoseStamped, PoseWithCovariance, Quaternion, TfMessage, Twist, TwistWithCovariance, Vector3,
};
use super::topics::{self, BASE_LINK, GROUND_TRUTH_FRAME, MAP};
use super::LogTick;
use crate::scenario::Prepared;
use waymark_core::geometry::Pose;
use waymark_core::route::Route;
use waymark_sim::world::Obstacle;

/// Route poses in `/route`, one every this many metres (and the end).
const PATH_STEP_M: f64 = 0.05;
/// Drawn heights of what has none in 2-D, m.
const MAGNET_HEIGHT_M: f64 = 0.005;
const OBSTACLE_HEIGHT_M: f64 = 0.3;
const FOOTPRINT_HEIGHT_M: f64 = 0.2;
/// A magnet's drawn diameter, m.
const MAGNET_DIAMETER_M: f64 = 0.02;

fn ros_pose(p: Pose, z_m: f64) -> RosPose {
    RosPose { position: Vector3 { x: p.x_m, y: p.y_m, z: z_m }, orientation: Quaternion::yaw(p.heading_rad) }
}

/// `base_link` → each sonar (on its ring, pointing outward) and → the Hall bar.
pub fn static_transforms(prepared: &Prepared) -> TfMessage {
    let m = &prepared.sonar;
    let mut transforms: Vec<_> = m
        .angles_rad
        .iter()
        .enumerate()
        .map(|(i, &a)| {
            let at = Pose::new(m.mount_radius_m * a.cos(), m.mount_radius_m * a.sin(), a);
            transform(0, BASE_LINK, &topics::sonar_frame(i as u8), at)
        })
        .collect();
    let bar = Pose::new(prepared.hall.mount_forward_m, 0.0, 0.0);
    transforms.push(transform(0, BASE_LINK, topics::HALL_BAR_FRAME, bar));
    TfMessage { transforms }
}

/// The route as `nav_msgs/Path` in `map`.
pub fn route_path(route: &Route) -> Path {
    let n = (route.length_m() / PATH_STEP_M).ceil().clamp(1.0, 1e6) as usize;
    let poses = (0..=n)
        .map(|k| {
            let s = (k as f64 * PATH_STEP_M).min(route.length_m());
            PoseStamped { header: Header::at(0, MAP), pose: ros_pose(route.pose_at(s), 0.0) }
        })
        .collect();
    Path { header: Header::at(0, MAP), poses }
}

fn color(r: f32, g: f32, b: f32, a: f32) -> ColorRgba {
    ColorRgba { r, g, b, a }
}

fn shape(ns: &str, id: i32, kind: i32, frame: &str, pose: RosPose, scale: Vector3, c: ColorRgba) -> Marker {
    Marker {
        header: Header::at(0, frame),
        ns: ns.into(),
        id,
        kind,
        pose,
        scale,
        color: c,
        ..Marker::default()
    }
}

/// Magnets (with their names), obstacles, and the footprint on `base_link` and on the truth.
pub fn markers(prepared: &Prepared) -> MarkerArray {
    let mut markers = Vec::new();
    let names = prepared.scenario.map.magnets.iter().map(|m| m.name.as_str());
    for (i, (name, p)) in names.zip(&prepared.magnets).enumerate() {
        let at = ros_pose(Pose::new(p.x_m, p.y_m, 0.0), 0.5 * MAGNET_HEIGHT_M);
        let size = Vector3 { x: MAGNET_DIAMETER_M, y: MAGNET_DIAMETER_M, z: MAGNET_HEIGHT_M };
        markers.push(shape("magnets", i as i32, marker::CYLINDER, MAP, at, size, color(0.8, 0.1, 0.1, 1.0)));
        let label_at = ros_pose(Pose::new(p.x_m, p.y_m, 0.0), 0.05);
        let mut label = shape(
            "magnet_names",
            i as i32,
            marker::TEXT_VIEW_FACING,
            MAP,
            label_at,
            Vector3 { x: 0.0, y: 0.0, z: 0.05 },
            color(1.0, 1.0, 1.0, 1.0),
        );
        label.text = name.to_string();
        markers.push(label);
    }
    for (i, o) in prepared.world.obstacles().iter().enumerate() {
        let grey = color(0.5, 0.5, 0.5, 0.9);
        let m = match *o {
            Obstacle::Circle { centre, radius_m } => {
                let at = ros_pose(Pose::new(centre.x_m, centre.y_m, 0.0), 0.5 * OBSTACLE_HEIGHT_M);
                let d = 2.0 * radius_m;
                shape(
                    "obstacles",
                    i as i32,
                    marker::CYLINDER,
                    MAP,
                    at,
                    Vector3 { x: d, y: d, z: OBSTACLE_HEIGHT_M },
                    grey,
                )
            }
            Obstacle::Box { pose, width_m, depth_m } => {
                let size = Vector3 { x: width_m, y: depth_m, z: OBSTACLE_HEIGHT_M };
                shape(
                    "obstacles",
                    i as i32,
                    marker::CUBE,
                    MAP,
                    ros_pose(pose, 0.5 * OBSTACLE_HEIGHT_M),
                    size,
                    grey,
                )
            }
        };
        markers.push(m);
    }
    let d = 2.0 * prepared.scenario.robot.radius_m;
    let size = Vector3 { x: d, y: d, z: FOOTPRINT_HEIGHT_M };
    let at = ros_pose(Pose::new(0.0, 0.0, 0.0), 0.5 * FOOTPRINT_HEIGHT_M);
    for (id, (frame, c)) in
        [(BASE_LINK, color(0.1, 0.4, 0.9, 0.5)), (GROUND_TRUTH_FRAME, color(0.1, 0.7, 0.2, 0.3))]
            .into_iter()
            .enumerate()
    {
        let mut m = shape("footprint", id as i32, marker::CYLINDER, frame, at, size, c);
        m.frame_locked = true;
        markers.push(m);
    }
    MarkerArray { markers }
}

/// The 6×6 covariance (x, y, z, roll, pitch, yaw) of a planar 3×3 (x, y, yaw); z, roll and
/// pitch are not estimated and are left 0.
fn covariance6(c: [[f64; 3]; 3]) -> Covariance6 {
    let index = [0, 1, 5];
    let mut out = [0.0; 36];
    for (r, &i) in index.iter().enumerate() {
        for (k, &j) in index.iter().enumerate() {
            out[6 * i + j] = c[r][k];
        }
    }
    Covariance6(out)
}

fn twist(v_mps: f64, omega_radps: f64) -> Twist {
    Twist {
        linear: Vector3 { x: v_mps, y: 0.0, z: 0.0 },
        angular: Vector3 { x: 0.0, y: 0.0, z: omega_radps },
    }
}

/// The estimate in `map`, with its covariance, and the measured twist in `base_link`.
pub fn estimate(stamp_ns: u64, tick: &LogTick) -> Odometry {
    Odometry {
        header: Header::at(stamp_ns, MAP),
        child_frame_id: BASE_LINK.into(),
        pose: PoseWithCovariance {
            pose: ros_pose(tick.estimate, 0.0),
            covariance: covariance6(tick.covariance),
        },
        twist: TwistWithCovariance {
            twist: twist(tick.est_v_mps, tick.est_omega_radps),
            covariance: Covariance6::default(),
        },
    }
}

/// The true pose and twist (exact: zero covariance).
pub fn ground_truth(stamp_ns: u64, tick: &LogTick) -> Odometry {
    Odometry {
        header: Header::at(stamp_ns, MAP),
        child_frame_id: GROUND_TRUTH_FRAME.into(),
        pose: PoseWithCovariance { pose: ros_pose(tick.truth, 0.0), covariance: Covariance6::default() },
        twist: TwistWithCovariance {
            twist: twist(tick.true_v_mps, tick.true_omega_radps),
            covariance: Covariance6::default(),
        },
    }
}
