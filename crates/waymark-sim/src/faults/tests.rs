use super::*;

fn plan(kind: FaultKind, start_us: u64, end_us: u64) -> FaultPlan {
    FaultPlan::new(vec![ScheduledFault { kind, start_us, end_us }], 4, 1)
}

fn sample(sensor: u8, range_m: f64) -> SonarSample {
    SonarSample { stamp_us: 0, sensor, range_m }
}

#[test]
fn frozen_encoders_repeat_the_counts_of_the_fault_start_and_stale_ones_are_silent() {
    let mut p = plan(FaultKind::EncodersFrozen, 100, 300);
    assert_eq!(p.encoders(0, (10, 20)), Some((10, 20)));
    assert_eq!(p.encoders(100, (15, 25)), Some((10, 20)), "frozen from 100 µs");
    assert_eq!(p.encoders(200, (30, 40)), Some((10, 20)));
    assert_eq!(p.encoders(300, (35, 45)), Some((35, 45)), "the window is half-open");
    let mut p = plan(FaultKind::EncodersStale, 100, u64::MAX);
    assert_eq!(p.encoders(50, (1, 1)), Some((1, 1)));
    assert_eq!(p.encoders(100, (2, 2)), None);
}

#[test]
fn gyro_faults_add_or_hold() {
    let mut p = plan(FaultKind::GyroBiasStep { bias_radps: 0.5 }, 100, u64::MAX);
    assert_eq!(p.gyro(0, 0.1), 0.1);
    assert_eq!(p.gyro(100, 0.1), 0.6);
    let mut p = plan(FaultKind::GyroStuck, 100, 200);
    p.gyro(50, 0.25);
    assert_eq!(p.gyro(100, -1.0), 0.25);
    assert_eq!(p.gyro(150, 2.0), 0.25);
    assert_eq!(p.gyro(200, 2.0), 2.0);
}

#[test]
fn hall_faults_blank_or_add_bits() {
    let p = plan(FaultKind::HallBarDead, 0, 10);
    assert_eq!(p.hall(5, 0b1100), 0);
    assert_eq!(p.hall(10, 0b1100), 0b1100);
    let p = plan(FaultKind::SpuriousPattern { pattern: 0b1_0000_0000 }, 0, 10);
    assert_eq!(p.hall(5, 0b11), 0b1_0000_0011);
    let p = plan(FaultKind::MagnetMissed { magnet: 2 }, 0, 10);
    assert!(p.magnet_missing(5, 2) && !p.magnet_missing(5, 1) && !p.magnet_missing(10, 2));
}

#[test]
fn sonar_faults_touch_only_their_sensor() {
    let mut p = plan(FaultKind::SonarNan { sensor: Some(1) }, 0, 10);
    let mut r = vec![sample(0, 1.0), sample(1, 2.0)];
    p.sonar(5, &mut r, 0.3, 4.0);
    assert_eq!(r[0].range_m, 1.0);
    assert!(r[1].range_m.is_nan());
    let mut p = plan(FaultKind::SonarLost { sensor: None }, 0, 10);
    let mut r = vec![sample(0, 1.0), sample(1, 2.0)];
    p.sonar(5, &mut r, 0.3, 4.0);
    assert!(r.is_empty());
}

#[test]
fn a_stuck_sonar_repeats_and_crosstalk_reads_the_nearer_echo() {
    let mut p = plan(FaultKind::SonarStuck { sensor: Some(0) }, 10, u64::MAX);
    let mut r = vec![sample(0, 1.25)];
    p.sonar(0, &mut r, 0.3, 4.0);
    let mut r = vec![sample(0, 3.0)];
    p.sonar(10, &mut r, 0.3, 4.0);
    assert_eq!(r[0].range_m, 1.25);
    let mut p = plan(FaultKind::SonarCrosstalk { sensor: 1, from: 0 }, 0, u64::MAX);
    let mut r = vec![sample(0, 0.8), sample(1, 2.0)];
    p.sonar(0, &mut r, 0.3, 4.0);
    assert_eq!(r[1].range_m, 0.8, "its neighbour's nearer echo");
    let mut r = vec![sample(0, 3.0), sample(1, f64::INFINITY)];
    p.sonar(1, &mut r, 0.3, 4.0);
    assert_eq!(r[1].range_m, 3.0, "an echo heard where it had none");
}

#[test]
fn phantoms_come_at_their_rate_within_the_range() {
    let mut p = plan(FaultKind::SonarPhantom { sensor: None, probability: 0.3 }, 0, u64::MAX);
    let n = 20_000;
    let mut changed = 0;
    for _ in 0..n {
        let mut r = vec![sample(0, 10.0)];
        p.sonar(0, &mut r, 0.3, 4.0);
        if r[0].range_m != 10.0 {
            changed += 1;
            assert!((0.3..=4.0).contains(&r[0].range_m));
        }
    }
    // Binomial: mean 6,000, σ = √(n·0.3·0.7) ≈ 65.
    assert!((changed as f64 - 6000.0).abs() < 400.0, "{changed}");
}

#[test]
fn out_of_order_delays_every_second_reading_and_late_ones_by_their_delay() {
    let mut p = plan(FaultKind::OutOfOrder { channel: Channel::Gyro }, 0, u64::MAX);
    let d: Vec<Delivery> = (0..4).map(|k| p.delivery(k, Channel::Gyro)).collect();
    assert_eq!(d, [Delivery::AfterNext, Delivery::Now, Delivery::AfterNext, Delivery::Now]);
    assert_eq!(p.delivery(0, Channel::Encoders), Delivery::Now);
    let mut p = plan(FaultKind::LateReadings { channel: Channel::Encoders, delay_us: 30_000 }, 0, u64::MAX);
    assert_eq!(p.delivery(0, Channel::Encoders), Delivery::Late(30_000));
    let p = plan(FaultKind::CommandDelay { delay_us: 20_000 }, 5, 10);
    assert_eq!((p.command_delay_us(4), p.command_delay_us(5)), (0, 20_000));
}
