//! The safety pilot's RC receiver in the control cycle: manual within one cycle, the stabilised
//! mode, the override over the ground link, the bumpless return, RC loss and its actions, and
//! arming on the RC link.

use braver_dynamics::atmosphere::G0_MPS2;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Controls};
use braver_flight::core::cycle::ArmRefusal;
use braver_flight::core::health::{EventKind, flags};
use braver_flight::core::rc::{Drive, RcConfig, RcLossAction, manual_controls};
use braver_flight::{CoreConfig, FlightCore, Gains, Home, Measurement, Mode, SourceTimes, Start};
use braver_io::sbus::{SbusFrame, us_to_raw};
use nalgebra::Vector3;

const MS: u64 = 1_000_000;
const MANUAL_US: f64 = 1000.0;
const FBWA_US: f64 = 1500.0;
const AUTO_US: f64 = 2000.0;

fn core(start: Start, rc: RcConfig) -> FlightCore {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    FlightCore::new(
        aircraft,
        t,
        CoreConfig {
            mode: Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: 0.5,
                airspeed_mps: 7.0,
            },
            gains: Gains::default(),
            home: Home::default(),
            failsafe: Default::default(),
            pitot: Default::default(),
            static_pressure_pa: 98_800.0,
            period_ns: 10 * MS,
            start,
            estimator: Default::default(),
            rc: Some(rc),
        },
    )
}

/// Level flight at trim 48 m up, every sensor fresh (the AHRS's last sample frozen at
/// `ahrs_until_ns`).
fn measured(c: &FlightCore, t_ns: u64, ahrs_until_ns: u64) -> Measurement {
    let t = c.trim();
    Measurement {
        t_ns,
        sources: SourceTimes {
            last_good_ns: [Some(t_ns), Some(t_ns.min(ahrs_until_ns)), Some(t_ns)],
        },
        euler_rad: t.state.euler(),
        omega_body_radps: Vector3::zeros(),
        altitude_m: 48.0,
        climb_rate_mps: 0.0,
        airspeed_mps: 7.0,
        rotor_speed_radps: t.rotor_speed_radps,
        specific_force_body_mps2: -(t.state.attitude().inverse() * Vector3::new(0.0, 0.0, G0_MPS2)),
        pos_ned_m: Vector3::new(0.0, 0.0, -48.0),
        vel_ned_mps: t.state.vel_ned_mps(),
    }
}

/// An S.BUS frame: roll, pitch, throttle, yaw pulses (µs) and the mode switch's.
fn sbus(sticks_us: [f64; 4], mode_us: f64, failsafe: bool) -> [u8; 25] {
    let mut f = SbusFrame::default();
    for (k, us) in sticks_us.iter().enumerate() {
        f.channels[k] = us_to_raw(*us);
    }
    f.channels[7] = us_to_raw(mode_us);
    f.failsafe = failsafe;
    f.to_bytes()
}

const CENTRED: [f64; 4] = [1500.0, 1500.0, 1250.0, 1500.0];

/// One 10 ms cycle at cycle number `k` with these RC bytes.
fn step(c: &mut FlightCore, k: u64, rc: &[u8]) -> Controls {
    let m = measured(c, k * 10 * MS, u64::MAX);
    c.cycle_measured_rc(&m, rc, false)
}

fn events(c: &mut FlightCore) -> Vec<(u64, EventKind, f64)> {
    std::iter::from_fn(|| c.pop_event())
        .map(|e| (e.t_ns / (10 * MS), e.kind, e.value))
        .collect()
}

#[test]
fn manual_takes_the_sticks_in_the_cycle_its_frame_arrives_and_beats_the_ground_link() {
    let mut c = core(Start::InFlight, RcConfig::default());
    for k in 0..100 {
        step(&mut c, k, &sbus(CENTRED, AUTO_US, false));
    }
    assert_eq!(c.drive(), Drive::Auto);
    // Full right roll, half nose-up, the switch to manual: in that very cycle.
    let sticks = [2012.0, 1756.0, 1500.0, 1244.0];
    let out = step(&mut c, 100, &sbus(sticks, MANUAL_US, false));
    let s = *c.rc().unwrap().sticks();
    assert!(
        (s.roll - 1.0).abs() < 1e-3 && (s.pitch - 0.5).abs() < 2e-3,
        "{s:?}"
    );
    let travel = c.controller().aircraft().surface_travel_rad();
    let nose_up = c
        .controller()
        .aircraft()
        .surface_moment_per_rad(100.0)
        .y
        .signum();
    let want = manual_controls(&s, &c.trim().controls, &travel, nose_up);
    assert_eq!(out, want);
    assert_eq!(out.aileron_rad, travel.x, "full stick, full travel");
    assert!((out.rudder_rad - (c.trim().controls.rudder_rad - 0.5 * travel.z)).abs() < 1e-3);
    assert!(
        out.elevator_rad < c.trim().controls.elevator_rad - 0.4 * travel.y,
        "nose up is trailing edge up: {} against trim {}",
        out.elevator_rad,
        c.trim().controls.elevator_rad
    );
    assert!((out.throttle - 0.5).abs() < 1e-3);
    assert_eq!(c.drive(), Drive::Manual);
    // The ground link asks for another mode: the pilot keeps the surfaces.
    c.set_mode(Mode::Level { heading_rad: 0.0 });
    let out = step(&mut c, 101, &sbus(sticks, MANUAL_US, false));
    assert_eq!(out, want);
    let record = c.record(Default::default(), 0, 0);
    assert_eq!(record.failsafe & flags::RC_OVERRIDE, flags::RC_OVERRIDE);
    let ev = events(&mut c);
    assert!(ev.contains(&(100, EventKind::RcModeChanged, 0.0)), "{ev:?}");
}

