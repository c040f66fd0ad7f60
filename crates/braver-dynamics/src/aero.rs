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
//!   both per α̇ c / 2V (the model in `model.rs` solves for α̇ in closed form, no loop);
//! - the fin for C_Yβ = −η_v (S_v/S) a_v, C_nβ = η_v V_v a_v, and the rate terms from the fin's
//!   local sideslip β + 2 z_v/b · p̂ − 2 l_v/b · r̂; its lift slope from Helmbold at the
//!   effective aspect ratio, the geometric one times the end-plate factor of the horizontal tail
//!   at its root (an airframe input, DATCOM §5.3.1.1);
//! - the fuselage by Munk's slender-body theory (Munk 1924, NACA Report 184): in potential flow a
//!   body of volume 𝒱 at incidence feels a destabilising couple M = 2 q̄ 𝒱 (k₂ − k₁) α about any
//!   point, with Lamb's apparent-mass factors k₁, k₂ of the prolate spheroid of the same
//!   fineness ratio (Lamb, Hydrodynamics §373); taken as the ellipsoid of the fuselage's length,
//!   width and depth, ΔC_mα = 2 (k₂ − k₁) 𝒱 / (S c) and ΔC_nβ = −2 (k₂ − k₁) 𝒱 / (S b);
//! - dihedral by strip theory: a panel of chord c at span y with dihedral Γ sees a local angle
//!   of attack Γ β, so C_lβ = −(2 a_w Γ c / (S b)) ∫ y dy over the panels with dihedral, which
//!   is −a_w Γ (1 − η₁²) / 4 for a rectangular wing with dihedral outboard of η₁ = 2y₁/b (the
//!   paper puts it at the tips; −a_w Γ / 4 for the whole span overstated it), plus the fin above
//!   the C.G.;
//! - strip theory for C_lp = −a_w / 6 (rectangular wing), C_lr = C_L / 4, C_np = −C_L / 8;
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
    /// The fuselage's share of C_mα (Munk moment, destabilising), 1/rad.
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
    /// Dihedral effect, 1/rad.
    pub c_roll_beta: f64,
    /// Roll damping, per p̂.
    pub c_roll_p: f64,
    /// Fin part of roll due to yaw rate, per r̂ (the wing adds C_L / 4).
    pub c_roll_r_fin: f64,
    /// Aileron power, 1/rad (equivalent of the force–arm model).
    pub c_roll_delta_a: f64,
    /// Weathercock stability, 1/rad.
    pub c_yaw_beta: f64,
    /// Fin part of yaw due to roll rate, per p̂ (the wing adds −C_L / 8).
    pub c_yaw_p_fin: f64,
    /// Yaw damping, per r̂.
    pub c_yaw_r: f64,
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

