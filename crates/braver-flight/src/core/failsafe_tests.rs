//! The failsafes and the pre-arm checks of the whole core, in simulated time: what flies after
//! each loss, when each transition happens, and which events it leaves.

use crate::core::arming::ArmRefusal;
use crate::core::battery::BatteryConfig;
use crate::core::controller::{Gains, Mode};
use crate::core::cycle::{CoreConfig, CycleInput, FlightCore, Start};
use crate::core::gps_loss::{FenceWithoutPosition, GpsLossConfig};
use crate::core::health::{EventKind, FailsafeConfig, FenceAction, Geofence};
use crate::core::home::Home;
use crate::core::measurement::{Measurement, Source, SourceTimes};
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Controls};
use braver_io::airspeed::Ms4525;
use braver_io::power::PowerReading;
use nalgebra::Vector3;

pub(crate) const MS: u64 = 1_000_000;

/// The core in cruise at 7.5 m/s about the 7 m/s trim, with `failsafe`.
pub(crate) fn core(start: Start, failsafe: FailsafeConfig) -> FlightCore {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    FlightCore::new(
        aircraft,
        t,
        CoreConfig {
            mode: Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: 0.5,
                airspeed_mps: 7.5,
            },
            gains: Gains::default(),
            home: Home::default(),
            failsafe,
            pitot: Ms4525::default(),
            static_pressure_pa: 98_800.0,
            period_ns: 10 * MS,
            start,
            estimator: Default::default(),
            rc: None,
        },
    )
}

/// Level flight at trim, 48 m up, with the last good sample of each source at `last`.
pub(crate) fn measured(c: &FlightCore, t_ns: u64, last: [Option<u64>; 3]) -> Measurement {
    let t = c.trim();
    Measurement {
        t_ns,
        sources: SourceTimes { last_good_ns: last },
        euler_rad: t.state.euler(),
        omega_body_radps: Vector3::zeros(),
        altitude_m: 48.0,
        climb_rate_mps: 0.0,
        airspeed_mps: 7.0,
        rotor_speed_radps: t.rotor_speed_radps,
        specific_force_body_mps2: -(t.state.attitude().inverse()
            * Vector3::new(0.0, 0.0, braver_dynamics::atmosphere::G0_MPS2)),
        pos_ned_m: Vector3::new(0.0, 0.0, -48.0),
        vel_ned_mps: t.state.vel_ned_mps(),
    }
}

/// 10 ms cycles from `from_ms` to `until_ms`, each source's last sample frozen at its
/// `stop_ms`; the events of the span with their times, ms.
fn fly(
    c: &mut FlightCore,
    from_ms: u64,
    until_ms: u64,
    stop_ms: [u64; 3],
) -> (Controls, Vec<(u64, EventKind)>) {
    let mut out = *c.controls();
    let mut events = Vec::new();
    for k in from_ms / 10..until_ms / 10 {
        let t = k * 10 * MS;
        let last = stop_ms.map(|s| Some(t.min(s.saturating_mul(MS))));
        out = c.cycle_measured(&measured(c, t, last), false);
        while let Some(e) = c.pop_event() {
            events.push((e.t_ns / MS, e.kind));
        }
    }
    (out, events)
}

const ALL: [u64; 3] = [u64::MAX; 3];

#[test]
fn a_lost_gps_loiters_at_the_fixed_bank_and_terminates_at_the_time_out() {
    let mut c = core(
        Start::InFlight,
        FailsafeConfig {
            gps_loss: GpsLossConfig {
                terminate_after_s: 20.0,
                ..GpsLossConfig::default()
            },
            ..FailsafeConfig::default()
        },
    );
    fly(&mut c, 0, 1000, ALL);
    // The last fix at 1 s: lost in the first cycle past 2 s (time-out 1 s), the loiter with it.
    let (_, events) = fly(&mut c, 1000, 3000, [1000, u64::MAX, u64::MAX]);
    assert_eq!(
        events,
        [
            (2010, EventKind::SourceLost),
            (2010, EventKind::GpsLossLoiter)
        ]
    );
    let st = *c.controller().status();
    assert!((st.euler_setpoint_rad[2] - 15f64.to_radians()).abs() < 1e-12);
    assert_eq!(st.euler_setpoint_rad[1], c.trim().theta_rad);
    assert!(st.altitude_ref_m.is_nan());
    assert_eq!(
        st.airspeed_ref_mps, 7.5,
        "the Pitot still flies the airspeed"
    );
    // Terminated 20 s after the loss began, and not before.
    let (out, events) = fly(&mut c, 3000, 23_000, [1000, u64::MAX, u64::MAX]);
    assert_eq!(events, [(22_010, EventKind::Terminated)]);
    assert!(c.health().terminated());
    assert_eq!(out, c.safe_controls(), "the glide termination");
}

