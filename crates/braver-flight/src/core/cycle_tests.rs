//! The cycle's own tests: arming on health, and what flies after each loss.

use super::*;
use crate::core::health::TerminateAction;

use crate::core::failsafe_tests::{MS, measured};

fn core(start: Start, terminate: TerminateAction) -> FlightCore {
    crate::core::failsafe_tests::core(
        start,
        FailsafeConfig {
            terminate,
            ..FailsafeConfig::default()
        },
    )
}

/// Runs 10 ms cycles to `until_ms`, each source's last sample frozen at its `stop_ms`.
fn fly(c: &mut FlightCore, from_ms: u64, until_ms: u64, stop_ms: [u64; 3]) -> Controls {
    let mut out = *c.controls();
    for k in from_ms / 10..until_ms / 10 {
        let t = k * 10 * MS;
        let last = stop_ms.map(|s| Some(t.min(s.saturating_mul(MS))));
        out = c.cycle_measured(&measured(c, t, last), false);
    }
    out
}

#[test]
fn disarmed_it_holds_the_safe_outputs_and_arms_only_when_healthy() {
    let mut c = core(Start::Disarmed, TerminateAction::Glide);
    let out = fly(&mut c, 0, 500, [u64::MAX; 3]);
    assert_eq!(out, c.safe_controls());
    assert_eq!(out.throttle, 0.0);
    assert_eq!(out.elevator_rad, c.trim().controls.elevator_rad);
    // 0.5 s of samples: not yet healthy (release 1 s): refused, naming the GPS.
    assert_eq!(
        c.request_arm(500 * MS),
        Err(ArmRefusal::Unhealthy(Source::Gps))
    );
    fly(&mut c, 500, 1100, [u64::MAX; 3]);
    assert_eq!(c.request_arm(1100 * MS), Ok(()));
    let out = fly(&mut c, 1100, 1200, [u64::MAX; 3]);
    assert!(
        out.throttle > 0.0,
        "armed, the airspeed hold drives the motor"
    );
}

#[test]
fn without_the_gps_it_holds_the_trim_pitch_and_without_the_pitot_the_trim_thrust() {
    let mut c = core(Start::InFlight, TerminateAction::Glide);
    fly(&mut c, 0, 1000, [u64::MAX; 3]);
    // Below the set altitude and slow: the holds ask for more pitch and more thrust.
    let st = *c.controller().status();
    assert_eq!(st.altitude_ref_m, 50.0);
    assert!(st.euler_setpoint_rad[1] > c.trim().theta_rad);
    assert!(st.thrust_cmd_n > c.trim().thrust_n);
    // The GPS stops at 1 s: from 2.01 s the altitude hold is off and the pitch at trim.
    fly(&mut c, 1000, 2100, [1000, u64::MAX, u64::MAX]);
    let st = *c.controller().status();
    assert!(st.altitude_ref_m.is_nan());
    assert_eq!(st.euler_setpoint_rad[1], c.trim().theta_rad);
    assert_eq!(st.airspeed_ref_mps, 7.5);
    // The Pitot stops too: trim thrust.
    fly(&mut c, 2100, 3000, [1000, u64::MAX, 2100]);
    let st = *c.controller().status();
    assert!(st.airspeed_ref_mps.is_nan());
    assert_eq!(st.thrust_cmd_n, c.trim().thrust_n);
    // The heading is still steered (the AHRS gives the yaw).
    assert!(st.euler_setpoint_rad[2] != 0.0);
}

#[test]
fn without_the_ahrs_it_glides_at_trim_and_losing_everything_terminates() {
    let mut c = core(Start::InFlight, TerminateAction::Spiral);
    fly(&mut c, 0, 500, [u64::MAX; 3]);
    let out = fly(&mut c, 500, 800, [u64::MAX, 500, u64::MAX]);
    let trim = c.trim().controls;
    assert_eq!(
        out,
        Controls {
            throttle: 0.0,
            ..trim
        }
    );
    assert!(!c.health().terminated());
    // Every source silent: the spiral (full aileron and rudder, nose-up elevator, motor
    // off), latched although the samples come back.
    let out = fly(&mut c, 800, 2500, [800, 500, 800]);
    assert!(c.health().terminated());
    let travel = c.controller().aircraft().surface_travel_rad();
    assert_eq!(out.aileron_rad, travel.x);
    assert_eq!(out.rudder_rad, travel.z);
    assert_eq!(out.elevator_rad.abs(), travel.y);
    assert_eq!(out.throttle, 0.0);
    let out = fly(&mut c, 2500, 4000, [u64::MAX; 3]);
    assert_eq!(out.aileron_rad, travel.x, "latched");
    // Disarming clears the latch; arming again needs health, which it has.
    c.disarm(4000 * MS);
    assert_eq!(c.request_arm(4000 * MS), Ok(()));
    let out = fly(&mut c, 4000, 4100, [u64::MAX; 3]);
    assert!(out.aileron_rad.abs() < travel.x);
}
