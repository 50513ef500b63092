//! The protective stop: a safety laser scanner's protective field (IEC 61496-3; ISO 3691-4's
//! personnel detection for driverless trucks), kept apart from VFH+.
//!
//! Inputs: the robot's pose (world frame, m, rad) and the twist it is about to drive (m/s,
//! rad/s); obstacle points (world frame, m): the centres of the grid's certain cells and the
//! latest raw echoes; the footprint's radius grown by the least gap it may keep (m); the
//! protective margin (m) and the deceleration the robot is sure to manage (m/s²). Output: the
//! free distance along the arc the robot will sweep, and the twist limited by it.
//!
//! - Arc: the centre moves on a straight line (|ω| ≤ `STRAIGHT_CURVATURE_PER_M`·|v|) or on a
//!   circle of radius R = |v/ω| (curvature κ = ω/v); backwards, the same with the body frame
//!   turned by π. Turning on the spot sweeps nothing (the footprint is a disc).
//! - A point p is hit after the arc length at which the disc of radius ρ about the path's point
//!   first contains it: straight, s = x − √(ρ² − y²) for |y| < ρ (body frame, x ahead); on the
//!   circle about C with |pC| = D, the disc contains p while cos Δψ ≥ (R² + D² − ρ²)/(2RD), so
//!   s = R·(ψ_p − Δψ_max), ψ_p the angle from the robot to p about C in the sense of travel.
//!   A point the disc already contains counts when the robot is closing on it (0), never when
//!   it is moving away from it.
//! - Speed: v ≤ √(2·a·(free − margin − |v_now|·`REACTION_S`)), 0 when that room is gone: no
//!   floor (the robot brakes to a stop in front of what it would touch). `REACTION_S` covers a
//!   control period and the motors' lag before the braking takes hold, at the speed the robot
//!   has now. While the robot moves (|v_now| ≥ `STANDING_MPS`), ω is scaled with v, so the arc
//!   it brakes on is the one checked and the wheels' acceleration goes to braking, not turning;
//!   standing, it may turn on the spot toward a free direction.
//! - The squeeze rule: nearer than the safety distance to an obstacle, v ≤ `squeeze_speed_mps`.

use crate::geometry::{Point, Pose};
use crate::kinematics::Twist;

/// Below this |ω/v| the path counts as straight, 1/m.
const STRAIGHT_CURVATURE_PER_M: f64 = 1e-6;
/// Below this |v| the robot turns on the spot and sweeps nothing, m/s.
const STILL_MPS: f64 = 1e-6;
/// The time before braking takes hold: a control period and the motors' lag, s.
pub const REACTION_S: f64 = 0.1;
/// Below this measured speed the robot stands and may turn on the spot, m/s.
pub const STANDING_MPS: f64 = 0.02;

/// The protective field's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProtectiveField {
    /// ρ: the footprint's radius plus the least gap it may keep, m.
    pub swept_radius_m: f64,
    /// The free distance kept in front of the swept footprint when stopped, m.
    pub margin_m: f64,
    /// The deceleration the limit assumes, m/s².
    pub decel_mps2: f64,
}

/// One sweep (a pose and a twist), with its frame worked out once for many points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    origin: Point,
    /// The travel frame: sin and cos of the heading, turned by π when backing.
    sin: f64,
    cos: f64,
    /// 1 when turning left, −1 when right (the mirror), 0 when straight.
    side: f64,
    radius_m: f64,
    rho_m: f64,
    still: bool,
}

impl Sweep {
    /// The same sweep of a disc `by_m` wider in radius.
    pub fn widened(self, by_m: f64) -> Self {
        Self { rho_m: self.rho_m + by_m, ..self }
    }

    /// The arc length after which the swept disc contains `p` (module docs); `None` if it never
    /// does within one turn.
    pub fn contact(&self, p: Point) -> Option<f64> {
        if self.still {
            return None;
        }
        let (dx, dy) = (p.x_m - self.origin.x_m, p.y_m - self.origin.y_m);
        let (x, y) = (dx * self.cos + dy * self.sin, -dx * self.sin + dy * self.cos);
        if self.side == 0.0 {
            straight_contact(x, y, self.rho_m)
        } else {
            circle_contact(x, self.side * y, self.radius_m, self.rho_m)
        }
    }
}

impl ProtectiveField {
    /// The sweep of the disc of radius ρ from `pose` with `twist`.
    pub fn sweep(&self, pose: Pose, twist: Twist) -> Sweep {
        let backing = twist.v_mps < 0.0;
        let heading = if backing { pose.heading_rad + core::f64::consts::PI } else { pose.heading_rad };
        let (sin, cos) = libm::sincos(heading);
        let speed = libm::fabs(twist.v_mps);
        let kappa = if speed > 0.0 { twist.omega_radps / speed } else { 0.0 };
        let straight = libm::fabs(kappa) < STRAIGHT_CURVATURE_PER_M;
        Sweep {
            origin: pose.position(),
            sin,
            cos,
            side: if straight { 0.0 } else { libm::copysign(1.0, kappa) },
            radius_m: if straight { f64::INFINITY } else { 1.0 / libm::fabs(kappa) },
            rho_m: self.swept_radius_m,
            still: speed < STILL_MPS,
        }
    }

