//! The flight controller: the paper's saturated attitude law (15) with the outer loops a pilot
//! needs (altitude, heading and airspeed hold), allocated to the Braver's surfaces and motor.
//!
//! One [`FlightController::update`] is one control law evaluation: it takes a [`Measurement`], returns
//! the actuator [`Controls`], and allocates nothing, locks nothing and never blocks (a test
//! with a counting allocator checks it).
//!
//! The paper's feedback linearisation (10) makes η̈ = Γ̄ only if Γ is the *whole* moment, so
//! the airframe's own moments must be taken into account. The controller evaluates them with
//! the airframe model at the measured airspeed, rates and rotor speed. The angle of attack and
//! sideslip they need come from the accelerometers, not from vanes: the specific force is the
//! aerodynamic force over the mass, so its z component gives the lift coefficient (hence α
//! through the lift curve) and its y component the side force (hence β through C_Yβ). Two
//! simpler choices were tried and failed in simulation: α = θ − γ from a 5 Hz GPS drove the
//! airplane into a stall, and leaving α and β at trim let the uncancelled dihedral couple the
//! roll loop into a Dutch-roll limit cycle.
//!
//! Two ways of using them ([`AttitudeLaw`]):
//! - [`AttitudeLaw::Paper`], the paper's (10): the ailerons and elevator cancel *all* of them,
//!   including the natural rate damping (~30 1/s in roll and ~13 1/s in pitch on this light
//!   airplane) and the pitch stiffness, and law (15) alone shapes the loop. The cancellation is
//!   only as good as the model and the Pitot: the damping moment it cancels scales with V while
//!   the aileron power it divides by scales with V², so a Pitot reading low, or a real C_lp or
//!   C_lδa 20 % off the model, leaves a roll damping of a few 1/s or a negative one. And the
//!   airplane damps the rate *relative to the air*, p − p_gust, while the law cancels the
//!   inertial one, so a rotational gust meets only the law's 4.8 1/s.
//! - [`AttitudeLaw::NaturalDamping`] (the default) keeps the airplane's own damping of the
//!   Euler rates φ̇ and θ̇ and its pitch stiffness about the trim angle of attack, and cancels
//!   the rest (the trim moment, dihedral, roll due to yaw rate, the motor's torque, and the
//!   damping of the roll and pitch rates X(η)(ψ̇, 0, 0) that a turn at the measured ψ̇ needs).
//!   The Lyapunov argument covers exactly this: one roll axis, φ̇ = p, the aileron unsaturated
//!   and the other moments cancelled by a correct model; then `φ̈ = Γ̄ − d φ̇` with the
//!   airplane's d > 0 and `V̇ = −k_s2 φ̇ tanh φ̇ − d φ̇² ≤ 0` whatever d is, and an error in q̄
//!   or the aileron power scales Γ̄ (its gains) and leaves it of the same form; the damping is
//!   the airplane's own, gusts included. It covers neither saturated flight (its bound
//!   I_xx (k_s1 + k_s2) is about twice the aileron's authority at 7 m/s) nor both axes
//!   together in turns and climbs; there the bank and pitch errors are measured
//!   (`tests/attitude_turns.rs`, docs/onboard.md). In pitch the kept
//!   stiffness `−s (α − α_trim)` couples θ to the flight path, which (12) does not cover; it is
//!   kept because cancelling it needs α from the accelerometers through the model's lift curve,
//!   and in the ±20 % Monte Carlo that cancellation made the success rate 69 % (pitch
//!   k_s1 = 9) against 93.5 % keeping it (k_s1 = 20; 200 runs each; the failures altitude-hold
//!   errors). The price is that k_s1 must be larger to give the same bandwidth against the
//!   natural damping (the defaults are
//!   [`Gains::default`]'s), and that the pitch droops from its set-point while α is away from
//!   trim (`attitude-steps` holds its altitude worse, docs/model.md).
//!
//! In yaw the airplane keeps its natural weathercock stability and damping; the rudder is held
//! at trim unless the yaw gains are set. The thrust asked by the airspeed loop is turned into a
//! throttle through the propeller model.

