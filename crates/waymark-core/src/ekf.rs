//! The extended Kalman filter (paper Sect. 2.3, rebuilt as an EKF per ERRATA Eqs. 7-10).
//!
//! State: x = [x (m), y (m), θ (rad), b (rad/s, gyro bias), k_c, k_d], world frame, with k_c
//! the wheels' common scale error and k_d their differential one (ratios): a wheel's true
//! travel is its counted travel times s_l = 1 + k_c − k_d/2 (left) or s_r = 1 + k_c + k_d/2
//! (right), as a worn tyre or a load makes it. The along-track magnet fixes calibrate k_c as the
//! heading fixes calibrate b; k_d matters where the encoders give the heading. Covariance P
//! (6×6).
//!
//! Prediction, driven by the inputs (ERRATA 2.3: the encoders drive the prediction):
//! - wheel travels Δl, Δr (m) from the encoder counts over the interval between two stamps,
//!   scaled: l = s_l·Δl, r = s_r·Δr, Δs = (l + r)/2;
//! - heading change Δθ = (r − l)/L from the encoders, or Δθ = (ω̄ − b)·Δt from the gyro's mean
//!   rate ω̄ over the same Δt (gyrodometry: the gyro is far better at heading than two wheels of
//!   slightly unequal diameter, and a bias state lets the Hall heading fixes calibrate it);
//! - the pose moves along the exact arc ([`crate::kinematics::integrate_arc`]); F = ∂f/∂x (for θ: the ERRATA's
//!   \[\[1,0,−Δs c sin φ\],\[0,1,Δs c cos φ\],\[0,0,1\]\] with φ = θ + Δθ/2 and c = sinc(Δθ/2), the
//!   factor that makes it exact; for b: −Δt ∂f/∂Δθ; for k_c, k_d: ∂f/∂Δs·∂Δs/∂k +
//!   ∂f/∂Δθ·∂Δθ/∂k), G = ∂f/∂u, and P ← F P Fᵀ + G M Gᵀ + Q, with M the input noise, every
//!   term per metre driven or per second so that P does not depend on the sampling rates:
//!   each wheel σ_w²·|Δ| (a random walk in distance), the gyro's integrated heading N²·Δt (N
//!   its noise density), and Q: σ_bw² Δt on b and σ_kw²·|Δs| on k_c and k_d (random walks, the
//!   scales' per metre driven). The count quantisation is not added: counts are cumulative, so
//!   its error is bounded (one count) and does not accumulate. Prediction always starts from
//!   the posterior.
//!
//! Update (Eq. 10 made robust): innovation ν = z − h(x), S = H P Hᵀ + R, Mahalanobis gate
//! ν ᵀ S⁻¹ ν ≤ χ², K = P Hᵀ S⁻¹, x ← x + K ν, and P ← P − K H P symmetrised; a gain masked to
//! some components (not optimal) takes the Joseph form
//! P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ, computed expanded as P − KHP − (KHP)ᵀ + K S Kᵀ, which
//! equals the first for the optimal gain. A non-finite input leaves the state as it was.

use crate::angle::{sinc, sinc_derivative, wrap_angle};
use crate::geometry::Pose;
use crate::kinematics::arc_with;
use nalgebra::{SMatrix, SVector};

/// The state's size.
pub const N: usize = 6;
/// Index of the common wheel-scale error k_c in the state.
pub const K_COMMON: usize = 4;
/// Index of the differential wheel-scale error k_d in the state.
pub const K_DIFFERENTIAL: usize = 5;
/// The state x = [x m, y m, θ rad, b rad/s, k_c, k_d].
pub type State = SVector<f64, N>;
/// The state's covariance P.
pub type Covariance = SMatrix<f64, N, N>;
/// A measurement Jacobian H (M rows).
pub type Jacobian<const M: usize> = SMatrix<f64, M, N>;

/// H of a measurement of the pose alone: rows of ∂h/∂(x, y, θ), zeros for b, k_c, k_d.
pub fn pose_jacobian<const M: usize>(rows: [[f64; 3]; M]) -> Jacobian<M> {
    let mut h = Jacobian::<M>::zeros();
    for (i, row) in rows.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            h[(i, j)] = *v;
        }
    }
    h
}