#[test]
fn manual_flies_without_the_ahrs_which_otherwise_glides() {
    let mut c = core(Start::InFlight, RcConfig::default());
    let sticks = [1756.0, 1500.0, 2012.0, 1500.0];
    for k in 0..100 {
        let m = measured(&c, k * 10 * MS, 200 * MS);
        let out = c.cycle_measured_rc(&m, &sbus(sticks, MANUAL_US, false), false);
        assert!((out.throttle - 1.0).abs() < 1e-3, "cycle {k}: {out:?}");
    }
    // The same AHRS loss in auto: the fixed glide outputs.
    for k in 100..150 {
        let m = measured(&c, k * 10 * MS, 200 * MS);
        c.cycle_measured_rc(&m, &sbus(sticks, AUTO_US, false), false);
    }
    assert_eq!(c.drive(), Drive::Fixed);
    assert_eq!(c.controls().throttle, 0.0);
}

#[test]
fn fbwa_flies_the_sticks_bank_and_pitch_and_the_throttle_stick() {
    let mut c = core(Start::InFlight, RcConfig::default());
    let sticks = [1756.0, 1244.0, 1756.0, 1500.0];
    let mut out = Controls::default();
    for k in 0..200 {
        out = step(&mut c, k, &sbus(sticks, FBWA_US, false));
    }
    assert_eq!(c.drive(), Drive::Fbwa);
    let s = *c.controller().status();
    let g = Gains::default();
    let roll = c.rc().unwrap().sticks().roll;
    let pitch = c.rc().unwrap().sticks().pitch;
    assert!((roll - 0.5).abs() < 2e-3 && (pitch + 0.5).abs() < 2e-3);
    assert!((s.euler_setpoint_rad[2] - roll * g.bank_limit_rad).abs() < 1e-12);
    assert!(
        (s.euler_setpoint_rad[1] - (c.trim().theta_rad + pitch * g.pitch_limit_rad)).abs() < 1e-12
    );
    assert!(s.altitude_ref_m.is_nan() && s.airspeed_ref_mps.is_nan());
    let throttle = c.rc().unwrap().sticks().throttle;
    assert!((throttle - 0.75).abs() < 1e-3);
    assert_eq!(out.throttle, throttle, "after the fade, the stick's");
}

/// The largest change of any surface (rad) and of the throttle between two commands.
fn step_size(a: &Controls, b: &Controls) -> (f64, f64) {
    let s = [
        a.aileron_rad - b.aileron_rad,
        a.elevator_rad - b.elevator_rad,
        a.rudder_rad - b.rudder_rad,
    ]
    .iter()
    .fold(0.0f64, |m, x| m.max(x.abs()));
    (s, (a.throttle - b.throttle).abs())
}

