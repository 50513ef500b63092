//! Property (issue #16): for random sequences of readings (any kind, stamps late, early or
//! repeated, values plausible, extreme or not finite), the navigator's commands stay finite and
//! within the robot's limits, and its estimate stays finite.

use proptest::prelude::*;
use waymark_core::events::{Event, EventSink};
use waymark_core::navigator::{Navigator, Reading};
use waymark_core::Stamp;

struct Discard;

impl EventSink for Discard {
    fn emit(&mut self, _stamp: Stamp, _event: Event) {}
}

/// A number as a sensor might give it: mostly plausible, sometimes extreme or not finite.
fn value(plausible: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -plausible..plausible,
        1 => prop::num::f64::ANY,
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(1e300), Just(-1e300)],
    ]
}

#[derive(Clone, Debug)]
enum Step {
    Gyro(i64, f64),
    Encoders(i64, i64, i64),
    Hall(i64, u32),
    Range(i64, u8, f64),
    Control(u64),
}

fn step() -> impl Strategy<Value = Step> {
    // Stamps relative to the clock: mostly now, sometimes late or early.
    let skew = prop_oneof![6 => Just(0i64), 1 => -50_000i64..50_000];
    prop_oneof![
        3 => (skew.clone(), value(2.0)).prop_map(|(s, w)| Step::Gyro(s, w)),
        3 => (skew.clone(), -40i64..400, -40i64..400).prop_map(|(s, l, r)| Step::Encoders(s, l, r)),
        1 => (skew.clone(), any::<u32>()).prop_map(|(s, p)| Step::Hall(s, p)),
        2 => (skew, 0u8..14, value(4.0)).prop_map(|(s, i, r)| Step::Range(s, i, r)),
        4 => prop_oneof![8 => Just(10_000u64), 1 => 0u64..2_000_000].prop_map(Step::Control),
    ]
}

fn at(now: Stamp, skew: i64) -> Stamp {
    now.saturating_add_signed(skew)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn commands_stay_finite_and_within_the_limits(steps in prop::collection::vec(step(), 1..400)) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-obstacles.toml");
        let p = waymark::load_file(&path, &[]).unwrap();
        let mut nav = Navigator::new(p.navigator, &p.route, p.profile, &p.magnets);
        let drive = p.navigator.drive;
        let (mut now, mut left, mut right) = (0u64, 0i64, 0i64);
        for s in steps {
            match s {
                Step::Gyro(k, w) => nav.handle(Reading::Gyro { stamp: at(now, k), yaw_rate_radps: w }, &mut Discard),
                Step::Encoders(k, dl, dr) => {
                    left = left.saturating_add(dl);
                    right = right.saturating_add(dr);
                    nav.handle(Reading::Encoders { stamp: at(now, k), left_ticks: left, right_ticks: right }, &mut Discard)
                }
                Step::Hall(k, pattern) => nav.handle(Reading::HallBar { stamp: at(now, k), pattern }, &mut Discard),
                Step::Range(k, sensor, range_m) => {
                    nav.handle(Reading::Range { stamp: at(now, k), sensor, range_m }, &mut Discard)
                }
                Step::Control(dt) => {
                    now += dt;
                    let c = nav.control(now, &mut Discard);
                    let limit = drive.max_wheel_speed_mps * (1.0 + 1e-9);
                    prop_assert!(c.wheels.left_mps.is_finite() && c.wheels.right_mps.is_finite(), "{c:?}");
                    prop_assert!(c.wheels.left_mps.abs() <= limit && c.wheels.right_mps.abs() <= limit, "{c:?}");
                    prop_assert!(c.twist.v_mps.is_finite() && c.twist.omega_radps.is_finite(), "{c:?}");
                    prop_assert!(c.twist.omega_radps.abs() <= drive.max_turn_rate_radps * (1.0 + 1e-9), "{c:?}");
                    prop_assert!(nav.estimate().pose().is_finite(), "estimate {:?}", nav.estimate().pose());
                }
            }
        }
    }
}
