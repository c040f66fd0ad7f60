//! The natural-damping attitude law in turns: what its Lyapunov argument covers and what it
//! does not, measured on the 6-DOF model (RK4 at 1 kHz, control at 100 Hz, still air, the
//! controller given the true state).
//!
//! The argument `V̇ = −k_s2 φ̇ tanh φ̇ − d φ̇² ≤ 0` holds for one roll axis with φ̇ = p, the
//! surfaces unsaturated and every other moment cancelled. In a turn the kept damping adds terms
//! of both signs (d φ̇ ψ̇ sin θ in roll, M_q θ̇ ψ̇ sin φ in pitch: the pitch rate q of the turn
//! is damped as if it were an error), so the bank and pitch settle off their set-points by a
//! bounded amount instead of converging; these tests measure that amount in a steady 30° turn
//! and a climbing one, on the model and on an airplane whose aerodynamics are 20 % weaker or
//! stronger than the controller's model.

use braver_dynamics::dispersion::Dispersion;
use braver_dynamics::frames::AirData;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Airframe, Environment, State};
use braver_flight::{FlightController, Gains, Measurement, Targets};

const PHYSICS_HZ: u64 = 1000;
const CONTROL_HZ: u64 = 100;

/// The largest |bank − 30°| and |pitch − its set-point| after 5 s of a 20 s turn at 30° of
/// bank (climbing `climb_m` if asked), deg, and the altitude change, m.
fn turn(aero_scale: f64, climb_m: f64) -> (f64, f64, f64) {
    let model = Aircraft::default();
    let world = Dispersion {
        aero_scale: [aero_scale; braver_dynamics::dispersion::COEFFICIENTS.len()],
        ..Dispersion::default()
    }
    .apply(&Airframe::default());
    let t = trim(&model, &TrimRequest::level(7.0)).unwrap();
    // The default bank limit is 25°: a 30° turn needs a wider one.
    let gains = Gains {
        bank_limit_rad: 35f64.to_radians(),
        ..Gains::default()
    };
    let mut fc = FlightController::new(model.clone(), t, gains);
    let mut state: State = t.state;
    let h0 = state.altitude_m();
    let bank = 30f64.to_radians();
    let targets = Targets {
        altitude_m: Some(h0 + climb_m),
        heading_rad: 0.0,
        steer_heading: false,
        airspeed_mps: Some(7.0),
        bank_rad: Some(bank),
        pitch_rad: None,
        throttle: None,
    };
    let env = Environment::default();
    let mut controls = t.controls;
    let (mut bank_err, mut pitch_err) = (0.0f64, 0.0f64);
    let dt = 1.0 / PHYSICS_HZ as f64;
    for k in 0..(20 * PHYSICS_HZ) {
        let time = k as f64 * dt;
        if k % (PHYSICS_HZ / CONTROL_HZ) == 0 {
            let loads = world.loads(&state, &controls, &env);
            let vel = state.vel_ned_mps();
            let m = Measurement {
                t_ns: (time * 1e9) as u64,
                sources: Default::default(),
                euler_rad: state.euler(),
                omega_body_radps: state.omega_body_radps,
                altitude_m: state.altitude_m() - h0,
                climb_rate_mps: -vel.z,
                airspeed_mps: AirData::from_relative_velocity(&state.vel_body_mps).airspeed_mps,
                rotor_speed_radps: state.rotor_speed_radps,
                specific_force_body_mps2: loads.force_body_n / world.mass_kg(),
                pos_ned_m: state.pos_ned_m,
                vel_ned_mps: vel,
            };
            let targets = Targets {
                altitude_m: targets.altitude_m.map(|a| a - h0),
                ..targets
            };
            controls = fc.update_targets(0, &targets, &m, 1.0 / CONTROL_HZ as f64);
            if time >= 5.0 {
                let eta = state.euler();
                let theta_d = fc.status().euler_setpoint_rad[1];
                bank_err = bank_err.max((eta[2] - bank).abs());
                pitch_err = pitch_err.max((eta[1] - theta_d).abs());
            }
        }
        state = world.step(time, &state, &controls, &env, dt).unwrap();
    }
    (
        bank_err.to_degrees(),
        pitch_err.to_degrees(),
        state.altitude_m() - h0,
    )
}

#[test]
fn the_natural_damping_law_holds_bank_and_pitch_in_turns() {
    // (aerodynamics scale of the world, climb m, largest bank error deg, largest pitch error
    // deg, altitude change m), measured. Before the kept damping was restricted to the Euler
    // rates φ̇, θ̇, the level 30° turn on the model pulled the pitch 17.3° off its set-point and
    // lost 12.3 m in 20 s (the pitch damping opposed the turn's own q = ψ̇ sin φ cos θ).
    for case in [
        // (With the strip-theory lateral derivatives, no sidewash and the plain Munk moment:
        // 0.030/5.317/0.141, 0.417/1.946/−0.010, 0.031/5.132/10.941, 0.421/5.817/10.421,
        // 0.985/14.547/−12.178, 0.985/14.547/−11.622.)
        (1.0, 0.0, 0.036, 5.622, 0.178),
        (1.2, 0.0, 0.343, 2.150, 0.007),
        (1.0, 10.0, 0.033, 5.306, 10.958),
        (1.2, 10.0, 0.354, 5.999, 10.509),
        // 20 % less lift, damping and control power: 30° of bank at 7 m/s needs C_L 1.2 of its
        // 1.31; the bank is held within 1°, but the pitch is not, and the airplane sinks.
        (0.8, 0.0, 0.838, 13.854, -12.780),
        (0.8, 10.0, 0.832, 13.791, -12.621),
    ]
    .map(|(k, climb, bank_deg, pitch_deg, dh_m)| {
        let (b, p, h) = turn(k, climb);
        println!(
            "×{k}, climb {climb}: bank error {b:.3}, pitch error {p:.3}, altitude change {h:.3}"
        );
        (k, climb, bank_deg, pitch_deg, dh_m, b, p, h)
    }) {
        let (k, climb, bank_deg, pitch_deg, dh_m, b, p, h) = case;
        assert!(
            (b - bank_deg).abs() < 0.02,
            "×{k}, climb {climb}: bank error {b}"
        );
        assert!(
            (p - pitch_deg).abs() < 0.05,
            "×{k}, climb {climb}: pitch error {p}"
        );
        assert!(
            (h - dh_m).abs() < 0.1,
            "×{k}, climb {climb}: altitude change {h}"
        );
    }
}