use crate::core::guidance::L1Params;
use crate::core::measurement::Measurement;
use braver_control::attitude::{AttitudeGains, AttitudeStatus, Surfaces, attitude_law};
use braver_control::outer::{AirspeedHold, AltitudeHold, HeadingHold};
use braver_dynamics::frames::euler_rates_to_body;
use braver_dynamics::trim::Trim;
use braver_dynamics::{Aircraft, Controls, Environment, State, propulsion};
use nalgebra::{Matrix3, Vector3};

pub use crate::core::mode::{MODE_NAMES, Mode, Targets};

/// How the attitude law meets the airframe's own moments (module notes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AttitudeLaw {
    /// The paper's (10): every airframe moment is cancelled, law (15) alone shapes the loop.
    Paper,
    /// The airplane keeps its roll and pitch rate damping and its pitch stiffness; the rest is
    /// cancelled.
    #[default]
    NaturalDamping,
}

impl AttitudeLaw {
    /// Every law with its name in configuration files and on the command line.
    pub const NAMES: [(&'static str, AttitudeLaw); 2] = [
        ("paper", AttitudeLaw::Paper),
        ("natural-damping", AttitudeLaw::NaturalDamping),
    ];

    /// Its name (`paper` or `natural-damping`).
    pub fn name(&self) -> &'static str {
        match self {
            AttitudeLaw::Paper => "paper",
            AttitudeLaw::NaturalDamping => "natural-damping",
        }
    }

    /// The law of a name, or an error listing the names.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, l)| *l)
            .ok_or_else(|| format!("unknown attitude law {name:?} (paper or natural-damping)"))
    }

    /// The law's default (k_s1, k_s2) of (ψ, θ, φ).
    pub fn default_gains(&self) -> AttitudeGains {
        match self {
            AttitudeLaw::Paper => AttitudeGains {
                ks1: Vector3::new(0.0, 9.0, 9.0),
                ks2: Vector3::new(0.0, ATTITUDE_KS2, ATTITUDE_KS2),
            },
            AttitudeLaw::NaturalDamping => AttitudeGains {
                ks1: Vector3::new(0.0, NATURAL_PITCH_KS1, NATURAL_ROLL_KS1),
                ks2: Vector3::new(0.0, ATTITUDE_KS2, ATTITUDE_KS2),
            },
        }
    }
}

/// k_s2 of both laws on both axes: with the paper's k_s1 = 9, ωn = 3 rad/s and ζ = 0.8 as
/// η̈ = Γ̄ after the cancellation.
pub(crate) const ATTITUDE_KS2: f64 = 4.8;
/// Roll k_s1 of the natural-damping law: with the Braver's ~30 1/s of roll damping at 7 m/s
/// (+ k_s2 = 4.8), s² + 34.8 s + k_s1 has its slow pole at ≈ 3 rad/s, as the paper law's.
pub(crate) const NATURAL_ROLL_KS1: f64 = 100.0;
/// Pitch k_s1 of the natural-damping law, on top of ~13 1/s of pitch damping and the airplane's
/// own stiffness: a 5 m altitude step under a 0.1 Hz, 1 m/s sine wind keeps 1.2 m/s of stall
/// margin (0.9 m/s at k_s1 = 50, 1.23 with the paper's law), the main job's holds as at 50.
pub(crate) const NATURAL_PITCH_KS1: f64 = 20.0;

/// The altitude hold's PID: pitch set-point from the altitude error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeGains {
    /// Proportional, rad/m.
    pub kp_rad_per_m: f64,
    /// Integral, rad/(m s).
    pub ki_rad_per_m_s: f64,
    /// Climb-rate damping, rad s/m.
    pub kd_rad_s_per_m: f64,
}

/// The airspeed hold's PI: thrust from the airspeed error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirspeedGains {
    /// Proportional, N s/m.
    pub kp_n_s_per_m: f64,
    /// Integral, N/m.
    pub ki_n_per_m: f64,
}

