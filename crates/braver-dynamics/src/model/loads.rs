//! The forces and moments on the airplane (paper eqs. (4)–(9): F = F_p + F_a with
//! F_a = Bᵀ(−D, Y, −L), and Γ = Γ_act + Γ_rot + Γ_gyro + Γ_a), with the α̇ terms closed exactly
//! (see the model's module notes), written for speed: they run four times per RK4 step.

use super::{Aircraft, Environment, Loads, rotation_body_to_ned};
use crate::aero::AeroInput;
use crate::atmosphere::G0_MPS2;
use crate::frames::{self, AirData};
use crate::state::{Controls, State};
use nalgebra::{Matrix3, Vector3};

impl Aircraft {
    /// Forces and moments at a state, for given commands and air, with α̇ solved for (see the
    /// module notes).
    pub fn loads(&self, state: &State, controls: &Controls, env: &Environment) -> Loads {
        self.loads_with(state, controls, env, None)
    }

    /// Forces and moments with the α̇ terms evaluated at a given α̇ instead of the solved one
    /// (for linearisations that treat α̇ as an input, and for checking the α̇ derivatives).
    pub fn loads_at_alpha_rate(
        &self,
        state: &State,
        controls: &Controls,
        env: &Environment,
        alpha_rate_radps: f64,
    ) -> Loads {
        self.loads_with(state, controls, env, Some(alpha_rate_radps))
    }

    fn loads_with(
        &self,
        state: &State,
        controls: &Controls,
        env: &Environment,
        alpha_rate: Option<f64>,
    ) -> Loads {
        let held = self.held_inputs(state, controls, env);
        let rot = rotation_body_to_ned(&state.q_body_to_ned);
        self.loads_core(state, &held, &rot, alpha_rate)
    }

    /// What stays fixed over a step (and so over its four RK4 stages): the clamped surface
    /// deflections, their moments per pascal of dynamic pressure, the throttle, the wind, and
    /// the air density's tangent line at the step's start (`state`): within the centimetre
    /// a millisecond's step climbs it is the ISA density to 4e-13 of it
    /// ([`Atmosphere::density_and_slope`]), and it saves the power law in each stage.
    #[inline]
    pub(super) fn held_inputs(
        &self,
        state: &State,
        controls: &Controls,
        env: &Environment,
    ) -> HeldInputs {
        let down_m = state.pos_ned_m.z;
        let (density_kgpm3, density_slope) = self.atmosphere.density_and_slope(down_m);
        let t = &self.travel_rad;
        let da = controls.aileron_rad.clamp(-t.x, t.x);
        let de = controls.elevator_rad.clamp(-t.y, t.y);
        let dr = controls.rudder_rad.clamp(-t.z, t.z);
        let per = &self.surface_moment_per_rad_pa;
        HeldInputs {
            elevator_rad: de,
            rudder_rad: dr,
            throttle: controls.throttle,
            surface_moment_per_pa: Vector3::new(per.x * da, per.y * de, per.z * dr),
            wind_ned_mps: env.wind_ned_mps,
            gust_rates_body_radps: env.gust_rates_body_radps,
            down_m,
            density_kgpm3,
            density_slope,
        }
    }

