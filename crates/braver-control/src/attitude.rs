//! The paper's saturated attitude law, eqs. (10)–(16), in tracking form, with the feedback
//! linearisation of eq. (10) and the allocation of the body moment to the control surfaces.
//!
//! With `Γ̄ = M(η)⁻¹ [τ_η − C(η, η̇) η̇]` the attitude dynamics (9) become `η̈ = Γ̄` (11). Per
//! axis, with the error `e = η − η_d` (angles wrapped to (−π, π]):
//!
//! `Γ̄ = −k_s1 tanh(e) − k_s2 tanh(η̇)`  (15),
//!
//! so that `V = Σ ½ η̇ᵢ² + k_s1,ᵢ ln cosh(eᵢ)` (12) has `V̇ = −Σ k_s2,ᵢ η̇ᵢ tanh(η̇ᵢ) ≤ 0` (16)
//! for a constant set-point. The generalised torque is `τ_η = M(η) Γ̄ + C(η, η̇) η̇`, the body
//! moment `Γ = X(η)⁻ᵀ τ_η` (since `τ_η = Xᵀ Γ`), and the surfaces are
//! `δ = Γ ./ (∂Γ_act/∂δ at the current q̄)`, clamped to their travel: aileron for roll,
//! elevator for pitch, rudder for yaw.
//!
//! The law knows only η, η̇, the set-point, the inertia and the surface effectiveness, not the
//! 6-DOF state layout. It never panics: non-finite inputs, the `θ = ±90°` singularity of `X`,
//! or a surface without authority (q̄ → 0) give neutral surfaces for the affected axes and a
//! flag in [`AttitudeOutput::status`].

use braver_dynamics::frames::{euler_rates_to_body, euler_rates_to_body_dot};
use nalgebra::{Matrix3, Vector3};

/// Gains `k_s1`, `k_s2` per axis, in the order of η = (ψ, θ, φ), rad/s².
///
/// For small errors the closed loop is `ë + k_s2 ė + k_s1 e = 0`: natural frequency
/// `√k_s1`, damping `k_s2 / (2√k_s1)`; `k_s1 + k_s2` bounds the commanded acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeGains {
    /// `k_s1` (ψ, θ, φ), rad/s².
    pub ks1: Vector3<f64>,
    /// `k_s2` (ψ, θ, φ), rad/s².
    pub ks2: Vector3<f64>,
}

impl Default for AttitudeGains {
    /// ωn = 3 rad/s, ζ = 0.8 on pitch and roll; a soft yaw loop (ωn = 1 rad/s, ζ = 1), since
    /// heading is normally steered through bank by the outer loop.
    fn default() -> Self {
        Self {
            ks1: Vector3::new(1.0, 9.0, 9.0),
            ks2: Vector3::new(2.0, 4.8, 4.8),
        }
    }
}

/// The control surfaces as the law sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surfaces {
    /// Body moment per radian of (aileron → roll, elevator → pitch, rudder → yaw) at the
    /// current dynamic pressure, N·m/rad (signed, as the airframe's sign conventions give).
    pub moment_per_rad: Vector3<f64>,
    /// Travel limit of (aileron, elevator, rudder), rad (symmetric, ≥ 0).
    pub travel_rad: Vector3<f64>,
}

/// Flags of one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AttitudeStatus {
    /// An input was not finite: all surfaces neutral.
    pub nonfinite_input: bool,
    /// `X(η)` is singular (θ = ±90°): all surfaces neutral.
    pub singular_attitude: bool,
    /// Per surface (aileron, elevator, rudder): the deflection was clamped to its travel.
    pub saturated: [bool; 3],
    /// Per surface: no authority (|moment per rad| too small), deflection neutral.
    pub no_authority: [bool; 3],
}

