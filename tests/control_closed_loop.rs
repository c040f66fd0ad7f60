//! braver-control's laws closed around the full 6-DOF model of braver-dynamics (RK4 at 1 kHz,
//! control at 100 Hz, still air):
//! - the saturated attitude law (15) with feedback linearisation and allocation levels the
//!   airplane from 30° of bank and 10° of pitch without exceeding surface travel;
//! - the paper's range loop (18), discretised at 100 Hz, drives the thrust on a cruise ramp
//!   `x_d = V t` north and tracks a step on top of it with zero steady-state error; when the
//!   thrust saturates, back-calculation anti-windup keeps the overshoot bounded, unlike the
//!   same loop without it.
//!
//! The adapter from the 6-DOF state to the law (η, η̇ = X⁻¹Ω, q̄) lives here: the law itself
//! knows nothing of the state layout. As in the paper's eq. (10), the linearisation needs the
//! whole moment: the airframe's own moments (Γ_a, Γ_rot, Γ_gyro) with neutral surfaces are
//! evaluated by the model and cancelled by the ailerons and elevator; in yaw the airplane keeps
//! its own weathercock stability (yaw gains zero), the heading being steered through bank.

use braver_control::attitude::{AttitudeGains, Surfaces, attitude_law};
use braver_control::discretize::Method;
use braver_control::outer::{AltitudeHold, HeadingHold};
use braver_control::range::RangeController;
use braver_control::sos::AntiWindup;
use braver_dynamics::frames::{AirData, euler_rates_to_body};
use braver_dynamics::trim::{Trim, TrimRequest, trim};
use braver_dynamics::{Aircraft, Controls, Environment, State, propulsion};
use nalgebra::Vector3;

const PHYSICS_HZ: u64 = 1000;
const CONTROL_HZ: u64 = 100;
const CRUISE_MPS: f64 = 7.0;

fn gains() -> AttitudeGains {
    AttitudeGains {
        ks1: Vector3::new(0.0, 9.0, 9.0),
        ks2: Vector3::new(0.0, 4.8, 4.8),
    }
}

/// Surface commands from the attitude law for a set-point η_d, at the current state and
/// throttle.
fn attitude_controls(
    aircraft: &Aircraft,
    trim: &Trim,
    state: &State,
    eta_d: &Vector3<f64>,
    throttle: f64,
) -> Controls {
    let eta = state.euler();
    let eta_dot = euler_rates_to_body(&eta)
        .lu()
        .solve(&state.omega_body_radps)
        .expect("away from θ = ±90°");
    let air = AirData::from_relative_velocity(&state.vel_body_mps);
    let rho = aircraft.atmosphere().density_kgpm3(-state.altitude_m());
    let qbar = 0.5 * rho * air.airspeed_mps.powi(2);
    let per_rad = aircraft.surface_moment_per_rad(qbar);
    let travel = aircraft.surface_travel_rad();
    let surfaces = Surfaces {
        moment_per_rad: per_rad,
        travel_rad: travel,
    };
    let out = attitude_law(
        &gains(),
        &eta,
        &eta_dot,
        eta_d,
        aircraft.inertia_body(),
        &surfaces,
    );
    assert!(!out.status.nonfinite_input && !out.status.singular_attitude);
    let neutral = Controls {
        throttle,
        ..Controls::default()
    };
    let other = aircraft
        .loads(state, &neutral, &Environment::default())
        .moment_body_nm;
    Controls {
        aileron_rad: (out.aileron_rad - other.x / per_rad.x).clamp(-travel.x, travel.x),
        elevator_rad: (out.elevator_rad - other.y / per_rad.y).clamp(-travel.y, travel.y),
        rudder_rad: trim.controls.rudder_rad,
        throttle,
    }
}

fn step_physics(aircraft: &Aircraft, t_s: f64, state: &State, controls: &Controls) -> State {
    aircraft
        .step(
            t_s,
            state,
            controls,
            &Environment::default(),
            1.0 / PHYSICS_HZ as f64,
        )
        .expect("the closed loop stays finite")
}

