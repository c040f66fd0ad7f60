//! Steady straight flight: level or climbing at a given airspeed (wings level, no sideslip).
//!
//! Unknowns: angle of attack α, elevator δe and thrust T; the pitch is θ = α + γ for a flight
//! path angle γ. They are found by Newton's method (Jacobian by central differences) on the
//! body-axis force balance u̇ = ẇ = 0 and the pitch balance q̇ = 0 of the full model; the thrust
//! is then turned into a rotor speed and throttle through the propeller model. A trim that would
//! need the wing past its stall, more than full throttle, less than idle or more elevator than
//! its travel is a [`TrimError`], not a number.

use crate::atmosphere::G0_MPS2;
use crate::error::TrimError;
use crate::model::{Aircraft, Environment};
use crate::propulsion;
use crate::state::{Controls, State};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// How close below the stall angle a failed search still counts as "needs the stall", rad.
const STALL_MARGIN_RAD: f64 = 0.01;

/// What to trim for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimRequest {
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Flight-path angle γ, rad (positive climbs).
    pub flight_path_rad: f64,
    /// Altitude above the NED origin, m (matters with the ISA atmosphere).
    pub altitude_m: f64,
}

impl TrimRequest {
    /// Level flight at an airspeed, at the NED origin's altitude.
    pub fn level(airspeed_mps: f64) -> Self {
        Self {
            airspeed_mps,
            flight_path_rad: 0.0,
            altitude_m: 0.0,
        }
    }
}

/// A trimmed flight condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trim {
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Flight-path angle, rad.
    pub flight_path_rad: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Pitch attitude θ = α + γ, rad.
    pub theta_rad: f64,
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Aileron that holds the motor's reaction torque, rad.
    pub aileron_rad: f64,
    /// Throttle in [0, 1].
    pub throttle: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Rotor speed, rad/s.
    pub rotor_speed_radps: f64,
    /// Airplane lift coefficient.
    pub lift_coefficient: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
    /// Largest remaining acceleration residual after convergence (m/s² or rad/s²).
    pub residual: f64,
    /// The trimmed state (at the requested altitude, heading north).
    #[serde(skip)]
    pub state: State,
    /// The trimmed commands.
    #[serde(skip)]
    pub controls: Controls,
}

/// Trims the aircraft for steady straight flight in still air.
///
/// Below the stall speed the error is [`TrimError::BelowStallSpeed`] with the one stall speed
/// of [`stall_speed_mps`] and the lift coefficients at the two speeds, so that the message
/// always reads "needed > available".
pub fn trim(aircraft: &Aircraft, request: &TrimRequest) -> Result<Trim, TrimError> {
    match trim_or_stall(aircraft, request) {
        Err(TrimError::BelowStallSpeed { .. }) => {
            let v = request.airspeed_mps;
            let v_stall = stall_speed_mps(aircraft, request);
            // The weight's share normal to the path, over q̄S: what the wing carries.
            let cl_at = |speed: f64| {
                let rho = aircraft.atmosphere().density_kgpm3(-request.altitude_m);
                2.0 * aircraft.mass_kg() * G0_MPS2 * libm::cos(request.flight_path_rad)
                    / (rho * aircraft.airframe().wing.area_m2 * speed * speed)
            };
            Err(TrimError::BelowStallSpeed {
                airspeed_mps: v,
                stall_speed_mps: v_stall,
                required_cl: cl_at(v),
                max_cl: cl_at(v_stall),
            })
        }
        other => other,
    }
}

