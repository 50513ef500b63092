use super::*;
use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};
use proptest::prelude::*;

const NOISE: ProcessNoise = ProcessNoise {
    wheel_travel_std_per_sqrt_m: 1e-3,
    gyro_noise_density_radps_per_sqrt_hz: 2e-4,
    gyro_bias_walk_radps_per_sqrt_s: 1e-4,
    wheel_scale_walk_per_sqrt_m: 1e-4,
};
const L: f64 = 0.47;

fn filter() -> Ekf {
    Ekf::new(Pose::new(0.0, 0.0, 0.0), 0.005, 0.01, 0.001, 0.01)
}

fn is_positive_definite(p: &Covariance) -> bool {
    p.cholesky().is_some()
}

#[test]
fn prediction_follows_the_closed_form_arc() {
    // Left and right travel of a 1 m radius left arc over a quarter turn: ds = π/2, dθ = π/2.
    let mut ekf = filter();
    let turn = core::f64::consts::FRAC_PI_2;
    let (left, right) = (turn * (1.0 - L / 2.0), turn * (1.0 + L / 2.0));
    assert!(ekf.predict(&NOISE, L, left, right, HeadingSource::Encoders, 1.0));
    let pose = ekf.pose();
    assert!((pose.x_m - 1.0).abs() < 1e-12 && (pose.y_m - 1.0).abs() < 1e-12);
    assert!((pose.heading_rad - turn).abs() < 1e-12);
}

#[test]
fn gyro_heading_subtracts_the_bias_state() {
    let mut ekf = filter();
    ekf.state[3] = 0.01;
    assert!(ekf.predict(&NOISE, L, 0.0, 0.0, HeadingSource::Gyro { mean_rate_radps: 0.11 }, 0.5));
    assert!((ekf.pose().heading_rad - 0.05).abs() < 1e-15);
}

const QUIET: ProcessNoise = ProcessNoise {
    wheel_travel_std_per_sqrt_m: 0.0,
    gyro_noise_density_radps_per_sqrt_hz: 0.0,
    gyro_bias_walk_radps_per_sqrt_s: 0.0,
    wheel_scale_walk_per_sqrt_m: 0.0,
};

