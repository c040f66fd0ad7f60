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
//! clamped to their travel and the throttle to [0, 1], as the hardware would.

use crate::aero::{AeroDerivatives, AeroInput};
use crate::airframe::Airframe;
use crate::atmosphere::{Atmosphere, G0_MPS2};
use crate::error::DynamicsError;
use crate::frames::{self, AirData, Euler};
use crate::propulsion::PowerPlant;
use crate::rk4::rk4_step;
use crate::state::{Controls, State, zero_if_finite3};
use nalgebra::{Matrix3, Quaternion, Vector3};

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
        DerivativesAt {
            airspeed_mps,
            dynamic_pressure_pa: qbar,
            coefficients: *d,
            lift_per_alpha_n_per_rad: qs * d.c_lift_alpha,
            pitch_moment_per_alpha_nm_per_rad: qs * c * d.c_pitch_alpha,
            pitch_damping_nm_per_radps: qs * c * d.c_pitch_q * per_radps(c),
            lift_per_alpha_rate_n_per_radps: qs * d.c_lift_alpha_dot * per_radps(c),
            pitch_moment_per_alpha_rate_nm_per_radps: qs * c * d.c_pitch_alpha_dot * per_radps(c),
            side_force_per_beta_n_per_rad: qs * d.c_side_beta,
            roll_moment_per_beta_nm_per_rad: qs * b * d.c_roll_beta,
            yaw_moment_per_beta_nm_per_rad: qs * b * d.c_yaw_beta,
            roll_damping_nm_per_radps: qs * b * d.c_roll_p * per_radps(b),
            yaw_damping_nm_per_radps: qs * b * d.c_yaw_r * per_radps(b),
            roll_moment_per_aileron_nm_per_rad: surfaces.x,
            pitch_moment_per_elevator_nm_per_rad: surfaces.y,
            yaw_moment_per_rudder_nm_per_rad: surfaces.z,
        }
    }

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
    fn held_inputs(&self, state: &State, controls: &Controls, env: &Environment) -> HeldInputs {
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
    fn loads_core(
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

    /// The time derivative of the state (Newton–Euler form on the quaternion state).
    pub fn derivative(&self, state: &State, controls: &Controls, env: &Environment) -> State {
        self.derivative_held(state, &self.held_inputs(state, controls, env))
    }

    #[inline(always)]
    fn derivative_held(&self, state: &State, held: &HeldInputs) -> State {
        let rot = rotation_body_to_ned(&state.q_body_to_ned);
        let loads = self.loads_core(state, held, &rot, None);
        let q = state.q_body_to_ned;
        let nu = state.vel_body_mps;
        let om = state.omega_body_radps;
        // Rᵀ (0, 0, g): the third row of R.
        let gravity_body = Vector3::new(rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]) * G0_MPS2;
        State {
            pos_ned_m: rot * nu,
            vel_body_mps: loads.force_body_n * self.inv_mass_per_kg + gravity_body - om.cross(&nu),
            // nalgebra's general product measured faster here than one written out without the
            // zero real part.
            q_body_to_ned: q * Quaternion::from_imag(om) * 0.5,
            omega_body_radps: self
                .inertia_xz
                .angular_acceleration(&om, &loads.moment_body_nm),
            rotor_speed_radps: loads.rotor_accel_radps2,
        }
    }

    /// The paper's Euler–Lagrange accelerations (ξ̈ in NED, η̈) at a state given in generalised
    /// coordinates: position ξ, NED velocity ξ̇, Euler angles η, Euler rates η̇, rotor speed.
    #[allow(clippy::too_many_arguments)]
    pub fn euler_lagrange_accelerations(
        &self,
        xi_ned_m: &Vector3<f64>,
        xi_dot_ned_mps: &Vector3<f64>,
        eta: &Euler,
        eta_dot: &Euler,
        rotor_speed_radps: f64,
        controls: &Controls,
        env: &Environment,
    ) -> (Vector3<f64>, Euler) {
        let r = frames::r_body_to_ned(eta);
        let x = frames::euler_rates_to_body(eta);
        let state = State::from_euler(
            *xi_ned_m,
            r.transpose() * xi_dot_ned_mps,
            eta,
            x * eta_dot,
            rotor_speed_radps,
        );
        let loads = self.loads(&state, controls, env);
        let m = self.mass_kg();
        // (4): m ξ̈ = R (F_p + F_a) + m g e_z.
        let xi_ddot = (r * loads.force_body_n) / m + Vector3::new(0.0, 0.0, G0_MPS2);
        // (9): M η̈ + C η̇ = Xᵀ Γ.
        let mass_matrix = frames::euler_inertia(&self.inertia, eta);
        let tau = x.transpose() * loads.moment_body_nm
            - frames::coriolis(&self.inertia, eta, eta_dot) * eta_dot;
        let eta_ddot = mass_matrix
            .lu()
            .solve(&tau)
            .unwrap_or_else(|| Vector3::repeat(f64::NAN));
        (xi_ddot, eta_ddot)
    }

    /// One RK4 step of `dt` seconds from time `t_s`, with commands and air held over the step.
    ///
    /// The quaternion is re-normalised after the step. A non-finite input or result stops with
    /// [`DynamicsError::Diverged`] carrying the last finite state.
    pub fn step(
        &self,
        t_s: f64,
        state: &State,
        controls: &Controls,
        env: &Environment,
        dt_s: f64,
    ) -> Result<State, DynamicsError> {
        let diverged = |what| DynamicsError::Diverged {
            time_s: t_s,
            what,
            last_good: Box::new(*state),
        };
        // Checked before the step: a NaN throttle would otherwise read as "ESC off".
        if !controls.is_finite() {
            return Err(diverged("non-finite controls"));
        }
        let wind = &env.wind_ned_mps;
        let gust = &env.gust_rates_body_radps;
        if zero_if_finite3(wind) + zero_if_finite3(gust) != 0.0 {
            return Err(diverged("non-finite wind"));
        }
        // The clamped surfaces, their moments per pascal and the wind are the same in all four
        // stages: work them out once.
        let held = self.held_inputs(state, controls, env);
        let next = rk4_step(
            |_t, x: &State| self.derivative_held(x, &held),
            t_s,
            state,
            dt_s,
        )
        .normalized();
        if next.is_finite() {
            return Ok(next);
        }
        // A non-finite state gives a non-finite result: only then find out which it was.
        if !state.is_finite() {
            return Err(diverged("non-finite state"));
        }
        Err(diverged("the step produced a non-finite state"))
    }
}

