//! The coefficients at a flight condition (paper Section III-B, F_a and Γ_a): the linear
//! build-up of `mod.rs` evaluated at α, β, the rates and the surfaces, and the stall blend.
//!
//! Stall: the attached lift blends into flat-plate lift 2 sin α cos α (and flat-plate drag
//! 2 sin² α), the usual small-UAV model (Beard & McLain, *Small Unmanned Aircraft* §4.2), over a
//! finite window with a quintic smoothstep; the window is placed so that the blended curve
//! peaks at the file's stall angle.

use super::AeroDerivatives;

impl AeroDerivatives {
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
    pub(super) fn place_stall(&mut self, alpha_stall_rad: f64) {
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
        // The wing's lift-dependent rate terms (lifting line) last: C_L waits on α, the rest
        // does not.
        let c_roll =
            (self.c_roll_beta * x.beta_rad + self.c_roll_p * x.p_hat + self.c_roll_r_fin * x.r_hat)
                + cl_static * (self.c_roll_r_per_c_lift * x.r_hat);
        let c_pitch = self.c_pitch_0 + self.c_pitch_alpha * x.alpha_rad + self.c_pitch_q * x.q_hat;
        let c_yaw =
            (self.c_yaw_beta * x.beta_rad + self.c_yaw_p_fin * x.p_hat + self.c_yaw_r * x.r_hat)
                + cl_static
                    * (self.c_yaw_p_per_c_lift * x.p_hat
                        + self.c_yaw_r_per_c_lift_squared * cl_static * x.r_hat);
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
    use crate::airframe::Airframe;

    #[test]
    fn lift_breaks_down_past_the_stall() {
        let a = Airframe::default();
        let d = AeroDerivatives::from_airframe(&a);
        let cl_at = |alpha: f64| d.coefficients(&still_air(alpha)).c_lift;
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
}
