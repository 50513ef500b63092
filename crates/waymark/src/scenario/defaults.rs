//! Defaults of every key a scenario may omit (the paper's values where it gives one; they are
//! listed, with their reasons, in `docs/scenarios.md`).

use super::*;

pub fn max_turn_rate_dps() -> f64 {
    120.0
}
pub fn max_wheel_accel_mps2() -> f64 {
    1.0
}
pub fn motor_time_constant_s() -> f64 {
    0.05
}
pub fn radius_m() -> f64 {
    0.30
}
pub fn hall_count() -> u32 {
    16
}
pub fn hall_pitch_m() -> f64 {
    0.010
}
pub fn field_radius_m() -> f64 {
    0.012
}

impl Default for UltrasonicSpec {
    fn default() -> Self {
        Self {
            count: 12,
            angles_deg: vec![-82.5, -67.5, -52.5, -37.5, -22.5, -7.5, 7.5, 22.5, 37.5, 52.5, 67.5, 82.5],
            mount_radius_m: 0.30,
            min_range_m: 0.3,
            max_range_m: 4.0,
            beam_width_deg: 25.0,
            rate_hz: 10.0,
            noise_std_m: 0.01,
            nan_probability: 0.0,
            dropout_probability: 0.0,
            phantom_probability: 0.0,
        }
    }
}

impl Default for EstimatorSpec {
    fn default() -> Self {
        Self {
            mode: "encoder+imu+hall".into(),
            wheel_travel_std_ratio: 0.02,
            gyro_rate_std_dps: 0.1,
            gyro_bias_walk_dps_per_sqrt_s: 0.005,
            initial_position_std_m: 0.005,
            initial_heading_std_deg: 0.5,
            initial_gyro_bias_std_dps: 0.05,
            hall_along_std_m: 0.003,
            hall_lateral_std_m: 0.003,
            heading_fix_std_floor_deg: 0.2,
            magnet_gate_chi2: 13.8,
            heading_gate_chi2: 10.8,
            heading_fix_max_turn_deg: 3.0,
            zero_velocity_bias: true,
            goal_tolerance_m: 0.01,
            encoder_stale_after_s: 0.05,
            gyro_stale_after_s: 0.05,
            degraded_speed_ratio: 0.5,
            start_standstill_s: 2.0,
        }
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        Self { k1: 1.0, k2: 25.0, k3: 3.0 }
    }
}

impl Default for WeightsSpec {
    fn default() -> Self {
        Self { target: 5.0, current: 2.0, previous: 2.0 }
    }
}

impl Default for AvoidanceSpec {
    fn default() -> Self {
        Self {
            enabled: false,
            grid_cells: 81,
            cell_m: 0.1,
            window_cells: 33,
            sector_deg: 5.0,
            wide_opening_sectors: 16,
            weights: WeightsSpec::default(),
            safety_distance_m: 0.1,
            threshold_low: 2000.0,
            threshold_high: 7000.0,
            blocking_certainty: 3,
            lookahead_m: 1.0,
            trigger_distance_m: 0.6,
            slow_clearance_m: 0.3,
            min_speed_mps: 0.05,
            sonar_stale_after_s: 0.5,
            max_faulty_sensors: 4,
            heading_gain_per_s: 2.0,
            max_detour_deg: 110.0,
        }
    }
}
