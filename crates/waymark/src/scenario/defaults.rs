//! Defaults of every key a scenario may omit. The navigator's come from core's one table
//! ([`NavigatorConfig::default`], radians and µs turned into the file's degrees and seconds);
//! the simulated hardware's truth keys default to a perfect sensor (0 noise, 0 faults), and the
//! motors to the paper-lab robot's. `docs/scenarios.md` lists them, and a test checks it
//! against these.

use super::*;
use waymark_core::angle::rad_to_deg;
use waymark_core::navigator::NavigatorConfig;

fn core() -> NavigatorConfig {
    NavigatorConfig::default()
}

fn seconds(us: u64) -> f64 {
    us as f64 / 1e6
}

/// Degrees of a default in radians, rounded to 1e-9° (0.5° stays 0.5 after the round trip).
fn degrees(rad: f64) -> f64 {
    (rad_to_deg(rad) * 1e9).round() / 1e9
}

pub fn max_turn_rate_dps() -> f64 {
    degrees(core().drive.max_turn_rate_radps)
}
/// The simulated motors' truth (the navigator never reads it).
pub fn max_wheel_accel_mps2() -> f64 {
    1.0
}
/// The simulated motors' truth (the navigator never reads it).
pub fn motor_time_constant_s() -> f64 {
    0.05
}
pub fn max_lateral_accel_mps2() -> f64 {
    waymark_core::profile::DEFAULT_MAX_LATERAL_ACCEL_MPS2
}
pub fn radius_m() -> f64 {
    core().avoidance.vfh.robot_radius_m
}
pub fn hall_count() -> u32 {
    core().bar.count as u32
}
pub fn hall_pitch_m() -> f64 {
    core().bar.pitch_m
}
/// The simulated field's truth: a sensor fires within this of a magnet's centre.
pub fn field_radius_m() -> f64 {
    0.012
}