#[test]
fn a_gps_back_within_the_time_out_ends_the_loiter_without_terminating() {
    let mut c = core(Start::InFlight, FailsafeConfig::default());
    fly(&mut c, 0, 1000, ALL);
    fly(&mut c, 1000, 10_000, [1000, u64::MAX, u64::MAX]);
    // Fixes again from 10 s: healthy after the 1 s release, then the heading hold again.
    let (_, events) = fly(&mut c, 10_000, 40_000, ALL);
    assert_eq!(events, [(11_000, EventKind::SourceHealthy)]);
    assert!(!c.health().terminated());
    let st = *c.controller().status();
    assert_eq!(st.altitude_ref_m, 50.0);
    assert!((st.euler_setpoint_rad[2] - 15f64.to_radians()).abs() > 1e-3);
}

#[test]
fn without_gps_and_pitot_it_flies_the_trim_pitch_and_throttle_on_the_trim_airspeed() {
    for blind in [None, Some(0.55)] {
        let mut c = core(
            Start::InFlight,
            FailsafeConfig {
                gps_loss: GpsLossConfig {
                    blind_throttle: blind,
                    ..GpsLossConfig::default()
                },
                ..FailsafeConfig::default()
            },
        );
        fly(&mut c, 0, 1000, ALL);
        let (out, events) = fly(&mut c, 1000, 3000, [1000, u64::MAX, 1000]);
        let kinds: Vec<_> = events.iter().map(|e| e.1).collect();
        assert_eq!(
            kinds,
            [
                EventKind::SourceLost, // Pitot at 1.51 s
                EventKind::SourceLost, // GPS at 2.01 s
                EventKind::GpsLossLoiter
            ]
        );
        let st = *c.controller().status();
        assert_eq!(st.euler_setpoint_rad[1], c.trim().theta_rad);
        assert!((st.euler_setpoint_rad[2] - 15f64.to_radians()).abs() < 1e-12);
        assert!(st.airspeed_ref_mps.is_nan());
        assert_eq!(out.throttle, blind.unwrap_or(c.trim().controls.throttle));
        // The law's dynamic pressure is the trim airspeed's, not the measurement's 7.0 m/s.
        assert_eq!(c.measurement().airspeed_mps, c.trim().airspeed_mps);
    }
}

#[test]
fn a_fence_that_cannot_be_checked_terminates_when_asked_to() {
    let fence = Some(Geofence {
        radius_m: 300.0,
        ceiling_m: 120.0,
        action: FenceAction::Return,
    });
    for (action, terminated_at) in [
        (FenceWithoutPosition::Terminate, Some(2010)),
        (FenceWithoutPosition::Loiter, Some(32_010)),
    ] {
        let mut c = core(
            Start::InFlight,
            FailsafeConfig {
                geofence: fence,
                gps_loss: GpsLossConfig {
                    fence_without_position: action,
                    ..GpsLossConfig::default()
                },
                ..FailsafeConfig::default()
            },
        );
        let (_, events) = fly(&mut c, 0, 33_000, [1000, u64::MAX, u64::MAX]);
        let at = events
            .iter()
            .find(|e| e.1 == EventKind::Terminated)
            .map(|e| e.0);
        assert_eq!(at, terminated_at, "{action:?}");
    }
}

#[test]
fn a_non_finite_measurement_is_an_event_and_flies_the_fixed_outputs_until_finite() {
    let mut c = core(Start::InFlight, FailsafeConfig::default());
    fly(&mut c, 0, 500, ALL);
    let mut events = Vec::new();
    let mut out = Controls::default();
    for k in 50..80u64 {
        let t = k * 10 * MS;
        let mut m = measured(&c, t, [Some(t); 3]);
        if k < 70 {
            m.omega_body_radps.x = f64::NAN;
        }
        out = c.cycle_measured(&m, false);
        if k < 70 {
            assert_eq!(out.elevator_rad, c.trim().controls.elevator_rad);
            assert_eq!(out.throttle, 0.0, "the glide throttle");
        }
        while let Some(e) = c.pop_event() {
            events.push((e.t_ns / MS, e.kind));
        }
    }
    // One event for the run of 20 non-finite cycles; then the law flies again.
    assert_eq!(events, [(500, EventKind::NonFiniteMeasurement)]);
    assert!(out.throttle > 0.0);
}