/// Tunable gains of the flight controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// How the attitude law meets the airframe's moments.
    pub law: AttitudeLaw,
    /// The attitude law's k_s1, k_s2.
    pub attitude: AttitudeGains,
    /// Altitude hold.
    pub altitude: AltitudeGains,
    /// Largest pitch change from trim the altitude loop may ask, rad.
    pub pitch_limit_rad: f64,
    /// Heading error to turn rate, 1/s.
    pub heading_gain_per_s: f64,
    /// Bank limit, rad.
    pub bank_limit_rad: f64,
    /// Airspeed hold.
    pub airspeed: AirspeedGains,
    /// L1 guidance of the auto, loiter and return modes.
    pub guidance: L1Params,
}

/// Diagnostics of the last cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Status {
    /// The attitude law's flags.
    pub attitude: AttitudeStatus,
    /// Set-point η_d given to the attitude law, rad.
    pub euler_setpoint_rad: [f64; 3],
    /// Thrust asked, N.
    pub thrust_cmd_n: f64,
    /// The mode number ([`Mode::number`]).
    pub mode_id: u8,
    /// Altitude reference, m (NaN when the mode holds none).
    pub altitude_ref_m: f64,
    /// Airspeed reference, m/s (NaN when the mode holds none).
    pub airspeed_ref_mps: f64,
}

/// The flight controller of one airframe about one trim.
#[derive(Debug, Clone)]
pub struct FlightController {
    aircraft: Aircraft,
    inertia: Matrix3<f64>,
    trim: Trim,
    gains: Gains,
    altitude: AltitudeHold,
    heading: HeadingHold,
    airspeed: AirspeedHold,
    thrust_max_n: f64,
    status: Status,
    last: Controls,
    /// Thrust given from outside instead of the airspeed hold's, N (a range loop).
    thrust_override_n: Option<f64>,
}

/// The outer loops of `gains` about `trim`, integrators empty.
fn holds(
    gains: &Gains,
    trim: &Trim,
    thrust_max_n: f64,
) -> (AltitudeHold, HeadingHold, AirspeedHold) {
    let (a, s) = (&gains.altitude, &gains.airspeed);
    (
        AltitudeHold::new(
            a.kp_rad_per_m,
            a.ki_rad_per_m_s,
            a.kd_rad_s_per_m,
            trim.theta_rad,
            gains.pitch_limit_rad,
        ),
        HeadingHold::new(gains.heading_gain_per_s, gains.bank_limit_rad),
        AirspeedHold::new(s.kp_n_s_per_m, s.ki_n_per_m, trim.thrust_n, thrust_max_n),
    )
}

impl FlightController {
    /// A controller for `aircraft` flying about `trim`.
    pub fn new(aircraft: Aircraft, trim: Trim, gains: Gains) -> Self {
        let prop = &aircraft.airframe().propulsion;
        let rho = aircraft.atmosphere().density_kgpm3(0.0);
        let thrust_max_n = propulsion::max_thrust_n(prop, 0.0, rho);
        let (altitude, heading, airspeed) = holds(&gains, &trim, thrust_max_n);
        Self {
            inertia: *aircraft.inertia_body(),
            altitude,
            heading,
            airspeed,
            thrust_max_n,
            aircraft,
            trim,
            gains,
            status: Status::default(),
            last: trim.controls,
            thrust_override_n: None,
        }
    }

    /// Flies `thrust_n` (clamped to `[0, T_max]`) instead of the airspeed hold's thrust from
    /// the next cycle on, so that the throttle and the moment cancellation (the motor's torque)
    /// follow an outer loop of the caller's, e.g. the paper's range loop; `None` gives the
    /// thrust back to the airspeed hold.
    pub fn set_thrust_override(&mut self, thrust_n: Option<f64>) {
        self.thrust_override_n = thrust_n
            .filter(|t| t.is_finite())
            .map(|t| t.clamp(0.0, self.thrust_max_n));
    }

    /// Clears the holds' integrators and the last commands: on arming, and when a failsafe that
    /// took the controller out of the loop releases, so that no stale integral is flown.
    pub fn reset(&mut self) {
        (self.altitude, self.heading, self.airspeed) =
            holds(&self.gains, &self.trim, self.thrust_max_n);
        self.last = self.trim.controls;
    }

