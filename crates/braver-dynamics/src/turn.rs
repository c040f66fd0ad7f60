//! Steady flight at any bank: level, climbing or descending, straight or in a steady turn.
//!
//! A steady turn at bank φ and flight-path angle γ turns at a constant rate ψ̇ about the NED
//! vertical, so the body rates are constant, Ω = ψ̇ (−sin θ, sin φ cos θ, cos φ cos θ) (the
//! kinematics X(η) of eq. (3) with φ̇ = θ̇ = 0), and gravity is constant in the body frame. The
//! trim is the zero-sideslip turn: with β = 0 the unknowns are the angle of attack α, the turn
//! rate ψ̇, the three surfaces, the throttle and the rotor speed, and the residuals the body
//! accelerations u̇, v̇, ẇ, ṗ, q̇, ṙ and the rotor's ω̇_r of the full model, solved by Newton's
//! method (Jacobian by central differences) from the straight trim at the same airspeed and
//! path, with ψ̇ = g tan φ / V. The pitch follows from the path: with β = 0,
//! sin γ = cos α sin θ − sin α cos φ cos θ. Bank 0 is [`crate::trim::trim`] itself.

use crate::atmosphere::G0_MPS2;
use crate::error::TrimError;
use crate::model::{Aircraft, Environment};
use crate::propulsion;
use crate::state::{Controls, State};
use crate::trim::{Trim, TrimRequest, trim};
use nalgebra::{SMatrix, SVector, Vector3};
use serde::Serialize;

/// The largest bank a steady turn is trimmed at, rad (75°, a load factor of 3.9).
pub const MAX_BANK_RAD: f64 = 75.0 * std::f64::consts::PI / 180.0;

/// What to trim for: a straight or turning steady flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyRequest {
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Flight-path angle γ, rad (positive climbs).
    pub flight_path_rad: f64,
    /// Bank φ, rad (positive right wing down: a right turn).
    pub bank_rad: f64,
    /// Altitude above the NED origin, m.
    pub altitude_m: f64,
}

/// A trimmed steady flight, straight or turning.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyTrim {
    /// The longitudinal quantities (α, θ, elevator, throttle, thrust, ...), and the state and
    /// commands of the trim.
    #[serde(flatten)]
    pub trim: Trim,
    /// Bank φ, rad.
    pub bank_rad: f64,
    /// Turn rate ψ̇ about the vertical, rad/s (positive turns right).
    pub turn_rate_radps: f64,
    /// Turn radius V cos γ / ψ̇, m (none when straight).
    pub turn_radius_m: Option<f64>,
    /// Rudder, rad.
    pub rudder_rad: f64,
    /// Load factor: the lift-axis specific force over g.
    pub load_factor: f64,
}