#[test]
fn arming_is_refused_naming_the_real_time_the_outputs_and_the_configuration() {
    let mut c = core(Start::Disarmed, FailsafeConfig::default());
    fly(&mut c, 0, 1100, ALL);
    assert_eq!(c.arm_check(1100 * MS), Ok(()));
    c.set_realtime(false);
    assert_eq!(c.request_arm(1100 * MS), Err(ArmRefusal::RealTime));
    let e = c.pop_event().unwrap();
    assert_eq!((e.kind, e.value), (EventKind::ArmRefused, 3.0));
    assert_eq!(
        e.to_string(),
        "t = 1.100 s: arming refused: the real-time set-up failed"
    );
    c.set_realtime(true);
    c.set_output_ok(false);
    c.set_output_ok(false);
    assert_eq!(c.request_arm(1100 * MS), Err(ArmRefusal::Output));
    let kinds: Vec<_> = std::iter::from_fn(|| c.pop_event())
        .map(|e| e.kind)
        .collect();
    assert_eq!(kinds, [EventKind::OutputFailed, EventKind::ArmRefused]);
    c.set_output_ok(true);
    assert_eq!(c.request_arm(1100 * MS), Ok(()));
    let e = c.pop_event().unwrap();
    assert_eq!(e.to_string(), "t = 1.100 s: armed (no battery monitor)");

    // Allowed explicitly: arms without the real-time set-up.
    let mut c = core(
        Start::Disarmed,
        FailsafeConfig {
            arm_without_realtime: true,
            ..FailsafeConfig::default()
        },
    );
    c.set_realtime(false);
    fly(&mut c, 0, 1100, ALL);
    assert_eq!(c.request_arm(1100 * MS), Ok(()));

    // A loiter bank beyond the controller's bank limit, and a fence tighter than the circle.
    let limit_deg = Gains::default().bank_limit_rad.to_degrees();
    for (failsafe, field) in [
        (
            FailsafeConfig {
                gps_loss: GpsLossConfig {
                    bank_deg: limit_deg + 1.0,
                    ..GpsLossConfig::default()
                },
                ..FailsafeConfig::default()
            },
            "failsafe.gps_loss.bank_deg",
        ),
        (
            FailsafeConfig {
                geofence: Some(Geofence {
                    radius_m: 20.0,
                    ceiling_m: 120.0,
                    action: FenceAction::Return,
                }),
                ..FailsafeConfig::default()
            },
            "failsafe.geofence.radius_m",
        ),
        (
            FailsafeConfig {
                geofence: Some(Geofence {
                    radius_m: 300.0,
                    ceiling_m: 52.0,
                    action: FenceAction::Return,
                }),
                ..FailsafeConfig::default()
            },
            "failsafe.geofence.ceiling_m",
        ),
    ] {
        let mut c = core(Start::Disarmed, failsafe);
        fly(&mut c, 0, 1100, ALL);
        assert_eq!(
            c.request_arm(1100 * MS),
            Err(ArmRefusal::Configuration(field))
        );
    }
}

fn pitot_read(dp_pa: f64) -> [u8; 4] {
    Ms4525::default().encode(dp_pa, 298.15).unwrap()
}