    /// Changes the gains between cycles. The holds take the new gains and keep their
    /// integrators.
    pub fn set_gains(&mut self, gains: Gains) {
        self.gains = gains;
        self.altitude.kp_rad_per_m = gains.altitude.kp_rad_per_m;
        self.altitude.ki_rad_per_m_s = gains.altitude.ki_rad_per_m_s;
        self.altitude.kd_rad_per_mps = gains.altitude.kd_rad_s_per_m;
        self.altitude.theta_limit_rad = gains.pitch_limit_rad.abs();
        self.heading.k_psi_per_s = gains.heading_gain_per_s;
        self.heading.max_bank_rad = gains.bank_limit_rad.abs();
        self.airspeed.kp_n_per_mps = gains.airspeed.kp_n_s_per_m;
        self.airspeed.ki_n_per_m = gains.airspeed.ki_n_per_m;
    }

    /// The gains it flies with.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The airframe model it cancels the moments with.
    pub fn aircraft(&self) -> &Aircraft {
        &self.aircraft
    }

    /// The trim it flies about.
    pub fn trim(&self) -> &Trim {
        &self.trim
    }

    /// Diagnostics of the last cycle.
    pub fn status(&self) -> &Status {
        &self.status
    }

    /// One control cycle of period `dt_s` in `mode`: measurement in, actuator commands out.
    ///
    /// A non-finite measurement holds the last commands.
    pub fn update(&mut self, mode: &Mode, m: &Measurement, dt_s: f64) -> Controls {
        self.update_targets(mode.number(), &mode.targets(), m, dt_s)
    }

