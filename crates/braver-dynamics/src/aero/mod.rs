//! Aerodynamic coefficients derived from the airframe's geometry (paper Section III-B, F_a and
//! Γ_a; docs/model.md lists every coefficient and its source).
//!
//! Method (all standard build-ups, e.g. Etkin & Reid ch. 3, Nelson ch. 2–3, Raymer ch. 12):
//! - finite-wing lift slope from the aspect ratio (Helmbold's formula), for the wing, the tail
//!   and the fin; the wing's zero-lift angle is calibrated so that the wing gives the paper's
//!   C_L = 0.83 at a wing angle of attack of 5°;
//! - downwash at the tail at its finite distance behind the wing (USAF DATCOM §4.4.1, as in
//!   Roskam Part VI §8.1 and Raymer eq. 16.22): dε/dα = 4.44 [K_A K_λ K_H √cos Λ]^1.19 with
//!   K_A = 1/A − 1/(1 + A^1.7), K_λ = (10 − 3λ)/7, K_H = (1 − |h_H/b|) / (2 l_H/b)^(1/3), l_H the
//!   distance from the wing's to the tail's quarter chord and h_H the tail's height above the
//!   wing's chord plane (unswept, untapered: Λ = 0, λ = 1). The far-wake limit 2 a_w/(π A) = 0.46
//!   overstated it; at the Braver's l_H/b ≈ 0.5 this gives 0.34;
//! - pitch stability by tail-volume build-up: C_mα = a_w (h − h_ac) − η_h V_h a_h (1 − dε/dα),
//!   C_mq = −2 η_h V_h a_h l_h / c, C_Lq = 2 η_h V_h a_h;
//! - the lag of the downwash at the tail (Etkin & Reid §5.9, Nelson §3.6): the tail sees the
//!   downwash the wing shed l_h / V earlier, ε(t) = dε/dα α(t − l_h/V), which to first order
//!   adds C_Lα̇ = 2 η_h V_h a_h dε/dα and C_mα̇ = −2 η_h V_h a_h dε/dα l_h / c = C_mq dε/dα,
//!   both per α̇ c / 2V (the model's `loads.rs` solves for α̇ in closed form, no loop);
//! - the fin for C_Yβ = −(1 + dσ/dβ) η_v (S_v/S) a_v, C_nβ = −C_Yβ l_v / b, with DATCOM's
//!   sidewash of the wing–body (DATCOM §5.4.1.1),
//!   (1 + dσ/dβ) η_v = 0.724 + 3.06 (S_v/S)/(1 + cos Λ) + 0.4 z_w/d + 0.009 A; the rate terms from the fin's local sideslip
//!   β + 2 z_v/b · p̂ − 2 l_v/b · r̂ at η_v; its lift slope from Helmbold at the effective aspect
//!   ratio, the geometric one times the end-plate factor of the horizontal tail at its root (an
//!   airframe input, DATCOM §5.3.1.1);
//! - the fuselage (`fuselage.rs`): Multhopp's strip method in pitch, Munk's moment in yaw;
//! - the wing's lateral derivatives by lifting line (`lifting_line.rs`, Glauert's series at
//!   Multhopp's stations): C_lp, the dihedral panels' C_lβ, C_lr ∝ C_L, C_np ∝ C_L and the
//!   induced C_nr ∝ C_L², computed once per airframe; plus DATCOM's wing–body C_lβ of a high or
//!   low wing, 1.2 √A (z_w/b)(2D/b) (DATCOM §5.2.2.1), the fin's shares, and the wing's
//!   profile-drag yaw damping −C_D0/4 (strip theory);
//! - thin-airfoil flap effectiveness τ = 1 − (θ_f − sin θ_f)/π, cos θ_f = 2 c_f/c − 1, times the
//!   file's viscous correction, for the elevator, rudder and ailerons;
//! - drag C_D0 + C_L² / (π e AR) with Raymer's e = 1.78 (1 − 0.045 AR^0.68) − 0.64;
//! - stall: the attached lift blends into flat-plate lift 2 sin α cos α (and flat-plate drag
//!   2 sin² α), the usual small-UAV model (Beard & McLain), but over a finite window with a
//!   quintic smoothstep instead of their sigmoid: the sigmoid leaks far below the stall (its
//!   attached fraction was 0.994 at the 7 m/s trim and 0.94 at 6 m/s), while the smoothstep
//!   leaves the attached flow exactly unaffected until the window opens. The window's start is
//!   placed so that the blended curve's maximum falls at the file's stall angle; C_L,max and
//!   α_stall are then read off the blended curve itself (no linear extrapolation).
//!
//! Rates are non-dimensional: p̂ = p b / 2V, q̂ = q c / 2V, r̂ = r b / 2V. The control surfaces
//! act through forces at arms, as the paper's Γ_act; their equivalent coefficients are reported
//! for inspection.