/// The stall speed of a flight path: the lowest airspeed at which [`trim`] finds the airplane
/// trimmed below its stall angle, with the elevator's down-load and the thrust's share of the
/// lift, m/s (to 10⁻⁶ m/s, by bisection from the weight-only √(2W cos γ / ρ S C_L,max), which
/// is a little below it). The one stall speed of trim, its message and the simulator's stall
/// margin.
pub fn stall_speed_mps(aircraft: &Aircraft, request: &TrimRequest) -> f64 {
    let rho = aircraft.atmosphere().density_kgpm3(-request.altitude_m);
    let weight = aircraft.mass_kg() * G0_MPS2;
    let weight_only = (2.0 * weight * libm::cos(request.flight_path_rad)
        / (rho * aircraft.airframe().wing.area_m2 * aircraft.aero().c_lift_max))
        .sqrt();
    let stalls = |v: f64| {
        matches!(
            trim_or_stall(
                aircraft,
                &TrimRequest {
                    airspeed_mps: v,
                    ..*request
                }
            ),
            Err(TrimError::BelowStallSpeed { .. })
        )
    };
    let mut low = 0.9 * weight_only;
    let mut high = weight_only;
    // Widen until the top of the bracket trims (a few per cent above the weight-only value).
    let mut widened = 0;
    while stalls(high) {
        low = high;
        high *= 1.05;
        widened += 1;
        if widened > 40 || !high.is_finite() {
            return weight_only;
        }
    }
    if !stalls(low) {
        return weight_only.min(low);
    }
    // Bisection to 1e-6 m/s; bounded, because at speeds where the spacing of doubles exceeds
    // 1e-6 the interval never shrinks below it (200 halvings take any bracket of doubles to
    // adjacent values).
    for _ in 0..200 {
        if (high - low).is_nan() || high - low <= 1e-6 {
            break;
        }
        let mid = 0.5 * (low + high);
        if stalls(mid) {
            low = mid;
        } else {
            high = mid;
        }
    }
    high
}

/// The fastest airspeed trimmed, m/s: far beyond any small UAV, and below the speeds where the
/// incompressible model stops holding (Mach 0.3).
pub const MAX_AIRSPEED_MPS: f64 = 100.0;