    /// The loads, given the held inputs and the body-to-NED rotation of the state.
    ///
    /// Written for speed (it runs four times per RK4 step): the trigonometric functions of α
    /// and β come from the velocity components, B(α, β)ᵀ is applied in closed form, and
    /// gravity in body axes is the rotation's third row.
    #[inline(always)]
    pub(super) fn loads_core(
        &self,
        state: &State,
        held: &HeldInputs,
        rot: &Matrix3<f64>,
        alpha_rate: Option<f64>,
    ) -> Loads {
        let af = &self.airframe;
        let v_rel = state.vel_body_mps - rot.tr_mul(&held.wind_ned_mps);
        let (u, vy, w) = (v_rel.x, v_rel.y, v_rel.z);
        let v_xz2 = u * u + w * w;
        let v2 = v_xz2 + vy * vy;
        let v_xz = v_xz2.sqrt();
        let v = v2.sqrt();
        // cos/sin of α and β from the components: α = atan2(w, u), β = asin(v / V). 1/V is
        // √(V²)·(1/V²): the root and the division run side by side, not one after the other
        // (this stage is a chain of dependent operations, and its length is the step's time).
        let inv_v = v * (1.0 / v2);
        let inv_xz = v_xz * (1.0 / v_xz2);
        let (air, sa, ca, sb, cb) = if v < 1e-9 {
            (AirData::at_rest(v), 0.0, 1.0, 0.0, 1.0)
        } else if v_xz2 == 0.0 {
            // Pure sideslip: α = atan2(0, 0) = 0, β = ±90°.
            let air = AirData {
                airspeed_mps: v,
                alpha_rad: 0.0,
                beta_rad: libm::atan2(vy, 0.0),
            };
            (air, 0.0, 1.0, vy.signum(), 0.0)
        } else {
            // In forward flight |w| ≤ u and |v| ≤ V_xz: the ratios go straight to the arctangent
            // kernel; other attitudes of the airflow take the general atan2.
            let alpha_rad = if u > 0.0 && w.abs() <= u {
                frames::atan_within_unit(w / u)
            } else {
                frames::atan2(w, u)
            };
            let beta_rad = if vy.abs() <= v_xz {
                frames::atan_within_unit(vy * inv_xz)
            } else {
                frames::atan2(vy, v_xz)
            };
            let air = AirData {
                airspeed_mps: v,
                alpha_rad,
                beta_rad,
            };
            (air, w * inv_xz, u * inv_xz, vy * inv_v, v_xz * inv_v)
        };
        let rho = held.density_kgpm3 + held.density_slope * (state.pos_ned_m.z - held.down_m);
        // From V², not V: the dynamic pressure need not wait for the square root.
        let qbar = 0.5 * rho * v2;

        let (b, c, s) = (af.wing.span_m, af.wing.chord_m, af.wing.area_m2);
        let inv_2v = if v > 1e-6 { 0.5 * inv_v } else { 0.0 };
        let om = state.omega_body_radps;
        // Rates relative to the air: the rotational gusts enter only the aerodynamic terms.
        let om_air = om - held.gust_rates_body_radps;
        let coeffs = self.aero.coefficients_trig(
            &AeroInput {
                alpha_rad: air.alpha_rad,
                beta_rad: air.beta_rad,
                p_hat: om_air.x * b * inv_2v,
                q_hat: om_air.y * c * inv_2v,
                r_hat: om_air.z * b * inv_2v,
                elevator_rad: held.elevator_rad,
                rudder_rad: held.rudder_rad,
            },
            sa,
            ca,
        );
        let qs = qbar * s;
        // Bᵀ (−D, Y, −L), with B(α, β) of `frames::body_to_wind`.
        let (fx, fy, fz) = (-coeffs.c_drag * qs, coeffs.c_side * qs, -coeffs.c_lift * qs);
        let force_aero = Vector3::new(
            ca * cb * fx - ca * sb * fy - sa * fz,
            sb * fx + cb * fy,
            sa * cb * fx - sa * sb * fy + ca * fz,
        );

        let prop = &af.propulsion;
        let wr = state.rotor_speed_radps;
        let axial_mps = u.max(0.0);
        let thrust = self.power.thrust_n(wr, axial_mps, rho);
        let (rotor_accel, motor_torque) =
            self.power.rotor_dynamics(held.throttle, wr, axial_mps, rho);

        // α̇ terms. The lift per α̇, k = q̄ S C_Lα̇ c / 2V (N per rad/s), along the lift's body
        // direction (sin α, 0, −cos α).
        let k_lift = qs * self.aero.c_lift_alpha_dot * c * inv_2v;
        let alpha_rate_factor = 1.0 / (1.0 + k_lift * self.inv_mass_per_kg * inv_xz);
        let alpha_rate = match alpha_rate {
            Some(rate) => rate,
            None if v_xz > 1e-6 => {
                // Only the x and z components of ν̇_r enter α̇.
                // α̇ = α̇₀ / (1 + k / (m V_xz)), α̇₀ = (u a_z − w a_x) / V_xz². Drag and side
                // force have no share in u a_z − w a_x (u = V_xz cos α, w = V_xz sin α: both
                // are along (cos α cos β, ·, sin α cos β)), and the lift's is −V_xz L / m. So
                // α̇ waits only on C_L, not on the whole force, and the rest is formed early:
                // the stage's time is the length of the chain through α.
                let (gx, gz) = (rot[(2, 0)] * G0_MPS2, rot[(2, 2)] * G0_MPS2);
                let inv_m = self.inv_mass_per_kg;
                let ax_rest = thrust * inv_m + gx - (om.y * w - om.z * vy);
                let az_rest = gz - (om.x * vy - om.y * u);
                let per_lift = qs * inv_m * inv_xz * alpha_rate_factor;
                (u * az_rest - w * ax_rest) * (inv_xz * inv_xz * alpha_rate_factor)
                    - coeffs.c_lift * per_lift
            }
            None => 0.0,
        };
        let lift_rate = k_lift * alpha_rate;
        // Written out: adding zeros is not free in floating point (−0 + 0 = +0).
        let force_aero = Vector3::new(
            force_aero.x + sa * lift_rate,
            force_aero.y,
            force_aero.z - ca * lift_rate,
        );
        let c_pitch = coeffs.c_pitch + self.aero.c_pitch_alpha_dot * alpha_rate * c * inv_2v;

        let moment_aero = Vector3::new(b * coeffs.c_roll, c * c_pitch, b * coeffs.c_yaw) * qs;
        let moment_surfaces = held.surface_moment_per_pa * qbar;
        // The rotor's angular momentum h = ±I_r ω_r x_B (sign by the sense of rotation). The
        // motor's reaction on the airframe is −τ_m = −(I_r ω̇_r + Q) about the spin axis (the
        // paper's Γ_rot and the propeller's drag torque), the gyroscopic moment −Ω × h. The
        // paper's Γ_rot + Γ_gyro = (I_r ω̇_r, r I_r ω_r, −q I_r ω_r) is the counter-clockwise
        // case without the drag torque.
        let sense = prop.rotation.axis_sign();
        let ir = prop.rotor_inertia_kgm2 * sense;
        let moment_rotor = Vector3::new(-sense * motor_torque, -om.z * ir * wr, om.y * ir * wr);

        Loads {
            force_body_n: Vector3::new(force_aero.x + thrust, force_aero.y, force_aero.z),
            moment_body_nm: moment_surfaces + moment_aero + moment_rotor,
            moment_surfaces_nm: moment_surfaces,
            moment_aero_nm: moment_aero,
            moment_rotor_nm: moment_rotor,
            air,
            dynamic_pressure_pa: qbar,
            density_kgpm3: rho,
            thrust_n: thrust,
            rotor_accel_radps2: rotor_accel,
            motor_torque_nm: motor_torque,
            alpha_rate_radps: alpha_rate,
        }
    }
}