/// H of a measurement of one state component.
pub fn component_jacobian(index: usize) -> Jacobian<1> {
    let mut h = Jacobian::<1>::zeros();
    h[(0, index)] = 1.0;
    h
}

/// Where a prediction takes its heading change from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeadingSource {
    /// Δθ = (Δr − Δl)/L.
    Encoders,
    /// Δθ = (ω̄ − b)·Δt, with ω̄ the gyro's mean rate over the interval.
    Gyro {
        /// ω̄, rad/s.
        mean_rate_radps: f64,
    },
}

/// The filter's own noise model (never the simulator's truth). Every intensity is per metre
/// driven or per second, so that the same robot gets the same covariance at any sampling rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProcessNoise {
    /// σ_w: each wheel's travel error grows as a random walk in distance, σ_w·√|Δ| over a
    /// travel Δ, m per √m.
    pub wheel_travel_std_per_sqrt_m: f64,
    /// N: the gyro's rate noise density (angle random walk): the heading it integrates over Δt
    /// has σ = N·√Δt, rad/s per √Hz.
    pub gyro_noise_density_radps_per_sqrt_hz: f64,
    /// σ_bw: random walk of the gyro bias, rad/s per √s.
    pub gyro_bias_walk_radps_per_sqrt_s: f64,
    /// σ_kw: random walk of each wheel-scale error, per √m driven.
    pub wheel_scale_walk_per_sqrt_m: f64,
}

/// Why an update was not applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UpdateRejection {
    /// ν ᵀ S⁻¹ ν exceeded the gate.
    OutsideGate {
        /// νᵀ S⁻¹ ν.
        mahalanobis2: f64,
    },
    /// A non-finite innovation, Jacobian or noise.
    NonFinite,
    /// S could not be inverted.
    Singular,
}

impl core::fmt::Display for UpdateRejection {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::OutsideGate { mahalanobis2 } => write!(f, "outside the gate (d² = {mahalanobis2:.3})"),
            Self::NonFinite => write!(f, "a non-finite innovation, Jacobian or noise"),
            Self::Singular => write!(f, "a singular innovation covariance"),
        }
    }
}

impl core::error::Error for UpdateRejection {}

/// What an applied update did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateOutcome {
    /// νᵀ S⁻¹ ν of the applied update.
    pub mahalanobis2: f64,
}

/// The filter's state and covariance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ekf {
    state: State,
    covariance: Covariance,
}

impl Ekf {
    /// A filter at `pose` with diagonal initial standard deviations (the wheel scales' shared:
    /// common and differential alike).
    pub fn new(
        pose: Pose,
        position_std_m: f64,
        heading_std_rad: f64,
        bias_std_radps: f64,
        scale_std: f64,
    ) -> Self {
        let state = State::from_column_slice(&[pose.x_m, pose.y_m, pose.heading_rad, 0.0, 0.0, 0.0]);
        let diag = State::from_column_slice(&[
            position_std_m * position_std_m,
            position_std_m * position_std_m,
            heading_std_rad * heading_std_rad,
            bias_std_radps * bias_std_radps,
            scale_std * scale_std,
            scale_std * scale_std,
        ]);
        Self { state, covariance: Covariance::from_diagonal(&diag) }
    }

    /// Sets the pose, with diagonal standard deviations for it and no correlation with the
    /// gyro bias and wheel scales, which keep their estimates and variances (a relocalisation).
    pub fn reset_pose(&mut self, pose: Pose, position_std_m: f64, heading_std_rad: f64) {
        let mut p = Covariance::zeros();
        for i in 3..N {
            for j in 3..N {
                p[(i, j)] = self.covariance[(i, j)];
            }
        }
        p[(0, 0)] = position_std_m * position_std_m;
        p[(1, 1)] = position_std_m * position_std_m;
        p[(2, 2)] = heading_std_rad * heading_std_rad;
        self.state[0] = pose.x_m;
        self.state[1] = pose.y_m;
        self.state[2] = pose.heading_rad;
        self.covariance = p;
    }