    /// One control cycle flying to `targets` (a mode's, possibly reduced by the failsafes);
    /// `mode_number` is recorded in the status.
    pub fn update_targets(
        &mut self,
        mode_number: u8,
        targets: &Targets,
        m: &Measurement,
        dt_s: f64,
    ) -> Controls {
        if !m.is_finite() {
            return self.last;
        }
        let theta_d = match targets.altitude_m {
            Some(altitude_m) => {
                self.altitude
                    .pitch_setpoint(altitude_m, m.altitude_m, m.climb_rate_mps, dt_s)
            }
            None => match targets.pitch_rad.filter(|p| p.is_finite()) {
                Some(p) => {
                    let limit = self.gains.pitch_limit_rad.abs();
                    p.clamp(self.trim.theta_rad - limit, self.trim.theta_rad + limit)
                }
                None => self.trim.theta_rad,
            },
        };
        let thrust = match (self.thrust_override_n, targets.airspeed_mps) {
            (Some(t), _) => t,
            (None, Some(v)) => self.airspeed.thrust(v, m.airspeed_mps, dt_s),
            (None, None) => self.trim.thrust_n,
        };
        let heading_ref = if targets.heading_rad.is_finite() {
            targets.heading_rad
        } else {
            m.euler_rad[0]
        };
        let limit = self.gains.bank_limit_rad;
        let phi_d = if let Some(bank) = targets.bank_rad.filter(|b| b.is_finite()) {
            bank.clamp(-limit, limit)
        } else if targets.steer_heading {
            self.heading
                .roll_setpoint(heading_ref, m.euler_rad[0], m.airspeed_mps)
        } else {
            0.0
        };
        // ψ_d only matters if the yaw gains are set (they are zero by default).
        let eta_d = Vector3::new(heading_ref, theta_d, phi_d);
        // η̇ = X⁻¹ Ω (away from θ = ±90°; the law itself guards the singularity).
        let eta_dot = euler_rates_to_body(&m.euler_rad)
            .lu()
            .solve(&m.omega_body_radps)
            .unwrap_or_else(Vector3::zeros);
        let rho = self.aircraft.atmosphere().density_kgpm3(-m.altitude_m);
        let qbar = 0.5 * rho * m.airspeed_mps * m.airspeed_mps;
        let travel = self.aircraft.surface_travel_rad();
        let per_rad = self.aircraft.surface_moment_per_rad(qbar);
        let surfaces = Surfaces {
            moment_per_rad: per_rad,
            travel_rad: travel,
        };
        let out = attitude_law(
            &self.gains.attitude,
            &m.euler_rad,
            &eta_dot,
            &eta_d,
            &self.inertia,
            &surfaces,
        );
        let (alpha, beta) = self.air_angles_from_accelerometers(m);
        let prop = &self.aircraft.airframe().propulsion;
        // The propeller sees the axial component of the relative wind.
        let axial_mps = m.airspeed_mps * libm::cos(alpha) * libm::cos(beta);
        let throttle = match targets.throttle.filter(|t| t.is_finite()) {
            Some(t) => t.clamp(0.0, 1.0),
            None => propulsion::rotor_speed_for_thrust(prop, thrust, axial_mps, rho)
                .map_or(0.0, |w| {
                    propulsion::throttle_for_rotor_speed(prop, w, axial_mps, rho).clamp(0.0, 1.0)
                }),
        };
        // The airframe's own roll and pitch moments at this flight condition, with the surfaces
        // neutral, to be cancelled by the ailerons and elevator: all of them (the paper), or
        // all but the roll and pitch rate damping and the pitch stiffness about trim.
        let other = match self.gains.law {
            AttitudeLaw::Paper => self.airframe_moments(m, alpha, beta, throttle, None),
            AttitudeLaw::NaturalDamping => {
                let mut moment = self.airframe_moments(m, alpha, beta, throttle, Some(eta_dot[0]));
                let af = self.aircraft.airframe();
                let qsc = qbar * af.wing.area_m2 * af.wing.chord_m;
                moment.y -=
                    qsc * self.aircraft.aero().c_pitch_alpha * (alpha - self.trim.alpha_rad);
                moment
            }
        };
        let cancel = |i: usize| {
            if per_rad[i].abs() > 1e-9 {
                -other[i] / per_rad[i]
            } else {
                0.0
            }
        };
        let aileron = (out.aileron_rad + cancel(0)).clamp(-travel.x, travel.x);
        let elevator = (out.elevator_rad + cancel(1)).clamp(-travel.y, travel.y);
        // The yaw row of Γ = I (X Γ̄ + Ẋ η̇) + Ω × I Ω is the yaw moment that makes ψ̈ = Γ̄_ψ,
        // with none of the airframe's own yaw moments cancelled: with the yaw gains zero it
        // still asks ψ̈ = 0 of a turning airplane (full rudder against the turn). Without yaw
        // gains the rudder therefore holds its trim and the airplane's weathercock stability
        // and yaw damping keep the sideslip small; with them, law (15)'s yaw row is flown.
        let yaw_law = self.gains.attitude.ks1.x != 0.0 || self.gains.attitude.ks2.x != 0.0;
        let rudder_law = if yaw_law { out.rudder_rad } else { 0.0 };
        let rudder = (self.trim.controls.rudder_rad + rudder_law).clamp(-travel.z, travel.z);
        self.status = Status {
            attitude: out.status,
            euler_setpoint_rad: [eta_d.x, eta_d.y, eta_d.z],
            thrust_cmd_n: thrust,
            mode_id: mode_number,
            altitude_ref_m: targets.altitude_m.unwrap_or(f64::NAN),
            airspeed_ref_mps: targets.airspeed_mps.unwrap_or(f64::NAN),
        };
        self.last = Controls {
            aileron_rad: aileron,
            elevator_rad: elevator,
            rudder_rad: rudder,
            throttle,
        };
        self.last
    }

