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
    sweep_over_from(offset_m, field_radius_m, step_m, -0.05)
}

/// The same, with the first sample `first_along_m` along the track from the magnet (the phase
/// of the bar's samples against it).
fn sweep_over_from(offset_m: f64, field_radius_m: f64, step_m: f64, first_along_m: f64) -> Crossing {
    let mut detector = CrossingDetector::default();
    for k in 0..200u64 {
        let along = first_along_m + k as f64 * step_m;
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

#[test]
fn the_chord_fit_solves_two_chords_by_hand() {
    // Sensors 7 and 8 (p = −5 and +5 mm) under a magnet 2 mm left of the centre, field radius
    // 12 mm: chords 2·√(144 − 49) = 19.49 mm and 2·√(144 − 9) = 23.24 mm. Driven at 1 m/s with a
    // 1 ms bar (a step of 1 mm), sensor i fires over (c_i − 1 mm) of travel. Then
    // a = ((c₈/2)² − (c₇/2)²)/(2·(p₈ − p₇)) = (135 − 95)/20 = 2 mm, whatever the radius.
    let chord = |d_mm: f64| 2.0 * (144.0 - d_mm * d_mm).sqrt();
    let mut spans = SensorSpans { fired: (1 << 7) | (1 << 8), ..SensorSpans::default() };
    for (i, d_mm) in [(7usize, 7.0), (8, 3.0)] {
        let fired_us = ((chord(d_mm) - 1.0) * 1000.0).round() as u32;
        spans.first_us[i] = 30_000 - fired_us / 2;
        spans.last_us[i] = spans.first_us[i] + fired_us;
    }
    let crossing =
        Crossing { first_stamp: 0, last_stamp: 60_000, offset_m: 0.0, patterns: 60, garbled: 0, spans };
    let fit = crossing.chord_fit(&BAR, 1.0, 0.001).expect("two sensors fired");
    assert!((fit.offset_m - 0.002).abs() < 1e-5, "{}", fit.offset_m);
    // Two sensors, two unknowns: var(a) = var_y/(2·pitch²) with equal weights; here the weights
    // differ, and the variance is positive and of the step's order (1 mm).
    assert!(fit.variance_m2 > 0.0 && fit.variance_m2.sqrt() < 0.001, "{}", fit.variance_m2);
    // One sensor, or no motion, gives no fit.
    let one = Crossing { spans: SensorSpans { fired: 1 << 8, ..spans }, ..crossing };
    assert!(one.chord_fit(&BAR, 1.0, 0.001).is_none());
    assert!(crossing.chord_fit(&BAR, 0.0, 0.001).is_none());
}

#[test]
fn the_chord_fit_has_no_dead_zone_and_needs_no_field_radius() {
    // Swept at a 2 mm step over offsets of 0.5-4.5 mm, each at 20 sample phases: the centroid's
    // mean reads about 0.4 of the offset near a sensor pair's middle (its dead zone), the fit's
    // mean lies within 0.25 mm of the truth for a field of 10, 12 or 14 mm (the bar is not told
    // which), and its stated variance covers its spread (mean normalised error² within [0.2, 3]).
    for radius_m in [0.010, 0.012, 0.014] {
        let (mut nees, mut n) = (0.0, 0.0);
        for tenth in [5, 10, 20, 30, 45] {
            let offset_m = f64::from(tenth) * 1e-4;
            let (mut fit_sum, mut centroid_sum) = (0.0, 0.0);
            for phase in 0..20 {
                let c = sweep_over_from(offset_m, radius_m, 0.002, -0.05 + f64::from(phase) * 1e-4);
                let fit = c.chord_fit(&BAR, 0.2, 0.01).expect("at least two sensors fire");
                fit_sum += fit.offset_m;
                centroid_sum += c.offset_m;
                nees += (fit.offset_m - offset_m).powi(2) / fit.variance_m2;
                n += 1.0;
            }
            let (fit_mean, centroid_mean) = (fit_sum / 20.0, centroid_sum / 20.0);
            assert!((fit_mean - offset_m).abs() < 2.5e-4, "r {radius_m}, a {offset_m}: fit {fit_mean}");
            if radius_m == 0.012 && tenth == 20 {
                assert!((centroid_mean - offset_m).abs() > 8e-4, "centroid {centroid_mean}");
            }
        }
        assert!((0.2..=3.0).contains(&(nees / n)), "r {radius_m}: mean normalised error² {}", nees / n);
    }
}