/// The result of one evaluation of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeOutput {
    /// `Γ̄`, the commanded Euler acceleration (ψ̈, θ̈, φ̈), rad/s².
    pub eta_ddot_cmd: Vector3<f64>,
    /// `τ_η = M Γ̄ + C η̇`, N·m.
    pub tau_eta: Vector3<f64>,
    /// `Γ = X⁻ᵀ τ_η`, the body moment (roll, pitch, yaw) asked of the surfaces, N·m.
    pub moment_body_nm: Vector3<f64>,
    /// Aileron, rad.
    pub aileron_rad: f64,
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Rudder, rad.
    pub rudder_rad: f64,
    /// Flags.
    pub status: AttitudeStatus,
}

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// `Γ̄` of eq. (15) in tracking form: `−k_s1 tanh(η − η_d) − k_s2 tanh(η̇)` per axis, the
/// errors wrapped to (−π, π].
#[inline]
pub fn saturated_law(
    gains: &AttitudeGains,
    eta: &Vector3<f64>,
    eta_dot: &Vector3<f64>,
    eta_d: &Vector3<f64>,
) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        -gains.ks1[i] * libm::tanh(wrap_pi(eta[i] - eta_d[i]))
            - gains.ks2[i] * libm::tanh(eta_dot[i])
    })
}

/// The Lyapunov function (12) of the tracking error, `Σ ½ η̇ᵢ² + k_s1,ᵢ ln cosh(eᵢ)`.
pub fn lyapunov(
    gains: &AttitudeGains,
    eta: &Vector3<f64>,
    eta_dot: &Vector3<f64>,
    eta_d: &Vector3<f64>,
) -> f64 {
    (0..3)
        .map(|i| {
            let e = wrap_pi(eta[i] - eta_d[i]);
            // ln cosh e = |e| + ln(1 + e^{−2|e|}) − ln 2, stable for large |e|.
            let lc = e.abs() + libm::log1p(libm::exp(-2.0 * e.abs())) - std::f64::consts::LN_2;
            0.5 * eta_dot[i] * eta_dot[i] + gains.ks1[i] * lc
        })
        .sum()
}