/// Trims for steady flight at a bank (0 is straight flight, [`trim`]).
pub fn trim_steady(aircraft: &Aircraft, request: &SteadyRequest) -> Result<SteadyTrim, TrimError> {
    let phi = request.bank_rad;
    if !(phi.is_finite() && phi.abs() <= MAX_BANK_RAD) {
        return Err(TrimError::InvalidRequest(format!(
            "bank must be within ±{:.0} deg, got {:.1} deg",
            MAX_BANK_RAD.to_degrees(),
            phi.to_degrees()
        )));
    }
    let straight = trim(
        aircraft,
        &TrimRequest {
            airspeed_mps: request.airspeed_mps,
            flight_path_rad: request.flight_path_rad,
            altitude_m: request.altitude_m,
        },
    )?;
    if phi == 0.0 {
        return Ok(SteadyTrim {
            trim: straight,
            bank_rad: 0.0,
            turn_rate_radps: 0.0,
            turn_radius_m: None,
            rudder_rad: straight.controls.rudder_rad,
            load_factor: load_factor(aircraft, &straight.state, &straight.controls),
        });
    }
    let v = request.airspeed_mps;
    let gamma = request.flight_path_rad;
    let rho = aircraft.atmosphere().density_kgpm3(-request.altitude_m);
    let prop = &aircraft.airframe().propulsion;
    let env = Environment::default();
    // z = [α, ψ̇, δa, δe, δr, throttle, ω_r].
    let build = |z: &SVector<f64, 7>| -> (State, Controls) {
        let alpha = z[0];
        let (a, b) = (libm::cos(alpha), libm::sin(alpha) * libm::cos(phi));
        let theta = libm::atan2(b, a) + libm::asin(libm::sin(gamma) / (a * a + b * b).sqrt());
        let psi_dot = z[1];
        let omega = Vector3::new(
            -libm::sin(theta),
            libm::sin(phi) * libm::cos(theta),
            libm::cos(phi) * libm::cos(theta),
        ) * psi_dot;
        let state = State::from_euler(
            Vector3::new(0.0, 0.0, -request.altitude_m),
            Vector3::new(v * libm::cos(alpha), 0.0, v * libm::sin(alpha)),
            &Vector3::new(0.0, theta, phi),
            omega,
            z[6],
        );
        let controls = Controls {
            aileron_rad: z[2],
            elevator_rad: z[3],
            rudder_rad: z[4],
            throttle: z[5],
        };
        (state, controls)
    };
    let residual = |z: &SVector<f64, 7>| -> SVector<f64, 7> {
        let (state, controls) = build(z);
        let d = aircraft.derivative(&state, &controls, &env);
        SVector::<f64, 7>::from_column_slice(&[
            d.vel_body_mps.x,
            d.vel_body_mps.y,
            d.vel_body_mps.z,
            d.omega_body_radps.x,
            d.omega_body_radps.y,
            d.omega_body_radps.z,
            d.rotor_speed_radps,
        ])
    };
    let s = &straight;
    let mut z = SVector::<f64, 7>::from_column_slice(&[
        s.alpha_rad,
        G0_MPS2 * libm::tan(phi) / v,
        s.controls.aileron_rad,
        s.controls.elevator_rad,
        s.controls.rudder_rad,
        s.controls.throttle,
        s.rotor_speed_radps,
    ]);
    let no_convergence = |r: f64| TrimError::NoConvergence {
        airspeed_mps: v,
        residual: r,
    };
    let mut r = residual(&z);
    for _ in 0..80 {
        if r.amax() < 1e-12 {
            break;
        }
        let mut jac = SMatrix::<f64, 7, 7>::zeros();
        for j in 0..7 {
            // The rotor speed is hundreds of rad/s; the others are of order one.
            let h = 1e-7 * (1.0 + z[j].abs());
            let mut zp = z;
            let mut zm = z;
            zp[j] += h;
            zm[j] -= h;
            jac.set_column(j, &((residual(&zp) - residual(&zm)) / (2.0 * h)));
        }
        let Some(dz) = jac.lu().solve(&(-r)) else {
            return Err(no_convergence(r.norm()));
        };
        // Damped step: halve until the residual decreases.
        let mut lambda = 1.0;
        loop {
            let candidate = z + dz * lambda;
            let rc = residual(&candidate);
            if rc.norm() < r.norm() || lambda < 1e-3 {
                z = candidate;
                r = rc;
                break;
            }
            lambda *= 0.5;
        }
    }
    if r.amax().is_nan() || r.amax() > 1e-9 {
        return Err(no_convergence(r.norm()));
    }
    let d = aircraft.aero();
    let alpha = z[0];
    if alpha > d.alpha_stall_rad {
        let lift_needed = |speed: f64| {
            2.0 * aircraft.mass_kg() * G0_MPS2 * libm::cos(gamma)
                / (libm::cos(phi) * rho * aircraft.airframe().wing.area_m2 * speed * speed)
        };
        return Err(TrimError::BelowStallSpeed {
            airspeed_mps: v,
            stall_speed_mps: s.airspeed_mps * (lift_needed(v) / s.lift_coefficient).sqrt(),
            required_cl: lift_needed(v),
            max_cl: d.c_lift_max,
        });
    }
    let travel = aircraft.surface_travel_rad();
    let (state, controls) = build(&z);
    if controls.elevator_rad.abs() > travel.y {
        return Err(TrimError::ElevatorSaturated {
            airspeed_mps: v,
            elevator_deg: controls.elevator_rad.to_degrees(),
            travel_deg: travel.y.to_degrees(),
        });
    }
    if controls.aileron_rad.abs() > travel.x {
        return Err(TrimError::AileronSaturated {
            airspeed_mps: v,
            aileron_deg: controls.aileron_rad.to_degrees(),
            travel_deg: travel.x.to_degrees(),
        });
    }
    if controls.rudder_rad.abs() > travel.z {
        return Err(TrimError::InvalidRequest(format!(
            "no trim at {v:.2} m/s and {:.1} deg of bank: needs {:.1} deg of rudder, the travel is {:.1} deg",
            phi.to_degrees(),
            controls.rudder_rad.to_degrees(),
            travel.z.to_degrees()
        )));
    }
    let u_axial = v * libm::cos(alpha);
    let thrust = propulsion::thrust_n(prop, state.rotor_speed_radps, u_axial, rho);
    if controls.throttle > 1.0 {
        return Err(TrimError::BeyondFullThrottle {
            airspeed_mps: v,
            required_thrust_n: thrust,
            max_thrust_n: propulsion::max_thrust_n(prop, u_axial, rho),
        });
    }
    if controls.throttle < 0.0 || thrust < 0.0 {
        return Err(TrimError::BelowIdle {
            airspeed_mps: v,
            required_thrust_n: thrust,
        });
    }
    let loads = aircraft.loads(&state, &controls, &env);
    let theta = state.euler()[1];
    let trimmed = Trim {
        airspeed_mps: v,
        flight_path_rad: gamma,
        alpha_rad: alpha,
        theta_rad: theta,
        elevator_rad: controls.elevator_rad,
        aileron_rad: controls.aileron_rad,
        throttle: controls.throttle,
        thrust_n: thrust,
        rotor_speed_radps: state.rotor_speed_radps,
        lift_coefficient: d.static_lift_coefficient(alpha)
            + d.c_lift_delta_e * controls.elevator_rad,
        dynamic_pressure_pa: loads.dynamic_pressure_pa,
        residual: r.amax(),
        state,
        controls,
    };
    Ok(SteadyTrim {
        trim: trimmed,
        bank_rad: phi,
        turn_rate_radps: z[1],
        turn_radius_m: Some(v * libm::cos(gamma) / z[1].abs()),
        rudder_rad: controls.rudder_rad,
        load_factor: load_factor(aircraft, &state, &controls),
    })
}

