//! `/tf` as REP-105 has it: `map` → `odom` → `base_link`, with `odom` → `base_link` continuous
//! and the magnet fixes moving `map` → `odom`. The estimate is in `map`; between fixes
//! `map` → `odom` stays put and `odom` → `base_link` = (`map` → `odom`)⁻¹ ∘ estimate. On a tick
//! whose estimate a fix (or a relocalisation) corrected, `odom` → `base_link` keeps its last
//! value and `map` → `odom` takes the correction (with that tick's motion, one control period
//! of travel). The true pose is `map` → `ground_truth`.

use super::ros::{Header, Quaternion, TfMessage, Transform, TransformStamped, Vector3};
use super::topics::{BASE_LINK, GROUND_TRUTH_FRAME, MAP, ODOM};
use waymark_core::geometry::Pose;

/// `a ∘ b`: the pose `b` (given in frame `a`) in `a`'s parent.
pub fn compose(a: Pose, b: Pose) -> Pose {
    let p = a.transform_point(b.x_m, b.y_m);
    Pose::new(p.x_m, p.y_m, waymark_core::angle::wrap_angle(a.heading_rad + b.heading_rad))
}

/// `a⁻¹`.
pub fn inverse(a: Pose) -> Pose {
    let (c, s) = (a.heading_rad.cos(), a.heading_rad.sin());
    Pose::new(
        -(c * a.x_m + s * a.y_m),
        s * a.x_m - c * a.y_m,
        waymark_core::angle::wrap_angle(-a.heading_rad),
    )
}

/// The transforms kept between ticks.
pub struct Frames {
    map_from_odom: Pose,
    odom_from_base: Pose,
    corrected: bool,
}

/// A transform message part for `child` in `parent`.
pub fn transform(stamp_ns: u64, parent: &str, child: &str, pose: Pose) -> TransformStamped {
    TransformStamped {
        header: Header::at(stamp_ns, parent),
        child_frame_id: child.to_string(),
        transform: Transform {
            translation: Vector3 { x: pose.x_m, y: pose.y_m, z: 0.0 },
            rotation: Quaternion::yaw(pose.heading_rad),
        },
    }
}

impl Frames {
    /// `odom` starts where the robot starts.
    pub fn new(start: Pose) -> Self {
        Self { map_from_odom: start, odom_from_base: Pose::new(0.0, 0.0, 0.0), corrected: false }
    }

    /// This tick's estimate was corrected by a fix.
    pub fn corrected(&mut self) {
        self.corrected = true;
    }

    /// This tick's `/tf`.
    pub fn tick(&mut self, stamp_ns: u64, estimate: Pose, truth: Pose) -> TfMessage {
        if self.corrected {
            self.map_from_odom = compose(estimate, inverse(self.odom_from_base));
            self.corrected = false;
        } else {
            self.odom_from_base = compose(inverse(self.map_from_odom), estimate);
        }
        TfMessage {
            transforms: vec![
                transform(stamp_ns, MAP, ODOM, self.map_from_odom),
                transform(stamp_ns, ODOM, BASE_LINK, self.odom_from_base),
                transform(stamp_ns, MAP, GROUND_TRUTH_FRAME, truth),
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Pose, b: Pose) -> bool {
        (a.x_m - b.x_m).abs() < 1e-12
            && (a.y_m - b.y_m).abs() < 1e-12
            && (a.heading_rad - b.heading_rad).abs() < 1e-12
    }

    #[test]
    fn the_chain_gives_the_estimate_and_odom_does_not_jump_at_a_fix() {
        let a = Pose::new(1.0, 2.0, 0.5);
        assert!(close(compose(a, inverse(a)), Pose::new(0.0, 0.0, 0.0)));
        // By hand: (1, 2, 90°) ∘ (1, 0, 0) = (1, 3, 90°).
        assert!(close(
            compose(Pose::new(1.0, 2.0, core::f64::consts::FRAC_PI_2), Pose::new(1.0, 0.0, 0.0)),
            Pose::new(1.0, 3.0, core::f64::consts::FRAC_PI_2)
        ));
        let mut f = Frames::new(Pose::new(0.0, 0.0, 0.0));
        f.tick(0, Pose::new(1.0, 0.0, 0.0), a);
        let before = f.odom_from_base;
        f.corrected();
        let fixed = Pose::new(1.0, 0.05, 0.01);
        f.tick(1, fixed, a);
        assert!(close(f.odom_from_base, before));
        assert!(close(compose(f.map_from_odom, f.odom_from_base), fixed));
    }
}