#[test]
fn attitude_law_levels_the_airplane_from_30_deg_bank_and_10_deg_pitch() {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(CRUISE_MPS)).expect("trim at 7 m/s");
    let mut eta0 = t.state.euler();
    eta0[1] += 10f64.to_radians();
    eta0[2] = 30f64.to_radians();
    let mut state = State::from_euler(
        t.state.pos_ned_m,
        t.state.vel_body_mps,
        &eta0,
        Vector3::zeros(),
        t.state.rotor_speed_radps,
    );
    let eta_d = Vector3::new(0.0, t.theta_rad, 0.0);
    let travel = aircraft.surface_travel_rad();
    let mut controls = t.controls;
    let mut settled_at = None;
    for k in 0..(6 * PHYSICS_HZ) {
        let time = k as f64 / PHYSICS_HZ as f64;
        if k % (PHYSICS_HZ / CONTROL_HZ) == 0 {
            controls = attitude_controls(&aircraft, &t, &state, &eta_d, t.controls.throttle);
            assert!(controls.aileron_rad.abs() <= travel.x);
            assert!(controls.elevator_rad.abs() <= travel.y);
            let eta = state.euler();
            let level = eta[2].abs() < 1f64.to_radians()
                && (eta[1] - t.theta_rad).abs() < 1f64.to_radians();
            match (level, settled_at) {
                (true, None) => settled_at = Some(time),
                (false, Some(_)) => settled_at = None,
                _ => {}
            }
        }
        state = step_physics(&aircraft, time, &state, &controls);
    }
    let settled = settled_at.expect("levelled and stayed level");
    assert!(settled < 3.0, "levelled within 1° only after {settled} s");
}

struct RangeRun {
    /// (t, x_d − x) each control period.
    error: Vec<(f64, f64)>,
    /// Largest distance past the reference after the step, m.
    overshoot_m: f64,
    /// Control periods with the thrust at a limit.
    saturated_periods: usize,
    /// Thrust commands outside [0, T_max].
    thrust_out_of_range: usize,
    /// Largest bank seen, rad (the lateral loops stay quiet).
    max_bank_rad: f64,
}

/// Flies the range loop: thrust from the paper's compensator, pitch from the altitude hold,
/// bank from the heading hold, surfaces from the attitude law.
fn fly_range(step_m: f64, anti_windup: AntiWindup, thrust_max_n: f64, seconds: u64) -> RangeRun {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(CRUISE_MPS)).expect("trim at 7 m/s");
    let prop = aircraft.airframe().propulsion;
    let rho = aircraft.atmosphere().density_kgpm3(0.0);
    let dt_c = 1.0 / CONTROL_HZ as f64;
    let mut range =
        RangeController::with_method(CONTROL_HZ as f64, thrust_max_n, Method::TUSTIN, anti_windup)
            .expect("the compensator at 100 Hz");
    range.bumpless_start(t.thrust_n);
    let mut altitude = AltitudeHold::new(0.1, 0.02, 0.25, t.theta_rad, 15f64.to_radians());
    let mut heading = HeadingHold::new(0.4, 25f64.to_radians());
    let step_time_s = 5.0;
    let mut state = t.state;
    let mut controls = t.controls;
    let mut run = RangeRun {
        error: Vec::new(),
        overshoot_m: 0.0,
        saturated_periods: 0,
        thrust_out_of_range: 0,
        max_bank_rad: 0.0,
    };
    for k in 0..(seconds * PHYSICS_HZ) {
        let time = k as f64 / PHYSICS_HZ as f64;
        if k % (PHYSICS_HZ / CONTROL_HZ) == 0 {
            let x_ref = CRUISE_MPS * time + if time >= step_time_s { step_m } else { 0.0 };
            let x = state.pos_ned_m.x;
            let air = AirData::from_relative_velocity(&state.vel_body_mps);
            let eta = state.euler();
            let thrust = range.step(x_ref, x);
            if !(0.0..=thrust_max_n).contains(&thrust) {
                run.thrust_out_of_range += 1;
            }
            run.saturated_periods += usize::from(range.is_saturated());
            let throttle = propulsion::rotor_speed_for_thrust(&prop, thrust, air.airspeed_mps, rho)
                .map_or(0.0, |w| {
                    propulsion::throttle_for_rotor_speed(&prop, w, air.airspeed_mps, rho)
                        .clamp(0.0, 1.0)
                });
            let theta_d = altitude.pitch_setpoint(
                t.state.altitude_m(),
                state.altitude_m(),
                -state.vel_ned_mps().z,
                dt_c,
            );
            let phi_d = heading.roll_setpoint(0.0, eta[0], air.airspeed_mps);
            controls = attitude_controls(
                &aircraft,
                &t,
                &state,
                &Vector3::new(0.0, theta_d, phi_d),
                throttle,
            );
            run.error.push((time, x_ref - x));
            if time >= step_time_s {
                run.overshoot_m = run.overshoot_m.max(x - x_ref);
            }
            run.max_bank_rad = run.max_bank_rad.max(eta[2].abs());
        }
        state = step_physics(&aircraft, time, &state, &controls);
    }
    run
}