/// The rotation body → NED of the unit quaternion q / |q| as a matrix, without forming |q|: the
/// RK4 stages carry quaternions that are not exactly unit, and R = I + 2 (w v̂ + v̂²) / |q|² is
/// the rotation of the normalised one.
#[inline]
pub fn rotation_body_to_ned(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let n2 = w * w + x * x + y * y + z * z;
    let s = if n2 > 0.0 { 2.0 / n2 } else { 0.0 };
    // s (x x), not (s x) x: the products form while the division runs.
    let (xx, yy, zz) = (s * (x * x), s * (y * y), s * (z * z));
    let (xy, xz, yz) = (s * (x * y), s * (x * z), s * (y * z));
    let (wx, wy, wz) = (s * (w * x), s * (w * y), s * (w * z));
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// Newton–Euler rigid-body derivative for a body force (no gravity) and moment; gravity is
/// added here. The rotor-speed component of the result is zero.
pub fn rigid_body_derivative(
    mass_kg: f64,
    inertia: &Matrix3<f64>,
    inertia_inv: &Matrix3<f64>,
    state: &State,
    force_body_n: &Vector3<f64>,
    moment_body_nm: &Vector3<f64>,
) -> State {
    let rot = rotation_body_to_ned(&state.q_body_to_ned);
    let q = state.q_body_to_ned;
    let nu = state.vel_body_mps;
    let om = state.omega_body_radps;
    // Rᵀ (0, 0, g): the third row of R.
    let gravity_body = Vector3::new(rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]) * G0_MPS2;
    let q_dot = q * Quaternion::from_imag(om) * 0.5;
    State {
        pos_ned_m: rot * nu,
        vel_body_mps: force_body_n / mass_kg + gravity_body - om.cross(&nu),
        q_body_to_ned: q_dot,
        omega_body_radps: inertia_inv * (moment_body_nm - om.cross(&(inertia * om))),
        rotor_speed_radps: 0.0,
    }
}