/// 2 (k₂ − k₁) 𝒱, m³: Munk's couple per pascal of dynamic pressure per radian of incidence of
/// the fuselage's ellipsoid.
fn munk_moment_factor(f: &crate::airframe::Fuselage) -> f64 {
    let volume = PI / 6.0 * f.length_m * f.width_m * f.depth_m;
    let diameter = (f.width_m * f.depth_m).sqrt();
    let (k1, k2) = lamb_apparent_mass_factors((f.length_m / diameter).max(1.0));
    2.0 * (k2 - k1) * volume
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
        let munk = munk_moment_factor(&a.fuselage);
        let c_pitch_alpha_fuselage = munk / (s * c);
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

        // Lateral-directional.
        let fin = eta_v * (s_v / s) * a_v;
        let c_side_beta = -fin;
        let c_side_p = -fin * 2.0 * vt.height_m / b;
        let c_side_r = fin * 2.0 * vt.arm_m / b;
        let rudder_force = eta_v * s_v * a_v * tau_r * span_r;
        let c_side_delta_r = rudder_force / s;
        let gamma = a.wing.dihedral_deg * deg;
        let eta_1 = a.wing.dihedral_start_span_fraction;
        let c_roll_beta =
            -a_w * gamma * (1.0 - eta_1 * eta_1) / 4.0 + c_side_beta * vt.height_m / b;
        let c_roll_p = -a_w / 6.0 + c_side_p * vt.height_m / b;
        let c_roll_r_fin = c_side_r * vt.height_m / b;
        let c_yaw_beta_fuselage = -munk / (s * b);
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
            c_roll_p,
            c_roll_r_fin,
            c_roll_delta_a,
            c_yaw_beta,
            c_yaw_p_fin,
            c_yaw_r,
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

    /// Static lift coefficient of the blended curve (q̂ = 0, no elevator).
    #[inline]
    pub fn static_lift_coefficient(&self, alpha_rad: f64) -> f64 {
        let w = self.attached_fraction(alpha_rad);
        let cl_attached = self.c_lift_0 + self.c_lift_alpha * alpha_rad;
        if w == 1.0 {
            cl_attached
        } else {
            w * cl_attached + (1.0 - w) * libm::sin(2.0 * alpha_rad)
        }
    }

    /// The maximum of the blended static lift curve inside the blend window, as (α, C_L).
    ///
    /// Below the window the curve is the attached line (rising); past it, flat-plate lift, which
    /// stays below ~1 and so below any working wing's maximum. A scan then a golden-section
    /// refinement of the bracketing cell.
    pub fn blended_lift_maximum(&self) -> (f64, f64) {
        const N: usize = 400;
        let lo = self.stall_blend_start_rad;
        let h = self.stall_blend_width_rad / N as f64;
        let best = (0..=N)
            .max_by(|&i, &j| {
                self.static_lift_coefficient(lo + i as f64 * h)
                    .total_cmp(&self.static_lift_coefficient(lo + j as f64 * h))
            })
            .unwrap_or(0);
        let (mut a, mut b) = (lo + (best as f64 - 1.0) * h, lo + (best as f64 + 1.0) * h);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..80 {
            let x1 = b - g * (b - a);
            let x2 = a + g * (b - a);
            if self.static_lift_coefficient(x1) < self.static_lift_coefficient(x2) {
                a = x1;
            } else {
                b = x2;
            }
        }
        let alpha = 0.5 * (a + b);
        (alpha, self.static_lift_coefficient(alpha))
    }

    /// Places the blend window so that the blended curve peaks at `alpha_stall_rad`, and
    /// records the peak. The peak sits a nearly fixed distance past the window's start (the
    /// attached line has a constant slope), so a few shifts converge to round-off.
    fn place_stall(&mut self, alpha_stall_rad: f64) {
        for _ in 0..8 {
            let (alpha_peak, _) = self.blended_lift_maximum();
            self.stall_blend_start_rad += alpha_stall_rad - alpha_peak;
        }
        let (alpha_peak, cl_peak) = self.blended_lift_maximum();
        self.alpha_stall_rad = alpha_peak;
        self.c_lift_max = cl_peak;
    }
}

/// Non-dimensional aerodynamic coefficients at one flight condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// Lift (wind axes, up positive).
    pub c_lift: f64,
    /// Drag.
    pub c_drag: f64,
    /// Side force.
    pub c_side: f64,
    /// Rolling moment (about body x).
    pub c_roll: f64,
    /// Pitching moment.
    pub c_pitch: f64,
    /// Yawing moment.
    pub c_yaw: f64,
}

/// The inputs of the coefficient model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroInput {
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip, rad.
    pub beta_rad: f64,
    /// p b / 2V.
    pub p_hat: f64,
    /// q c / 2V.
    pub q_hat: f64,
    /// r b / 2V.
    pub r_hat: f64,
    /// Elevator, rad (its lift; its moment is in Γ_act).
    pub elevator_rad: f64,
    /// Rudder, rad (its side force; its moment is in Γ_act).
    pub rudder_rad: f64,
}

impl AeroDerivatives {
    /// Attached-flow weight w ∈ [0, 1] of the stall blend at angle of attack α: exactly 1 for
    /// |α| below the blend's start, 0 past its end, a quintic smoothstep (C² at both ends, so
    /// the lift slope and its derivative are continuous) in between.
    #[inline]
    pub fn attached_fraction(&self, alpha_rad: f64) -> f64 {
        let t = (alpha_rad.abs() - self.stall_blend_start_rad) * self.stall_blend_inv_width_per_rad;
        if t <= 0.0 {
            1.0
        } else if t >= 1.0 {
            0.0
        } else {
            1.0 - t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
        }
    }

    /// Coefficients at a flight condition.
    #[inline]
    pub fn coefficients(&self, x: &AeroInput) -> Coefficients {
        let (sa, ca) = libm::sincos(x.alpha_rad);
        self.coefficients_trig(x, sa, ca)
    }