    /// Sets the pose with a full position covariance `position` (2×2, m²) and heading variance
    /// `heading_var` (rad²), uncorrelated with the rest, and adds `added_bias_var` to the gyro
    /// bias's variance (a recovery's reset: the bias may be what lost the filter). The wheel
    /// scales keep their estimates and variances. Non-finite inputs change nothing.
    pub fn reset_pose_with(
        &mut self,
        pose: Pose,
        position: [[f64; 2]; 2],
        heading_var: f64,
        added_bias_var: f64,
    ) {
        let inputs = [position[0][0], position[0][1], position[1][1], heading_var, added_bias_var];
        if !pose.is_finite() || inputs.iter().any(|v| !v.is_finite()) {
            return;
        }
        self.reset_pose(pose, 0.0, 0.0);
        let p = &mut self.covariance;
        p[(0, 0)] = position[0][0];
        p[(0, 1)] = position[0][1];
        p[(1, 0)] = position[0][1];
        p[(1, 1)] = position[1][1];
        p[(2, 2)] = heading_var;
        p[(3, 3)] += added_bias_var.max(0.0);
    }

    /// Turns the heading estimate by `delta_rad` and adds `added_var` to its variance (a
    /// correction from outside the filter: the heading a faulty gyro put in, taken back).
    /// Non-finite inputs change nothing.
    pub fn rotate_heading(&mut self, delta_rad: f64, added_var: f64) {
        if delta_rad.is_finite() && added_var.is_finite() && added_var >= 0.0 {
            self.state[2] = crate::angle::wrap_angle(self.state[2] + delta_rad);
            self.covariance[(2, 2)] += added_var;
        }
    }

    /// Scales the pose-and-bias block of P by `factor` (≥ 1), and its correlations with the
    /// wheel scales by √`factor` (P ← D P D, D = diag(√f, √f, √f, √f, 1, 1): still a
    /// covariance). A fading-memory step (Fagin 1964; Xia et al., "Adaptive fading Kalman
    /// filter", 1994): the filter admits it was more uncertain than it believed. Other inputs
    /// change nothing.
    pub fn inflate_pose_and_bias(&mut self, factor: f64) {
        if !(factor.is_finite() && factor >= 1.0) {
            return;
        }
        let root = libm::sqrt(factor);
        for i in 0..N {
            for j in 0..N {
                let di = if i < K_COMMON { root } else { 1.0 };
                let dj = if j < K_COMMON { root } else { 1.0 };
                self.covariance[(i, j)] *= di * dj;
            }
        }
    }

    /// The factors a wheel's counted travel is multiplied by for its true travel, left and
    /// right: 1 + k_c ∓ k_d/2.
    pub fn wheel_scale_factors(&self) -> (f64, f64) {
        let (kc, kd) = self.wheel_scale();
        (1.0 + kc - 0.5 * kd, 1.0 + kc + 0.5 * kd)
    }

    /// The same filter with its pose replaced by `pose` (an estimate brought forward in time:
    /// the covariance is kept).
    pub fn with_pose(&self, pose: Pose) -> Self {
        let mut moved = *self;
        moved.state[0] = pose.x_m;
        moved.state[1] = pose.y_m;
        moved.state[2] = pose.heading_rad;
        moved
    }

    /// The wheel-scale errors (k_c, k_d).
    pub fn wheel_scale(&self) -> (f64, f64) {
        (self.state[K_COMMON], self.state[K_DIFFERENTIAL])
    }

    /// The estimated pose.
    pub fn pose(&self) -> Pose {
        Pose::new(self.state[0], self.state[1], self.state[2])
    }

    /// The gyro bias estimate b, rad/s.
    pub fn gyro_bias_radps(&self) -> f64 {
        self.state[3]
    }

    /// The whole state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The covariance P.
    pub fn covariance(&self) -> &Covariance {
        &self.covariance
    }

    /// Standard deviations of x, y (m) and θ (rad).
    pub fn pose_std(&self) -> (f64, f64, f64) {
        let p = &self.covariance;
        (libm::sqrt(p[(0, 0)]), libm::sqrt(p[(1, 1)]), libm::sqrt(p[(2, 2)]))
    }

