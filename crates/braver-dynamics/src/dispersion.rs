//! A simulated airplane that differs from its model: scale factors on the mass, the inertia
//! and the aerodynamic coefficients, and a shift of the C.G., applied to an airframe.
//!
//! The flight controller keeps its nominal model (the one derived from the airframe file);
//! the simulated world flies the dispersed one, so a simulation shows how the controller's
//! model-based moment cancellation copes with an airplane it does not know exactly (the
//! dispersions of Monte Carlo campaigns, docs/scenarios.md). Mass, inertia and C.G. change the airframe before the coefficients are derived
//! (the C.G. moves the static margin through `C_mα`); the coefficient factors then multiply the
//! derived values. The control-surface factors scale the surfaces' moment per radian as well.

use crate::aero::AeroDerivatives;
use crate::airframe::Airframe;
use crate::model::Aircraft;
use serde::{Deserialize, Serialize};

/// A coefficient's place in [`AeroDerivatives`].
pub type Field = fn(&mut AeroDerivatives) -> &mut f64;

/// The aerodynamic coefficients a dispersion may scale, by name (as `braver airframe` prints
/// them), with a setter of each.
pub const COEFFICIENTS: [(&str, Field); 16] = [
    ("c_lift_0", |d| &mut d.c_lift_0),
    ("c_lift_alpha", |d| &mut d.c_lift_alpha),
    ("c_lift_q", |d| &mut d.c_lift_q),
    ("c_drag_0", |d| &mut d.c_drag_0),
    ("c_drag_k", |d| &mut d.c_drag_k),
    ("c_pitch_0", |d| &mut d.c_pitch_0),
    ("c_pitch_alpha", |d| &mut d.c_pitch_alpha),
    ("c_pitch_q", |d| &mut d.c_pitch_q),
    ("c_side_beta", |d| &mut d.c_side_beta),
    ("c_roll_beta", |d| &mut d.c_roll_beta),
    ("c_roll_p", |d| &mut d.c_roll_p),
    ("c_yaw_beta", |d| &mut d.c_yaw_beta),
    ("c_yaw_r", |d| &mut d.c_yaw_r),
    ("c_roll_delta_a", |d| &mut d.c_roll_delta_a),
    ("c_pitch_delta_e", |d| &mut d.c_pitch_delta_e),
    ("c_yaw_delta_r", |d| &mut d.c_yaw_delta_r),
];

/// How the simulated airplane differs from its airframe file. The default changes nothing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dispersion {
    /// Factor on the mass.
    pub mass_scale: f64,
    /// Factor on every inertia (I_xx, I_yy, I_zz, I_xz).
    pub inertia_scale: f64,
    /// C.G. moved aft by this fraction of the chord.
    pub cg_shift_chord: f64,
    /// Factors on the coefficients of [`COEFFICIENTS`], in that order.
    pub aero_scale: [f64; COEFFICIENTS.len()],
}

impl Default for Dispersion {
    fn default() -> Self {
        Self {
            mass_scale: 1.0,
            inertia_scale: 1.0,
            cg_shift_chord: 0.0,
            aero_scale: [1.0; COEFFICIENTS.len()],
        }
    }
}

impl Dispersion {
    /// The index of a coefficient's name in [`COEFFICIENTS`].
    pub fn coefficient_index(name: &str) -> Option<usize> {
        COEFFICIENTS.iter().position(|(n, _)| *n == name)
    }

    /// Whether this changes nothing (the world is the controller's model).
    pub fn is_nominal(&self) -> bool {
        *self == Self::default()
    }

    /// The first factor out of its bounds (factors within 0.1..=10, the C.G. shift within
    /// ±0.5 chord), named, with why.
    pub fn first_violation(&self) -> Option<(String, String)> {
        let factor = |name: String, v: f64| {
            (!(v.is_finite() && (0.1..=10.0).contains(&v))).then(|| {
                (
                    name,
                    format!(
                        "must be a factor within 0.1..=10, got {}",
                        crate::toml_location::show_number(v)
                    ),
                )
            })
        };
        factor("mass_scale".into(), self.mass_scale)
            .or_else(|| factor("inertia_scale".into(), self.inertia_scale))
            .or_else(|| {
                (!(self.cg_shift_chord.is_finite() && self.cg_shift_chord.abs() <= 0.5)).then(
                    || {
                        (
                            "cg_shift_chord".into(),
                            format!(
                                "must be within -0.5..=0.5 chord, got {}",
                                self.cg_shift_chord
                            ),
                        )
                    },
                )
            })
            .or_else(|| {
                COEFFICIENTS
                    .iter()
                    .zip(self.aero_scale)
                    .find_map(|((name, _), v)| factor(format!("aero_scale.{name}"), v))
            })
    }