    /// [`AeroDerivatives::coefficients`] with sin α and cos α supplied (the model has them from
    /// the velocity components and saves the trigonometric call).
    #[inline(always)]
    pub fn coefficients_trig(&self, x: &AeroInput, sin_alpha: f64, cos_alpha: f64) -> Coefficients {
        let (sa, ca) = (sin_alpha, cos_alpha);
        let w = self.attached_fraction(x.alpha_rad);
        let cl_attached = self.c_lift_0 + self.c_lift_alpha * x.alpha_rad;
        let cd_attached = self.c_drag_0 + self.c_drag_k * cl_attached * cl_attached;
        // Below the blend's start (all of normal flight) the weight is exactly 1: a branch the
        // processor predicts, instead of the blend's arithmetic on every stage.
        let (cl_static, cd) = if w == 1.0 {
            (cl_attached, cd_attached)
        } else {
            (
                w * cl_attached + (1.0 - w) * (2.0 * sa * ca),
                w * cd_attached + (1.0 - w) * (self.c_drag_0 + 2.0 * sa * sa),
            )
        };
        let cl = cl_static + self.c_lift_q * x.q_hat + self.c_lift_delta_e * x.elevator_rad;
        let cy = self.c_side_beta * x.beta_rad
            + self.c_side_p * x.p_hat
            + self.c_side_r * x.r_hat
            + self.c_side_delta_r * x.rudder_rad;
        // The wing's C_L/4 and C_L/8 rate terms last: C_L waits on α, the rest does not.
        let c_roll =
            (self.c_roll_beta * x.beta_rad + self.c_roll_p * x.p_hat + self.c_roll_r_fin * x.r_hat)
                + cl_static * (0.25 * x.r_hat);
        let c_pitch = self.c_pitch_0 + self.c_pitch_alpha * x.alpha_rad + self.c_pitch_q * x.q_hat;
        let c_yaw =
            (self.c_yaw_beta * x.beta_rad + self.c_yaw_p_fin * x.p_hat + self.c_yaw_r * x.r_hat)
                - cl_static * (0.125 * x.p_hat);
        Coefficients {
            c_lift: cl,
            c_drag: cd,
            c_side: cy,
            c_roll,
            c_pitch,
            c_yaw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn the_fuselage_destabilises_by_munks_moment() {
        // 0.90 × 0.07 × 0.08 m ellipsoid: 𝒱 = 2.64e-3 m³, fineness 12.0, k₂ − k₁ = 0.955;
        // ΔC_mα = 2 (k₂ − k₁) 𝒱 / (S c) = +0.0791 /rad, ΔC_nβ = −0.0132 /rad.
        let af = Airframe::default();
        let d = AeroDerivatives::from_airframe(&af);
        assert!(
            (d.c_pitch_alpha_fuselage - 0.0791).abs() < 5e-4,
            "{}",
            d.c_pitch_alpha_fuselage
        );
        assert!(
            (d.c_yaw_beta_fuselage + 0.0132).abs() < 2e-4,
            "{}",
            d.c_yaw_beta_fuselage
        );
        // Without the fuselage's share the margin is larger by ΔC_mα / C_Lα.
        let margin_without = -(d.c_pitch_alpha - d.c_pitch_alpha_fuselage) / d.c_lift_alpha;
        let shift = margin_without - d.static_margin;
        assert!((shift - d.c_pitch_alpha_fuselage / d.c_lift_alpha).abs() < 1e-15);
        assert!((shift - 0.017).abs() < 1e-3, "margin shift {shift}");
    }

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
    fn lift_breaks_down_past_the_stall() {
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let cl_at = |alpha: f64| {
            d.coefficients(&AeroInput {
                alpha_rad: alpha,
                beta_rad: 0.0,
                p_hat: 0.0,
                q_hat: 0.0,
                r_hat: 0.0,
                elevator_rad: 0.0,
                rudder_rad: 0.0,
            })
            .c_lift
        };
        let below = cl_at(d.alpha_stall_rad - 0.1);
        let peak = (0..400)
            .map(|i| cl_at(i as f64 * 0.002))
            .fold(f64::MIN, f64::max);
        let past = cl_at(d.alpha_stall_rad + 0.25);
        assert!(
            past < below,
            "post-stall lift {past} not below pre-stall {below}"
        );
        assert!(peak <= d.c_lift_max * 1.05);
        // Continuous: the steepest part of the blend falls at 1.875 |C_L,att − C_L,plate| / width
        // ≈ 1.875 × 1.1 / 0.0698 ≈ 30 /rad, so neighbours 0.2 mrad apart differ by < 0.006.
        for i in 0..6000 {
            let a0 = -0.6 + i as f64 * 0.0002;
            assert!((cl_at(a0 + 0.0002) - cl_at(a0)).abs() < 0.01);
        }
    }

    fn still_air(alpha_rad: f64) -> AeroInput {
        AeroInput {
            alpha_rad,
            beta_rad: 0.0,
            p_hat: 0.0,
            q_hat: 0.0,
            r_hat: 0.0,
            elevator_rad: 0.0,
            rudder_rad: 0.0,
        }
    }

    #[test]
    fn stall_blend_leaves_the_attached_flow_alone_below_the_stall() {
        // Before: the sigmoid's attached fraction was 0.994 at the 7 m/s trim (α 3.6°) and its
        // local lift slope 4.50 instead of 4.64 /rad.
        let d = AeroDerivatives::from_airframe(&Airframe::default());
        let two_deg = 2f64.to_radians();
        for i in 0..=1000 {
            let alpha = -(d.alpha_stall_rad - two_deg)
                + 2.0 * (d.alpha_stall_rad - two_deg) * i as f64 / 1000.0;
            let w = d.attached_fraction(alpha);
            assert!(
                w > 0.999,
                "attached fraction {w} at {:.2}°",
                alpha.to_degrees()
            );
        }
        let h = 1e-6;
        for alpha_deg in [-5.0, 0.0, 3.56, 7.36, 10.0] {
            let a = f64::to_radians(alpha_deg);
            let slope = (d.coefficients(&still_air(a + h)).c_lift
                - d.coefficients(&still_air(a - h)).c_lift)
                / (2.0 * h);
            assert!(
                (slope / d.c_lift_alpha - 1.0).abs() < 1e-6,
                "slope {slope} vs {} at {alpha_deg}°",
                d.c_lift_alpha
            );
        }
        // Fully flat-plate past the window.
        let past = d.stall_blend_start_rad + d.stall_blend_width_rad;
        assert_eq!(d.attached_fraction(past + 1e-9), 0.0);
        assert_eq!(d.attached_fraction(-past - 1e-9), 0.0);
    }

    #[test]
    fn cl_max_and_stall_angle_come_from_the_blended_curve() {
        // Before: reported C_L,max 1.62 at 13.4°, while the blended curve peaked at 1.20 at 10.3°.
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let (mut best_cl, mut best_alpha) = (f64::MIN, 0.0);
        for i in 0..=200_000 {
            let alpha = -0.5 + 1.3 * i as f64 / 200_000.0;
            let cl = d.coefficients(&still_air(alpha)).c_lift;
            if cl > best_cl {
                (best_cl, best_alpha) = (cl, alpha);
            }
        }
        assert!(
            (best_cl - d.c_lift_max).abs() < 1e-9,
            "{best_cl} vs {}",
            d.c_lift_max
        );
        assert!((best_alpha - d.alpha_stall_rad).abs() < 1e-4);
        // The peak is where the file puts the stall (15° wing angle, 13.37° body).
        let file_stall = (a.wing.stall_alpha_deg - a.wing.incidence_deg).to_radians();
        assert!((d.alpha_stall_rad - file_stall).abs() < 1e-9);
        assert!((d.c_lift_max - 1.6362).abs() < 1e-4, "{}", d.c_lift_max);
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
        assert_eq!(coefficients.count(), 27, "{keys:?}");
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
        // h_n = h − C_mα / C_Lα = 0.474 (static margin 0.174; it was 0.150 with the far-wake
        // downwash, 0.191 with DATCOM's before the fuselage's Munk moment).
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        assert_eq!(d.cg_chord_fraction, a.mass.cg_chord_fraction);
        assert!((d.static_margin + d.c_pitch_alpha / d.c_lift_alpha).abs() < 1e-15);
        assert!(
            (d.neutral_point_chord_fraction - d.cg_chord_fraction - d.static_margin).abs() < 1e-15
        );
        assert!((d.neutral_point_chord_fraction - 0.4740).abs() < 1e-4);
        assert!((d.static_margin - 0.1740).abs() < 1e-4);
    }

    #[test]
    fn dihedral_only_at_the_tips_reduces_the_dihedral_effect() {
        // Dihedral outboard of 60 % of the semi-span gives (1 − 0.6²) = 64 % of the whole-span
        // wing's −a_w Γ / 4; with the fin's share, C_lβ goes from −0.0855 to −0.0606 (−29 %).
        let a = Airframe::default();
        let tips = AeroDerivatives::from_airframe(&a);
        let mut whole = a.clone();
        whole.wing.dihedral_start_span_fraction = 0.0;
        let whole = AeroDerivatives::from_airframe(&whole);
        let mut flat = a.clone();
        flat.wing.dihedral_deg = 0.0;
        let fin_only = AeroDerivatives::from_airframe(&flat).c_roll_beta;
        let ratio = (tips.c_roll_beta - fin_only) / (whole.c_roll_beta - fin_only);
        assert!((ratio - 0.64).abs() < 1e-12, "{ratio}");
        let gamma = a.wing.dihedral_deg.to_radians();
        assert!(
            (whole.c_roll_beta - fin_only + tips.wing_lift_slope_per_rad * gamma / 4.0).abs()
                < 1e-12
        );
        assert!(
            (whole.c_roll_beta + 0.0855).abs() < 1e-4,
            "{}",
            whole.c_roll_beta
        );
        assert!(
            (tips.c_roll_beta + 0.0606).abs() < 1e-4,
            "{}",
            tips.c_roll_beta
        );
    }
}