#[test]
fn switching_back_from_manual_is_bumpless() {
    let mut c = core(Start::InFlight, RcConfig::default());
    // The pilot holds a deflected right roll and full throttle in manual.
    let sticks = [1900.0, 1600.0, 2012.0, 1600.0];
    let mut last = Controls::default();
    for k in 0..100 {
        last = step(&mut c, k, &sbus(sticks, MANUAL_US, false));
    }
    // The switch to auto: the controller's own commands differ from the pilot's by a lot.
    let mut steps = Vec::new();
    let mut prev = last;
    let mut first = None;
    for k in 100..200 {
        let out = step(&mut c, k, &sbus(sticks, AUTO_US, false));
        first.get_or_insert(out);
        steps.push(step_size(&out, &prev));
        prev = out;
    }
    assert_eq!(c.drive(), Drive::Auto);
    // What the controller flies once the fade is over, against the manual commands.
    let (jump_surface, jump_throttle) = step_size(&prev, &last);
    assert!(
        jump_surface > 0.1 && jump_throttle > 0.3,
        "{jump_surface} {jump_throttle}"
    );
    // The step at the switch is the offset over the 50 cycles of the fade plus the controller's
    // own change in one cycle: a fiftieth of the jump, within 5 mrad.
    let (s0, t0) = steps[0];
    eprintln!(
        "manual -> auto: jump {jump_surface:.4} rad / {jump_throttle:.3} throttle; step at the switch {s0:.5} rad / {t0:.4}"
    );
    assert!(
        s0 < jump_surface / 50.0 + 0.005,
        "{s0} against {jump_surface}"
    );
    assert!(
        t0 < jump_throttle / 50.0 + 0.01,
        "{t0} against {jump_throttle}"
    );
    let worst = steps.iter().fold(0.0f64, |m, s| m.max(s.0));
    assert!(
        worst < 0.02,
        "largest surface step in the fade: {worst} rad"
    );
    // Without a receiver's fade the same switch would have stepped by the whole jump.
    assert!(step_size(&first.unwrap(), &last).0 < 0.1 * jump_surface);
}

#[test]
fn rc_loss_is_an_event_and_its_action_flies() {
    for action in [
        RcLossAction::Continue,
        RcLossAction::Return,
        RcLossAction::Glide,
    ] {
        let rc = RcConfig {
            loss_action: action,
            ..RcConfig::default()
        };
        let mut c = core(Start::InFlight, rc);
        for k in 0..50 {
            step(&mut c, k, &sbus(CENTRED, MANUAL_US, false));
        }
        assert_eq!(c.drive(), Drive::Manual);
        // The receiver goes silent at cycle 50 (last frame at 490 ms).
        let mut lost_at = None;
        for k in 50..200 {
            step(&mut c, k, &[]);
            if lost_at.is_none() && !c.rc().unwrap().healthy() {
                lost_at = Some(k);
            }
        }
        // 0.5 s after the last frame: the first cycle past 990 ms.
        assert_eq!(lost_at, Some(100), "{action:?}");
        assert_eq!(c.drive(), Drive::RcLoss, "{action:?}");
        let record = c.record(Default::default(), 0, 0);
        assert_eq!(record.failsafe & flags::RC_LOST, flags::RC_LOST);
        let ev = events(&mut c);
        let lost: Vec<_> = ev.iter().filter(|e| e.1 == EventKind::RcLost).collect();
        assert_eq!(lost.len(), 1);
        assert_eq!(lost[0].0, 100);
        assert!((lost[0].2 - 0.51).abs() < 1e-9, "{lost:?}");
        let st = *c.controller().status();
        match action {
            // Cruise goes on: its altitude and heading.
            RcLossAction::Continue => assert_eq!(st.altitude_ref_m, 50.0),
            RcLossAction::Return => {
                assert_eq!(st.altitude_ref_m, 50.0);
                assert!(c.autopilot().output().nav_bearing_rad.is_finite());
            }
            RcLossAction::Glide => {
                assert_eq!(c.controls().throttle, 0.0);
                assert_eq!(st.euler_setpoint_rad[2], 0.0, "wings level");
                assert!(st.altitude_ref_m.is_nan());
            }
        }
        // Frames with the failsafe flag do not bring it back; good ones do after 0.5 s.
        for k in 200..300 {
            step(&mut c, k, &sbus(CENTRED, MANUAL_US, true));
        }
        assert!(!c.rc().unwrap().healthy());
        let mut regained = None;
        for k in 300..400 {
            step(&mut c, k, &sbus(CENTRED, MANUAL_US, false));
            if regained.is_none() && c.rc().unwrap().healthy() {
                regained = Some(k);
            }
        }
        assert_eq!(regained, Some(350));
        assert_eq!(c.drive(), Drive::Manual);
    }
}

#[test]
fn arming_may_require_the_rc_link() {
    let rc = RcConfig {
        arm_requires_rc: true,
        ..RcConfig::default()
    };
    let mut c = core(Start::Disarmed, rc);
    for k in 0..150 {
        step(&mut c, k, &[]);
    }
    assert_eq!(c.request_arm(1500 * MS), Err(ArmRefusal::RcLost));
    for k in 150..210 {
        step(&mut c, k, &sbus(CENTRED, AUTO_US, false));
    }
    assert_eq!(c.request_arm(2100 * MS), Ok(()));
    // Not required: the sensors alone decide.
    let mut c = core(Start::Disarmed, RcConfig::default());
    for k in 0..150 {
        step(&mut c, k, &[]);
    }
    assert_eq!(c.request_arm(1500 * MS), Ok(()));
}
