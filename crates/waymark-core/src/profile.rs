//! The speed profile along the route: accelerate, cruise, brake to rest on the goal.
//!
//! Inputs: route length L (m), cruise speed v_c (m/s), acceleration a (m/s²), braking distance
//! d (m). Outputs: arc length s (m), speed v (m/s) and acceleration at time t (s) since the start.
//!
//! Equations: accelerate at a for t_a = v_c/a over s_a = v_c²/(2a); cruise; from s = L − d brake
//! at b = v_c²/(2d) for t_b = 2d/v_c, so that the reference comes to rest exactly on the goal.
//! (ERRATA 4.1: the paper's "−0.15 m/s² from 0.2 m before the goal" stops 0.067 m short; its
//! 0.2 m braking distance is kept and the rate follows from it: 0.1 m/s² for the lab run.)
//! Refused: any input not > 0; b > a; s_a + d > L (cruise speed never reached).

/// Why a profile cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProfileError {
    NotPositive,
    /// The braking rate v_c²/(2d) exceeds the acceleration limit.
    BrakingAboveAccel {
        braking_mps2: f64,
        accel_mps2: f64,
    },
    /// Accelerating and braking need more than the route's length.
    TooShort {
        needed_m: f64,
        length_m: f64,
    },
}

/// Arc length, speed and acceleration of the reference at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileState {
    pub s_m: f64,
    pub v_mps: f64,
    pub accel_mps2: f64,
}

/// A trapezoidal speed profile (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    length_m: f64,
    cruise_mps: f64,
    accel_mps2: f64,
    braking_mps2: f64,
    accel_end_s: f64,
    cruise_end_s: f64,
    cruise_start_m: f64,
    braking_start_m: f64,
}

impl SpeedProfile {
    pub fn new(
        length_m: f64,
        cruise_mps: f64,
        accel_mps2: f64,
        decel_distance_m: f64,
    ) -> Result<Self, ProfileError> {
        let all = [length_m, cruise_mps, accel_mps2, decel_distance_m];
        if all.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
            return Err(ProfileError::NotPositive);
        }
        let braking_mps2 = cruise_mps * cruise_mps / (2.0 * decel_distance_m);
        if braking_mps2 > accel_mps2 * (1.0 + 1e-12) {
            return Err(ProfileError::BrakingAboveAccel { braking_mps2, accel_mps2 });
        }
        let cruise_start_m = cruise_mps * cruise_mps / (2.0 * accel_mps2);
        let needed_m = cruise_start_m + decel_distance_m;
        if needed_m > length_m {
            return Err(ProfileError::TooShort { needed_m, length_m });
        }
        let braking_start_m = length_m - decel_distance_m;
        let accel_end_s = cruise_mps / accel_mps2;
        let cruise_end_s = accel_end_s + (braking_start_m - cruise_start_m) / cruise_mps;
        Ok(Self {
            length_m,
            cruise_mps,
            accel_mps2,
            braking_mps2,
            accel_end_s,
            cruise_end_s,
            cruise_start_m,
            braking_start_m,
        })
    }

    /// Time from the start until the reference rests on the goal, seconds.
    pub fn duration_s(&self) -> f64 {
        self.cruise_end_s + self.cruise_mps / self.braking_mps2
    }

    pub fn braking_mps2(&self) -> f64 {
        self.braking_mps2
    }

    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The reference's state `t_s` seconds after the start (clamped to [0, duration]).
    pub fn at(&self, t_s: f64) -> ProfileState {
        let t = t_s.clamp(0.0, self.duration_s());
        if t < self.accel_end_s {
            let a = self.accel_mps2;
            return ProfileState { s_m: 0.5 * a * t * t, v_mps: a * t, accel_mps2: a };
        }
        if t < self.cruise_end_s {
            let s_m = self.cruise_start_m + self.cruise_mps * (t - self.accel_end_s);
            return ProfileState { s_m, v_mps: self.cruise_mps, accel_mps2: 0.0 };
        }
        let tau = t - self.cruise_end_s;
        let b = self.braking_mps2;
        let v_mps = (self.cruise_mps - b * tau).max(0.0);
        let s_m = (self.braking_start_m + self.cruise_mps * tau - 0.5 * b * tau * tau).min(self.length_m);
        let accel_mps2 = if t >= self.duration_s() { 0.0 } else { -b };
        ProfileState { s_m, v_mps, accel_mps2 }
    }

    /// The first time at which the reference reaches arc length `s_m` (inverse of [`Self::at`]).
    pub fn time_at(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m);
        if s < self.cruise_start_m {
            return libm::sqrt(2.0 * s / self.accel_mps2);
        }
        if s < self.braking_start_m {
            return self.accel_end_s + (s - self.cruise_start_m) / self.cruise_mps;
        }
        // s − s_b = v_c τ − b τ²/2, the smaller root.
        let b = self.braking_mps2;
        let disc = (self.cruise_mps * self.cruise_mps - 2.0 * b * (s - self.braking_start_m)).max(0.0);
        self.cruise_end_s + (self.cruise_mps - libm::sqrt(disc)) / b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAB_LENGTH: f64 = 3.5 + core::f64::consts::PI;

    #[test]
    fn area_under_speed_equals_length_and_ends_at_rest_on_goal() {
        let p = SpeedProfile::new(LAB_LENGTH, 0.2, 0.15, 0.2).unwrap();
        // Closed form: t_a = 4/3 s, t_b = 2 s, cruise (L − 0.4/3 − 0.2)/0.2.
        let expected = 4.0 / 3.0 + (LAB_LENGTH - 0.04 / 0.3 - 0.2) / 0.2 + 2.0;
        assert!((p.duration_s() - expected).abs() < 1e-12);
        // Integrate v(t) by the trapezoid rule on a fine grid: the area is the route length.
        let n = 200_000;
        let dt = p.duration_s() / n as f64;
        let mut area = 0.0;
        let mut max_accel: f64 = 0.0;
        let mut prev = p.at(0.0);
        for i in 1..=n {
            let cur = p.at(i as f64 * dt);
            area += 0.5 * (prev.v_mps + cur.v_mps) * dt;
            max_accel = max_accel.max(((cur.v_mps - prev.v_mps) / dt).abs());
            prev = cur;
        }
        assert!((area - LAB_LENGTH).abs() < 1e-6, "area {area}");
        assert!(max_accel <= 0.15 + 1e-9);
        let end = p.at(p.duration_s() + 5.0);
        assert_eq!(end.v_mps, 0.0);
        assert!((end.s_m - LAB_LENGTH).abs() < 1e-12);
        assert!((p.braking_mps2() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn time_at_inverts_at() {
        let p = SpeedProfile::new(LAB_LENGTH, 0.2, 0.15, 0.2).unwrap();
        for &t in &[0.3, 1.0, 5.0, 20.0, p.duration_s() - 1.0, p.duration_s() - 0.01] {
            let s = p.at(t).s_m;
            assert!((p.time_at(s) - t).abs() < 1e-6, "t {t}");
        }
    }

    #[test]
    fn refused_profiles() {
        assert!(matches!(
            SpeedProfile::new(5.0, 0.2, 0.05, 0.2),
            Err(ProfileError::BrakingAboveAccel { .. })
        ));
        assert!(matches!(SpeedProfile::new(0.25, 0.2, 0.15, 0.2), Err(ProfileError::TooShort { .. })));
        assert_eq!(SpeedProfile::new(5.0, 0.0, 0.1, 0.2), Err(ProfileError::NotPositive));
    }
}