    /// The dispersed airplane of `airframe`.
    pub fn apply(&self, airframe: &Airframe) -> Aircraft {
        // The C.G. moves on a fixed airframe: the tail's arms shorten with it.
        let mut af = airframe.with_cg_shift(self.cg_shift_chord);
        af.mass.mass_kg *= self.mass_scale;
        af.mass.ixx_kgm2 *= self.inertia_scale;
        af.mass.iyy_kgm2 *= self.inertia_scale;
        af.mass.izz_kgm2 *= self.inertia_scale;
        af.mass.ixz_kgm2 *= self.inertia_scale;
        let aircraft = Aircraft::new(af);
        let mut aero = *aircraft.aero();
        for ((_, field), k) in COEFFICIENTS.iter().zip(self.aero_scale) {
            *field(&mut aero) *= k;
        }
        let k = |name| self.aero_scale[Self::coefficient_index(name).unwrap_or(0)];
        aero.aileron_force_m2_per_rad *= k("c_roll_delta_a");
        aero.elevator_force_m2_per_rad *= k("c_pitch_delta_e");
        aero.rudder_force_m2_per_rad *= k("c_yaw_delta_r");
        aircraft.with_aero(aero)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::{TrimRequest, trim};

    #[test]
    fn the_default_is_the_airframe() {
        let af = Airframe::default();
        let a = Dispersion::default().apply(&af);
        let b = Aircraft::new(af);
        assert_eq!(a.aero(), b.aero());
        assert_eq!(
            a.surface_moment_per_rad(100.0),
            b.surface_moment_per_rad(100.0)
        );
        assert!(Dispersion::default().is_nominal());
    }

    #[test]
    fn factors_reach_the_model() {
        let af = Airframe::default();
        let nominal = Aircraft::new(af.clone());
        let mut d = Dispersion {
            mass_scale: 1.2,
            inertia_scale: 0.5,
            ..Dispersion::default()
        };
        d.aero_scale[Dispersion::coefficient_index("c_roll_delta_a").unwrap()] = 0.8;
        let a = d.apply(&af);
        assert!((a.mass_kg() - 1.2 * nominal.mass_kg()).abs() < 1e-12);
        assert!((a.inertia_body()[(0, 0)] - 0.5 * nominal.inertia_body()[(0, 0)]).abs() < 1e-15);
        assert!((a.aero().c_roll_delta_a - 0.8 * nominal.aero().c_roll_delta_a).abs() < 1e-12);
        let ratio = a.surface_moment_per_rad(50.0).x / nominal.surface_moment_per_rad(50.0).x;
        assert!((ratio - 0.8).abs() < 1e-12, "{ratio}");
        // 20 % more weight: the trim lift coefficient rises by 20 %.
        let t0 = trim(&nominal, &TrimRequest::level(8.0)).unwrap();
        let t1 = trim(&a, &TrimRequest::level(8.0)).unwrap();
        let ratio = t1.lift_coefficient / t0.lift_coefficient;
        assert!((ratio - 1.2).abs() < 0.01, "{ratio}");
    }

    #[test]
    fn an_aft_cg_lowers_the_static_margin() {
        // 5 % of the chord aft.
        let af = Airframe::default();
        let d = Dispersion {
            cg_shift_chord: 0.05,
            ..Dispersion::default()
        };
        let nominal = *Aircraft::new(af.clone()).aero();
        let shifted = *d.apply(&af).aero();
        // The tail stays on the airframe, so the neutral point does not move and the margin
        // falls by the shift itself, dSM/dh = −1 (it fell by 0.0453, dSM/dh = −0.906, while
        // the tail's arm was kept from the moved C.G.).
        assert!(
            (nominal.static_margin - shifted.static_margin - 0.05).abs() < 1e-12,
            "{} {}",
            nominal.static_margin,
            shifted.static_margin
        );
        assert!(
            (nominal.neutral_point_chord_fraction - shifted.neutral_point_chord_fraction).abs()
                < 1e-12
        );
        // The shorter arm damps less: C_mq ∝ l_h², by (0.66 − 0.05 c)² / 0.66².
        let c = af.wing.chord_m;
        let l = af.horizontal_tail.arm_m;
        let ratio = shifted.c_pitch_q / nominal.c_pitch_q;
        assert!(
            (ratio - ((l - 0.05 * c) / l).powi(2)).abs() < 1e-12,
            "{ratio}"
        );
        // At +0.10 chord the margin is the nominal less 0.10 (0.0834 before).
        let far = Dispersion {
            cg_shift_chord: 0.10,
            ..Dispersion::default()
        };
        let sm = far.apply(&af).aero().static_margin;
        assert!((nominal.static_margin - sm - 0.10).abs() < 1e-12, "{sm}");
    }

    #[test]
    fn bounds_name_the_factor() {
        let mut d = Dispersion::default();
        assert_eq!(d.first_violation(), None);
        d.aero_scale[3] = f64::NAN;
        assert_eq!(d.first_violation().unwrap().0, "aero_scale.c_drag_0");
        d.mass_scale = -1.0;
        assert_eq!(d.first_violation().unwrap().0, "mass_scale");
    }
}
