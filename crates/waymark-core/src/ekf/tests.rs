use super::*;
use nalgebra::{Matrix1, Matrix2, RowVector4, Vector1, Vector2};
use proptest::prelude::*;

const NOISE: ProcessNoise = ProcessNoise {
    wheel_travel_std_ratio: 0.02,
    wheel_travel_std_floor_m: 3e-5,
    gyro_rate_std_radps: 0.002,
    gyro_bias_walk_radps_per_sqrt_s: 1e-4,
};
const L: f64 = 0.47;

fn filter() -> Ekf {
    Ekf::new(Pose::new(0.0, 0.0, 0.0), 0.005, 0.01, 0.001)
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

#[test]
fn jacobian_matches_finite_differences_of_the_motion() {
    // The covariance propagation for a tiny input noise equals F P Fᵀ: check F column by
    // column against finite differences of the state transition.
    let base = State::new(0.3, -0.2, 0.7, 0.004);
    let step = |s: State| {
        let mut e = filter();
        e.state = s;
        e.covariance = Covariance::zeros();
        let quiet = ProcessNoise {
            wheel_travel_std_ratio: 0.0,
            wheel_travel_std_floor_m: 0.0,
            gyro_rate_std_radps: 0.0,
            gyro_bias_walk_radps_per_sqrt_s: 0.0,
        };
        e.predict(&quiet, L, 0.011, 0.014, HeadingSource::Gyro { mean_rate_radps: 0.3 }, 0.01);
        e
    };
    let h = 1e-6;
    for j in 0..4 {
        let mut probe = filter();
        probe.state = base;
        probe.covariance = Covariance::zeros();
        probe.covariance[(j, j)] = 1.0;
        let quiet = ProcessNoise {
            wheel_travel_std_ratio: 0.0,
            wheel_travel_std_floor_m: 0.0,
            gyro_rate_std_radps: 0.0,
            gyro_bias_walk_radps_per_sqrt_s: 0.0,
        };
        probe.predict(&quiet, L, 0.011, 0.014, HeadingSource::Gyro { mean_rate_radps: 0.3 }, 0.01);
        // With P = e_j e_jᵀ, F P Fᵀ = F_j F_jᵀ: its diagonal is F_{ij}².
        let mut plus = base;
        plus[j] += h;
        let fd = (step(plus).state - step(base).state) / h;
        for i in 0..4 {
            assert!((fd[i] * fd[i] - probe.covariance[(i, i)]).abs() < 1e-6, "F[{i}][{j}]");
        }
    }
}

#[test]
fn outlier_fix_is_rejected_by_the_gate() {
    let mut ekf = filter();
    let before = ekf;
    let h = SMatrix::<f64, 2, 4>::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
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
    let h = Matrix1x4::new(0.0, 0.0, 1.0, 0.0);
    let r = Matrix1::new(1e-4);
    assert_eq!(ekf.update(&Vector1::new(f64::NAN), &h, &r, 10.0), Err(UpdateRejection::NonFinite));
    assert_eq!(ekf, before);
}

type Matrix1x4 = RowVector4<f64>;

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
                    let h = SMatrix::<f64, 2, 4>::new(-c, -s, b, 0.0, s, -c, -a, 0.0);
                    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 9e-6));
                    let _ = ekf.update(&Vector2::new(a, b), &h, &r, 1e9);
                }
                Step::Heading(d) => {
                    let _ = ekf.update(&Vector1::new(d), &Matrix1x4::new(0.0, 0.0, 1.0, 0.0), &Matrix1::new(1e-6), 1e9);
                }
                Step::Bias(d) => {
                    let _ = ekf.update(&Vector1::new(d), &Matrix1x4::new(0.0, 0.0, 0.0, 1.0), &Matrix1::new(1e-8), 1e9);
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
    let h = SMatrix::<f64, 2, 4>::new(-1.0, 0.0, 0.3, 0.0, 0.0, -1.0, -0.1, 0.0);
    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 4e-6));
    ekf.update_masked(&Vector2::new(1e-3, -2e-3), &h, &r, 1e9, [true, false, true, false]).unwrap();
    let s = h * p * h.transpose() + r;
    let mut k = p * h.transpose() * s.try_inverse().unwrap();
    k.row_mut(1).fill(0.0);
    k.row_mut(3).fill(0.0);
    let i_kh = Covariance::identity() - k * h;
    let factored = i_kh * p * i_kh.transpose() + k * r * k.transpose();
    assert!((ekf.covariance - factored).abs().max() < 1e-15);
}
