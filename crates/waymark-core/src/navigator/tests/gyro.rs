//! The navigator's gyro at its own rate, late, and spiking: the estimator's heading from it, and
//! the prior on its bias walk.

use super::*;

/// A robot turning in place through `turned(t)` rad on the straight test route, `EncoderImu`,
/// encoders every 10 ms for `intervals` intervals: before the k-th encoder reading the gyro
/// reading `gyro(k)` (if any) is handed over, after it `check(k, t, heading)` is called.
fn turn_in_place(
    intervals: u64,
    turned: impl Fn(f64) -> f64,
    gyro: impl Fn(u64) -> Option<Reading>,
    mut check: impl FnMut(u64, f64, &crate::ekf::Ekf),
) {
    let (route, profile) = straight();
    let config = config(EstimatorMode::EncoderImu);
    let per_tick = config.travel_per_tick_m();
    let mut nav = Navigator::new(config, &route, profile, &[]);
    let mut log = Log::default();
    let half_base = 0.5 * 0.47;
    for k in 0..=intervals {
        let stamp = k * 10_000;
        let t = stamp as f64 * 1e-6;
        if let Some(reading) = gyro(k) {
            nav.handle(reading, &mut log);
        }
        let ticks = (half_base * turned(t) / per_tick).round() as i64;
        nav.handle(Reading::Encoders { stamp, left_ticks: -ticks, right_ticks: ticks }, &mut log);
        check(k, t, nav.estimate());
    }
}

#[test]
fn a_gyro_slower_than_the_encoders_turns_the_heading_through_what_its_samples_average() {
    // A 25 Hz gyro (each sample the mean rate over its 40 ms) and 100 Hz encoders; the robot
    // turns in place at 0.5 rad/s from t = 80 ms, a gyro sample's stamp. The intervals
    // (80, 110] ms come before the sample of (80, 120] and hold the last rate (0): at 120 ms the
    // heading must still be the whole turn, 0.5 rad/s · 40 ms = 20 mrad, not the 5 mrad of the
    // last interval alone; at each later sample, 0.5 · (t − 0.08) s.
    let rate = 0.5;
    let turned = |t: f64| rate * (t - 0.08).max(0.0);
    let gyro = |k: u64| {
        // The mean over (t − 40 ms, t]: the turn began at 80 ms.
        let (stamp, t) = (k * 10_000, k as f64 * 0.01);
        let mean = if t > 0.0801 { rate } else { 0.0 };
        (k % 4 == 0).then_some(Reading::Gyro { stamp, yaw_rate_radps: mean })
    };
    turn_in_place(40, turned, gyro, |k, t, estimate| {
        let heading = estimate.pose().heading_rad;
        if k % 4 == 0 && k >= 12 {
            let truth = rate * (t - 0.08);
            assert!((heading - truth).abs() < 2e-4, "at {t} s: heading {heading} against {truth}");
        }
    });
}

#[test]
fn a_late_gyro_is_extrapolated_across_its_delay_and_corrected_as_its_samples_come() {
    // A 100 Hz gyro whose samples reach the navigator 30 ms after their stamps; the robot turns
    // in place, its rate rising at 1 rad/s² from t = 50 ms to 0.5 rad/s and holding. The heading
    // at each encoder reading is the samples' turn up to t − 30 ms and their last rate over the
    // last 30 ms: short of the truth by at most ½·1 rad/s²·(30 ms)² + a sample's own lag,
    // 1 rad/s²·5 ms·30 ms (0.6 mrad); while the rate holds, by nothing. Taking each sample as the
    // rate of the interval it arrives in instead lags by 30 ms times the rate: 15 mrad.
    let (accel, top, delay) = (1.0, 0.5, 3u64);
    // The turn by time t, rad, and the mean rate over the 10 ms before t.
    let turned = |t: f64| {
        let ramp = ((t - 0.05).max(0.0)).min(top / accel);
        0.5 * accel * ramp * ramp + top * (t - 0.05 - top / accel).max(0.0)
    };
    let mean_before = |t: f64| (turned(t) - turned(t - 0.01)) / 0.01;
    let gyro = |k: u64| {
        let sampled = k.checked_sub(delay)? * 10_000;
        Some(Reading::Gyro { stamp: sampled, yaw_rate_radps: mean_before(sampled as f64 * 1e-6) })
    };
    turn_in_place(80, turned, gyro, |k, t, estimate| {
        let heading = estimate.pose().heading_rad;
        if k >= 4 {
            let tolerance = if t > 0.05 + top / accel + 0.04 { 2e-5 } else { 6.5e-4 };
            assert!(
                (heading - turned(t)).abs() < tolerance,
                "at {t} s: heading {heading} against {}",
                turned(t)
            );
        }
    });
}

/// The heading variance after each of 40 encoder intervals turning in place at 0.5 rad/s by
/// the encoders, the gyro agreeing except on the interval that ends at 300 ms (k = 30), where it
/// reads `spike_radps` more.
fn heading_variance_with_a_spike(spike_radps: f64) -> Vec<f64> {
    let gyro = |k: u64| {
        let spike = if k == 30 { spike_radps } else { 0.0 };
        Some(Reading::Gyro { stamp: k * 10_000, yaw_rate_radps: 0.5 + spike })
    };
    let mut variances = Vec::new();
    turn_in_place(40, |t| 0.5 * t, gyro, |_, _, estimate| variances.push(estimate.covariance()[(2, 2)]));
    variances
}

#[test]
fn a_spiking_interval_carries_the_gyros_disagreement_with_the_encoders_as_heading_variance() {
    // The spike reads 1 rad/s more (57 °/s, beyond the 30 °/s spike limit). That interval's
    // heading comes from the encoders, and one of the two is wrong by 1 rad/s · 10 ms = 10 mrad:
    // its heading variance grows by (10 mrad)² = 1e-4 rad², on top of an interval's ordinary
    // growth (under 1e-8 rad² here). The encoders' ticks make their rate jitter by a few per
    // cent.
    let var = heading_variance_with_a_spike(1.0);
    let grown = var[30] - var[29];
    assert!((0.9e-4..1.1e-4).contains(&grown), "grown by {grown}");
    for later in &var[31..=40] {
        assert!(later - var[29] < 1.1e-4, "the next intervals add their own growth only");
    }
}

#[test]
fn a_spike_beyond_what_the_drive_can_turn_is_the_gyros_fault_and_adds_no_variance() {
    // The spike reads 10 rad/s more: 10.5 rad/s, beyond the 2·1 m/s / 0.47 m = 4.26 rad/s of
    // both wheels at their limit, opposite. No slip turns the robot that fast, so the encoders
    // are right: the interval's heading variance grows by its ordinary noise alone (under
    // 1e-8 rad²), not by (10 rad/s · 10 ms)² = 1e-2 rad².
    let var = heading_variance_with_a_spike(10.0);
    assert!(var[30] - var[29] < 1e-6, "grown by {}", var[30] - var[29]);
}

#[test]
fn the_prior_on_the_bias_walk_is_only_where_magnet_fixes_can_bring_it_down() {
    let (route, profile) = straight();
    for (mode, expected) in [(EstimatorMode::EncoderImuHall, 30.0), (EstimatorMode::EncoderImu, 1.0)] {
        let nav = Navigator::new(config(mode), &route, profile, &[]);
        assert_eq!(nav.estimator.noise_scales(), (expected, 1.0), "{mode:?}");
    }
}