#[test]
fn jacobian_matches_finite_differences_of_the_motion_with_signs() {
    // With no process noise and P = e_j e_jᵀ, the propagated P is F_j F_jᵀ (F_j the j-th
    // column of F). Its every entry against fd·fdᵀ, with fd the finite difference of the state
    // transition along e_j, checks F_j entry by entry up to one common sign, and F_jj = 1 (F is
    // the identity plus the pose rows) fixes that sign: a wrong sign anywhere fails.
    let base = State::from_column_slice(&[0.3, -0.2, 0.7, 0.004, 0.003, -0.002]);
    for heading in [HeadingSource::Gyro { mean_rate_radps: 0.3 }, HeadingSource::Encoders] {
        let step = |s: State| {
            let mut e = filter();
            e.state = s;
            e.covariance = Covariance::zeros();
            e.predict(&QUIET, L, 0.011, 0.014, heading, 0.01);
            e
        };
        let h = 1e-6;
        for j in 0..N {
            let mut probe = filter();
            probe.state = base;
            probe.covariance = Covariance::zeros();
            probe.covariance[(j, j)] = 1.0;
            probe.predict(&QUIET, L, 0.011, 0.014, heading, 0.01);
            let mut plus = base;
            plus[j] += h;
            let fd = (step(plus).state - step(base).state) / h;
            assert!((fd[j] - 1.0).abs() < 1e-6, "F[{j}][{j}] = {}", fd[j]);
            for i in 0..N {
                for k in 0..N {
                    let expected = fd[i] * fd[k];
                    let got = probe.covariance[(i, k)];
                    assert!(
                        (expected - got).abs() < 1e-6,
                        "{heading:?}: F[{i}][{j}]·F[{k}][{j}] {got} vs {expected}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_common_scale_error_stretches_the_travel_and_a_differential_one_turns() {
    let mut ekf = filter();
    ekf.state[K_COMMON] = 0.01;
    assert!(ekf.predict(&QUIET, L, 1.0, 1.0, HeadingSource::Encoders, 1.0));
    assert!((ekf.pose().x_m - 1.01).abs() < 1e-12 && ekf.pose().heading_rad.abs() < 1e-15);
    let mut ekf = filter();
    ekf.state[K_DIFFERENTIAL] = 0.002;
    assert!(ekf.predict(&QUIET, L, 1.0, 1.0, HeadingSource::Encoders, 1.0));
    // Right travels 1.001 m, left 0.999 m: Δθ = 0.002/L.
    assert!((ekf.pose().heading_rad - 0.002 / L).abs() < 1e-12);
}

#[test]
fn along_track_fixes_calibrate_the_common_wheel_scale() {
    // Counted travel 1 m between magnets 1.005 m apart (wheels 0.5 % larger than nominal):
    // after fixes at each magnet, k_c tends to 0.005.
    let mut ekf = filter();
    let r = Matrix2::from_diagonal(&Vector2::new(1e-6, 1e-6));
    for n in 1..=8 {
        for _ in 0..100 {
            ekf.predict(&NOISE, L, 0.01, 0.01, HeadingSource::Gyro { mean_rate_radps: 0.0 }, 0.01);
        }
        let truth_x = 1.005 * n as f64;
        let h = pose_jacobian([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let innovation = Vector2::new(truth_x - ekf.pose().x_m, 0.0 - ekf.pose().y_m);
        ekf.update(&innovation, &h, &r, 1e9).expect("a fix");
    }
    let (kc, _) = ekf.wheel_scale();
    assert!((kc - 0.005).abs() < 0.0005, "k_c {kc}");
}

#[test]
fn outlier_fix_is_rejected_by_the_gate() {
    let mut ekf = filter();
    let before = ekf;
    let h = pose_jacobian([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let r = Matrix2::from_diagonal(&Vector2::new(1e-6, 1e-6));
    // 0.5 m off with a 5 mm prior: far outside a 99.9 % gate.
    let result = ekf.update(&Vector2::new(0.5, 0.0), &h, &r, 13.8);
    assert!(matches!(result, Err(UpdateRejection::OutsideGate { mahalanobis2 }) if mahalanobis2 > 1e3));
    assert_eq!(ekf, before);
    // A consistent fix is accepted and pulls the state toward it by K = P/(P + R).
    let ok = ekf.update(&Vector2::new(0.004, 0.0), &h, &r, 13.8).unwrap();
    let k = 25e-6 / (25e-6 + 1e-6);
    assert!((ekf.state[0] - k * 0.004).abs() < 1e-12);
    assert!((ok.mahalanobis2 - 0.004 * 0.004 / 26e-6).abs() < 1e-9);
}

#[test]
fn nan_inputs_leave_the_state_unchanged() {
    let mut ekf = filter();
    let before = ekf;
    assert!(!ekf.predict(&NOISE, L, f64::NAN, 0.01, HeadingSource::Encoders, 0.01));
    assert!(!ekf.predict(&NOISE, L, 0.01, 0.01, HeadingSource::Gyro { mean_rate_radps: f64::NAN }, 0.01));
    let h = component_jacobian(2);
    let r = Matrix1::new(1e-4);
    assert_eq!(ekf.update(&Vector1::new(f64::NAN), &h, &r, 10.0), Err(UpdateRejection::NonFinite));
    assert_eq!(ekf, before);
}

#[derive(Clone, Debug)]
enum Step {
    Encoders(f64, f64),
    Gyro(f64, f64, f64),
    Position(f64, f64),
    Heading(f64),
    Bias(f64),
}

fn step_strategy() -> impl Strategy<Value = Step> {
    prop_oneof![
        (-0.05..0.05f64, -0.05..0.05f64).prop_map(|(l, r)| Step::Encoders(l, r)),
        (-0.05..0.05f64, -0.05..0.05f64, -3.0..3.0f64).prop_map(|(l, r, w)| Step::Gyro(l, r, w)),
        (-0.02..0.02f64, -0.02..0.02f64).prop_map(|(a, b)| Step::Position(a, b)),
        (-0.05..0.05f64).prop_map(Step::Heading),
        (-0.01..0.01f64).prop_map(Step::Bias),
    ]
}

proptest! {
    #[test]
    fn covariance_stays_symmetric_positive_definite(steps in prop::collection::vec(step_strategy(), 1..300)) {
        let mut ekf = filter();
        for step in steps {
            match step {
                Step::Encoders(l, r) => { ekf.predict(&NOISE, L, l, r, HeadingSource::Encoders, 0.01); }
                Step::Gyro(l, r, w) => { ekf.predict(&NOISE, L, l, r, HeadingSource::Gyro { mean_rate_radps: w }, 0.01); }
                Step::Position(a, b) => {
                    let th = ekf.pose().heading_rad;
                    let (s, c) = (th.sin(), th.cos());
                    let h = pose_jacobian([[-c, -s, b], [s, -c, -a]]);
                    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 9e-6));
                    let _ = ekf.update(&Vector2::new(a, b), &h, &r, 1e9);
                }
                Step::Heading(d) => {
                    let _ = ekf.update(&Vector1::new(d), &component_jacobian(2), &Matrix1::new(1e-6), 1e9);
                }
                Step::Bias(d) => {
                    let _ = ekf.update(&Vector1::new(d), &component_jacobian(3), &Matrix1::new(1e-8), 1e9);
                }
            }
            let p = ekf.covariance();
            prop_assert!((p - p.transpose()).abs().max() == 0.0);
            prop_assert!(is_positive_definite(p), "not PD: {p}");
        }
    }
}

#[test]
fn expanded_joseph_equals_the_factored_form_for_any_gain() {
    // For a gain that is not optimal (a masked one), both forms must still agree.
    let mut ekf = filter();
    ekf.covariance[(0, 2)] = 2e-5;
    ekf.covariance[(2, 0)] = 2e-5;
    let p = ekf.covariance;
    let h = pose_jacobian([[-1.0, 0.0, 0.3], [0.0, -1.0, -0.1]]);
    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 4e-6));
    ekf.update_masked(&Vector2::new(1e-3, -2e-3), &h, &r, 1e9, [true, false, true, false, true, false])
        .unwrap();
    let s = h * p * h.transpose() + r;
    let mut k = p * h.transpose() * s.try_inverse().unwrap();
    k.row_mut(1).fill(0.0);
    k.row_mut(3).fill(0.0);
    k.row_mut(5).fill(0.0);
    let i_kh = Covariance::identity() - k * h;
    let factored = i_kh * p * i_kh.transpose() + k * r * k.transpose();
    assert!((ekf.covariance - factored).abs().max() < 1e-15);
}

#[test]
fn widening_scales_the_pose_and_bias_block_and_its_correlations_by_hand() {
    let mut ekf = Ekf::new(Pose::new(0.0, 0.0, 0.0), 0.01, 0.02, 0.001, 0.01);
    // Give P a correlation between y and k_c, and between θ and b.
    let mut p = *ekf.covariance();
    p[(1, K_COMMON)] = 1e-6;
    p[(K_COMMON, 1)] = 1e-6;
    p[(2, 3)] = 2e-7;
    p[(3, 2)] = 2e-7;
    ekf.covariance = p;
    ekf.inflate_pose_and_bias(4.0);
    let q = ekf.covariance();
    // Pose-and-bias block × 4, its correlations with the wheel scales × 2, the wheel block as it was.
    assert!((q[(0, 0)] - 4.0 * 1e-4).abs() < 1e-15);
    assert!((q[(2, 3)] - 4.0 * 2e-7).abs() < 1e-18);
    assert!((q[(1, K_COMMON)] - 2.0 * 1e-6).abs() < 1e-18 && (q[(K_COMMON, 1)] - 2e-6).abs() < 1e-18);
    assert!((q[(K_COMMON, K_COMMON)] - 1e-4).abs() < 1e-15);
    // A factor below 1, or not finite, changes nothing.
    let before = *ekf.covariance();
    ekf.inflate_pose_and_bias(0.5);
    ekf.inflate_pose_and_bias(f64::NAN);
    assert_eq!(*ekf.covariance(), before);
}
