//! The fuselage's moments: in pitch by Multhopp's strip method, in yaw by Munk's
//! slender-body theory.
//!
//! - **Pitch** (Multhopp, "Aerodynamics of the fuselage", NACA TM 1036, 1942; as Perkins & Hage,
//!   *Airplane Performance, Stability and Control* eq. 5-33, and Raymer §16.3): each strip of
//!   the body of width w_f feels Munk's couple at the local flow angle, not the airplane's α:
//!   ΔC_mα = (π / 2Sc) ∫ w_f² (dβ/dα) dx. Ahead of the wing the wing's upwash raises the flow
//!   angle, dβ/dα = 1 + dε_u/dα (here from the Biot–Savart field of the wing's horseshoe vortex,
//!   bound at the quarter chord with the elliptic loading's span πb/4, which is what Multhopp's
//!   chart plots); over the wing the body carries no moment of its own; behind it the downwash
//!   lowers it, dβ/dα = (x / l_h)(1 − dε/dα) from the trailing edge (x = 0) to the tail
//!   (x = l_h). The plain Munk moment of the whole body, 2 (k₂ − k₁) 𝒱 / (S c), overstated it
//!   about threefold: it is the body alone, with neither the wing's upwash nor its downwash.
//! - **Yaw** (Munk 1924, NACA Report 184): in potential flow a body of volume 𝒱 in sideslip
//!   feels the destabilising couple 2 q̄ 𝒱 (k₂ − k₁) β, with Lamb's apparent-mass factors k₁,
//!   k₂ of the prolate spheroid of the same fineness ratio (Lamb, *Hydrodynamics* §373): no
//!   wing field turns the flow there. ΔC_nβ = −2 (k₂ − k₁) 𝒱 / (S b).
//!
//! The body is the ellipsoid of the file's length, width and depth, its nose the file's
//! distance ahead of the C.G.

use crate::airframe::Airframe;
use std::f64::consts::PI;

/// Strips of each part of the body in Multhopp's sum (its integrand is smooth: the sum has
/// converged to 1e-6 of itself).
const STRIPS: usize = 2000;

/// Lamb's apparent-mass factors (k₁ axial, k₂ transverse) of a prolate spheroid of fineness
/// ratio `fineness` = length / diameter ≥ 1 (Lamb, Hydrodynamics §373).
pub fn lamb_apparent_mass_factors(fineness: f64) -> (f64, f64) {
    if fineness <= 1.0 + 1e-9 {
        return (0.5, 0.5); // the sphere
    }
    let e = (1.0 - 1.0 / (fineness * fineness)).sqrt();
    let ln = libm::log((1.0 + e) / (1.0 - e));
    let one_e2 = 1.0 - e * e;
    let e3 = e * e * e;
    let alpha0 = 2.0 * one_e2 / e3 * (0.5 * ln - e);
    let beta0 = 1.0 / (e * e) - one_e2 / (2.0 * e3) * ln;
    (alpha0 / (2.0 - alpha0), beta0 / (2.0 - beta0))
}

/// The fuselage's share of C_nβ by Munk's moment, −2 (k₂ − k₁) 𝒱 / (S b), 1/rad.
pub fn munk_yaw_beta(a: &Airframe) -> f64 {
    let f = &a.fuselage;
    let volume = PI / 6.0 * f.length_m * f.width_m * f.depth_m;
    let diameter = (f.width_m * f.depth_m).sqrt();
    let (k1, k2) = lamb_apparent_mass_factors((f.length_m / diameter).max(1.0));
    -2.0 * (k2 - k1) * volume / (a.wing.area_m2 * a.wing.span_m)
}

/// The plain Munk moment of the whole body in pitch, 2 (k₂ − k₁) 𝒱 / (S c), 1/rad (what the
/// model used before Multhopp's method; kept for comparison).
pub fn munk_pitch_alpha(a: &Airframe) -> f64 {
    -munk_yaw_beta(a) * a.wing.span_m / a.wing.chord_m
}

/// Upwash gradient dε_u/dα on the body's axis `ahead_m` ahead of the wing's bound vortex: the
/// horseshoe of span s' = πb/4 and circulation Γ = V S a_w / (2 s') per radian (its lift
/// ρ V Γ s' is the wing's), the bound vortex's upwash less the trailing pair's downwash.
fn upwash_gradient(a: &Airframe, wing_lift_slope_per_rad: f64, ahead_m: f64) -> f64 {
    let span = PI * a.wing.span_m / 4.0;
    let gamma_per_v = a.wing.area_m2 * wing_lift_slope_per_rad / (2.0 * span);
    let s = 0.5 * span;
    let x = ahead_m;
    let r = (x * x + s * s).sqrt();
    gamma_per_v / (4.0 * PI) * (2.0 * s / (x * r) - 2.0 * (1.0 - x / r) / s)
}