fn max_abs_error(run: &RangeRun, from_s: f64, to_s: f64) -> f64 {
    run.error
        .iter()
        .filter(|(t, _)| (from_s..to_s).contains(t))
        .fold(0.0f64, |m, (_, e)| m.max(e.abs()))
}

#[test]
fn range_loop_tracks_a_step_on_a_cruise_ramp_with_zero_steady_state_error() {
    let r = fly_range(1.0, AntiWindup::BackCalculation, 4.0, 40);
    assert_eq!(r.thrust_out_of_range, 0);
    // Before the step the ramp is tracked: the compensator's integrator holds the drag.
    let before = max_abs_error(&r, 0.0, 5.0);
    assert!(before < 0.02, "ramp error before the step {before} m");
    // The step is taken and the error on the ramp goes to zero.
    let after = max_abs_error(&r, 5.0, 6.0);
    assert!(after > 0.9, "the step was asked ({after} m)");
    let tail = max_abs_error(&r, 30.0, 40.0);
    assert!(tail < 0.01, "steady-state range error {tail} m");
    assert!(r.max_bank_rad < 5f64.to_radians());
}

#[test]
fn anti_windup_bounds_the_overshoot_when_thrust_saturates() {
    let step = 5.0;
    let with = fly_range(step, AntiWindup::BackCalculation, 4.0, 40);
    let without = fly_range(step, AntiWindup::None, 4.0, 40);
    // The thrust really saturates in both runs (the paper's C(s) asks tens of newtons).
    assert!(with.saturated_periods > 20 && without.saturated_periods > 20);
    assert_eq!(with.thrust_out_of_range + without.thrust_out_of_range, 0);
    eprintln!(
        "5 m step, thrust in [0, 4] N: overshoot {:.6} m with anti-windup, {:.6} m without",
        with.overshoot_m, without.overshoot_m
    );
    // The numbers it reports (a deterministic run): 0.0015 m of overshoot with back-calculation,
    // 16.31 m without, the integrator wound up over the saturated stretch (15.19 m when the
    // rotor was a first-order lag; with the DC motor, whose ESC brakes, 16.31 m). Held to ±0.0005 m
    // and ±1 %, which a change of the anti-windup or of the loop would leave.
    assert!(
        (with.overshoot_m - 0.0015).abs() < 0.0005,
        "with anti-windup {} m",
        with.overshoot_m
    );
    assert!(
        (without.overshoot_m / 16.31 - 1.0).abs() < 0.01,
        "without anti-windup {} m",
        without.overshoot_m
    );
    // With anti-windup the loop still settles on the ramp.
    let tail = max_abs_error(&with, 30.0, 40.0);
    assert!(tail < 0.01, "{tail}");
}