use crate::airframe::Airframe;
use serde::Serialize;
use std::f64::consts::PI;

mod coefficients;
pub mod fuselage;
pub mod lifting_line;

use lifting_line::LiftingLine;

pub use coefficients::{AeroInput, Coefficients};
pub use fuselage::lamb_apparent_mass_factors;

/// Every derived aerodynamic quantity, by name (non-dimensional unless the name has a unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AeroDerivatives {
    /// Wing finite lift slope a_w, 1/rad.
    pub wing_lift_slope_per_rad: f64,
    /// Wing zero-lift angle of attack (wing axes), rad.
    pub wing_zero_lift_alpha_rad: f64,
    /// Horizontal-tail lift slope a_h, 1/rad.
    pub tail_lift_slope_per_rad: f64,
    /// Fin lift slope a_v, 1/rad.
    pub fin_lift_slope_per_rad: f64,
    /// The fuselage's share of C_mα (Multhopp's method, destabilising), 1/rad.
    pub c_pitch_alpha_fuselage: f64,
    /// The fuselage's share of C_nβ (Munk moment, destabilising), 1/rad.
    pub c_yaw_beta_fuselage: f64,
    /// Downwash gradient dε/dα.
    pub downwash_gradient: f64,
    /// Horizontal tail volume V_h = S_h l_h / (S c).
    pub tail_volume: f64,
    /// Vertical tail volume V_v = S_v l_v / (S b).
    pub fin_volume: f64,
    /// Oswald efficiency e.
    pub oswald_efficiency: f64,
    /// Static margin (h_n − h), fraction of the chord.
    pub static_margin: f64,
    /// C.G. the derivatives are taken about (the airframe's input), fraction of the chord
    /// behind the leading edge.
    pub cg_chord_fraction: f64,
    /// Neutral point h_n = h − C_mα / C_Lα, fraction of the chord behind the leading edge.
    pub neutral_point_chord_fraction: f64,
    /// Lift coefficient at α = 0 (body).
    pub c_lift_0: f64,
    /// Lift-curve slope of the airplane, 1/rad.
    pub c_lift_alpha: f64,
    /// Lift due to pitch rate, per q̂.
    pub c_lift_q: f64,
    /// Lift due to elevator, 1/rad.
    pub c_lift_delta_e: f64,
    /// Lift due to the rate of change of the angle of attack (downwash lag), per α̇ c / 2V.
    pub c_lift_alpha_dot: f64,
    /// Body angle of attack at the stall: the maximum of the blended static lift curve, rad.
    pub alpha_stall_rad: f64,
    /// Maximum static lift coefficient of the blended curve (q̂ = 0, no elevator).
    pub c_lift_max: f64,
    /// Body angle of attack where the stall blend starts (attached fraction exactly 1 below),
    /// rad; the negative stall mirrors it at −α.
    pub stall_blend_start_rad: f64,
    /// Width of the blend from attached to flat-plate flow, rad.
    pub stall_blend_width_rad: f64,
    /// Its reciprocal (the step multiplies rather than divides), 1/rad.
    pub stall_blend_inv_width_per_rad: f64,
    /// Zero-lift drag coefficient.
    pub c_drag_0: f64,
    /// Induced-drag factor k in C_D = C_D0 + k C_L².
    pub c_drag_k: f64,
    /// Pitching moment at α = 0.
    pub c_pitch_0: f64,
    /// Pitch stiffness, 1/rad.
    pub c_pitch_alpha: f64,
    /// Pitch damping, per q̂.
    pub c_pitch_q: f64,
    /// Pitching moment due to α̇ (downwash lag), per α̇ c / 2V.
    pub c_pitch_alpha_dot: f64,
    /// Elevator power, 1/rad (equivalent of the force–arm model).
    pub c_pitch_delta_e: f64,
    /// Side force due to sideslip, 1/rad.
    pub c_side_beta: f64,
    /// Side force due to roll rate, per p̂.
    pub c_side_p: f64,
    /// Side force due to yaw rate, per r̂.
    pub c_side_r: f64,
    /// Side force due to rudder, 1/rad.
    pub c_side_delta_r: f64,
    /// Dihedral effect, 1/rad: the wing's, the wing–body term's and the fin's.
    pub c_roll_beta: f64,
    /// The wing's dihedral effect (lifting line over the panels with dihedral), 1/rad.
    pub c_roll_beta_wing: f64,
    /// The wing–body term of a high or low wing (DATCOM), 1/rad.
    pub c_roll_beta_wing_body: f64,
    /// Roll damping (the wing by lifting line, and the fin), per p̂.
    pub c_roll_p: f64,
    /// Fin part of roll due to yaw rate, per r̂ (the wing adds `c_roll_r_per_c_lift` C_L).
    pub c_roll_r_fin: f64,
    /// The wing's roll due to yaw rate per unit lift coefficient (lifting line), C_lr / C_L.
    pub c_roll_r_per_c_lift: f64,
    /// Aileron power, 1/rad (equivalent of the force–arm model).
    pub c_roll_delta_a: f64,
    /// Weathercock stability, 1/rad.
    pub c_yaw_beta: f64,
    /// Fin part of yaw due to roll rate, per p̂ (the wing adds `c_yaw_p_per_c_lift` C_L).
    pub c_yaw_p_fin: f64,
    /// The wing's yaw due to roll rate per unit lift coefficient (lifting line), C_np / C_L.
    pub c_yaw_p_per_c_lift: f64,
    /// Yaw damping at zero lift (the fin and the wing's profile drag), per r̂; the wing's
    /// induced drag adds `c_yaw_r_per_c_lift_squared` C_L².
    pub c_yaw_r: f64,
    /// The wing's induced yaw damping per squared lift coefficient (lifting line), C_nr / C_L².
    pub c_yaw_r_per_c_lift_squared: f64,
    /// Sidewash and dynamic-pressure factor of the fin in sideslip, (1 + dσ/dβ) η_v (DATCOM).
    pub fin_sidewash_efficiency: f64,
    /// Rudder power, 1/rad (equivalent of the force–arm model).
    pub c_yaw_delta_r: f64,
    /// Elevator flap effectiveness τ_e.
    pub tau_elevator: f64,
    /// Rudder flap effectiveness τ_r.
    pub tau_rudder: f64,
    /// Aileron flap effectiveness τ_a.
    pub tau_aileron: f64,
    /// Elevator force per radian per unit dynamic pressure, N/(Pa·rad) = m²/rad.
    pub elevator_force_m2_per_rad: f64,
    /// Rudder force per radian per unit dynamic pressure, m²/rad.
    pub rudder_force_m2_per_rad: f64,
    /// One aileron's force per radian per unit dynamic pressure, m²/rad.
    pub aileron_force_m2_per_rad: f64,
    /// Aileron arm a (spanwise centroid of one aileron), m.
    pub aileron_arm_m: f64,
}