impl Default for UltrasonicSpec {
    fn default() -> Self {
        let s = core().avoidance.sensors;
        Self {
            count: s.count as u32,
            angles_deg: s.angles_rad[..s.count].iter().map(|a| degrees(*a)).collect(),
            mount_radius_m: s.mount_radius_m,
            min_range_m: s.min_range_m,
            max_range_m: s.max_range_m,
            beam_width_deg: degrees(s.beam_width_rad),
            // The simulated sonars' truth: the paper's rate and noise.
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
        let c = core();
        let e = c.estimator;
        Self {
            mode: e.mode,
            wheel_travel_std_per_sqrt_m: e.wheel_travel_std_per_sqrt_m,
            gyro_noise_density_dps_per_sqrt_hz: degrees(e.gyro_noise_density_radps_per_sqrt_hz),
            gyro_bias_walk_dps_per_sqrt_s: degrees(e.gyro_bias_walk_radps_per_sqrt_s),
            adaptive_noise: e.adaptive.enabled,
            adaptive_gain: e.adaptive.gain,
            adaptive_max_innovation_ratio: e.adaptive.max_innovation_ratio,
            adaptive_max_scale: e.adaptive.max_scale,
            adaptive_initial_heading_scale: e.adaptive.initial_heading_scale,
            widen_on_rejection: e.recovery.widen_on_rejection,
            relocalise_after_rejections: e.recovery.relocalise_after_rejections,
            relocalise_radius_m: e.recovery.relocalise_radius_m,
            relocalise_position_std_m: e.recovery.relocalise_position_std_m,
            relocalise_heading_std_deg: degrees(e.recovery.relocalise_heading_std_rad),
            initial_position_std_m: e.initial_position_std_m,
            initial_heading_std_deg: degrees(e.initial_heading_std_rad),
            initial_gyro_bias_std_dps: degrees(e.initial_gyro_bias_std_radps),
            initial_wheel_scale_std: e.initial_wheel_scale_std,
            wheel_scale_walk_per_sqrt_m: e.wheel_scale_walk_per_sqrt_m,
            hall_along_std_floor_m: e.hall_along_std_floor_m,
            hall_lateral_std_floor_m: e.hall_lateral_std_floor_m,
            heading_fix_std_floor_deg: degrees(e.heading_fix_std_floor_rad),
            magnet_gate_chi2: e.magnet_gate_chi2,
            heading_gate_chi2: e.heading_gate_chi2,
            heading_fix_max_turn_deg: degrees(e.heading_fix_max_turn_rad),
            magnet_search_radius_m: e.magnet_search_radius_m,
            gyro_range_dps: degrees(e.gyro_range_radps),
            encoder_speed_limit_ratio: e.encoder_speed_limit_ratio,
            zero_velocity_bias: e.zero_velocity_bias,
            goal_tolerance_m: c.controller.goal_tolerance_m,
            encoder_stale_after_s: seconds(c.encoder_stale_after_us),
            gyro_stale_after_s: seconds(c.gyro_stale_after_us),
            degraded_speed_ratio: c.degraded_speed_ratio,
            start_standstill_s: seconds(c.start_standstill_us),
        }
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        let c = core().controller;
        Self {
            k1: c.gains.k1_per_s,
            k2: c.gains.k2_per_m2,
            k3: c.gains.k3_per_s,
            min_damping_ratio: c.min_damping_ratio,
            curvature_preview_s: c.curvature_preview_s,
            stop_tolerance_m: c.stop_tolerance_m,
            settle_speed_mps: c.settle_speed_mps,
            rejoin_tolerance_m: c.rejoin_tolerance_m,
            rejoin_heading_tolerance_deg: c.rejoin_heading_tolerance_rad.to_degrees(),
        }
    }
}

impl Default for WeightsSpec {
    fn default() -> Self {
        let w = core().avoidance.vfh.weights;
        Self { target: w.target, current: w.current, previous: w.previous }
    }
}

impl Default for AvoidanceSpec {
    fn default() -> Self {
        let a = core().avoidance;
        let v = a.vfh;
        Self {
            enabled: a.enabled,
            grid_cells: v.grid_cells as u32,
            cell_m: v.cell_m,
            window_cells: v.window_cells as u32,
            sector_deg: 360.0 / v.sectors as f64,
            wide_opening_sectors: v.wide_opening_sectors as u32,
            wide_opening_aim_deg: v.wide_opening_aim_sectors as f64 * 360.0 / v.sectors as f64,
            weights: WeightsSpec::default(),
            safety_distance_m: v.safety_distance_m,
            threshold_low: v.threshold_low,
            threshold_high: v.threshold_high,
            blocking_certainty: v.blocking_certainty as u32,
            blocking_reach_m: v.blocking_reach_m,
            lookahead_m: a.lookahead_m,
            trigger_distance_m: a.trigger_distance_m,
            slow_clearance_m: a.slow_clearance_m,
            min_speed_mps: a.min_speed_mps,
            sonar_stale_after_s: seconds(a.stale_after_us),
            max_faulty_sensors: a.max_faulty_sensors as u32,
            heading_gain_per_s: a.heading_gain_per_s,
            max_detour_deg: degrees(a.max_detour_rad),
            b_per_m2: v.b_per_m2,
            progress_behind_m: a.progress_behind_m,
            progress_ahead_m: a.progress_ahead_m,
            end_of_route_m: a.end_of_route_m,
            protective_margin_m: a.protective_margin_m,
            protective_decel_mps2: a.protective_decel_mps2,
            min_gap_m: a.min_gap_m,
            squeeze_speed_mps: a.squeeze_speed_mps,
            blocked_retry_s: seconds(a.blocked_retry_us),
        }
    }
}

impl Default for HealthSpec {
    fn default() -> Self {
        let c = core();
        let h = c.health;
        let stuck = c.avoidance.stuck;
        Self {
            frozen_speed_mps: h.frozen_speed_mps,
            frozen_after_s: seconds(h.frozen_after_us),
            gyro_spike_dps: degrees(h.gyro_spike_radps),
            gyro_heading_budget_deg: degrees(h.gyro_heading_budget_rad),
            gyro_window_s: seconds(h.gyro_window_us),
            gyro_recover_s: seconds(h.gyro_recover_us),
            gyro_recover_turn_dps: degrees(h.gyro_recover_turn_radps),
            hall_margin_m: h.hall_margin_m,
            hall_missed_before_silent: h.hall_missed_before_silent,
            give_up_after_s: seconds(h.give_up_after_us),
            range_stuck_readings: stuck.readings,
            range_stuck_axis_m: stuck.axis_m,
            range_stuck_turn_deg: degrees(stuck.turn_rad),
            range_jump_m: c.avoidance.erratic.jump_m,
            range_erratic_of_32: c.avoidance.erratic.of_32,
        }
    }
}
