//! Reference frames and attitude kinematics of the paper (Section III-A, eqs. (2)–(9)).
//!
//! Conventions (docs/model.md, "Frames and conventions"): inertial frame NED, body frame FRD, Euler angles
//! η = (ψ, θ, φ) = (yaw, pitch, roll) in the yaw–pitch–roll order, so that
//! `R(η) = Rz(ψ)·Ry(θ)·Rx(φ)` maps body vectors to NED and `Ṙ = R Ω̂`.
//! The body rates Ω = (p, q, r) relate to the Euler rates by `Ω = X(η) η̇`; the rotational
//! kinetic energy is `½ η̇ᵀ M(η) η̇` with `M(η) = X(η)ᵀ I X(η)`, and the Coriolis matrix
//! `C(η, η̇)` of eq. (8) is given in closed form (no finite differences).

use nalgebra::{Matrix3, Vector3};

/// Euler angles η = (ψ, θ, φ) in radians, in the paper's order: yaw, pitch, roll.
pub type Euler = Vector3<f64>;

/// The skew-symmetric matrix `v̂` with `v̂ a = v × a`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `R(η)`: the rotation from the body frame to NED.
pub fn r_body_to_ned(eta: &Euler) -> Matrix3<f64> {
    let (spsi, cpsi) = libm::sincos(eta[0]);
    let (sth, cth) = libm::sincos(eta[1]);
    let (sphi, cphi) = libm::sincos(eta[2]);
    Matrix3::new(
        cth * cpsi,
        sphi * sth * cpsi - cphi * spsi,
        cphi * sth * cpsi + sphi * spsi,
        cth * spsi,
        sphi * sth * spsi + cphi * cpsi,
        cphi * sth * spsi - sphi * cpsi,
        -sth,
        sphi * cth,
        cphi * cth,
    )
}

/// Euler angles (ψ, θ, φ) of a body-to-NED rotation matrix (the inverse of [`r_body_to_ned`]).
///
/// At θ = ±90° the yaw and roll are not separable; the roll is then reported as zero.
pub fn euler_from_r(r: &Matrix3<f64>) -> Euler {
    let sth = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let theta = libm::asin(sth);
    if sth.abs() > 1.0 - 1e-12 {
        // Gimbal lock: only ψ ∓ φ is defined; put it all in ψ.
        let psi = libm::atan2(-r[(0, 1)], r[(1, 1)]);
        return Vector3::new(psi, theta, 0.0);
    }
    let psi = libm::atan2(r[(1, 0)], r[(0, 0)]);
    let phi = libm::atan2(r[(2, 1)], r[(2, 2)]);
    Vector3::new(psi, theta, phi)
}

/// `B(α, β)`: the rotation from the body frame to the wind frame (Stevens & Lewis form).
///
/// It maps the relative air velocity `(u_r, v_r, w_r)` to `(V, 0, 0)`.
pub fn body_to_wind(alpha: f64, beta: f64) -> Matrix3<f64> {
    let (sa, ca) = libm::sincos(alpha);
    let (sb, cb) = libm::sincos(beta);
    Matrix3::new(ca * cb, sb, sa * cb, -ca * sb, cb, -sa * sb, -sa, 0.0, ca)
}

/// Airspeed, angle of attack and sideslip of a relative air velocity in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// True airspeed V = |ν_r| in m/s.
    pub airspeed_mps: f64,
    /// Angle of attack α = atan2(w_r, u_r), rad.
    pub alpha_rad: f64,
    /// Sideslip β = asin(v_r / V), rad.
    pub beta_rad: f64,
}

impl AirData {
    /// Air data at (near) zero airspeed: α and β are defined as zero.
    pub fn at_rest(airspeed_mps: f64) -> Self {
        Self {
            airspeed_mps,
            alpha_rad: 0.0,
            beta_rad: 0.0,
        }
    }

    /// Air data of the relative air velocity `v_rel_body` (body velocity minus wind, in body axes).
    ///
    /// At zero airspeed α and β are defined as zero.
    pub fn from_relative_velocity(v_rel_body: &Vector3<f64>) -> Self {
        let airspeed_mps = v_rel_body.norm();
        if airspeed_mps < 1e-9 {
            return Self {
                airspeed_mps,
                alpha_rad: 0.0,
                beta_rad: 0.0,
            };
        }
        Self {
            airspeed_mps,
            alpha_rad: libm::atan2(v_rel_body.z, v_rel_body.x),
            beta_rad: libm::asin((v_rel_body.y / airspeed_mps).clamp(-1.0, 1.0)),
        }
    }
}