#[test]
fn the_pitot_zero_is_taken_on_the_ground_before_arming_and_an_implausible_one_refuses() {
    let mut c = core(Start::Disarmed, FailsafeConfig::default());
    let read = [pitot_read(14.0)];
    let mut events = Vec::new();
    for k in 0..30u64 {
        let t = k * 100 * MS;
        if k < 19 || k == 25 {
            // Before the 20th read (and still short of the sensors' health).
            assert!(c.arm_check(t).is_err());
        }
        if k == 5 {
            assert_eq!(c.arm_check(t), Err(ArmRefusal::PitotCalibrating));
        }
        c.cycle(&CycleInput {
            t_ns: t,
            pitot: &read,
            ..CycleInput::default()
        });
        while let Some(e) = c.pop_event() {
            events.push((e.t_ns / MS, e.kind, e.value));
        }
    }
    // The 20th read at 1.9 s; the offset is the read's 14 Pa within one count (0.84 Pa).
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(
        (events[0].0, events[0].1),
        (1900, EventKind::PitotCalibrated)
    );
    assert!((events[0].2 - 14.0).abs() < 0.84, "{}", events[0].2);
    // Past it, the GPS and AHRS (silent here) are what is missing.
    assert_eq!(
        c.arm_check(3000 * MS),
        Err(ArmRefusal::Unhealthy(Source::Gps))
    );

    let mut c = core(Start::Disarmed, FailsafeConfig::default());
    let read = [pitot_read(180.0)];
    for k in 0..25u64 {
        c.cycle(&CycleInput {
            t_ns: k * 100 * MS,
            pitot: &read,
            ..CycleInput::default()
        });
    }
    assert_eq!(
        c.request_arm(2500 * MS),
        Err(ArmRefusal::PitotCalibrationFailed)
    );
    let kinds: Vec<_> = std::iter::from_fn(|| c.pop_event())
        .map(|e| e.kind)
        .collect();
    assert_eq!(
        kinds,
        [EventKind::PitotCalibrationFailed, EventKind::ArmRefused]
    );
    assert_eq!(c.nav_counters().pitot_samples, 0, "no airspeed from it");
}

#[test]
fn the_low_battery_warns_then_returns_after_its_timer_and_arming_needs_a_reading() {
    let battery = BatteryConfig {
        warn_v: 10.5,
        return_v: 10.0,
        timer_s: 3.0,
    };
    let failsafe = FailsafeConfig {
        battery: Some(battery),
        // No Pitot bytes here: no zero to take.
        pitot: crate::core::pitot_check::PitotCheckConfig {
            calibration_samples: 0,
            ..Default::default()
        },
        ..FailsafeConfig::default()
    };
    let mut c = core(Start::Disarmed, failsafe);
    fly(&mut c, 0, 1100, ALL);
    assert_eq!(c.arm_check(1100 * MS), Err(ArmRefusal::BatterySilent));
    let reading = |v| PowerReading {
        voltage_v: v,
        current_a: Some(5.0),
    };
    c.cycle(&CycleInput {
        t_ns: 1100 * MS,
        battery: Some(reading(10.2)),
        ..CycleInput::default()
    });
    assert_eq!(c.arm_check(1100 * MS), Err(ArmRefusal::BatteryLow));

    // In flight: 11.4 V, 10.3 V from 2 s, 9.9 V from 10 s, a reading every 100 ms.
    let mut c = core(Start::InFlight, failsafe);
    let mut events = Vec::new();
    for k in 0..200u64 {
        let t = k * 100 * MS;
        let v = match k {
            0..20 => 11.4,
            20..100 => 10.3,
            _ => 9.9,
        };
        c.cycle(&CycleInput {
            t_ns: t,
            battery: Some(reading(v)),
            ..CycleInput::default()
        });
        while let Some(e) = c.pop_event() {
            if matches!(
                e.kind,
                EventKind::BatteryLow | EventKind::BatteryReturn | EventKind::ModeChanged
            ) {
                events.push((e.t_ns / MS, e.kind, e.value));
            }
        }
    }
    assert_eq!(
        events,
        [
            (5000, EventKind::BatteryLow, 10.3),
            (13_000, EventKind::BatteryReturn, 9.9),
            (13_000, EventKind::ModeChanged, 4.0),
        ]
    );
    assert_eq!(
        c.config().mode,
        Mode::Return {
            altitude_m: 50.0,
            airspeed_mps: 7.5
        }
    );
}

#[test]
fn level_needs_no_position_so_a_lost_gps_neither_loiters_nor_terminates_it() {
    let mut c = core(Start::InFlight, FailsafeConfig::default());
    c.set_mode(Mode::Level { heading_rad: 0.5 });
    fly(&mut c, 0, 1000, ALL);
    let (_, events) = fly(&mut c, 1000, 40_000, [1000, u64::MAX, u64::MAX]);
    assert_eq!(events, [(2010, EventKind::SourceLost)]);
    assert_eq!(c.controller().status().euler_setpoint_rad[2], 0.0);
    assert!(!c.health().terminated());
}