/// The inertia tensor of an airplane symmetric about its x–z plane, I = [[A, 0, −E], [0, B, 0],
/// [−E, 0, C]] (the only kind an airframe file describes), and its inverse in closed form:
/// Euler's equation I Ω̇ = Γ − Ω × I Ω then costs a third of the general 3 × 3 products.
#[derive(Debug, Clone, Copy)]
struct XzInertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    ixz: f64,
    /// I⁻¹ = [[C/Δ, 0, E/Δ], [0, 1/B, 0], [E/Δ, 0, A/Δ]], Δ = AC − E².
    inv_xx: f64,
    inv_yy: f64,
    inv_zz: f64,
    inv_xz: f64,
}

impl XzInertia {
    fn new(airframe: &Airframe) -> Self {
        let m = &airframe.mass;
        let (a, b, c, e) = (m.ixx_kgm2, m.iyy_kgm2, m.izz_kgm2, m.ixz_kgm2);
        // A validated airframe has a positive-definite tensor, so Δ > 0 and B > 0.
        let det = a * c - e * e;
        Self {
            ixx: a,
            iyy: b,
            izz: c,
            ixz: e,
            inv_xx: c / det,
            inv_yy: 1.0 / b,
            inv_zz: a / det,
            inv_xz: e / det,
        }
    }

    /// Ω̇ = I⁻¹ (Γ − Ω × I Ω), rad/s².
    #[inline(always)]
    fn angular_acceleration(&self, om: &Vector3<f64>, moment_nm: &Vector3<f64>) -> Vector3<f64> {
        let h = Vector3::new(
            self.ixx * om.x - self.ixz * om.z,
            self.iyy * om.y,
            self.izz * om.z - self.ixz * om.x,
        );
        let m = moment_nm - om.cross(&h);
        Vector3::new(
            self.inv_xx * m.x + self.inv_xz * m.z,
            self.inv_yy * m.y,
            self.inv_xz * m.x + self.inv_zz * m.z,
        )
    }
}

/// Inputs held over one step (see `Aircraft::held_inputs`).
#[derive(Debug, Clone, Copy)]
struct HeldInputs {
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
    use crate::frames::euler_rates_to_body_dot;
    use crate::propulsion;

