//! Forces, moments and the equations of motion of the airplane (paper eqs. (4)–(9)).
//!
//! [`Aircraft::loads`] evaluates the paper's force F = F_p + F_a, with F_a = Bᵀ(−D, Y, −L), and
//! moment Γ = Γ_act + Γ_rot + Γ_gyro + Γ_a. Two forms of the equations of motion use them:
//! - [`Aircraft::derivative`]: the non-singular Newton–Euler form on a quaternion state, which
//!   the simulator integrates: ṗ = R ν, ν̇ = F/m + Rᵀ g e_z − Ω × ν, q̇ = ½ q ⊗ Ω,
//!   I Ω̇ = Γ − Ω × I Ω;
//! - [`Aircraft::euler_lagrange_accelerations`]: the paper's form, m ξ̈ = R F + m g e_z (4) and
//!   M(η) η̈ + C(η, η̇) η̇ = τ_η with τ_η = X(η)ᵀ Γ (9), the paper-faithful reference.
//!
//! The α̇ terms (downwash lag at the tail, see `aero.rs`) make the lift depend on the
//! acceleration it causes. The loop is closed exactly rather than iterated: with the wind held
//! over the step, ν̇_r = F/m + Rᵀ g e_z − Ω × ν_r, and α̇ = (u_r ẇ_r − w_r u̇_r) / (u_r² + w_r²).
//! An extra lift ΔL = k α̇ acts along (sin α, 0, −cos α) in body axes and so changes α̇ by
//! −ΔL / (m V_xz), V_xz = √(u_r² + w_r²); hence α̇ = α̇₀ / (1 + k / (m V_xz)) where α̇₀ is the
//! rate without the α̇ terms. Both forms of the equations of motion see the same loads. The
//! rate of change of the wind itself (a gust's onset) is not part of α̇.
//!
//! Wind enters only through the relative air velocity ν_r = ν − Rᵀ w. Surface deflections are
//!
//! In three files: this one (the airplane, and its derivatives at an airspeed), `loads.rs`
//! (F and Γ with α̇ solved for, eqs. (4)–(9)'s right-hand sides) and `motion.rs` (both forms of
//! the equations of motion, and the step).

use crate::aero::AeroDerivatives;
use crate::airframe::Airframe;
use crate::atmosphere::{Atmosphere, G0_MPS2};
use crate::frames::AirData;
use crate::propulsion::PowerPlant;
use nalgebra::{Matrix3, Vector3};

mod loads;
mod motion;

use motion::XzInertia;
pub use motion::{rigid_body_derivative, rotation_body_to_ned};

/// The air the airplane flies through at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Environment {
    /// Wind (mean plus turbulence) in NED, m/s.
    pub wind_ned_mps: Vector3<f64>,
    /// Rotational gusts (p_g, q_g, r_g) in body axes, rad/s: the aerodynamic rate terms see
    /// Ω − ω_g (MIL-F-8785C), the inertial and gyroscopic terms Ω.
    pub gust_rates_body_radps: Vector3<f64>,
}

/// Forces and moments on the airplane, body axes, and the flight condition they came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loads {
    /// Aerodynamic plus propulsive force (no gravity), N.
    pub force_body_n: Vector3<f64>,
    /// Total moment about the C.G., N·m.
    pub moment_body_nm: Vector3<f64>,
    /// Γ_act: moments of the control-surface forces, N·m.
    pub moment_surfaces_nm: Vector3<f64>,
    /// Γ_a: aerodynamic moments of the airframe, N·m.
    pub moment_aero_nm: Vector3<f64>,
    /// Γ_rot + Γ_gyro: rotor reaction and gyroscopic moments, N·m.
    pub moment_rotor_nm: Vector3<f64>,
    /// Air data of the relative wind.
    pub air: AirData,
    /// Dynamic pressure q̄ = ½ ρ V², Pa.
    pub dynamic_pressure_pa: f64,
    /// Air density, kg/m³.
    pub density_kgpm3: f64,
    /// Propeller thrust T_c, N.
    pub thrust_n: f64,
    /// Rotor acceleration ω̇_r, rad/s².
    pub rotor_accel_radps2: f64,
    /// The motor's shaft torque τ_m = I_r ω̇_r + Q, N·m (its reaction rolls the airframe).
    pub motor_torque_nm: f64,
    /// Rate of change of the angle of attack α̇ the α̇ terms were evaluated at, rad/s.
    pub alpha_rate_radps: f64,
}