/// atan2(y, x) in (−π, π], within 2 ulp of the standard library's, without a library call.
///
/// The model evaluates α and β four times per RK4 step, and the C library's correctly rounded
/// atan2 was a quarter of the step's time. This reduces to t = min/max ∈ [0, 1] (one
/// division), then uses the arctangent kernel of fdlibm's s_atan.c (the reduction
/// atan t = atan c + atan((t − c)/(1 + c t)) about c = ½, 1 and its degree-23 odd polynomial).
/// atan2(0, 0) is 0, as the air data define α and β at rest.
///
/// The kernel's constants are from FreeBSD msun s_atan.c, which carries this notice:
/// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved. Developed at SunPro, a Sun
/// Microsystems, Inc. business. Permission to use, copy, modify, and distribute this software
/// is freely granted, provided that this notice is preserved.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return if x.is_sign_negative() {
            PI.copysign(y)
        } else {
            0.0f64.copysign(y)
        };
    }
    let swap = ay > ax;
    let t = if swap { ax / ay } else { ay / ax };
    let mut a = atan_unit(t);
    if swap {
        a = FRAC_PI_2 - a;
    }
    if x.is_sign_negative() {
        a = PI - a;
    }
    a.copysign(y)
}

/// atan x for |x| ≤ 1 (fdlibm's kernel, see [`atan2`]); the model calls it with the ratio
/// w / u, which the processor can divide while the airspeed's square root is still running.
#[inline(always)]
pub fn atan_within_unit(x: f64) -> f64 {
    atan_unit(x.abs()).copysign(x)
}

/// atan t for t ∈ [0, 1] (fdlibm's kernel; see [`atan2`]).
#[inline(always)]
fn atan_unit(t: f64) -> f64 {
    // fdlibm's coefficients, as its bit patterns.
    const AT: [f64; 11] = [
        f64::from_bits(0x3FD5_5555_5555_550D),
        f64::from_bits(0xBFC999999998EBC4),
        f64::from_bits(0x3FC24924920083FF),
        f64::from_bits(0xBFBC71C6FE231671),
        f64::from_bits(0x3FB745CDC54C206E),
        f64::from_bits(0xBFB3B0F2AF749A6D),
        f64::from_bits(0x3FB10D66A0D03D51),
        f64::from_bits(0xBFADDE2D52DEFD9A),
        f64::from_bits(0x3FA97B4B24760DEB),
        f64::from_bits(0xBFA2B4442C6A6C2F),
        f64::from_bits(0x3F90AD3AE322DA11),
    ];
    // fdlibm's two polynomials in w = x⁴, by Estrin's scheme rather than Horner's: the pairs
    // and the powers of w evaluate side by side, which shortens the chain of dependent
    // multiply-adds from six to three (the model waits for α on every stage).
    let poly = |x: f64| {
        let z = x * x;
        let w = z * z;
        let w2 = w * w;
        let w4 = w2 * w2;
        let s1 = z * ((AT[0] + w * AT[2]) + w2 * (AT[4] + w * AT[6]) + w4 * (AT[8] + w * AT[10]));
        let s2 = w * ((AT[1] + w * AT[3]) + w2 * (AT[5] + w * AT[7]) + w4 * AT[9]);
        x * (s1 + s2)
    };
    if t < 0.4375 {
        t - poly(t)
    } else if t < 0.6875 {
        // atan(½) in two parts (hi + lo) keeps the sum within an ulp.
        let x = (2.0 * t - 1.0) / (2.0 + t);
        f64::from_bits(0x3FDD_AC67_0561_BB4F)
            - (poly(x) - f64::from_bits(0x3C7A_2B7F_222F_65E2) - x)
    } else {
        let x = (t - 1.0) / (t + 1.0);
        std::f64::consts::FRAC_PI_4 - (poly(x) - f64::from_bits(0x3C81_A626_3314_5C07) - x)
    }
}

