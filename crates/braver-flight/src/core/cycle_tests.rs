//! The cycle's own tests: arming on health, and what flies after each loss.

use super::*;
use crate::core::health::FailsafeConfig;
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

#[test]
fn a_moved_home_is_where_return_fence_and_mission_altitudes_refer() {
    use crate::core::health::{FenceAction, Geofence};
    use crate::core::home::HomeRefusal;
    use crate::core::log::GroundReplay;
    use crate::core::mission::{Mission, MissionItem, NavCommand};
    use braver_io::mcap_log::{GROUND_VALUES, GroundChange};
    let mut c = crate::core::failsafe_tests::core(
        Start::InFlight,
        FailsafeConfig {
            geofence: Some(Geofence {
                radius_m: 300.0,
                ceiling_m: 120.0,
                action: FenceAction::Return,
            }),
            ..FailsafeConfig::default()
        },
    );
    let origin = c.config().home;
    fly(&mut c, 0, 1000, [u64::MAX; 3]);
    assert!(!c.health().fence_breached());
    // Home 400 m north of the origin, 30 m higher: the airplane (over the origin) is now
    // outside the 300 m fence, whose return steers north, under a ceiling 30 m higher.
    let (lat, lon) = origin.lat_lon_deg(400.0, 0.0);
    let home = Home {
        lat_deg: lat,
        lon_deg: lon,
        h_msl_m: origin.h_msl_m + 30.0,
    };
    c.set_home(home).unwrap();
    assert_eq!(*c.home(), home);
    fly(&mut c, 1000, 1100, [u64::MAX; 3]);
    assert!(c.health().fence_breached());
    let m = measured(&c, 1100 * MS, [Some(1100 * MS); 3]);
    let t = c.targets(&m);
    assert!(
        t.heading_rad.abs() < 1e-9,
        "fence return heading {}",
        t.heading_rad
    );
    // The cruise's 50 m is under the ceiling, 120 + 30 - 10 m above the origin.
    assert_eq!(t.altitude_m, Some(50.0));
    // Return circles the new home: the circle's centre is 400 m due north.
    c.set_mode(Mode::Return {
        altitude_m: 60.0,
        airspeed_mps: 7.5,
    });
    c.targets(&m);
    let g = c.autopilot().output();
    assert!((g.distance_m - 400.0).abs() < 1e-6, "{}", g.distance_m);
    assert!(g.target_bearing_rad.abs() < 1e-9);
    // A mission item 50 m above home is flown 80 m above the origin; its return to launch
    // goes to the new home.
    let (wlat, wlon) = origin.lat_lon_deg(0.0, 200.0);
    let mission = Mission::from_items(&[
        MissionItem::waypoint(wlat, wlon, 50.0),
        MissionItem {
            command: NavCommand::ReturnToLaunch,
            ..MissionItem::waypoint(0.0, 0.0, f64::NAN)
        },
    ])
    .unwrap();
    c.set_mission(&mission);
    c.set_mode(Mode::Auto { airspeed_mps: 7.5 });
    assert_eq!(c.targets(&m).altitude_m, Some(80.0));
    assert!(c.set_current_item(1));
    c.targets(&m);
    let g = c.autopilot().output();
    assert!((g.distance_m - 400.0).abs() < 1e-6, "{}", g.distance_m);
    // Refused homes change nothing.
    let far = origin.lat_lon_deg(60_000.0, 0.0);
    let e = c.set_home(Home {
        lat_deg: far.0,
        lon_deg: far.1,
        h_msl_m: 540.0,
    });
    assert!(matches!(e, Err(HomeRefusal::TooFar { .. })), "{e:?}");
    let e = c.set_home(Home {
        h_msl_m: f64::INFINITY,
        ..home
    });
    assert!(matches!(e, Err(HomeRefusal::Invalid { .. })), "{e:?}");
    assert_eq!(*c.home(), home);
    // The log's record of the change makes it again in replay.
    let mut values = [f64::NAN; GROUND_VALUES];
    values[..3].copy_from_slice(&[home.lat_deg, home.lon_deg, home.h_msl_m]);
    let mut replay = GroundReplay::default();
    replay
        .take(&GroundChange {
            t_ns: 0,
            change: "home",
            index: 0,
            count: 0,
            values,
        })
        .unwrap();
    let mut again = crate::core::failsafe_tests::core(Start::InFlight, FailsafeConfig::default());
    replay.apply(&mut again);
    assert_eq!(*again.home(), home);
    assert_eq!(again.autopilot().home().up_m, 30.0);
}