/// Inputs held over one step (see `Aircraft::held_inputs`).
#[derive(Debug, Clone, Copy)]
pub(super) struct HeldInputs {
    elevator_rad: f64,
    rudder_rad: f64,
    throttle: f64,
    surface_moment_per_pa: Vector3<f64>,
    wind_ned_mps: Vector3<f64>,
    gust_rates_body_radps: Vector3<f64>,
    /// Where the density's line touches: the step's start, m down.
    down_m: f64,
    /// The density there, kg/m³, and its slope, kg/m³ per m down.
    density_kgpm3: f64,
    density_slope: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airframe::Airframe;
    use crate::model::test_rng::Rng;
    use crate::propulsion;

    #[test]
    fn the_solved_alpha_rate_is_the_one_the_motion_produces() {
        // No algebraic loop left open: the α̇ inside the loads equals the α̇ of the resulting
        // derivative, ν̇_r = ν̇ + Ω × Rᵀ w for a wind held in NED.
        let ac = Aircraft::default();
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        for _ in 0..200 {
            let eta = Vector3::new(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.2, 1.2),
                rng.uniform(-3.0, 3.0),
            );
            let nu = Vector3::new(
                rng.uniform(4.0, 20.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-3.0, 3.0),
            );
            let state = State::from_euler(
                Vector3::zeros(),
                nu,
                &eta,
                rng.vec(-2.0, 2.0),
                rng.uniform(0.0, 900.0),
            );
            let (controls, env) = rng.controls_and_air();
            let loads = ac.loads(&state, &controls, &env);
            let dot = ac.derivative(&state, &controls, &env);
            let wind_body = state.attitude().inverse_transform_vector(&env.wind_ned_mps);
            let v_rel = nu - wind_body;
            let a_rel = dot.vel_body_mps + state.omega_body_radps.cross(&wind_body);
            let alpha_rate =
                (v_rel.x * a_rel.z - v_rel.z * a_rel.x) / (v_rel.x * v_rel.x + v_rel.z * v_rel.z);
            assert!(
                (alpha_rate - loads.alpha_rate_radps).abs() < 1e-10 * (1.0 + alpha_rate.abs()),
                "{alpha_rate} vs {}",
                loads.alpha_rate_radps
            );
        }
    }

    #[test]
    fn fast_loads_equal_the_textbook_evaluation() {
        // The step's loads use trigonometric values from the velocity components and Bᵀ in
        // closed form; here they are recomputed the long way (atan2, asin, B(α, β) as a matrix,
        // a normalised quaternion rotation) over a wide range of states, including post-stall
        // and reversed flow.
        let ac = Aircraft::default();
        let af = ac.airframe();
        let mut rng = Rng(0x0DDB_1A5E_5BAD_5EED);
        for _ in 0..500 {
            let nu = Vector3::new(
                rng.uniform(-5.0, 25.0),
                rng.uniform(-8.0, 8.0),
                rng.uniform(-10.0, 10.0),
            );
            let eta = rng.vec(-1.4, 1.4);
            let mut state = State::from_euler(
                rng.vec(-50.0, 50.0),
                nu,
                &eta,
                rng.vec(-3.0, 3.0),
                rng.uniform(0.0, 900.0),
            );
            state.q_body_to_ned *= rng.uniform(0.9, 1.1);
            let controls = Controls {
                aileron_rad: rng.uniform(-0.5, 0.5),
                elevator_rad: rng.uniform(-0.5, 0.5),
                rudder_rad: rng.uniform(-0.5, 0.5),
                throttle: rng.uniform(0.0, 1.0),
            };
            let env = Environment {
                wind_ned_mps: rng.vec(-4.0, 4.0),
                gust_rates_body_radps: rng.vec(-0.5, 0.5),
            };
            let fast = ac.loads_at_alpha_rate(&state, &controls, &env, 0.0);

            let r = nalgebra::UnitQuaternion::new_normalize(state.q_body_to_ned);
            let v_rel = state.vel_body_mps - r.inverse_transform_vector(&env.wind_ned_mps);
            let air = AirData::from_relative_velocity(&v_rel);
            let v = air.airspeed_mps;
            let qs =
                0.5 * ac.atmosphere().density_kgpm3(state.pos_ned_m.z) * v * v * af.wing.area_m2;
            let t = ac.surface_travel_rad();
            let (b, c) = (af.wing.span_m, af.wing.chord_m);
            let om = state.omega_body_radps - env.gust_rates_body_radps;
            let k = ac.aero().coefficients(&AeroInput {
                alpha_rad: air.alpha_rad,
                beta_rad: air.beta_rad,
                p_hat: om.x * b / (2.0 * v),
                q_hat: om.y * c / (2.0 * v),
                r_hat: om.z * b / (2.0 * v),
                elevator_rad: controls.elevator_rad.clamp(-t.y, t.y),
                rudder_rad: controls.rudder_rad.clamp(-t.z, t.z),
            });
            let force = frames::body_to_wind(air.alpha_rad, air.beta_rad).transpose()
                * Vector3::new(-k.c_drag, k.c_side, -k.c_lift)
                * qs
                + Vector3::new(fast.thrust_n, 0.0, 0.0);
            let moment = Vector3::new(b * k.c_roll, c * k.c_pitch, b * k.c_yaw) * qs;
            assert!((fast.air.alpha_rad - air.alpha_rad).abs() < 1e-12);
            assert!((fast.air.beta_rad - air.beta_rad).abs() < 1e-12);
            assert!((fast.force_body_n - force).norm() < 1e-12 * (1.0 + force.norm()));
            assert!((fast.moment_aero_nm - moment).norm() < 1e-12 * (1.0 + moment.norm()));
        }
    }

    #[test]
    fn propeller_rotation_sets_the_gyroscopic_signs() {
        // Counter-clockwise seen from behind gives the paper's Γ_rot + Γ_gyro =
        // (I_r ω̇_r, r I_r ω_r, −q I_r ω_r); the standard clockwise tractor the opposite, so that
        // pitching nose up yaws it to the right (the pilot's rule for a clockwise propeller).
        use crate::airframe::PropellerRotation;
        let (q, r, wr) = (0.8, -0.3, 700.0);
        let state = State::from_euler(
            Vector3::zeros(),
            Vector3::new(9.0, 0.0, 0.4),
            &Vector3::zeros(),
            Vector3::new(0.1, q, r),
            wr,
        );
        let controls = Controls {
            throttle: 0.9,
            ..Controls::default()
        };
        let env = Environment::default();
        let mut ccw = Airframe::default();
        ccw.propulsion.rotation = PropellerRotation::CounterClockwiseFromBehind;
        let ccw = Aircraft::new(ccw);
        let cw = Aircraft::default();
        assert_eq!(
            cw.airframe().propulsion.rotation,
            PropellerRotation::ClockwiseFromBehind
        );
        let l = ccw.loads(&state, &controls, &env);
        let prop = &ccw.airframe().propulsion;
        let ir = prop.rotor_inertia_kgm2;
        // The paper's Γ_rot + Γ_gyro, plus the propeller's drag torque Q about the spin axis.
        let drag = propulsion::propeller_torque_nm(prop, wr, 9.0, l.density_kgpm3);
        assert!(drag > 0.01, "{drag}");
        let paper = Vector3::new(ir * l.rotor_accel_radps2 + drag, r * ir * wr, -q * ir * wr);
        assert!((l.motor_torque_nm - (ir * l.rotor_accel_radps2 + drag)).abs() < 1e-15);
        assert!(
            (l.moment_rotor_nm - paper).norm() < 1e-15,
            "{}",
            l.moment_rotor_nm
        );
        let l_cw = cw.loads(&state, &controls, &env);
        assert!((l_cw.moment_rotor_nm + paper).norm() < 1e-15);
        assert!(l_cw.moment_rotor_nm.z > 0.0 && q > 0.0);
    }
}