    /// Angle of attack and sideslip from the specific force, by inverting the lift curve and
    /// the side-force model at the measured rates and the last surface commands. Below 2 m/s
    /// (no usable aerodynamic force) the trim values.
    pub fn air_angles_from_accelerometers(&self, m: &Measurement) -> (f64, f64) {
        let d = self.aircraft.aero();
        let af = self.aircraft.airframe();
        let v = m.airspeed_mps;
        let rho = self.aircraft.atmosphere().density_kgpm3(-m.altitude_m);
        let qs = 0.5 * rho * v * v * af.wing.area_m2;
        if v < 2.0 || qs <= 0.0 {
            return (self.trim.alpha_rad, 0.0);
        }
        let mass = self.aircraft.mass_kg();
        let (b, c) = (af.wing.span_m, af.wing.chord_m);
        let om = m.omega_body_radps;
        let (p_hat, q_hat, r_hat) = (
            om.x * b / (2.0 * v),
            om.y * c / (2.0 * v),
            om.z * b / (2.0 * v),
        );
        // Body-axis aerodynamic force over q̄S, from the accelerometers (thrust acts along x):
        // z = −C_L cos α − C_D sin α, y = C_Y cos β − C_D sin β (small-angle products dropped).
        let cz = -mass * m.specific_force_body_mps2.z / qs;
        let cy_body = mass * m.specific_force_body_mps2.y / qs;
        let rates_and_surfaces = d.c_lift_q * q_hat + d.c_lift_delta_e * self.last.elevator_rad;
        let mut alpha = self.trim.alpha_rad;
        let mut cd = d.c_drag_0;
        // Two fixed-point passes: the drag's share is a correction of a few per cent.
        for _ in 0..2 {
            let (sa, ca) = libm::sincos(alpha);
            let cl = (cz - cd * sa) / ca;
            alpha = (cl - d.c_lift_0 - rates_and_surfaces) / d.c_lift_alpha;
            cd = d.c_drag_0 + d.c_drag_k * cl * cl;
        }
        let side_rates =
            d.c_side_p * p_hat + d.c_side_r * r_hat + d.c_side_delta_r * self.last.rudder_rad;
        let beta = (cy_body - side_rates) / (d.c_side_beta - cd);
        let stall = d.alpha_stall_rad;
        (alpha.clamp(-stall, stall), beta.clamp(-0.5, 0.5))
    }