/// The derivatives of the airplane at one airspeed, by name (see [`Aircraft::derivatives_at`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DerivativesAt {
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
    /// The non-dimensional coefficients (independent of airspeed in this model).
    pub coefficients: AeroDerivatives,
    /// The level-flight lift coefficient m g / (q̄ S) (at most C_L,max) at which the wing's
    /// lift-dependent rate derivatives below are taken.
    pub lift_coefficient: f64,
    /// ∂L/∂α, N/rad.
    pub lift_per_alpha_n_per_rad: f64,
    /// ∂M/∂α, N·m/rad.
    pub pitch_moment_per_alpha_nm_per_rad: f64,
    /// ∂M/∂q, N·m/(rad/s).
    pub pitch_damping_nm_per_radps: f64,
    /// ∂L/∂α̇ (downwash lag), N/(rad/s).
    pub lift_per_alpha_rate_n_per_radps: f64,
    /// ∂M/∂α̇ (downwash lag), N·m/(rad/s).
    pub pitch_moment_per_alpha_rate_nm_per_radps: f64,
    /// ∂Y/∂β, N/rad.
    pub side_force_per_beta_n_per_rad: f64,
    /// ∂L̄/∂β (dihedral), N·m/rad.
    pub roll_moment_per_beta_nm_per_rad: f64,
    /// ∂N̄/∂β (weathercock), N·m/rad.
    pub yaw_moment_per_beta_nm_per_rad: f64,
    /// ∂L̄/∂p, N·m/(rad/s).
    pub roll_damping_nm_per_radps: f64,
    /// ∂N̄/∂r, N·m/(rad/s).
    pub yaw_damping_nm_per_radps: f64,
    /// ∂L̄/∂r, N·m/(rad/s).
    pub roll_moment_per_yaw_rate_nm_per_radps: f64,
    /// ∂N̄/∂p, N·m/(rad/s).
    pub yaw_moment_per_roll_rate_nm_per_radps: f64,
    /// Roll moment per radian of aileron, N·m/rad.
    pub roll_moment_per_aileron_nm_per_rad: f64,
    /// Pitch moment per radian of elevator, N·m/rad.
    pub pitch_moment_per_elevator_nm_per_rad: f64,
    /// Yaw moment per radian of rudder, N·m/rad.
    pub yaw_moment_per_rudder_nm_per_rad: f64,
}

/// The airplane: its airframe, the derivatives derived from it, and cached mass properties.
#[derive(Debug, Clone)]
pub struct Aircraft {
    airframe: Airframe,
    aero: AeroDerivatives,
    atmosphere: Atmosphere,
    inertia: Matrix3<f64>,
    /// The same tensor by its four entries, for the step (see [`XzInertia`]).
    inertia_xz: XzInertia,
    travel_rad: Vector3<f64>,
    /// Γ_act per radian of (aileron, elevator, rudder) per pascal of dynamic pressure.
    surface_moment_per_rad_pa: Vector3<f64>,
    /// 1 / m, so that the step multiplies instead of dividing, 1/kg.
    inv_mass_per_kg: f64,
    /// The motor and propeller's constants.
    power: PowerPlant,
}

impl Default for Aircraft {
    /// The Braver of the paper.
    fn default() -> Self {
        Self::new(Airframe::default())
    }
}