/// `X(η)`: the matrix that maps Euler rates to body rates, `Ω = X(η) η̇`. Singular at θ = ±90°.
pub fn euler_rates_to_body(eta: &Euler) -> Matrix3<f64> {
    let (sth, cth) = libm::sincos(eta[1]);
    let (sphi, cphi) = libm::sincos(eta[2]);
    Matrix3::new(
        -sth,
        0.0,
        1.0,
        cth * sphi,
        cphi,
        0.0,
        cth * cphi,
        -sphi,
        0.0,
    )
}

/// `∂X/∂θ` and `∂X/∂φ` (X does not depend on ψ).
fn x_partials(eta: &Euler) -> (Matrix3<f64>, Matrix3<f64>) {
    let (sth, cth) = libm::sincos(eta[1]);
    let (sphi, cphi) = libm::sincos(eta[2]);
    let dx_dtheta = Matrix3::new(-cth, 0.0, 0.0, -sth * sphi, 0.0, 0.0, -sth * cphi, 0.0, 0.0);
    let dx_dphi = Matrix3::new(
        0.0,
        0.0,
        0.0,
        cth * cphi,
        -sphi,
        0.0,
        -cth * sphi,
        -cphi,
        0.0,
    );
    (dx_dtheta, dx_dphi)
}

/// `Ẋ(η, η̇)`, the time derivative of [`euler_rates_to_body`].
pub fn euler_rates_to_body_dot(eta: &Euler, eta_dot: &Euler) -> Matrix3<f64> {
    let (dx_dtheta, dx_dphi) = x_partials(eta);
    dx_dtheta * eta_dot[1] + dx_dphi * eta_dot[2]
}

/// `M(η) = X(η)ᵀ I X(η)`, the inertia matrix in Euler coordinates (eq. (3)).
pub fn euler_inertia(inertia_body: &Matrix3<f64>, eta: &Euler) -> Matrix3<f64> {
    let x = euler_rates_to_body(eta);
    x.transpose() * inertia_body * x
}