/// The specific force along the body's −z axis over g: the load factor the wing carries.
fn load_factor(aircraft: &Aircraft, state: &State, controls: &Controls) -> f64 {
    let d = aircraft.derivative(state, controls, &Environment::default());
    // Specific force = acceleration − gravity, in body axes: v̇ + Ω × v − g_body.
    let g_body = state.attitude().inverse() * Vector3::new(0.0, 0.0, G0_MPS2);
    let accel = d.vel_body_mps + state.omega_body_radps.cross(&state.vel_body_mps);
    -(accel - g_body).z / G0_MPS2
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(v: f64, gamma_deg: f64, bank_deg: f64) -> SteadyRequest {
        SteadyRequest {
            airspeed_mps: v,
            flight_path_rad: gamma_deg.to_radians(),
            bank_rad: bank_deg.to_radians(),
            altitude_m: 0.0,
        }
    }

    #[test]
    fn a_banked_turn_is_steady_and_turns_at_g_tan_phi_over_v() {
        let ac = Aircraft::default();
        for (v, gamma, bank) in [(8.0, 0.0, 20.0), (10.0, 0.0, -30.0), (9.0, 3.0, 25.0)] {
            let t = trim_steady(&ac, &request(v, gamma, bank)).unwrap();
            let d = ac.derivative(&t.trim.state, &t.trim.controls, &Environment::default());
            assert!(
                d.vel_body_mps.amax() < 1e-9,
                "{v} {bank}: {}",
                d.vel_body_mps
            );
            assert!(d.omega_body_radps.amax() < 1e-9);
            assert!(d.rotor_speed_radps.abs() < 1e-9);
            // No sideslip, on the requested path, at the requested bank.
            assert!(t.trim.state.vel_body_mps.y.abs() < 1e-12);
            let vel = t.trim.state.vel_ned_mps();
            let path = libm::atan2(-vel.z, libm::hypot(vel.x, vel.y));
            assert!((path - gamma.to_radians()).abs() < 1e-9, "{path}");
            assert!((t.trim.state.euler()[2] - bank.to_radians()).abs() < 1e-12);
            // The coordinated-turn rate g tan φ / V within 2 % (the thrust's and the tail's
            // share of the lift and the climb make it differ slightly), turning to the bank.
            let ideal = G0_MPS2 * libm::tan(bank.to_radians()) / v;
            assert!(
                (t.turn_rate_radps / ideal - 1.0).abs() < 0.02,
                "{} vs {ideal}",
                t.turn_rate_radps
            );
            // Level: n = 1/cos φ within 2 %.
            if gamma == 0.0 {
                let n = 1.0 / libm::cos(bank.to_radians());
                assert!(
                    (t.load_factor / n - 1.0).abs() < 0.02,
                    "{} vs {n}",
                    t.load_factor
                );
            }
        }
    }

    #[test]
    fn bank_zero_is_the_straight_trim_and_a_bad_bank_is_refused() {
        let ac = Aircraft::default();
        let t = trim_steady(&ac, &request(7.0, 0.0, 0.0)).unwrap();
        assert_eq!(t.trim, trim(&ac, &TrimRequest::level(7.0)).unwrap());
        assert_eq!(t.turn_rate_radps, 0.0);
        assert!(t.turn_radius_m.is_none());
        let e = trim_steady(&ac, &request(7.0, 0.0, 80.0)).unwrap_err();
        assert!(
            e.to_string()
                .contains("bank must be within ±75 deg, got 80.0 deg"),
            "{e}"
        );
        // A steep turn at a low speed needs more lift than the wing has.
        assert!(trim_steady(&ac, &request(6.5, 0.0, 60.0)).is_err());
    }
}