    /// The arc length after which the disc of radius ρ sweeping from `pose` with `twist`
    /// contains `p` (module docs); `None` if it never does within one turn.
    pub fn contact_distance(&self, pose: Pose, twist: Twist, p: Point) -> Option<f64> {
        self.sweep(pose, twist).contact(p)
    }

    /// The greatest speed that can stop `margin_m` short of an obstacle `free_m` ahead, for a
    /// robot moving at `speed_now_mps`.
    pub fn speed_limit(&self, free_m: f64, speed_now_mps: f64) -> f64 {
        let room = free_m - self.margin_m - libm::fabs(speed_now_mps) * REACTION_S;
        if room <= 0.0 {
            0.0
        } else {
            libm::sqrt(2.0 * self.decel_mps2 * room)
        }
    }

    /// How far ahead the field must look at speed `v_mps`: the reaction and stopping distance,
    /// the margin, and one swept radius.
    pub fn reach_m(&self, v_mps: f64) -> f64 {
        v_mps * REACTION_S + v_mps * v_mps / (2.0 * self.decel_mps2) + self.margin_m + self.swept_radius_m
    }
}

/// `twist` with |v| at most `limit_mps` (module docs: a standing robot keeps its ω; a moving
/// one that must slow has ω scaled with the speed it keeps, so it brakes along its arc rather
/// than swing: a drive whose wheels are rate-limited cannot brake and turn hard at once).
pub fn limit_speed(twist: Twist, limit_mps: f64, speed_now_mps: f64) -> Twist {
    let (speed, now) = (libm::fabs(twist.v_mps), libm::fabs(speed_now_mps));
    let v_mps =
        if speed <= limit_mps { twist.v_mps } else { libm::copysign(limit_mps.max(0.0), twist.v_mps) };
    let braking = now > limit_mps.max(libm::fabs(v_mps));
    if now < STANDING_MPS || !braking {
        let scale = if speed > 0.0 { libm::fabs(v_mps) / speed } else { 1.0 };
        let keep_turn = now < STANDING_MPS || speed <= limit_mps;
        return Twist {
            v_mps,
            omega_radps: if keep_turn { twist.omega_radps } else { twist.omega_radps * scale },
        };
    }
    // Slowing from `now` to |v|: ω follows the speed down.
    Twist { v_mps, omega_radps: twist.omega_radps * libm::fabs(v_mps) / now }
}

/// Straight ahead: s = x − √(ρ² − y²) for |y| < ρ; 0 if the disc holds p and p is ahead.
fn straight_contact(x: f64, y: f64, rho: f64) -> Option<f64> {
    if libm::fabs(y) >= rho {
        return None;
    }
    let half_chord = libm::sqrt(rho * rho - y * y);
    if x - half_chord >= 0.0 {
        Some(x - half_chord)
    } else if x > 0.0 {
        Some(0.0) // inside the disc and ahead of the centre: closing
    } else {
        None // inside or behind and the robot moves away
    }
}

/// Turning left on radius `r` about C = (0, r): the arc length to contact (module docs).
fn circle_contact(x: f64, y: f64, r: f64, rho: f64) -> Option<f64> {
    let (cx, cy) = (x, y - r);
    let d2 = cx * cx + cy * cy;
    // Farther than ρ from the whole circle, outside or inside it (|d − r| > ρ), before any
    // root or angle: most cells the field checks are.
    if d2 > (r + rho) * (r + rho) || (r > rho && d2 < (r - rho) * (r - rho)) {
        return None;
    }
    let d = libm::sqrt(d2);
    if d + r <= rho {
        // Within ρ of the whole circle: as on a straight, closing while it lies ahead.
        return (x > 0.0).then_some(0.0);
    }
    let cos_reach = (r * r + d * d - rho * rho) / (2.0 * r * d);
    if cos_reach > 1.0 {
        return None; // never within ρ of the circle
    }
    let reach = libm::acos(cos_reach.max(-1.0));
    // The robot is at angle −π/2 about C and moves counter-clockwise.
    let two_pi = 2.0 * core::f64::consts::PI;
    let mut psi = libm::atan2(cy, cx) + core::f64::consts::FRAC_PI_2;
    if psi < 0.0 {
        psi += two_pi; // atan2 ∈ (−π, π]: ψ ∈ (−π/2, 3π/2] before this
    }
    if psi >= reach {
        Some(r * (psi - reach))
    } else if psi > 0.0 && psi < core::f64::consts::PI {
        Some(0.0) // inside and closing
    } else {
        None
    }
}

#[cfg(test)]
mod tests;
