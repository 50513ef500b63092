//! Angles: the one wrapping helper, differences, and the `sinc` that the tracker and the exact
//! arc integration need.
//!
//! Inputs and outputs in radians. Every angle the project stores is wrapped to (−π, π] here.

use core::f64::consts::PI;

/// Wraps an angle to (−π, π]. Non-finite input is returned unchanged (NaN stays NaN).
pub fn wrap_angle(angle_rad: f64) -> f64 {
    if !angle_rad.is_finite() || (angle_rad > -PI && angle_rad <= PI) {
        return angle_rad;
    }
    let mut a = libm::fmod(angle_rad, 2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    } else if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// The signed difference `to − from`, wrapped to (−π, π].
pub fn angle_diff(to_rad: f64, from_rad: f64) -> f64 {
    wrap_angle(to_rad - from_rad)
}

/// sin(x)/x, equal to 1 at x = 0 and smooth around it (Taylor series below 1e-2).
pub fn sinc(x: f64) -> f64 {
    if libm::fabs(x) < 1e-2 {
        let x2 = x * x;
        1.0 - x2 / 6.0 + x2 * x2 / 120.0
    } else {
        libm::sin(x) / x
    }
}

/// d/dx of [`sinc`]: (x cos x − sin x)/x², equal to −x/3 + x³/30 near 0 (below 1e-2, where
/// the closed form loses its digits to cancellation).
pub fn sinc_derivative(x: f64) -> f64 {
    if libm::fabs(x) < 1e-2 {
        -x / 3.0 + x * x * x / 30.0
    } else {
        (x * libm::cos(x) - libm::sin(x)) / (x * x)
    }
}

/// Degrees to radians (files hold degrees, the code radians).
pub fn deg_to_rad(deg: f64) -> f64 {
    deg * PI / 180.0
}

/// Radians to degrees.
pub fn rad_to_deg(rad: f64) -> f64 {
    rad * 180.0 / PI
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_lands_in_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
        assert!((wrap_angle(-2.0 * PI - 0.25) + 0.25).abs() < 1e-12);
        assert!(wrap_angle(f64::NAN).is_nan());
    }

    #[test]
    fn diff_takes_the_short_way_round() {
        let d = angle_diff(deg_to_rad(-170.0), deg_to_rad(170.0));
        assert!((d - deg_to_rad(20.0)).abs() < 1e-12);
    }

    #[test]
    fn sinc_is_continuous_at_the_series_switch() {
        let a = sinc(0.999e-2);
        let b = sinc(1.001e-2);
        assert!((a - b).abs() < 1e-7);
        let da = sinc_derivative(0.999e-2);
        let db = sinc_derivative(1.001e-2);
        // The slope of sinc′ is about −1/3 here: the two sides differ by that times 2e-5.
        assert!((da - db - 2e-5 / 3.0).abs() < 1e-9);
        assert!((sinc(0.5) - libm::sin(0.5) / 0.5).abs() < 1e-15);
    }
}