    /// Γ_a + Γ_rot + Γ_gyro of the model at the measured airspeed, attitude, rates and rotor
    /// speed and the accelerometer-derived α and β, surfaces neutral, with the throttle about
    /// to be commanded (Γ_rot follows the rotor's acceleration). `turn_rate` (ψ̇, rad/s) takes
    /// them at the roll and pitch rates of that heading rate alone, (p, q) of X(η)(ψ̇, 0, 0),
    /// the yaw rate kept: the moments less the damping of (p, q) − X(η)(ψ̇, 0, 0) =
    /// (φ̇ − sin θ ψ̇ + sin θ ψ̇, cos φ θ̇) — the damping of the Euler rates φ̇ and θ̇ the law
    /// (15) damps too, never of the rates a steady turn needs (which, kept, pulled the pitch
    /// 17° off its set-point in a 30° turn at 7 m/s).
    fn airframe_moments(
        &self,
        m: &Measurement,
        alpha: f64,
        beta: f64,
        throttle: f64,
        turn_rate: Option<f64>,
    ) -> Vector3<f64> {
        let (sa, ca) = libm::sincos(alpha);
        let (sb, cb) = libm::sincos(beta);
        let v = m.airspeed_mps;
        let omega = match turn_rate {
            Some(psi_dot) => {
                let turn = euler_rates_to_body(&m.euler_rad) * Vector3::new(psi_dot, 0.0, 0.0);
                Vector3::new(turn.x, turn.y, m.omega_body_radps.z)
            }
            None => m.omega_body_radps,
        };
        let state = State::from_euler(
            Vector3::new(0.0, 0.0, -m.altitude_m),
            Vector3::new(v * ca * cb, v * sb, v * sa * cb),
            &m.euler_rad,
            omega,
            m.rotor_speed_radps,
        );
        let neutral = Controls {
            throttle,
            ..Controls::default()
        };
        // α̇ is not measured, and solving for it on this synthetic state (surfaces neutral) would
        // invent one: the model's moments are taken at α̇ = 0.
        self.aircraft
            .loads_at_alpha_rate(&state, &neutral, &Environment::default(), 0.0)
            .moment_body_nm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_dynamics::trim::{TrimRequest, trim};

    fn controller() -> FlightController {
        let aircraft = Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
        FlightController::new(aircraft, t, Gains::default())
    }

    fn at_trim(fc: &FlightController) -> Measurement {
        let t = fc.trim();
        Measurement {
            t_ns: 0,
            sources: Default::default(),
            euler_rad: t.state.euler(),
            omega_body_radps: Vector3::zeros(),
            altitude_m: 0.0,
            climb_rate_mps: 0.0,
            airspeed_mps: t.airspeed_mps,
            rotor_speed_radps: t.rotor_speed_radps,
            // In trimmed level flight the accelerometers read the reaction to gravity.
            specific_force_body_mps2: -(t.state.attitude().inverse()
                * Vector3::new(0.0, 0.0, braver_dynamics::atmosphere::G0_MPS2)),
            pos_ned_m: Vector3::zeros(),
            vel_ned_mps: t.state.vel_ned_mps(),
        }
    }

    #[test]
    fn at_trim_it_commands_the_trim() {
        let mut fc = controller();
        let m = at_trim(&fc);
        let c = fc.update(&Mode::Level { heading_rad: 0.0 }, &m, 0.01);
        let t = fc.trim().controls;
        assert!(
            (c.elevator_rad - t.elevator_rad).abs() < 1e-3,
            "{} vs {}",
            c.elevator_rad,
            t.elevator_rad
        );
        // Within what the accelerometer estimate of α (small-angle terms dropped) leaves.
        // The aileron holds the motor's reaction torque, as the trim's does.
        assert!(
            (c.aileron_rad - t.aileron_rad).abs() < 2e-5,
            "aileron {} vs {}",
            c.aileron_rad,
            t.aileron_rad
        );
        assert!(
            (c.throttle - t.throttle).abs() < 1e-4,
            "throttle {} vs {}",
            c.throttle,
            t.throttle
        );
        // The accelerometers give back the trim angle of attack and no sideslip.
        let (alpha, beta) = fc.air_angles_from_accelerometers(&m);
        assert!(
            (alpha - fc.trim().alpha_rad).abs() < 2e-3 && beta.abs() < 1e-9,
            "{alpha} {beta}"
        );
    }

    #[test]
    fn a_non_finite_measurement_holds_the_last_commands() {
        let mut fc = controller();
        let mut m = at_trim(&fc);
        m.euler_rad[2] = 0.3;
        let mode = Mode::Cruise {
            altitude_m: 5.0,
            heading_rad: 0.0,
            airspeed_mps: 7.0,
        };
        let before = fc.update(&mode, &m, 0.01);
        for bad in [f64::NAN, f64::INFINITY] {
            let mut b = m;
            b.specific_force_body_mps2.z = bad;
            assert_eq!(fc.update(&mode, &b, 0.01), before);
            let mut b = m;
            b.airspeed_mps = bad;
            assert_eq!(fc.update(&mode, &b, 0.01), before);
        }
        // A right bank asks for left aileron.
        assert!(before.aileron_rad < 0.0);
    }

    #[test]
    fn the_paper_law_cancels_the_roll_damping_the_natural_law_keeps() {
        // Wings level at trim rolling at 0.5 rad/s: law (15) asks the same of both (no angle
        // error, the same k_s2); the paper's law adds the aileron that cancels the airplane's
        // roll damping L_p p, the natural-damping law leaves it to the airplane.
        let paper = {
            let mut fc = controller();
            fc.set_gains(Gains {
                law: AttitudeLaw::Paper,
                attitude: AttitudeLaw::Paper.default_gains(),
                ..Gains::default()
            });
            fc
        };
        let mut natural = controller();
        let mut m = at_trim(&natural);
        m.omega_body_radps = Vector3::new(0.5, 0.0, 0.0);
        let mode = Mode::Level { heading_rad: 0.0 };
        let a_paper = paper.clone().update(&mode, &m, 0.01).aileron_rad;
        let a_natural = natural.update(&mode, &m, 0.01).aileron_rad;
        let d = natural.aircraft().derivatives_at(m.airspeed_mps);
        let expected = -d.roll_damping_nm_per_radps * 0.5 / d.roll_moment_per_aileron_nm_per_rad;
        assert!(
            ((a_paper - a_natural) - expected).abs() < 1e-9 * expected.abs(),
            "{a_paper} − {a_natural} vs {expected}"
        );
        // The cancellation is a positive aileron: it undoes the damping moment of a positive
        // roll rate…
        assert!(expected > 0.0);
        // …and the names round-trip.
        for (name, law) in AttitudeLaw::NAMES {
            assert_eq!(AttitudeLaw::from_name(name), Ok(law));
            assert_eq!(law.name(), name);
        }
        assert!(AttitudeLaw::from_name("cancel").is_err());
    }
}