impl Aircraft {
    /// Builds the model of a (validated) airframe.
    pub fn new(airframe: Airframe) -> Self {
        let aero = AeroDerivatives::from_airframe(&airframe);
        let inertia = airframe.inertia_body();
        let travel_rad = Vector3::new(
            airframe.ailerons.travel_deg,
            airframe.elevator.travel_deg,
            airframe.rudder.travel_deg,
        )
        .map(f64::to_radians);
        let airframe_mass = airframe.mass.mass_kg;
        let surface_moment_per_rad_pa = Vector3::new(
            2.0 * aero.aileron_arm_m * aero.aileron_force_m2_per_rad,
            -airframe.horizontal_tail.arm_m * aero.elevator_force_m2_per_rad,
            -airframe.vertical_tail.arm_m * aero.rudder_force_m2_per_rad,
        );
        let power = PowerPlant::new(&airframe.propulsion);
        let inertia_xz = XzInertia::new(&airframe);
        Self {
            atmosphere: Atmosphere::from_config(&airframe.atmosphere),
            airframe,
            aero,
            inertia,
            inertia_xz,
            travel_rad,
            surface_moment_per_rad_pa,
            inv_mass_per_kg: 1.0 / airframe_mass,
            power,
        }
    }

    /// The same airplane with other aerodynamic coefficients (a dispersed or identified
    /// model, see [`crate::dispersion`]); the surfaces' moment per radian follows them.
    pub fn with_aero(self, aero: AeroDerivatives) -> Self {
        let surface_moment_per_rad_pa = Vector3::new(
            2.0 * aero.aileron_arm_m * aero.aileron_force_m2_per_rad,
            -self.airframe.horizontal_tail.arm_m * aero.elevator_force_m2_per_rad,
            -self.airframe.vertical_tail.arm_m * aero.rudder_force_m2_per_rad,
        );
        Self {
            aero,
            surface_moment_per_rad_pa,
            ..self
        }
    }

    /// The airframe description.
    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }

    /// The derived aerodynamic coefficients.
    pub fn aero(&self) -> &AeroDerivatives {
        &self.aero
    }

    /// The density model.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    /// Mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.airframe.mass.mass_kg
    }

    /// Inertia tensor about the C.G., body axes, kg·m².
    pub fn inertia_body(&self) -> &Matrix3<f64> {
        &self.inertia
    }

    /// Travel of (aileron, elevator, rudder), rad.
    pub fn surface_travel_rad(&self) -> Vector3<f64> {
        self.travel_rad
    }

    /// Body moment per radian of (aileron, elevator, rudder) at dynamic pressure `q̄`, N·m/rad:
    /// roll per δa, pitch per δe, yaw per δr (the diagonal of Γ_act's Jacobian).
    pub fn surface_moment_per_rad(&self, dynamic_pressure_pa: f64) -> Vector3<f64> {
        self.surface_moment_per_rad_pa * dynamic_pressure_pa
    }

    /// Every derivative at an airspeed (at the NED origin's density): the non-dimensional
    /// coefficients and their dimensional values at that dynamic pressure.
    pub fn derivatives_at(&self, airspeed_mps: f64) -> DerivativesAt {
        let af = &self.airframe;
        let d = &self.aero;
        let rho = self.atmosphere.density_kgpm3(0.0);
        let qbar = 0.5 * rho * airspeed_mps * airspeed_mps;
        let (s, b, c) = (af.wing.area_m2, af.wing.span_m, af.wing.chord_m);
        let qs = qbar * s;
        // Rate derivatives are per p̂ = p b / 2V: per rad/s they carry b / 2V (or c / 2V).
        let per_radps = |len: f64| {
            if airspeed_mps > 0.0 {
                len / (2.0 * airspeed_mps)
            } else {
                0.0
            }
        };
        let surfaces = self.surface_moment_per_rad(qbar);
        let cl = if qs > 0.0 {
            (self.mass_kg() * G0_MPS2 / qs).min(d.c_lift_max)
        } else {
            d.c_lift_max
        };
        let c_roll_r = d.c_roll_r_fin + d.c_roll_r_per_c_lift * cl;
        let c_yaw_p = d.c_yaw_p_fin + d.c_yaw_p_per_c_lift * cl;
        let c_yaw_r = d.c_yaw_r + d.c_yaw_r_per_c_lift_squared * cl * cl;
        DerivativesAt {
            airspeed_mps,
            dynamic_pressure_pa: qbar,
            coefficients: *d,
            lift_coefficient: cl,
            lift_per_alpha_n_per_rad: qs * d.c_lift_alpha,
            pitch_moment_per_alpha_nm_per_rad: qs * c * d.c_pitch_alpha,
            pitch_damping_nm_per_radps: qs * c * d.c_pitch_q * per_radps(c),
            lift_per_alpha_rate_n_per_radps: qs * d.c_lift_alpha_dot * per_radps(c),
            pitch_moment_per_alpha_rate_nm_per_radps: qs * c * d.c_pitch_alpha_dot * per_radps(c),
            side_force_per_beta_n_per_rad: qs * d.c_side_beta,
            roll_moment_per_beta_nm_per_rad: qs * b * d.c_roll_beta,
            yaw_moment_per_beta_nm_per_rad: qs * b * d.c_yaw_beta,
            roll_damping_nm_per_radps: qs * b * d.c_roll_p * per_radps(b),
            yaw_damping_nm_per_radps: qs * b * c_yaw_r * per_radps(b),
            roll_moment_per_yaw_rate_nm_per_radps: qs * b * c_roll_r * per_radps(b),
            yaw_moment_per_roll_rate_nm_per_radps: qs * b * c_yaw_p * per_radps(b),
            roll_moment_per_aileron_nm_per_rad: surfaces.x,
            pitch_moment_per_elevator_nm_per_rad: surfaces.y,
            yaw_moment_per_rudder_nm_per_rad: surfaces.z,
        }
    }
}