/// [`trim`] with the stall reported by the weight-only lift coefficient (its first check).
fn trim_or_stall(aircraft: &Aircraft, request: &TrimRequest) -> Result<Trim, TrimError> {
    let v = request.airspeed_mps;
    let gamma = request.flight_path_rad;
    if !(v.is_finite() && v > 0.0 && v <= MAX_AIRSPEED_MPS) {
        return Err(TrimError::InvalidRequest(format!(
            "airspeed must be within (0, {MAX_AIRSPEED_MPS}] m/s, got {} m/s",
            crate::toml_location::show_number(v)
        )));
    }
    if !(gamma.is_finite() && gamma.abs() < 1.2) {
        return Err(TrimError::InvalidRequest(format!(
            "flight-path angle must be within ±69 deg, got {:.1} deg",
            gamma.to_degrees()
        )));
    }
    let af = aircraft.airframe();
    let d = aircraft.aero();
    let m = aircraft.mass_kg();
    let weight = m * G0_MPS2;
    let rho = aircraft.atmosphere().density_kgpm3(-request.altitude_m);
    let qbar = 0.5 * rho * v * v;
    let qs = qbar * af.wing.area_m2;

    let required_cl = weight * libm::cos(gamma) / qs;
    let below_stall = TrimError::BelowStallSpeed {
        airspeed_mps: v,
        stall_speed_mps: (2.0 * weight * libm::cos(gamma) / (rho * af.wing.area_m2 * d.c_lift_max))
            .sqrt(),
        required_cl,
        max_cl: d.c_lift_max,
    };
    if required_cl > d.c_lift_max {
        return Err(below_stall);
    }

    let env = Environment::default();
    let prop = &af.propulsion;
    let build = |z: &Vector3<f64>| -> Option<(State, Controls)> {
        let (alpha, elevator, thrust) = (z[0], z[1], z[2]);
        let rotor = propulsion::rotor_speed_for_thrust(prop, thrust, v * libm::cos(alpha), rho)?;
        let state = State::from_euler(
            Vector3::new(0.0, 0.0, -request.altitude_m),
            Vector3::new(v * libm::cos(alpha), 0.0, v * libm::sin(alpha)),
            &Vector3::new(0.0, alpha + gamma, 0.0),
            Vector3::zeros(),
            rotor,
        );
        let controls = Controls {
            aileron_rad: 0.0,
            elevator_rad: elevator,
            rudder_rad: 0.0,
            throttle: propulsion::throttle_for_rotor_speed(prop, rotor, v * libm::cos(alpha), rho),
        };
        Some((state, controls))
    };
    // The residual is evaluated with the elevator unclamped, so that Newton can report a trim
    // beyond the travel instead of stalling on the clamp.
    let unclamped = unclamped_copy(aircraft);
    let residual = |z: &Vector3<f64>| -> Option<Vector3<f64>> {
        let (state, controls) = build(z)?;
        let dot = unclamped.derivative(&state, &controls, &env);
        Some(Vector3::new(
            dot.vel_body_mps.x,
            dot.vel_body_mps.z,
            dot.omega_body_radps.y,
        ))
    };

    // Start on the attached line, which the blended curve follows up to near the stall.
    let alpha0 =
        ((required_cl - d.c_lift_0) / d.c_lift_alpha).min(d.alpha_stall_rad - STALL_MARGIN_RAD);
    let elevator0 = -(d.c_pitch_0 + d.c_pitch_alpha * alpha0) / d.c_pitch_delta_e;
    let drag0 = qs * (d.c_drag_0 + d.c_drag_k * required_cl * required_cl);
    let mut z = Vector3::new(alpha0, elevator0, drag0 + weight * libm::sin(gamma));
    // Newton stalls where the lift curve flattens: a search that ends at or past the stall angle
    // failed because the wing cannot carry the load (the elevator's down-load and the thrust's
    // share make the limit a little above the weight-only stall speed), so it says so.
    let no_convergence = |alpha: f64, residual: f64| {
        if alpha >= d.alpha_stall_rad - STALL_MARGIN_RAD {
            below_stall.clone()
        } else {
            TrimError::NoConvergence {
                airspeed_mps: v,
                residual,
            }
        }
    };
    let below_idle = |thrust: f64| TrimError::BelowIdle {
        airspeed_mps: v,
        required_thrust_n: thrust,
    };

    let mut r = residual(&z).ok_or_else(|| below_idle(z[2]))?;
    for _ in 0..60 {
        if r.amax() < 1e-12 {
            break;
        }
        let steps = Vector3::new(1e-7, 1e-7, 1e-7 * (1.0 + z[2].abs()));
        let mut jac = Matrix3::zeros();
        for j in 0..3 {
            let mut zp = z;
            let mut zm = z;
            zp[j] += steps[j];
            zm[j] -= steps[j];
            let (rp, rm) = match (residual(&zp), residual(&zm)) {
                (Some(rp), Some(rm)) => (rp, rm),
                _ => return Err(below_idle(z[2])),
            };
            jac.set_column(j, &((rp - rm) / (2.0 * steps[j])));
        }
        let Some(dz) = jac.lu().solve(&(-r)) else {
            return Err(no_convergence(z[0], r.norm()));
        };
        // Damped step: halve until the residual decreases.
        let mut lambda = 1.0;
        loop {
            let candidate = z + dz * lambda;
            if let Some(rc) = residual(&candidate)
                && (rc.norm() < r.norm() || lambda < 1e-3)
            {
                z = candidate;
                r = rc;
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-4 {
                return Err(no_convergence(z[0], r.norm()));
            }
        }
    }
    if r.amax() > 1e-9 {
        return Err(no_convergence(z[0], r.norm()));
    }

    let (alpha, elevator, thrust) = (z[0], z[1], z[2]);
    if alpha > d.alpha_stall_rad {
        return Err(below_stall);
    }
    let travel = aircraft.surface_travel_rad().y;
    if elevator.abs() > travel {
        return Err(TrimError::ElevatorSaturated {
            airspeed_mps: v,
            elevator_deg: elevator.to_degrees(),
            travel_deg: travel.to_degrees(),
        });
    }
    let (state, mut controls) = build(&z).ok_or_else(|| below_idle(thrust))?;
    // The motor's reaction torque rolls the airplane; the ailerons hold it. Nothing else rolls
    // it in straight, unyawed flight and the roll moment is linear in the aileron, so one
    // evaluation gives the deflection exactly.
    let roll_per_aileron = aircraft.surface_moment_per_rad(qbar).x;
    let roll = aircraft
        .derivative(&state, &controls, &env)
        .omega_body_radps;
    let roll_moment = (aircraft.inertia_body() * roll).x;
    controls.aileron_rad = -roll_moment / roll_per_aileron;
    let aileron_travel = aircraft.surface_travel_rad().x;
    if controls.aileron_rad.abs() > aileron_travel {
        return Err(TrimError::AileronSaturated {
            airspeed_mps: v,
            aileron_deg: controls.aileron_rad.to_degrees(),
            travel_deg: aileron_travel.to_degrees(),
        });
    }
    if controls.throttle > 1.0 {
        return Err(TrimError::BeyondFullThrottle {
            airspeed_mps: v,
            required_thrust_n: thrust,
            max_thrust_n: propulsion::max_thrust_n(prop, v * libm::cos(alpha), rho),
        });
    }
    if controls.throttle < 0.0 || thrust < 0.0 {
        return Err(below_idle(thrust));
    }
    let loads = aircraft.loads(&state, &controls, &env);
    Ok(Trim {
        airspeed_mps: v,
        flight_path_rad: gamma,
        alpha_rad: alpha,
        theta_rad: alpha + gamma,
        elevator_rad: elevator,
        aileron_rad: controls.aileron_rad,
        throttle: controls.throttle,
        thrust_n: thrust,
        rotor_speed_radps: state.rotor_speed_radps,
        lift_coefficient: d.static_lift_coefficient(alpha) + d.c_lift_delta_e * elevator,
        dynamic_pressure_pa: loads.dynamic_pressure_pa,
        residual: r.amax(),
        state,
        controls,
    })
}

/// A copy of the aircraft whose elevator travel does not clamp (for the trim search only).
fn unclamped_copy(aircraft: &Aircraft) -> Aircraft {
    let mut airframe = aircraft.airframe().clone();
    airframe.elevator.travel_deg = 1e6;
    Aircraft::new(airframe)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Airframe;

    #[test]
    fn trims_at_seven_metres_per_second_near_the_paper() {
        let ac = Aircraft::default();
        let t = trim(&ac, &TrimRequest::level(7.0)).unwrap();
        // The paper: lift equals weight at a (wing) angle of attack of 5 deg at 7 m/s.
        let wing_alpha = t.alpha_rad.to_degrees() + ac.airframe().wing.incidence_deg;
        assert!((wing_alpha - 5.0).abs() < 3.0, "wing alpha {wing_alpha}");
        assert!((t.alpha_rad.to_degrees() - 5.0).abs() < 4.0);
        assert!(t.throttle > 0.0 && t.throttle < 1.0);
        assert!(
            t.elevator_rad.abs() < 10f64.to_radians(),
            "elevator {}",
            t.elevator_rad.to_degrees()
        );
    }

    #[test]
    fn forces_and_moments_vanish_at_trim() {
        let ac = Aircraft::default();
        for (v, gamma) in [(7.0, 0.0), (10.0, 0.0), (12.0, 0.05), (9.0, -0.05)] {
            let t = trim(
                &ac,
                &TrimRequest {
                    airspeed_mps: v,
                    flight_path_rad: gamma,
                    altitude_m: 0.0,
                },
            )
            .unwrap();
            let d = ac.derivative(&t.state, &t.controls, &Environment::default());
            assert!(d.vel_body_mps.amax() < 1e-9, "{v}: {}", d.vel_body_mps);
            assert!(
                d.omega_body_radps.amax() < 1e-9,
                "{v}: {}",
                d.omega_body_radps
            );
            assert!(d.rotor_speed_radps.abs() < 1e-9);
            // Flying along the requested path.
            let vel = t.state.vel_ned_mps();
            assert!((libm::atan2(-vel.z, vel.x) - gamma).abs() < 1e-9);
        }
    }

    #[test]
    fn trimmed_flight_holds_altitude_open_loop() {
        // Ten seconds at 1 kHz from the 7 m/s trim, controls frozen, still air.
        let ac = Aircraft::default();
        let t = trim(&ac, &TrimRequest::level(7.0)).unwrap();
        let env = Environment::default();
        let mut s = t.state;
        let dt = 1e-3;
        for i in 0..10_000 {
            s = ac.step(i as f64 * dt, &s, &t.controls, &env, dt).unwrap();
            assert!(
                (s.altitude_m() - t.state.altitude_m()).abs() < 0.5,
                "t {}: {}",
                i as f64 * dt,
                s.altitude_m()
            );
        }
        // It flew 70 m north at the trim speed, with its attitude unchanged.
        assert!((s.pos_ned_m.x - 70.0).abs() < 0.1, "{}", s.pos_ned_m.x);
        assert!((s.euler() - t.state.euler()).norm() < 1e-6);
    }

    #[test]
    fn trim_errors_are_explicit() {
        let ac = Aircraft::default();
        assert!(matches!(
            trim(&ac, &TrimRequest::level(3.0)),
            Err(TrimError::BelowStallSpeed { .. })
        ));
        assert!(matches!(
            trim(&ac, &TrimRequest::level(-1.0)),
            Err(TrimError::InvalidRequest(_))
        ));
        assert!(matches!(
            trim(&ac, &TrimRequest::level(f64::NAN)),
            Err(TrimError::InvalidRequest(_))
        ));
        let steep = TrimRequest {
            airspeed_mps: 12.0,
            flight_path_rad: 0.9,
            altitude_m: 0.0,
        };
        assert!(
            matches!(trim(&ac, &steep), Err(TrimError::BeyondFullThrottle { .. })),
            "{:?}",
            trim(&ac, &steep)
        );
        // A weak motor cannot hold a fast level flight.
        let mut weak = Airframe::default();
        weak.propulsion.battery_voltage_v = 4.0;
        assert!(matches!(
            trim(&Aircraft::new(weak), &TrimRequest::level(12.0)),
            Err(TrimError::BeyondFullThrottle { .. })
        ));
    }

    #[test]
    fn below_the_stall_speed_trim_always_says_so() {
        // Before: 5.5 and 5.8 m/s gave "did not converge" (the true stall was 5.83 m/s while
        // 5.02 m/s was reported). Then the stall speed was the weight-only √(2W / ρ S C_L,max),
        // 5.0053 m/s, and at 5.01 m/s trim said "below the stall speed of 5.01 … 1.633 needed,
        // 1.636 available": the elevator's down-load needs more of the wing. Now one stall
        // speed, the lowest trimmable airspeed, and the lift coefficients at the two speeds.
        let ac = Aircraft::default();
        let d = ac.aero();
        let s = ac.airframe().wing.area_m2;
        let rho = ac.atmosphere().density_kgpm3(0.0);
        let weight = ac.mass_kg() * G0_MPS2;
        let weight_only = (2.0 * weight / (rho * s * d.c_lift_max)).sqrt();
        let v_stall = stall_speed_mps(&ac, &TrimRequest::level(5.0));
        assert!(
            v_stall > weight_only && v_stall < 1.01 * weight_only,
            "{v_stall}"
        );
        assert!(trim(&ac, &TrimRequest::level(v_stall)).is_ok());
        match trim(&ac, &TrimRequest::level(5.01)) {
            Err(e @ TrimError::BelowStallSpeed { .. }) => {
                let TrimError::BelowStallSpeed {
                    stall_speed_mps,
                    required_cl,
                    max_cl,
                    ..
                } = e
                else {
                    unreachable!()
                };
                assert_eq!(stall_speed_mps, v_stall);
                assert!(required_cl > max_cl, "{e}");
                assert!(stall_speed_mps > 5.01, "{e}");
            }
            other => panic!("5.01 m/s: {other:?}"),
        }
        for i in 0..=200 {
            let v = 3.0 + 0.02 * i as f64;
            match trim(&ac, &TrimRequest::level(v)) {
                Err(TrimError::BelowStallSpeed {
                    airspeed_mps,
                    stall_speed_mps,
                    required_cl,
                    max_cl,
                }) => {
                    assert_eq!(airspeed_mps, v);
                    assert_eq!(stall_speed_mps, v_stall);
                    let qs = 0.5 * rho * v * v * s;
                    assert!((required_cl - weight / qs).abs() < 1e-12);
                    let qs_stall = 0.5 * rho * v_stall * v_stall * s;
                    assert!((max_cl - weight / qs_stall).abs() < 1e-12);
                    assert!(max_cl < d.c_lift_max && required_cl > max_cl);
                }
                Ok(t) => {
                    assert!(v >= v_stall, "{v} m/s trimmed below the stall speed");
                    assert!(t.alpha_rad < d.alpha_stall_rad);
                }
                Err(e) => panic!("{v} m/s: {e}"),
            }
        }
        assert!(trim(&ac, &TrimRequest::level(5.5)).is_ok());
    }

    #[test]
    fn trim_reports_the_lift_coefficient_of_the_blended_model() {
        // Before: the linear C_L, 0.8361 at 7 m/s against the blended model's 0.8292.
        let ac = Aircraft::default();
        for v in [5.5, 7.0, 12.0] {
            let t = trim(&ac, &TrimRequest::level(v)).unwrap();
            let loads = ac.loads(&t.state, &t.controls, &Environment::default());
            let f = loads.force_body_n - Vector3::new(loads.thrust_n, 0.0, 0.0);
            let (sa, ca) = libm::sincos(t.alpha_rad);
            let lift = f.x * sa - f.z * ca;
            let cl = lift / (loads.dynamic_pressure_pa * ac.airframe().wing.area_m2);
            assert!(
                (cl - t.lift_coefficient).abs() < 1e-9,
                "{v}: {cl} vs {}",
                t.lift_coefficient
            );
        }
    }

    #[test]
    fn below_idle_reports_the_thrust_it_needs() {
        // A 20° dive at 12 m/s needs the propeller to brake: the error carries that thrust,
        // which matches the drag less the weight's component along the path, D − W sin 20°,
        // within the 1–2 % that thrust along the body axis (α off the path) makes.
        let ac = Aircraft::default();
        let gamma = -20f64.to_radians();
        let v = 12.0;
        let request = TrimRequest {
            airspeed_mps: v,
            flight_path_rad: gamma,
            altitude_m: 0.0,
        };
        let Err(TrimError::BelowIdle {
            airspeed_mps,
            required_thrust_n,
        }) = trim(&ac, &request)
        else {
            panic!("{:?}", trim(&ac, &request));
        };
        assert_eq!(airspeed_mps, v);
        let d = ac.aero();
        let weight = ac.mass_kg() * G0_MPS2;
        let qs = 0.5 * ac.atmosphere().density_kgpm3(0.0) * v * v * ac.airframe().wing.area_m2;
        let cl = weight * libm::cos(gamma) / qs;
        let estimate = qs * (d.c_drag_0 + d.c_drag_k * cl * cl) + weight * libm::sin(gamma);
        assert!(estimate < -1.0, "{estimate}");
        assert!(
            (required_thrust_n / estimate - 1.0).abs() < 0.02,
            "{required_thrust_n} vs {estimate}"
        );
    }

    #[test]
    fn elevator_saturation_reports_the_elevator_it_needs() {
        // With the travel cut to 0.5°, the 6 m/s trim (which needs more) fails, naming the
        // elevator an unlimited airframe trims with and the travel.
        let free = trim(&Aircraft::default(), &TrimRequest::level(6.0)).unwrap();
        let mut limited = Airframe::default();
        limited.elevator.travel_deg = 0.5;
        assert!(free.elevator_rad.to_degrees().abs() > 0.5);
        match trim(&Aircraft::new(limited), &TrimRequest::level(6.0)) {
            Err(TrimError::ElevatorSaturated {
                airspeed_mps,
                elevator_deg,
                travel_deg,
            }) => {
                assert_eq!(airspeed_mps, 6.0);
                assert!((travel_deg - 0.5).abs() < 1e-12);
                assert!(
                    (elevator_deg - free.elevator_rad.to_degrees()).abs() < 1e-6,
                    "{elevator_deg} vs {}",
                    free.elevator_rad.to_degrees()
                );
            }
            other => panic!("{other:?}"),
        }
    }
}
