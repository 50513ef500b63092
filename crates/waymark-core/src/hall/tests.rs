use super::*;
use crate::angle::deg_to_rad;

const BAR: BarGeometry = BarGeometry { count: 16, pitch_m: 0.01, mount_forward_m: 0.0 };

#[test]
fn pattern_centroids_by_hand() {
    // Bits 7 and 8 straddle the centre: offset 0.
    assert!((BAR.pattern_offset(0b1_1000_0000).unwrap()).abs() < 1e-15);
    // Bit 0 alone: 7.5 pitches to the right.
    assert!((BAR.pattern_offset(1).unwrap() + 0.075).abs() < 1e-15);
    // Bits 9, 10, 11: centre bit 10 at +2.5 pitches.
    assert!((BAR.pattern_offset(0b1110_0000_0000).unwrap() - 0.025).abs() < 1e-15);
    assert_eq!(BAR.pattern_offset(0), Err(PatternError::Empty));
    assert_eq!(BAR.pattern_offset(0b101), Err(PatternError::Split));
    assert_eq!(BAR.pattern_offset(1 << 16), Err(PatternError::UnknownBits));
}

/// Patterns of a bar moving straight over a magnet with a known lateral offset, computed
/// from geometry the same way the simulated bar does it.
fn sweep_over(offset_m: f64, field_radius_m: f64, step_m: f64) -> Crossing {
    let mut detector = CrossingDetector::default();
    for k in 0..200u64 {
        let along = -0.05 + k as f64 * step_m;
        let mut pattern = 0u32;
        for i in 0..BAR.count {
            let lateral = offset_m - BAR.sensor_offset_m(i);
            if along * along + lateral * lateral < field_radius_m * field_radius_m {
                pattern |= 1 << i;
            }
        }
        if let CrossingStep::Exited(c) = detector.step(&BAR, k * 10_000, pattern) {
            return c;
        }
    }
    panic!("no crossing");
}

#[test]
fn known_crossing_reproduced_within_half_pitch() {
    for i in 0..=120 {
        let offset = -0.06 + i as f64 * 0.001;
        let c = sweep_over(offset, 0.012, 0.002);
        assert!((c.offset_m - offset).abs() <= 0.005, "offset {offset} decoded {}", c.offset_m);
        // The midpoint is where the bar's centre line passed the magnet (along = 0 at k = 25).
        let mid_along = -0.05 + (c.mid_stamp() / 10_000) as f64 * 0.002;
        assert!(mid_along.abs() <= 0.002, "mid at {mid_along}");
    }
}

#[test]
fn measurement_zero_on_magnet_and_pose_inverts_it() {
    let magnet = Point::new(3.0, 1.5);
    let heading = deg_to_rad(88.0);
    let pose = pose_on_magnet(magnet, 0.013, heading, 0.1);
    let ([along, lateral], _) = bar_measurement(pose, 0.1, magnet);
    assert!(along.abs() < 1e-12 && (lateral - 0.013).abs() < 1e-12);
}

#[test]
#[allow(clippy::needless_range_loop)] // two arrays compared index by index
fn measurement_jacobian_matches_finite_differences() {
    let magnet = Point::new(1.0, 0.2);
    let pose = Pose::new(0.9, 0.15, 0.3);
    let (z, jac) = bar_measurement(pose, 0.12, magnet);
    let h = 1e-7;
    for j in 0..3 {
        let mut p = pose;
        match j {
            0 => p.x_m += h,
            1 => p.y_m += h,
            _ => p.heading_rad += h,
        }
        let (zp, _) = bar_measurement(p, 0.12, magnet);
        for r in 0..2 {
            let fd = (zp[r] - z[r]) / h;
            assert!((fd - jac[r][j]).abs() < 1e-6, "d z{r}/d s{j}: {fd} vs {}", jac[r][j]);
        }
    }
}

#[test]
fn heading_from_pair_by_hand() {
    // Driving from A=(0,0) to B=(0.5,0) with the magnets drifting 10 mm to the right means the
    // robot points left of AB by asin(0.01/0.5).
    let a = Point::new(0.0, 0.0);
    let b = Point::new(0.5, 0.0);
    let th = heading_from_pair(a, 0.004, b, -0.006).unwrap();
    assert!((th - libm::asin(0.02)).abs() < 1e-15);
    assert!(heading_from_pair(a, 1.0, b, 0.0).is_none());
    assert!(heading_from_pair(a, 0.0, a, 0.0).is_none());
}