    /// One prediction over `dt_s` from the wheel travels and a heading source (module docs).
    /// Returns `false`, changing nothing, if any input is non-finite or `dt_s` < 0.
    pub fn predict(
        &mut self,
        noise: &ProcessNoise,
        wheel_base_m: f64,
        left_m: f64,
        right_m: f64,
        heading: HeadingSource,
        dt_s: f64,
    ) -> bool {
        let rate = match heading {
            HeadingSource::Encoders => 0.0,
            HeadingSource::Gyro { mean_rate_radps } => mean_rate_radps,
        };
        if !(left_m.is_finite() && right_m.is_finite() && rate.is_finite() && dt_s >= 0.0) {
            return false;
        }
        let (scale_l, scale_r) = self.wheel_scale_factors();
        let (l, r) = (scale_l * left_m, scale_r * right_m);
        let ds = 0.5 * (l + r);
        let dtheta = match heading {
            HeadingSource::Encoders => (r - l) / wheel_base_m,
            HeadingSource::Gyro { .. } => (rate - self.state[3]) * dt_s,
        };
        let theta = self.state[2];
        let half = 0.5 * dtheta;
        let (sin_phi, cos_phi) = libm::sincos(theta + half);
        let c = sinc(half);
        let dc = 0.5 * sinc_derivative(half);
        // ∂(x, y, θ)/∂Δs and ∂(x, y, θ)/∂Δθ of the exact arc.
        let d_ds = [c * cos_phi, c * sin_phi, 0.0];
        let d_dtheta =
            [ds * (dc * cos_phi - 0.5 * c * sin_phi), ds * (dc * sin_phi + 0.5 * c * cos_phi), 1.0];
        // ∂Δs/∂(k_c, k_d) and, from the encoders, ∂Δθ/∂(k_c, k_d).
        let ds_dk = [0.5 * (left_m + right_m), 0.25 * (right_m - left_m)];
        let dtheta_dk = match heading {
            HeadingSource::Encoders => {
                [(right_m - left_m) / wheel_base_m, 0.5 * (left_m + right_m) / wheel_base_m]
            }
            HeadingSource::Gyro { .. } => [0.0, 0.0],
        };

        let mut f = Covariance::identity();
        f[(0, 2)] = -ds * c * sin_phi;
        f[(1, 2)] = ds * c * cos_phi;
        for r in 0..3 {
            for k in 0..2 {
                f[(r, K_COMMON + k)] = d_ds[r] * ds_dk[k] + d_dtheta[r] * dtheta_dk[k];
            }
        }
        // Inputs: left, right counted travel, and the gyro's integrated heading.
        let mut g = SMatrix::<f64, N, 3>::zeros();
        let mut input_var = SVector::<f64, 3>::zeros();
        let wheel_var = noise.wheel_travel_std_per_sqrt_m * noise.wheel_travel_std_per_sqrt_m;
        input_var[0] = wheel_var * libm::fabs(left_m);
        input_var[1] = wheel_var * libm::fabs(right_m);
        let mut bias_var = 0.0;
        match heading {
            HeadingSource::Encoders => {
                for r in 0..3 {
                    g[(r, 0)] = scale_l * (0.5 * d_ds[r] - d_dtheta[r] / wheel_base_m);
                    g[(r, 1)] = scale_r * (0.5 * d_ds[r] + d_dtheta[r] / wheel_base_m);
                }
            }
            HeadingSource::Gyro { .. } => {
                for r in 0..3 {
                    g[(r, 0)] = scale_l * 0.5 * d_ds[r];
                    g[(r, 1)] = scale_r * 0.5 * d_ds[r];
                    g[(r, 2)] = d_dtheta[r];
                    f[(r, 3)] = -d_dtheta[r] * dt_s;
                }
                let density = noise.gyro_noise_density_radps_per_sqrt_hz;
                input_var[2] = density * density * dt_s;
                bias_var =
                    noise.gyro_bias_walk_radps_per_sqrt_s * noise.gyro_bias_walk_radps_per_sqrt_s * dt_s;
            }
        }
        let scale_var =
            noise.wheel_scale_walk_per_sqrt_m * noise.wheel_scale_walk_per_sqrt_m * libm::fabs(ds);
        let pose = arc_with(self.pose(), ds * c, (sin_phi, cos_phi), dtheta);
        self.state[0] = pose.x_m;
        self.state[1] = pose.y_m;
        self.state[2] = pose.heading_rad;
        let mut p = transformed(&self.covariance, &f);
        // G M Gᵀ with M diagonal: one rank-1 update per input, on the pose block only (G's
        // other rows are zero).
        for (input, var) in input_var.iter().enumerate() {
            for i in 0..3 {
                for j in 0..3 {
                    p[(i, j)] += g[(i, input)] * g[(j, input)] * var;
                }
            }
        }
        p[(3, 3)] += bias_var;
        p[(K_COMMON, K_COMMON)] += scale_var;
        p[(K_DIFFERENTIAL, K_DIFFERENTIAL)] += scale_var;
        // Only the pose block's off-diagonal pairs can differ in their last bit ([`transformed`]
        // adds them in two orders); every other entry is built symmetric.
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let mean = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = mean;
            p[(j, i)] = mean;
        }
        self.covariance = p;
        true
    }

    /// A measurement update with innovation `innovation` (z − h(x), angles already wrapped),
    /// Jacobian `h` and noise `r`, applied only if its Mahalanobis distance² is within `gate_chi2`.
    pub fn update<const M: usize>(
        &mut self,
        innovation: &SVector<f64, M>,
        h: &Jacobian<M>,
        r: &SMatrix<f64, M, M>,
        gate_chi2: f64,
    ) -> Result<UpdateOutcome, UpdateRejection> {
        self.update_masked(innovation, h, r, gate_chi2, [true; N])
    }

    /// [`Self::update`] that corrects only the state components where `correct` is true (the
    /// gain's other rows are zeroed: a Schmidt "consider" update; the Joseph form keeps P
    /// consistent for any gain). Used to calibrate the gyro bias at a standstill without moving
    /// the pose of a robot that stands still.
    pub fn update_masked<const M: usize>(
        &mut self,
        innovation: &SVector<f64, M>,
        h: &Jacobian<M>,
        r: &SMatrix<f64, M, M>,
        gate_chi2: f64,
        correct: [bool; N],
    ) -> Result<UpdateOutcome, UpdateRejection> {
        let scored = self.score(innovation, h, r)?;
        if scored.mahalanobis2 > gate_chi2 {
            return Err(UpdateRejection::OutsideGate { mahalanobis2: scored.mahalanobis2 });
        }
        Ok(self.apply(&scored, correct))
    }

    /// S = H P Hᵀ + R, S⁻¹ and the Mahalanobis distance² of an innovation, without changing the
    /// filter: what association compares, and what [`Self::apply`] then uses as it is.
    pub fn score<const M: usize>(
        &self,
        innovation: &SVector<f64, M>,
        h: &Jacobian<M>,
        r: &SMatrix<f64, M, M>,
    ) -> Result<Scored<M>, UpdateRejection> {
        if !(all_finite(innovation.as_slice()) && all_finite(h.as_slice()) && all_finite(r.as_slice())) {
            return Err(UpdateRejection::NonFinite);
        }
        // A measurement of the pose alone (the magnet fixes) has zeros in H's last columns: H P
        // and H P Hᵀ from its pose block, half the products.
        let pose_only = h.fixed_columns::<3>(3).iter().all(|v| *v == 0.0);
        let (hp, s) = if pose_only {
            let j = h.fixed_columns::<3>(0);
            let hp: Jacobian<M> = j * self.covariance.fixed_rows::<3>(0);
            (hp, hp.fixed_columns::<3>(0) * j.transpose() + r)
        } else {
            let hp = h * self.covariance;
            (hp, hp * h.transpose() + r)
        };
        let s_inv = s.try_inverse().ok_or(UpdateRejection::Singular)?;
        let mahalanobis2 = (innovation.transpose() * s_inv * innovation)[(0, 0)];
        if !mahalanobis2.is_finite() {
            return Err(UpdateRejection::Singular);
        }
        Ok(Scored { innovation: *innovation, hp, s, s_inv, mahalanobis2 })
    }

    /// Applies a scored measurement (no gate: the caller has judged it), correcting the
    /// components where `correct` is true.
    pub fn apply<const M: usize>(&mut self, scored: &Scored<M>, correct: [bool; N]) -> UpdateOutcome {
        let p = self.covariance;
        // K = P Hᵀ S⁻¹ = (H P)ᵀ S⁻¹, P being symmetric.
        let hp = &scored.hp;
        let mut k = hp.transpose() * scored.s_inv;
        for (row, keep) in correct.iter().enumerate() {
            if !keep {
                k.row_mut(row).fill(0.0);
            }
        }
        let correction = k * scored.innovation;
        self.state += correction;
        self.state[2] = wrap_angle(self.state[2]);
        if correct.iter().all(|keep| *keep) {
            // The optimal gain: the Joseph form below equals P − K(HP) exactly, as K S Kᵀ =
            // K(HP) when K = (HP)ᵀS⁻¹. Its upper triangle is computed and mirrored, so the
            // result is symmetric by construction.
            let mut updated = p;
            for i in 0..N {
                for j in i..N {
                    let v = p[(i, j)] - k.row(i).dot(&hp.column(j).transpose());
                    updated[(i, j)] = v;
                    updated[(j, i)] = v;
                }
            }
            self.covariance = updated;
        } else {
            // A masked gain is not optimal: the Joseph form (I − KH)P(I − KH)ᵀ + KRKᵀ,
            // expanded: P − K(HP) − (HP)ᵀKᵀ + K S Kᵀ, holds for any K.
            let khp = k * hp;
            self.covariance = symmetrised(&(p - khp - khp.transpose() + k * scored.s * k.transpose()));
        }
        UpdateOutcome { mahalanobis2: scored.mahalanobis2 }
    }
}