/// A small deterministic generator (xorshift) so the tests need no RNG crate.
#[cfg(test)]
pub(crate) mod test_rng {
    use super::Environment;
    use crate::state::Controls;
    use nalgebra::Vector3;

    pub(crate) struct Rng(pub(crate) u64);
    impl Rng {
        pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
        pub(crate) fn vec(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
            Vector3::new(
                self.uniform(lo, hi),
                self.uniform(lo, hi),
                self.uniform(lo, hi),
            )
        }
        /// Surfaces within ±0.3 rad, any throttle, a wind of ±3 m/s and gust rates of ±0.5 rad/s.
        pub(crate) fn controls_and_air(&mut self) -> (Controls, Environment) {
            let controls = Controls {
                aileron_rad: self.uniform(-0.3, 0.3),
                elevator_rad: self.uniform(-0.3, 0.3),
                rudder_rad: self.uniform(-0.3, 0.3),
                throttle: self.uniform(0.0, 1.0),
            };
            let env = Environment {
                wind_ned_mps: self.vec(-3.0, 3.0),
                gust_rates_body_radps: self.vec(-0.5, 0.5),
            };
            (controls, env)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames;
    use crate::state::{Controls, State};

    #[test]
    fn every_listed_derivative_matches_the_full_loads() {
        // Each dimensional derivative `derivatives_at` lists against a central difference of the
        // full loads (total body moment, wind-axis force) at several airspeeds. The α̇ terms are
        // held at α̇ = 0 (`loads_at_alpha_rate`) for the other partials, and varied for theirs.
        // The rotor is stopped so that the gyroscopic terms do not enter the rate derivatives.
        let ac = Aircraft::default();
        let env = Environment::default();
        for v in [6.0, 9.0, 15.0] {
            let d = ac.derivatives_at(v);
            assert_eq!(d.coefficients, *ac.aero());
            // At the α of the level-flight C_L the lift-dependent rate terms are taken at.
            let a = ac.aero();
            let alpha0 = (d.lift_coefficient - a.c_lift_0) / a.c_lift_alpha;
            let eval = |alpha: f64, beta: f64, om: Vector3<f64>, u: [f64; 3], alpha_rate: f64| {
                let vel = Vector3::new(
                    v * libm::cos(alpha) * libm::cos(beta),
                    v * libm::sin(beta),
                    v * libm::sin(alpha) * libm::cos(beta),
                );
                let s = State::from_euler(Vector3::zeros(), vel, &Vector3::zeros(), om, 0.0);
                let controls = Controls {
                    aileron_rad: u[0],
                    elevator_rad: u[1],
                    rudder_rad: u[2],
                    throttle: 0.0,
                };
                let l = ac.loads_at_alpha_rate(&s, &controls, &env, alpha_rate);
                let wind = frames::body_to_wind(alpha, beta) * l.force_body_n;
                // (lift, side force, roll, pitch, yaw moments)
                [
                    -wind.z,
                    wind.y,
                    l.moment_body_nm.x,
                    l.moment_body_nm.y,
                    l.moment_body_nm.z,
                ]
            };
            let z = Vector3::zeros();
            let h = 1e-6;
            let fd = |k: usize, plus: [f64; 5], minus: [f64; 5]| (plus[k] - minus[k]) / (2.0 * h);
            let e = |dx: f64, what: usize| match what {
                0 => eval(alpha0 + dx, 0.0, z, [0.0; 3], 0.0),
                1 => eval(alpha0, dx, z, [0.0; 3], 0.0),
                2 => eval(alpha0, 0.0, Vector3::new(dx, 0.0, 0.0), [0.0; 3], 0.0),
                3 => eval(alpha0, 0.0, Vector3::new(0.0, dx, 0.0), [0.0; 3], 0.0),
                4 => eval(alpha0, 0.0, Vector3::new(0.0, 0.0, dx), [0.0; 3], 0.0),
                5 => eval(alpha0, 0.0, z, [dx, 0.0, 0.0], 0.0),
                6 => eval(alpha0, 0.0, z, [0.0, dx, 0.0], 0.0),
                7 => eval(alpha0, 0.0, z, [0.0, 0.0, dx], 0.0),
                _ => eval(alpha0, 0.0, z, [0.0; 3], dx),
            };
            // (listed value, variable, output, name)
            let cases = [
                (d.lift_per_alpha_n_per_rad, 0, 0, "∂L/∂α"),
                (d.pitch_moment_per_alpha_nm_per_rad, 0, 3, "∂M/∂α"),
                (d.side_force_per_beta_n_per_rad, 1, 1, "∂Y/∂β"),
                (d.roll_moment_per_beta_nm_per_rad, 1, 2, "∂L̄/∂β"),
                (d.yaw_moment_per_beta_nm_per_rad, 1, 4, "∂N̄/∂β"),
                (d.roll_damping_nm_per_radps, 2, 2, "∂L̄/∂p"),
                (d.pitch_damping_nm_per_radps, 3, 3, "∂M/∂q"),
                (d.yaw_damping_nm_per_radps, 4, 4, "∂N̄/∂r"),
                (d.roll_moment_per_yaw_rate_nm_per_radps, 4, 2, "∂L̄/∂r"),
                (d.yaw_moment_per_roll_rate_nm_per_radps, 2, 4, "∂N̄/∂p"),
                (d.roll_moment_per_aileron_nm_per_rad, 5, 2, "∂L̄/∂δa"),
                (d.pitch_moment_per_elevator_nm_per_rad, 6, 3, "∂M/∂δe"),
                (d.yaw_moment_per_rudder_nm_per_rad, 7, 4, "∂N̄/∂δr"),
                (d.lift_per_alpha_rate_n_per_radps, 8, 0, "∂L/∂α̇"),
                (d.pitch_moment_per_alpha_rate_nm_per_radps, 8, 3, "∂M/∂α̇"),
            ];
            for (listed, var, out, name) in cases {
                let numeric = fd(out, e(h, var), e(-h, var));
                assert!(
                    (numeric / listed - 1.0).abs() < 1e-6,
                    "{v} m/s {name}: listed {listed}, loads {numeric}"
                );
            }
            let qbar = 0.5 * ac.atmosphere().density_kgpm3(0.0) * v * v;
            assert!((d.dynamic_pressure_pa / qbar - 1.0).abs() < 1e-15);
        }
    }
}