/// The Coriolis matrix `C(η, η̇)` of eq. (8), defined by
/// `C η̇ = Ṁ η̇ − ½ ∂/∂η (η̇ᵀ M(η) η̇)`.
///
/// With Ω = X η̇ the kinetic energy is `½ Ωᵀ I Ω`, so the k-th row of the gradient term is
/// `Ωᵀ I ∂X/∂η_k`, and `Ṁ = Ẋᵀ I X + Xᵀ I Ẋ`; everything is closed form.
pub fn coriolis(inertia_body: &Matrix3<f64>, eta: &Euler, eta_dot: &Euler) -> Matrix3<f64> {
    let x = euler_rates_to_body(eta);
    let (dx_dtheta, dx_dphi) = x_partials(eta);
    let x_dot = dx_dtheta * eta_dot[1] + dx_dphi * eta_dot[2];
    let m_dot = x_dot.transpose() * inertia_body * x + x.transpose() * inertia_body * x_dot;
    let i_omega = inertia_body * (x * eta_dot);
    // Rows of the energy-gradient term: row ψ is zero, rows θ and φ are (I Ω)ᵀ ∂X/∂η_k.
    let row_theta = i_omega.transpose() * dx_dtheta;
    let row_phi = i_omega.transpose() * dx_dphi;
    let mut c = m_dot;
    for j in 0..3 {
        c[(1, j)] -= row_theta[j];
        c[(2, j)] -= row_phi[j];
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn etas() -> Vec<Euler> {
        vec![
            Vector3::new(0.3, -0.4, 0.7),
            Vector3::new(-2.0, 1.2, -2.5),
            Vector3::new(1.0, 0.05, 0.0),
            Vector3::new(3.0, -1.4, 1.9),
        ]
    }

    #[test]
    fn r_is_a_rotation() {
        for eta in etas() {
            let r = r_body_to_ned(&eta);
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn r_matches_the_yaw_pitch_roll_composition() {
        for eta in etas() {
            let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), eta[0]);
            let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), eta[1]);
            let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), eta[2]);
            let composed = (rz * ry * rx).into_inner();
            assert!((composed - r_body_to_ned(&eta)).norm() < 1e-14);
            let back = euler_from_r(&composed);
            assert!((back - eta).norm() < 1e-12, "{back} vs {eta}");
        }
    }

    #[test]
    fn r_dot_is_r_omega_hat() {
        let h = 1e-6;
        for eta in etas() {
            let eta_dot = Vector3::new(0.4, -0.2, 0.9);
            let omega = euler_rates_to_body(&eta) * eta_dot;
            let fd = (r_body_to_ned(&(eta + eta_dot * h)) - r_body_to_ned(&(eta - eta_dot * h)))
                / (2.0 * h);
            let exact = r_body_to_ned(&eta) * skew(&omega);
            assert!((fd - exact).norm() < 1e-8, "{}", (fd - exact).norm());
        }
    }

    #[test]
    fn b_maps_relative_air_velocity_onto_the_wind_axis() {
        for v in [
            Vector3::new(7.0, 0.3, 0.6),
            Vector3::new(12.0, -2.0, -1.5),
            Vector3::new(-3.0, 1.0, 4.0),
        ] {
            let air = AirData::from_relative_velocity(&v);
            let vw = body_to_wind(air.alpha_rad, air.beta_rad) * v;
            assert!((vw - Vector3::new(air.airspeed_mps, 0.0, 0.0)).norm() < 1e-12);
            let b = body_to_wind(air.alpha_rad, air.beta_rad);
            assert!((b * b.transpose() - Matrix3::identity()).norm() < 1e-14);
        }
    }

    #[test]
    fn x_dot_matches_finite_difference() {
        let h = 1e-6;
        for eta in etas() {
            let eta_dot = Vector3::new(0.4, -0.2, 0.9);
            let fd = (euler_rates_to_body(&(eta + eta_dot * h))
                - euler_rates_to_body(&(eta - eta_dot * h)))
                / (2.0 * h);
            assert!((fd - euler_rates_to_body_dot(&eta, &eta_dot)).norm() < 1e-8);
        }
    }

    #[test]
    fn coriolis_is_the_lagrangian_term() {
        // Check C η̇ against a finite-difference evaluation of its definition.
        let inertia = Matrix3::new(0.03, 0.0, -0.002, 0.0, 0.035, 0.0, -0.002, 0.0, 0.06);
        let h = 1e-6;
        for eta in etas() {
            let eta_dot = Vector3::new(0.4, -0.2, 0.9);
            let m_dot = (euler_inertia(&inertia, &(eta + eta_dot * h))
                - euler_inertia(&inertia, &(eta - eta_dot * h)))
                / (2.0 * h);
            let mut grad = Vector3::zeros();
            for k in 0..3 {
                let mut dp = eta;
                let mut dm = eta;
                dp[k] += h;
                dm[k] -= h;
                let ep = eta_dot.dot(&(euler_inertia(&inertia, &dp) * eta_dot));
                let em = eta_dot.dot(&(euler_inertia(&inertia, &dm) * eta_dot));
                grad[k] = (ep - em) / (2.0 * h);
            }
            let expected = m_dot * eta_dot - grad * 0.5;
            let got = coriolis(&inertia, &eta, &eta_dot) * eta_dot;
            assert!((expected - got).norm() < 1e-8, "{expected} vs {got}");
        }
    }

    #[test]
    fn fast_atan2_matches_the_library() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            let scale = libm::pow(10f64, 6.0 * next());
            let (y, x) = (next() * scale, next() * scale);
            let e = (atan2(y, x) - libm::atan2(y, x)).abs();
            worst = worst.max(e / libm::atan2(y, x).abs().max(f64::MIN_POSITIVE));
            assert!(
                e <= 4.5e-16 * libm::atan2(y, x).abs().max(1e-300),
                "atan2({y}, {x}): {e}"
            );
        }
        assert!(worst < 4.5e-16, "{worst}");
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (0.5, 1.0),
            (1e-300, 1.0),
        ] {
            assert_eq!(atan2(y, x), libm::atan2(y, x), "atan2({y}, {x})");
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
        for i in 0..=20_000 {
            let x = -1.0 + i as f64 / 10_000.0;
            assert!(
                (atan_within_unit(x) - libm::atan(x)).abs() <= 2.3e-16,
                "atan({x})"
            );
        }
    }
}