/// Evaluates the full law: eq. (15), the feedback linearisation, the body moment and the
/// allocation to the surfaces.
///
/// ```
/// use braver_control::attitude::{attitude_law, AttitudeGains, Surfaces};
/// use nalgebra::{Matrix3, Vector3};
/// let inertia = Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.05));
/// let surfaces = Surfaces { moment_per_rad: Vector3::new(0.5, -0.4, -0.1), travel_rad: Vector3::repeat(0.35) };
/// // Banked right 30°, level wanted: the ailerons roll left (negative), within travel.
/// let eta = Vector3::new(0.0, 0.0, 30f64.to_radians());
/// let out = attitude_law(&AttitudeGains::default(), &eta, &Vector3::zeros(), &Vector3::zeros(), &inertia, &surfaces);
/// assert!(out.aileron_rad < 0.0 && out.aileron_rad >= -0.35);
/// ```
pub fn attitude_law(
    gains: &AttitudeGains,
    eta: &Vector3<f64>,
    eta_dot: &Vector3<f64>,
    eta_d: &Vector3<f64>,
    inertia_body: &Matrix3<f64>,
    surfaces: &Surfaces,
) -> AttitudeOutput {
    let mut status = AttitudeStatus::default();
    let neutral = |status: AttitudeStatus| AttitudeOutput {
        eta_ddot_cmd: Vector3::zeros(),
        tau_eta: Vector3::zeros(),
        moment_body_nm: Vector3::zeros(),
        aileron_rad: 0.0,
        elevator_rad: 0.0,
        rudder_rad: 0.0,
        status,
    };
    let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
    if !(finite(eta)
        && finite(eta_dot)
        && finite(eta_d)
        && inertia_body.iter().all(|x| x.is_finite())
        && finite(&surfaces.moment_per_rad)
        && finite(&surfaces.travel_rad)
        && finite(&gains.ks1)
        && finite(&gains.ks2))
    {
        status.nonfinite_input = true;
        return neutral(status);
    }
    if libm::cos(eta[1]).abs() < 1e-6 {
        status.singular_attitude = true;
        return neutral(status);
    }
    let gbar = saturated_law(gains, eta, eta_dot, eta_d);
    // Γ = X⁻ᵀ (M Γ̄ + C η̇). With Ω = X η̇ the Euler–Lagrange form (9) is the Newton–Euler
    // form premultiplied by Xᵀ: M η̈ + C η̇ = Xᵀ (I Ω̇ + Ω × I Ω), Ω̇ = X η̈ + Ẋ η̇. Hence,
    // exactly and without inverting X or forming M and C,
    //   Γ = I (X Γ̄ + Ẋ η̇) + Ω × I Ω,   τ_η = Xᵀ Γ.
    // (A unit test checks this against M(η) and C(η, η̇) of braver_dynamics::frames.)
    let x = euler_rates_to_body(eta);
    let x_dot = euler_rates_to_body_dot(eta, eta_dot);
    let omega = x * eta_dot;
    let moment = inertia_body * (x * gbar + x_dot * eta_dot) + omega.cross(&(inertia_body * omega));
    if !finite(&moment) {
        status.nonfinite_input = true;
        return neutral(status);
    }
    let tau = x.transpose() * moment;
    let mut delta = [0.0; 3];
    for (i, d) in delta.iter_mut().enumerate() {
        let e = surfaces.moment_per_rad[i];
        let travel = surfaces.travel_rad[i].abs();
        if e.abs() < 1e-9 {
            status.no_authority[i] = true;
            continue;
        }
        let raw = moment[i] / e;
        *d = raw.clamp(-travel, travel);
        status.saturated[i] = *d != raw;
    }
    AttitudeOutput {
        eta_ddot_cmd: gbar,
        tau_eta: tau,
        moment_body_nm: moment,
        aileron_rad: delta[0],
        elevator_rad: delta[1],
        rudder_rad: delta[2],
        status,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_dynamics::frames::{coriolis, euler_inertia};

    /// A small deterministic generator (xorshift) for random initial conditions.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, a: f64, b: f64) -> f64 {
            a + (b - a) * self.next()
        }
    }

    #[test]
    fn lyapunov_never_increases_and_the_error_vanishes() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let gains = AttitudeGains {
            ks1: Vector3::new(2.0, 6.0, 8.0),
            ks2: Vector3::new(3.0, 4.0, 5.0),
        };
        for _ in 0..25 {
            let mut eta = Vector3::from_fn(|_, _| rng.range(-2.5, 2.5));
            let mut eta_dot = Vector3::from_fn(|_, _| rng.range(-3.0, 3.0));
            let eta_d = Vector3::from_fn(|_, _| rng.range(-1.0, 1.0));
            let f = |e: &Vector3<f64>, ed: &Vector3<f64>| saturated_law(&gains, e, ed, &eta_d);
            let dt = 1e-3;
            let mut v = lyapunov(&gains, &eta, &eta_dot, &eta_d);
            for _ in 0..20_000 {
                // RK4 on η̈ = Γ̄.
                let (k1x, k1v) = (eta_dot, f(&eta, &eta_dot));
                let (k2x, k2v) = (
                    eta_dot + k1v * (dt / 2.0),
                    f(&(eta + k1x * (dt / 2.0)), &(eta_dot + k1v * (dt / 2.0))),
                );
                let (k3x, k3v) = (
                    eta_dot + k2v * (dt / 2.0),
                    f(&(eta + k2x * (dt / 2.0)), &(eta_dot + k2v * (dt / 2.0))),
                );
                let (k4x, k4v) = (
                    eta_dot + k3v * dt,
                    f(&(eta + k3x * dt), &(eta_dot + k3v * dt)),
                );
                eta += (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (dt / 6.0);
                eta_dot += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
                let v_new = lyapunov(&gains, &eta, &eta_dot, &eta_d);
                assert!(v_new <= v + 1e-12, "V rose from {v} to {v_new}");
                v = v_new;
            }
            let err = Vector3::from_fn(|i, _| wrap_pi(eta[i] - eta_d[i]));
            assert!(
                err.norm() < 1e-6 && eta_dot.norm() < 1e-6,
                "{err} {eta_dot}"
            );
        }
    }

    #[test]
    fn feedback_linearisation_yields_the_commanded_acceleration() {
        // Plug the body moment into M η̈ + C η̇ = Xᵀ Γ: η̈ must equal Γ̄.
        let inertia = Matrix3::new(0.021, 0.0, -0.001, 0.0, 0.028, 0.0, -0.001, 0.0, 0.046);
        let surfaces = Surfaces {
            moment_per_rad: Vector3::new(1e3, -1e3, -1e3),
            travel_rad: Vector3::repeat(10.0),
        };
        let eta = Vector3::new(0.4, 0.3, -0.6);
        let eta_dot = Vector3::new(0.2, -0.5, 1.1);
        let eta_d = Vector3::new(0.0, 0.1, 0.2);
        let out = attitude_law(
            &AttitudeGains::default(),
            &eta,
            &eta_dot,
            &eta_d,
            &inertia,
            &surfaces,
        );
        let x = euler_rates_to_body(&eta);
        let m = euler_inertia(&inertia, &eta);
        let c = coriolis(&inertia, &eta, &eta_dot);
        let eta_ddot = m
            .lu()
            .solve(&(x.transpose() * out.moment_body_nm - c * eta_dot))
            .unwrap();
        assert!((eta_ddot - out.eta_ddot_cmd).norm() < 1e-12);
        assert!((out.tau_eta - (m * out.eta_ddot_cmd + c * eta_dot)).norm() < 1e-12);
        // And the allocation reproduces the moment (no clamping here).
        let d = Vector3::new(out.aileron_rad, out.elevator_rad, out.rudder_rad);
        assert!((d.component_mul(&surfaces.moment_per_rad) - out.moment_body_nm).norm() < 1e-12);
    }

    #[test]
    fn surfaces_stay_within_travel_and_bad_input_is_neutral() {
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.05));
        let weak = Surfaces {
            moment_per_rad: Vector3::new(0.01, -0.01, -0.01),
            travel_rad: Vector3::new(0.3, 0.25, 0.4),
        };
        let out = attitude_law(
            &AttitudeGains::default(),
            &Vector3::new(1.0, 0.5, 1.0),
            &Vector3::new(2.0, 2.0, 2.0),
            &Vector3::zeros(),
            &inertia,
            &weak,
        );
        assert_eq!(out.status.saturated, [true, true, true]);
        assert!(
            out.aileron_rad.abs() <= 0.3
                && out.elevator_rad.abs() <= 0.25
                && out.rudder_rad.abs() <= 0.4
        );
        let nan = attitude_law(
            &AttitudeGains::default(),
            &Vector3::new(f64::NAN, 0.0, 0.0),
            &Vector3::zeros(),
            &Vector3::zeros(),
            &inertia,
            &weak,
        );
        assert!(nan.status.nonfinite_input && nan.aileron_rad == 0.0 && nan.elevator_rad == 0.0);
        let vertical = attitude_law(
            &AttitudeGains::default(),
            &Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0),
            &Vector3::zeros(),
            &Vector3::zeros(),
            &inertia,
            &weak,
        );
        assert!(vertical.status.singular_attitude && vertical.rudder_rad == 0.0);
        let no_air = Surfaces {
            moment_per_rad: Vector3::zeros(),
            travel_rad: Vector3::repeat(0.3),
        };
        let out = attitude_law(
            &AttitudeGains::default(),
            &Vector3::new(0.0, 0.2, 0.2),
            &Vector3::zeros(),
            &Vector3::zeros(),
            &inertia,
            &no_air,
        );
        assert_eq!(out.status.no_authority, [true, true, true]);
        assert!(out.elevator_rad == 0.0);
    }

    #[test]
    fn heading_error_is_wrapped() {
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        let g = AttitudeGains::default();
        // 350° vs 10°: the short way is +20°, so yaw acceleration is positive.
        let out = saturated_law(
            &g,
            &Vector3::new(350f64.to_radians(), 0.0, 0.0),
            &Vector3::zeros(),
            &Vector3::new(10f64.to_radians(), 0.0, 0.0),
        );
        assert!(out[0] > 0.0);
    }
}