/// A measurement scored against the filter: innovation ν, H P, S, S⁻¹ and νᵀS⁻¹ν.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scored<const M: usize> {
    /// ν = z − h(x).
    pub innovation: SVector<f64, M>,
    /// H P, formed once for S and the gain.
    pub hp: Jacobian<M>,
    /// S = H P Hᵀ + R.
    pub s: SMatrix<f64, M, M>,
    /// S⁻¹.
    pub s_inv: SMatrix<f64, M, M>,
    /// νᵀ S⁻¹ ν.
    pub mahalanobis2: f64,
}

/// F P Fᵀ for an F that is the identity but for its first three rows (the pose's sensitivities
/// to θ, b, k_c and k_d), and a symmetric P: with F = I + E, E zero below its third row,
/// F P Fᵀ = P + E P + (E P)ᵀ + E P Eᵀ, where only E P (3×N) and E P Eᵀ (3×3) are products.
fn transformed(p: &Covariance, f: &Covariance) -> Covariance {
    // E's columns for x and y are zero (the motion does not depend on where the robot is), and
    // so is its θ row's θ entry: E is its 3×4 block over θ, b, k_c, k_d.
    let mut e: SMatrix<f64, 3, 4> = f.fixed_view::<3, 4>(0, 2).into_owned();
    e[(2, 0)] -= 1.0;
    let ep: SMatrix<f64, 3, N> = e * p.fixed_rows::<4>(2);
    let epe: SMatrix<f64, 3, 3> = ep.fixed_columns::<4>(2) * e.transpose();
    let mut out = *p;
    let mut top = out.fixed_rows_mut::<3>(0);
    top += ep;
    let mut left = out.fixed_columns_mut::<3>(0);
    left += ep.transpose();
    let mut corner = out.fixed_view_mut::<3, 3>(0, 0);
    corner += epe;
    out
}

/// Whether every value is finite: v·0 is 0 for a finite v and NaN otherwise, so the sum is 0
/// exactly when all are (one pass of multiply-adds, no branch per value).
#[inline]
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |sum, v| sum + v * 0.0) == 0.0
}

fn symmetrised(p: &Covariance) -> Covariance {
    (p + p.transpose()) * 0.5
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod transform_tests {
    use super::*;

    #[test]
    fn structured_product_equals_the_full_one() {
        let mut f = Covariance::identity();
        f[(0, 2)] = -0.3;
        f[(1, 2)] = 0.7;
        f[(0, 3)] = 0.01;
        f[(1, 3)] = -0.02;
        f[(2, 3)] = -0.01;
        f[(0, 4)] = 0.9;
        f[(1, 5)] = -0.05;
        f[(2, 4)] = 0.002;
        let a =
            Covariance::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 + if i == j { 1.0 } else { 0.0 });
        let p = a * a.transpose();
        let full = f * p * f.transpose();
        assert!((transformed(&p, &f) - full).abs().max() < 1e-12);
    }
}