    /// A small deterministic generator (xorshift) so the tests need no RNG crate.
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
        fn vec(&mut self, lo: f64, hi: f64) -> Vector3<f64> {
            Vector3::new(
                self.uniform(lo, hi),
                self.uniform(lo, hi),
                self.uniform(lo, hi),
            )
        }
    }

    #[test]
    fn the_plane_symmetric_inertia_solves_eulers_equation_as_the_full_tensor_does() {
        // A large product of inertia, so that a sign or a swapped entry shows.
        let mut af = Airframe::default();
        af.mass.ixz_kgm2 = 0.4 * af.mass.ixx_kgm2.min(af.mass.izz_kgm2);
        let inertia = af.inertia_body();
        let inverse = inertia.try_inverse().expect("positive definite");
        let xz = XzInertia::new(&af);
        let mut rng = Rng(7);
        for _ in 0..100 {
            let om = rng.vec(-5.0, 5.0);
            let moment = rng.vec(-2.0, 2.0);
            let full = inverse * (moment - om.cross(&(inertia * om)));
            let fast = xz.angular_acceleration(&om, &moment);
            assert!(
                (fast - full).norm() <= 1e-12 * full.norm(),
                "{fast} vs {full}"
            );
        }
    }

    #[test]
    fn euler_lagrange_and_newton_euler_agree() {
        let ac = Aircraft::default();
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for _ in 0..200 {
            let eta = Vector3::new(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.4, 1.4),
                rng.uniform(-3.0, 3.0),
            );
            let eta_dot = rng.vec(-2.0, 2.0);
            let xi = rng.vec(-100.0, 100.0);
            let r = frames::r_body_to_ned(&eta);
            let nu = Vector3::new(
                rng.uniform(4.0, 20.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 3.0),
            );
            let xi_dot = r * nu;
            let rotor = rng.uniform(0.0, 900.0);
            let controls = Controls {
                aileron_rad: rng.uniform(-0.3, 0.3),
                elevator_rad: rng.uniform(-0.3, 0.3),
                rudder_rad: rng.uniform(-0.3, 0.3),
                throttle: rng.uniform(0.0, 1.0),
            };
            let env = Environment {
                wind_ned_mps: rng.vec(-3.0, 3.0),
                gust_rates_body_radps: rng.vec(-0.5, 0.5),
            };
            let (xi_ddot, eta_ddot) = ac
                .euler_lagrange_accelerations(&xi, &xi_dot, &eta, &eta_dot, rotor, &controls, &env);

            let x = frames::euler_rates_to_body(&eta);
            let state = State::from_euler(xi, nu, &eta, x * eta_dot, rotor);
            let dot = ac.derivative(&state, &controls, &env);
            let omega = state.omega_body_radps;
            let xi_ddot_ne = r * (dot.vel_body_mps + omega.cross(&nu));
            let eta_ddot_ne = x
                .lu()
                .solve(&(dot.omega_body_radps - euler_rates_to_body_dot(&eta, &eta_dot) * eta_dot))
                .unwrap();
            let scale = 1.0 + xi_ddot.norm();
            assert!(
                (xi_ddot - xi_ddot_ne).norm() < 1e-9 * scale,
                "{xi_ddot} vs {xi_ddot_ne}"
            );
            let scale = 1.0 + eta_ddot.norm();
            assert!(
                (eta_ddot - eta_ddot_ne).norm() < 1e-9 * scale,
                "{eta_ddot} vs {eta_ddot_ne}"
            );
        }
    }

    fn torque_free(
        inertia: Matrix3<f64>,
        omega0: Vector3<f64>,
        seconds: f64,
        dt: f64,
    ) -> Vec<State> {
        let inv = inertia.try_inverse().unwrap();
        let mut s = State::from_euler(
            Vector3::zeros(),
            Vector3::zeros(),
            &Vector3::zeros(),
            omega0,
            0.0,
        );
        let mut out = vec![s];
        let steps = (seconds / dt).round() as usize;
        for i in 0..steps {
            s = rk4_step(
                |_t, x: &State| {
                    let mut d = rigid_body_derivative(
                        1.0,
                        &inertia,
                        &inv,
                        x,
                        &Vector3::zeros(),
                        &Vector3::zeros(),
                    );
                    // No gravity either: a free body.
                    d.vel_body_mps = -x.omega_body_radps.cross(&x.vel_body_mps);
                    d
                },
                i as f64 * dt,
                &s,
                dt,
            )
            .normalized();
            out.push(s);
        }
        out
    }

    #[test]
    fn torque_free_body_conserves_energy_and_momentum() {
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.025, 0.032, 0.055));
        let omega0 = Vector3::new(1.0, 2.0, -1.5);
        let states = torque_free(inertia, omega0, 10.0, 1e-3);
        let energy = |s: &State| 0.5 * s.omega_body_radps.dot(&(inertia * s.omega_body_radps));
        // |h| is frame-independent; h in NED is conserved as a vector too.
        let h_ned = |s: &State| s.attitude() * (inertia * s.omega_body_radps);
        let (e0, h0) = (energy(&states[0]), h_ned(&states[0]));
        let worst = |f: &dyn Fn(&State) -> f64| states.iter().map(f).fold(0.0, f64::max);
        let energy_err = worst(&|s| ((energy(s) - e0) / e0).abs());
        let h_norm_err = worst(&|s| ((h_ned(s).norm() - h0.norm()) / h0.norm()).abs());
        let h_vec_err = worst(&|s| (h_ned(s) - h0).norm() / h0.norm());
        // Over 10 s at 1 ms: measured 1.2e-14 (energy), 6.9e-15 (|h|) and 2.3e-13 (the vector
        // h_NED, which the test used to hold only to 1e-7). Held to 1e-11, well above round-off
        // growth and far below any integration defect.
        assert!(energy_err < 1e-11, "energy {energy_err:e}");
        assert!(h_norm_err < 1e-11, "|h| {h_norm_err:e}");
        assert!(h_vec_err < 1e-11, "h_NED {h_vec_err:e}");
    }

    #[test]
    fn rotation_about_the_intermediate_axis_flips() {
        // Dzhanibekov: spin about the intermediate axis (y) with a tiny perturbation.
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.025, 0.032, 0.055));
        let states = torque_free(inertia, Vector3::new(1e-3, 5.0, 1e-3), 20.0, 1e-3);
        let q0 = states[0].omega_body_radps.y;
        let min_q = states
            .iter()
            .map(|s| s.omega_body_radps.y)
            .fold(f64::MAX, f64::min);
        assert!(
            min_q < -0.9 * q0,
            "the spin about y never reversed (min {min_q})"
        );
        // Spin about the major axis (z) stays put.
        let states = torque_free(inertia, Vector3::new(1e-3, 1e-3, 5.0), 20.0, 1e-3);
        assert!(states.iter().all(|s| s.omega_body_radps.z > 4.9));
    }

    #[test]
    fn every_listed_derivative_matches_the_full_loads() {
        // Each dimensional derivative `derivatives_at` lists against a central difference of the
        // full loads (total body moment, wind-axis force) at several airspeeds. The α̇ terms are
        // held at α̇ = 0 (`loads_at_alpha_rate`) for the other partials, and varied for theirs.
        // The rotor is stopped so that the gyroscopic terms do not enter the rate derivatives.
        let ac = Aircraft::default();
        let env = Environment::default();
        let alpha0 = 0.05;
        for v in [6.0, 9.0, 15.0] {
            let d = ac.derivatives_at(v);
            assert_eq!(d.coefficients, *ac.aero());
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
            let controls = Controls {
                aileron_rad: rng.uniform(-0.3, 0.3),
                elevator_rad: rng.uniform(-0.3, 0.3),
                rudder_rad: rng.uniform(-0.3, 0.3),
                throttle: rng.uniform(0.0, 1.0),
            };
            let env = Environment {
                wind_ned_mps: rng.vec(-3.0, 3.0),
                gust_rates_body_radps: rng.vec(-0.5, 0.5),
            };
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
    fn rotation_matrix_is_that_of_the_normalised_quaternion() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for _ in 0..500 {
            let q = Quaternion::new(
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            );
            let reference = nalgebra::UnitQuaternion::new_normalize(q)
                .to_rotation_matrix()
                .into_inner();
            assert!((rotation_body_to_ned(&q) - reference).amax() < 1e-14);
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

    #[test]
    fn non_finite_state_is_an_error() {
        let ac = Aircraft::default();
        let mut s = State::from_euler(
            Vector3::zeros(),
            Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            Vector3::zeros(),
            500.0,
        );
        let env = Environment::default();
        s.omega_body_radps.x = f64::NAN;
        let err = ac
            .step(1.5, &s, &Controls::default(), &env, 1e-3)
            .unwrap_err();
        let DynamicsError::Diverged { time_s, .. } = err;
        assert_eq!(time_s, 1.5);
        let good = State::from_euler(
            Vector3::zeros(),
            Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            Vector3::zeros(),
            500.0,
        );
        let bad_controls = Controls {
            throttle: f64::INFINITY,
            ..Controls::default()
        };
        assert!(ac.step(0.0, &good, &bad_controls, &env, 1e-3).is_err());
        // A state that overflows in one step is caught and the last good state kept.
        let mut huge = good;
        huge.vel_body_mps.x = 1e300;
        match ac.step(0.0, &huge, &Controls::default(), &env, 1e-3) {
            Err(DynamicsError::Diverged { last_good, .. }) => assert_eq!(*last_good, huge),
            Ok(s) => panic!("overflow not detected: {s:?}"),
        }
        // Every one of the 14 components, each of inf, −inf and NaN, is named as the state's
        // fault; a NaN throttle (which the motor model would read as "off") and a NaN gust are
        // named as theirs.
        let what = |r: Result<State, DynamicsError>| match r {
            Err(DynamicsError::Diverged { what, .. }) => what,
            Ok(_) => "accepted",
        };
        for i in 0..14 {
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let mut s = good;
                match i {
                    0..=2 => s.pos_ned_m[i] = bad,
                    3..=5 => s.vel_body_mps[i - 3] = bad,
                    6..=9 => s.q_body_to_ned.coords[i - 6] = bad,
                    10..=12 => s.omega_body_radps[i - 10] = bad,
                    _ => s.rotor_speed_radps = bad,
                }
                assert!(!s.is_finite());
                let w = what(ac.step(0.0, &s, &Controls::default(), &env, 1e-3));
                assert_eq!(w, "non-finite state", "component {i} = {bad}");
            }
        }
        let nan_throttle = Controls {
            throttle: f64::NAN,
            ..Controls::default()
        };
        let w = what(ac.step(0.0, &good, &nan_throttle, &env, 1e-3));
        assert_eq!(w, "non-finite controls");
        let gusty = Environment {
            gust_rates_body_radps: Vector3::new(0.0, f64::NAN, 0.0),
            ..Environment::default()
        };
        let w = what(ac.step(0.0, &good, &Controls::default(), &gusty, 1e-3));
        assert_eq!(w, "non-finite wind");
        // Large but finite values are finite.
        let mut big = good;
        big.pos_ned_m = Vector3::new(1e307, -1e307, 1e307);
        assert!(big.is_finite());
    }
}