/// The fuselage's share of C_mα by Multhopp's method, 1/rad, for the wing's lift slope and
/// the downwash gradient at the tail.
pub fn multhopp_pitch_alpha(
    a: &Airframe,
    wing_lift_slope_per_rad: f64,
    downwash_gradient: f64,
) -> f64 {
    let f = &a.fuselage;
    let c = a.wing.chord_m;
    let half = 0.5 * f.length_m;
    // The ellipsoid's width at x behind the nose.
    let width_sq = |x: f64| {
        let t = x / half - 1.0;
        f.width_m * f.width_m * (1.0 - t * t).max(0.0)
    };
    let leading_edge = f.nose_ahead_of_cg_m - a.mass.cg_chord_fraction * c;
    let trailing_edge = leading_edge + c;
    let quarter_chord = leading_edge + a.wing.aerodynamic_centre_chord_fraction * c;
    let tail = f.nose_ahead_of_cg_m + a.horizontal_tail.arm_m;
    let midpoints = |from: f64, to: f64, g: &dyn Fn(f64) -> f64| {
        if to <= from {
            return 0.0;
        }
        let h = (to - from) / STRIPS as f64;
        (0..STRIPS)
            .map(|i| g(from + (i as f64 + 0.5) * h))
            .sum::<f64>()
            * h
    };
    let ahead = midpoints(0.0, leading_edge.min(f.length_m), &|x| {
        width_sq(x) * (1.0 + upwash_gradient(a, wing_lift_slope_per_rad, quarter_chord - x))
    });
    let l_h = tail - trailing_edge;
    let behind = midpoints(trailing_edge.max(0.0), f.length_m, &|x| {
        width_sq(x) * ((x - trailing_edge) / l_h).min(1.0) * (1.0 - downwash_gradient)
    });
    PI / 2.0 * (ahead + behind) / (a.wing.area_m2 * c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::AeroDerivatives;
    use crate::airframe::Airframe;

    #[test]
    fn lamb_factors_match_his_table() {
        // Lamb, Hydrodynamics §373: his table's fineness ratios and three decimals (1.5e-3
        // covers the rounding of both columns).
        assert_eq!(lamb_apparent_mass_factors(1.0), (0.5, 0.5));
        for &(fineness, k1, k2) in &[
            (2.99, 0.122, 0.803),
            (3.99, 0.082, 0.860),
            (4.99, 0.059, 0.895),
            (6.01, 0.045, 0.918),
            (6.97, 0.036, 0.933),
            (8.01, 0.029, 0.945),
            (9.97, 0.021, 0.960),
        ] {
            let (a, b) = lamb_apparent_mass_factors(fineness);
            assert!(
                (a - k1).abs() < 1.5e-3 && (b - k2).abs() < 1.5e-3,
                "{fineness}: {a} {b}"
            );
        }
    }

    #[test]
    fn the_fuselage_destabilises_by_multhopps_moment_in_pitch_and_munks_in_yaw() {
        // 0.90 × 0.07 × 0.08 m ellipsoid: 𝒱 = 2.64e-3 m³, fineness 12.0, k₂ − k₁ = 0.955; the
        // plain Munk moment 2 (k₂ − k₁) 𝒱 / (S c) = +0.0791 /rad in pitch (what the model used
        // before), −0.0132 /rad in yaw. Multhopp's strips with the wing's upwash ahead and its
        // downwash behind: +0.0235 /rad (a separate midpoint sum of the same integral in
        // Python, 20 000 strips, gave 0.02354).
        let af = Airframe::default();
        let d = AeroDerivatives::from_airframe(&af);
        assert!((munk_pitch_alpha(&af) - 0.0791).abs() < 5e-4);
        assert!(
            (d.c_pitch_alpha_fuselage - 0.02354).abs() < 1e-4,
            "{}",
            d.c_pitch_alpha_fuselage
        );
        assert!(
            (d.c_yaw_beta_fuselage + 0.0132).abs() < 2e-4,
            "{}",
            d.c_yaw_beta_fuselage
        );
        // Without the fuselage's share the margin is larger by ΔC_mα / C_Lα (0.005; it was
        // 0.017 with the plain Munk moment).
        let margin_without = -(d.c_pitch_alpha - d.c_pitch_alpha_fuselage) / d.c_lift_alpha;
        let shift = margin_without - d.static_margin;
        assert!((shift - d.c_pitch_alpha_fuselage / d.c_lift_alpha).abs() < 1e-15);
        assert!((shift - 0.0050).abs() < 1e-4, "margin shift {shift}");
    }

    #[test]
    fn the_upwash_ahead_of_the_wing_is_the_bound_vortexs_near_it() {
        // Close to the bound vortex the trailing pair is far: the upwash tends to the 2-D
        // vortex's Γ / (2π x V); far ahead it falls as 1/x² (the horseshoe's dipole).
        let af = Airframe::default();
        let a_w = 4.0;
        let span = PI * af.wing.span_m / 4.0;
        let gamma = af.wing.area_m2 * a_w / (2.0 * span);
        let x = 1e-3;
        let near = upwash_gradient(&af, a_w, x) / (gamma / (2.0 * PI * x));
        assert!((near - 1.0).abs() < 2e-3, "{near}");
        let ratio = upwash_gradient(&af, a_w, 40.0) / upwash_gradient(&af, a_w, 80.0);
        assert!((ratio - 4.0).abs() < 0.01, "{ratio}");
    }
}