/// Finite-wing lift slope from the section slope and aspect ratio (Helmbold, unswept).
pub fn helmbold_lift_slope(section_slope_per_rad: f64, aspect_ratio: f64) -> f64 {
    let k = section_slope_per_rad / (2.0 * PI);
    2.0 * PI * aspect_ratio / (2.0 + (aspect_ratio * aspect_ratio / (k * k) + 4.0).sqrt())
}

/// Thin-airfoil flap effectiveness dα₀/dδ for a flap of chord ratio `e` = c_f / c.
pub fn flap_effectiveness(chord_ratio: f64) -> f64 {
    let e = chord_ratio.clamp(0.0, 1.0);
    let theta_f = libm::acos(2.0 * e - 1.0);
    1.0 - (theta_f - libm::sin(theta_f)) / PI
}

impl AeroDerivatives {
    /// Derives every coefficient from the airframe geometry.
    pub fn from_airframe(a: &Airframe) -> Self {
        let s = a.wing.area_m2;
        let b = a.wing.span_m;
        let c = a.wing.chord_m;
        let ar = a.aspect_ratio();
        let deg = PI / 180.0;

        let a_w = helmbold_lift_slope(a.wing.section_lift_slope_per_rad, ar);
        let alpha0_w =
            a.wing.calibration_alpha_deg * deg - a.wing.calibration_lift_coefficient / a_w;
        let i_w = a.wing.incidence_deg * deg;

        let ht = &a.horizontal_tail;
        let s_h = ht.chord_m * ht.span_m;
        let ar_h = ht.span_m / ht.chord_m;
        let a_h = helmbold_lift_slope(a.wing.section_lift_slope_per_rad, ar_h);
        // DATCOM downwash at the tail's distance from the wing's quarter chord.
        let h_cg = a.mass.cg_chord_fraction;
        let l_h_wing = ht.arm_m + (h_cg - a.wing.aerodynamic_centre_chord_fraction) * c;
        let k_a = 1.0 / ar - 1.0 / (1.0 + libm::pow(ar, 1.7));
        let k_lambda = 1.0; // untapered
        let k_h = (1.0 - (ht.height_above_wing_m / b).abs()) / libm::cbrt(2.0 * l_h_wing / b);
        let deps = 4.44 * libm::pow(k_a * k_lambda * k_h, 1.19);
        let v_h = s_h * ht.arm_m / (s * c);
        let eta_h = ht.efficiency;
        let i_h = ht.incidence_deg * deg;
        let eps0 = deps * (i_w - alpha0_w);

        let vt = &a.vertical_tail;
        let s_v = vt.chord_m * vt.span_m;
        let ar_v = vt.span_m * vt.span_m / s_v;
        let a_v = helmbold_lift_slope(
            a.wing.section_lift_slope_per_rad,
            ar_v * vt.end_plate_factor,
        );
        let v_v = s_v * vt.arm_m / (s * b);
        let eta_v = vt.efficiency;
        // Sidewash at the fin in sideslip (DATCOM §5.4.1.1, Nelson eq. 2.71, unswept wing):
        // (1 + dσ/dβ) η_v = 0.724 + 3.06 (S_v/S) / (1 + cos Λ) + 0.4 z_w / d + 0.009 A, with z_w
        // the wing root's distance below the body's axis and d the body's depth.
        let fus = &a.fuselage;
        let z_w = -fus.wing_height_above_axis_m;
        let fin_sidewash_efficiency =
            0.724 + 3.06 * (s_v / s) / 2.0 + 0.4 * z_w / fus.depth_m + 0.009 * ar;

        let visc = a.control_surfaces.viscous_correction;
        let tau_e = flap_effectiveness(a.elevator.chord_m / ht.chord_m) * visc;
        let tau_r = flap_effectiveness(a.rudder.chord_m / vt.chord_m) * visc;
        let tau_a = flap_effectiveness(a.ailerons.chord_m / c) * visc;
        let span_e = (a.elevator.span_m / ht.span_m).min(1.0);
        let span_r = (a.rudder.span_m / vt.span_m).min(1.0);

        // Lift.
        let tail_lift = eta_h * (s_h / s) * a_h;
        let c_lift_alpha = a_w + tail_lift * (1.0 - deps);
        let c_lift_0 = a_w * (i_w - alpha0_w) + tail_lift * (i_h - eps0);
        let c_lift_q = 2.0 * eta_h * v_h * a_h;
        let elevator_force = eta_h * s_h * a_h * tau_e * span_e;
        let c_lift_delta_e = elevator_force / s;
        let alpha_stall = a.wing.stall_alpha_deg * deg - i_w;
        let blend_width = a.wing.stall_transition_deg * deg;

        // Pitching moment about the C.G.
        let h = a.mass.cg_chord_fraction;
        let h_ac = a.wing.aerodynamic_centre_chord_fraction;
        let c_pitch_alpha_fuselage = fuselage::multhopp_pitch_alpha(a, a_w, deps);
        let c_pitch_alpha =
            a_w * (h - h_ac) - eta_h * v_h * a_h * (1.0 - deps) + c_pitch_alpha_fuselage;
        let c_pitch_0 = a.wing.pitching_moment_coefficient + a_w * (i_w - alpha0_w) * (h - h_ac)
            - eta_h * v_h * a_h * (i_h - eps0);
        let c_pitch_q = -2.0 * eta_h * v_h * a_h * ht.arm_m / c;
        // The tail's angle of attack lags by dε/dα α̇ l_h / V: the same tail force per unit angle
        // as the pitch-rate term, times dε/dα.
        let c_lift_alpha_dot = c_lift_q * deps;
        let c_pitch_alpha_dot = c_pitch_q * deps;
        let c_pitch_delta_e = -elevator_force * ht.arm_m / (s * c);

        // Lateral-directional: the fin's sideslip sees the sidewash, its rates the dynamic
        // pressure ratio alone.
        let fin = eta_v * (s_v / s) * a_v;
        let c_side_beta = -fin_sidewash_efficiency * (s_v / s) * a_v;
        let c_side_p = -fin * 2.0 * vt.height_m / b;
        let c_side_r = fin * 2.0 * vt.arm_m / b;
        let rudder_force = eta_v * s_v * a_v * tau_r * span_r;
        let c_side_delta_r = rudder_force / s;
        let gamma = a.wing.dihedral_deg * deg;
        let wing = LiftingLine::new(b, s, a.wing.section_lift_slope_per_rad, |_| c)
            .span_loadings(gamma, a.wing.dihedral_start_span_fraction);
        // The high (or low) wing on the body (DATCOM §5.2.2.1, eq. 5.2.2.1-a, per radian):
        // ΔC_lβ = 1.2 √A (z_w / b)(2D / b), D the body's mean diameter at the wing.
        let body_diameter = (fus.width_m * fus.depth_m).sqrt();
        let c_roll_beta_wing_body = 1.2 * ar.sqrt() * (z_w / b) * (2.0 * body_diameter / b);
        let c_roll_beta_wing = wing.c_roll_beta;
        let c_roll_beta = c_roll_beta_wing + c_roll_beta_wing_body + c_side_beta * vt.height_m / b;
        let c_roll_p = wing.c_roll_p + c_side_p * vt.height_m / b;
        let c_roll_r_fin = c_side_r * vt.height_m / b;
        let c_yaw_beta_fuselage = fuselage::munk_yaw_beta(a);
        let c_yaw_beta = -c_side_beta * vt.arm_m / b + c_yaw_beta_fuselage;
        let c_yaw_p_fin = -c_side_p * vt.arm_m / b;
        let c_yaw_r = -c_side_r * vt.arm_m / b - a.drag.zero_lift_coefficient / 4.0;
        let c_yaw_delta_r = -rudder_force * vt.arm_m / (s * b);

        // Ailerons: strips of the wing between the inner and outer stations of each semi-span.
        let half = 0.5 * b;
        let y_in = a.ailerons.inner_span_fraction * half;
        let y_out = a.ailerons.outer_span_fraction * half;
        let aileron_force = c * (y_out - y_in) * a_w * tau_a;
        let aileron_arm = 0.5 * (y_in + y_out);
        let c_roll_delta_a = 2.0 * aileron_force * aileron_arm / (s * b);

        // Drag.
        let e =
            (1.78 * (1.0 - 0.045 * libm::pow(ar, 0.68)) - 0.64).min(a.drag.max_oswald_efficiency);
        let c_drag_k = 1.0 / (PI * e * ar);

        let static_margin = -c_pitch_alpha / c_lift_alpha;

        let mut d = Self {
            wing_lift_slope_per_rad: a_w,
            wing_zero_lift_alpha_rad: alpha0_w,
            tail_lift_slope_per_rad: a_h,
            fin_lift_slope_per_rad: a_v,
            c_pitch_alpha_fuselage,
            c_yaw_beta_fuselage,
            downwash_gradient: deps,
            tail_volume: v_h,
            fin_volume: v_v,
            oswald_efficiency: e,
            static_margin,
            cg_chord_fraction: h_cg,
            neutral_point_chord_fraction: h_cg + static_margin,
            c_lift_0,
            c_lift_alpha,
            c_lift_q,
            c_lift_delta_e,
            c_lift_alpha_dot,
            alpha_stall_rad: alpha_stall,
            c_lift_max: c_lift_0 + c_lift_alpha * alpha_stall,
            stall_blend_start_rad: alpha_stall - 0.1 * blend_width,
            stall_blend_width_rad: blend_width,
            stall_blend_inv_width_per_rad: 1.0 / blend_width,
            c_drag_0: a.drag.zero_lift_coefficient,
            c_drag_k,
            c_pitch_0,
            c_pitch_alpha,
            c_pitch_q,
            c_pitch_alpha_dot,
            c_pitch_delta_e,
            c_side_beta,
            c_side_p,
            c_side_r,
            c_side_delta_r,
            c_roll_beta,
            c_roll_beta_wing,
            c_roll_beta_wing_body,
            c_roll_p,
            c_roll_r_fin,
            c_roll_r_per_c_lift: wing.c_roll_r_per_c_lift,
            c_roll_delta_a,
            c_yaw_beta,
            c_yaw_p_fin,
            c_yaw_p_per_c_lift: wing.c_yaw_p_per_c_lift,
            c_yaw_r,
            c_yaw_r_per_c_lift_squared: wing.c_yaw_r_per_c_lift_squared,
            fin_sidewash_efficiency,
            c_yaw_delta_r,
            tau_elevator: tau_e,
            tau_rudder: tau_r,
            tau_aileron: tau_a,
            elevator_force_m2_per_rad: elevator_force,
            rudder_force_m2_per_rad: rudder_force,
            aileron_force_m2_per_rad: aileron_force,
            aileron_arm_m: aileron_arm,
        };
        d.place_stall(alpha_stall);
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_end_plate_raises_the_fin_slope() {
        let mut af = Airframe::default();
        let with = AeroDerivatives::from_airframe(&af).fin_lift_slope_per_rad;
        af.vertical_tail.end_plate_factor = 1.0;
        let without = AeroDerivatives::from_airframe(&af).fin_lift_slope_per_rad;
        let ar = af.vertical_tail.span_m / af.vertical_tail.chord_m;
        let slope = af.wing.section_lift_slope_per_rad;
        assert!((without - helmbold_lift_slope(slope, ar)).abs() < 1e-15);
        assert!((with - helmbold_lift_slope(slope, 1.5 * ar)).abs() < 1e-15);
        // Helmbold at A = 1.66 and 2.49: 2.23 → 2.94 /rad (+32 %).
        assert!(
            (without - 2.234).abs() < 1e-3 && (with - 2.941).abs() < 1e-3,
            "{without} {with}"
        );
    }

    #[test]
    fn stable_airplane_signs() {
        let d = AeroDerivatives::from_airframe(&Airframe::default());
        assert!(d.c_pitch_alpha < 0.0, "C_mα {}", d.c_pitch_alpha);
        assert!(d.c_roll_beta < 0.0, "C_lβ {}", d.c_roll_beta);
        assert!(d.c_yaw_beta > 0.0, "C_nβ {}", d.c_yaw_beta);
        assert!(d.c_roll_p < 0.0, "C_lp {}", d.c_roll_p);
        assert!(d.c_pitch_q < 0.0, "C_mq {}", d.c_pitch_q);
        assert!(d.c_yaw_r < 0.0, "C_nr {}", d.c_yaw_r);
        assert!(d.c_side_beta < 0.0);
        assert!(d.c_pitch_delta_e < 0.0 && d.c_roll_delta_a > 0.0 && d.c_yaw_delta_r < 0.0);
        assert!(
            d.static_margin > 0.05 && d.static_margin < 0.3,
            "{}",
            d.static_margin
        );
    }

    #[test]
    fn wing_is_calibrated_to_the_paper() {
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let cl_wing_5deg =
            d.wing_lift_slope_per_rad * (5f64.to_radians() - d.wing_zero_lift_alpha_rad);
        assert!((cl_wing_5deg - 0.83).abs() < 1e-12);
        // Helmbold at AR 6 with a section slope of 5.9/rad.
        assert!(d.wing_lift_slope_per_rad > 4.0 && d.wing_lift_slope_per_rad < 4.6);
    }

    #[test]
    fn flap_effectiveness_limits() {
        assert!((flap_effectiveness(1.0) - 1.0).abs() < 1e-12);
        assert!(flap_effectiveness(0.0).abs() < 1e-12);
        // Known thin-airfoil value: 0.55 for a 20 % flap.
        assert!((flap_effectiveness(0.2) - 0.55).abs() < 0.005);
    }

    #[test]
    fn coefficient_names_keep_lift_and_roll_apart() {
        // `cl_alpha` (lift) and `cl_beta` (roll) differed only by what followed. Every serialized
        // name of a force or moment coefficient now spells its axis: c_lift_, c_drag_, c_side_,
        // c_roll_, c_pitch_, c_yaw_.
        let d = AeroDerivatives::from_airframe(&Airframe::default());
        let table = toml::Value::try_from(d).unwrap();
        let keys: Vec<&String> = table.as_table().unwrap().keys().collect();
        let axes = [
            "c_lift_", "c_drag_", "c_side_", "c_roll_", "c_pitch_", "c_yaw_",
        ];
        for k in &keys {
            let ambiguous = ["cl", "cd", "cm", "cn", "cy"]
                .iter()
                .any(|p| k.starts_with(&format!("{p}_")) || k.as_str() == format!("{p}0"));
            assert!(!ambiguous, "ambiguous name {k}");
        }
        let coefficients = keys
            .iter()
            .filter(|k| axes.iter().any(|a| k.starts_with(a)));
        assert_eq!(coefficients.count(), 32, "{keys:?}");
        assert!(keys.iter().any(|k| *k == "c_lift_alpha"));
        assert!(keys.iter().any(|k| *k == "c_roll_beta"));
    }

    #[test]
    fn downwash_at_the_tails_distance_follows_datcom() {
        // Before: the far-wake limit 2 a_w / (π A) = 0.460. DATCOM at l_H/b ≈ 0.51 and
        // h_H/b ≈ −0.045: K_A = 0.1213, K_H = 0.950, dε/dα = 4.44 (K_A K_H)^1.19 = 0.339.
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let far_wake = 2.0 * d.wing_lift_slope_per_rad / (PI * a.aspect_ratio());
        assert!((far_wake - 0.4596).abs() < 1e-4, "{far_wake}");
        assert!(
            (d.downwash_gradient - 0.3386).abs() < 1e-4,
            "{}",
            d.downwash_gradient
        );
        // The closer the tail, the stronger the downwash it sees.
        let mut near = a.clone();
        near.horizontal_tail.arm_m = 0.4;
        assert!(AeroDerivatives::from_airframe(&near).downwash_gradient > d.downwash_gradient);
    }

    #[test]
    fn neutral_point_and_margin_are_reported_against_the_cg_input() {
        // The C.G. is the file's input (30 % of the chord); the neutral point follows from it:
        // h_n = h − C_mα / C_Lα = 0.486 (static margin 0.186; it was 0.150 with the far-wake
        // downwash, 0.191 with DATCOM's before the fuselage's moment, 0.174 with the plain Munk
        // moment of the fuselage, 0.186 with Multhopp's).
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        assert_eq!(d.cg_chord_fraction, a.mass.cg_chord_fraction);
        assert!((d.static_margin + d.c_pitch_alpha / d.c_lift_alpha).abs() < 1e-15);
        assert!(
            (d.neutral_point_chord_fraction - d.cg_chord_fraction - d.static_margin).abs() < 1e-15
        );
        assert!((d.neutral_point_chord_fraction - 0.4858).abs() < 1e-4);
        assert!((d.static_margin - 0.1858).abs() < 1e-4);
    }

    #[test]
    fn the_dihedral_effect_is_the_wings_lifting_line_the_wing_body_term_and_the_fin() {
        // Before: strip theory −a_w Γ (1 − η₁²)/4 = −0.0443 for the wing and no wing–body term,
        // C_lβ −0.0606. Lifting line over the tip panels: −0.0294; DATCOM's high-wing term
        // 1.2 √A (z_w/b)(2D/b) with z_w = −0.04 m, D = √(0.07 × 0.08) m: −0.0101; the fin
        // above the C.G. with the sidewash: −0.0127. Total −0.0522.
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        assert!(
            (d.c_roll_beta_wing + 0.0294).abs() < 1e-4,
            "{}",
            d.c_roll_beta_wing
        );
        let d_body = 0.07f64 * 0.08;
        let wing_body = 1.2 * 6.0f64.sqrt() * (-0.04 / 1.32) * (2.0 * d_body.sqrt() / 1.32);
        assert!((d.c_roll_beta_wing_body - wing_body).abs() < 1e-4);
        assert!((wing_body + 0.0101).abs() < 1e-4, "{wing_body}");
        let fin = d.c_side_beta * a.vertical_tail.height_m / a.wing.span_m;
        assert!((d.c_roll_beta - d.c_roll_beta_wing - d.c_roll_beta_wing_body - fin).abs() < 1e-15);
        assert!((d.c_roll_beta + 0.0522).abs() < 1e-4, "{}", d.c_roll_beta);
        // A flat wing has no dihedral effect of its own; a mid wing no wing–body term.
        let mut flat = a.clone();
        flat.wing.dihedral_deg = 0.0;
        flat.fuselage.wing_height_above_axis_m = 0.0;
        let flat = AeroDerivatives::from_airframe(&flat);
        assert!(flat.c_roll_beta_wing.abs() < 1e-15 && flat.c_roll_beta_wing_body == 0.0);
    }

    #[test]
    fn the_wings_rate_derivatives_come_from_the_lifting_line() {
        // Before (strip theory): C_lp −0.7254 (−a_w/6 and the fin), C_lr = C_L/4, C_np = −C_L/8,
        // no induced C_nr. The lifting line at the Braver's rectangular A = 6, a₀ = 5.9: C_lp
        // −0.5087 with the fin's −0.0025; C_lr/C_L 0.258, C_np/C_L −0.039, C_nr/C_L² −0.0234
        // (−0.0162 more yaw damping at the 7 m/s trim's C_L 0.832, on −0.116).
        let d = AeroDerivatives::from_airframe(&Airframe::default());
        for (got, want, what) in [
            (d.c_roll_p, -0.5087, "C_lp"),
            (d.c_roll_r_per_c_lift, 0.2578, "C_lr/C_L"),
            (d.c_yaw_p_per_c_lift, -0.0393, "C_np/C_L"),
            (d.c_yaw_r_per_c_lift_squared, -0.0234, "C_nr/C_L²"),
        ] {
            assert!((got - want).abs() < 1e-4, "{what}: {got}");
        }
    }

    #[test]
    fn the_fin_sees_the_sidewash_in_sideslip() {
        // DATCOM's (1 + dσ/dβ) η_v = 0.724 + 3.06 (S_v/S)/2 + 0.4 z_w/d + 0.009 A for the high
        // wing = 0.702 (the file's η_v = 0.9 before): C_Yβ −0.2146 → −0.1674, C_nβ 0.0941 →
        // 0.0705. The rate terms and the rudder keep η_v.
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let s_v = a.vertical_tail.chord_m * a.vertical_tail.span_m;
        let want = 0.724 + 3.06 * (s_v / a.wing.area_m2) / 2.0 - 0.4 * 0.04 / 0.08 + 0.009 * 6.0;
        assert!((d.fin_sidewash_efficiency - want).abs() < 1e-3);
        assert!((d.fin_sidewash_efficiency - 0.702).abs() < 1e-3);
        assert!((d.c_side_beta + 0.1674).abs() < 1e-4, "{}", d.c_side_beta);
        assert!((d.c_yaw_beta - 0.0705).abs() < 1e-4, "{}", d.c_yaw_beta);
        let fin = a.vertical_tail.efficiency * s_v / a.wing.area_m2 * d.fin_lift_slope_per_rad;
        assert!((d.c_side_r - fin * 2.0 * a.vertical_tail.arm_m / a.wing.span_m).abs() < 1e-12);
    }
}
