//! The flight controller flying the 6-DOF model: recovery from an upset, cruise hold in
//! turbulence, and the simulator's errors.

use braver_sim::world::sensors::{SensorModel, SensorNoise};
use braver_sim::{Pilot, SimConfig, SimError, run};

/// The main job on the white-noise sensors: these tests are of the controller (the realistic
/// sensors and the estimator are tested in `tests/estimator.rs`).
fn white() -> SimConfig {
    SimConfig {
        sensors: Some(SensorModel::White(SensorNoise::default())),
        ..SimConfig::default()
    }
}
use braver_dynamics::Aircraft;
use braver_flight::Mode;

fn still_air(pilot: Pilot, seconds: f64) -> SimConfig {
    SimConfig {
        duration_s: seconds,
        turbulence_w20_mps: None,
        pilot,
        ..white()
    }
}

#[test]
fn levels_the_airplane_from_30_deg_bank_and_10_deg_pitch() {
    let aircraft = Aircraft::default();
    let config = still_air(Pilot::Controller(Mode::Level { heading_rad: 0.0 }), 8.0);
    let r = run(&aircraft, &config).unwrap();
    let theta_trim = r.trim.theta_rad;
    let travel = aircraft.surface_travel_rad();
    for s in &r.samples {
        for (d, t) in s.surfaces_rad.iter().zip(travel.iter()) {
            assert!(d.abs() <= t + 1e-12, "surface beyond travel at {} s", s.t_s);
        }
        if s.t_s >= 3.0 {
            assert!(
                s.euler_rad[2].abs() < 2f64.to_radians(),
                "bank {} at {} s",
                s.euler_rad[2].to_degrees(),
                s.t_s
            );
            assert!(
                (s.euler_rad[1] - theta_trim).abs() < 3f64.to_radians(),
                "pitch {} at {} s",
                s.euler_rad[1].to_degrees(),
                s.t_s
            );
        }
    }
    // The start really was an upset.
    assert!((r.samples[0].euler_rad[2] - 30f64.to_radians()).abs() < 1e-9);
}

#[test]
fn open_loop_upset_does_not_recover_by_itself() {
    // The same upset without the controller: the spiral mode of the Braver at 7 m/s is
    // unstable (see `braver modes --airspeed 7`), so the bank does not return to zero.
    let r = run(&Aircraft::default(), &still_air(Pilot::OpenLoop, 8.0)).unwrap();
    let last = r.samples.last().unwrap();
    assert!(
        last.euler_rad[2].abs() > 5f64.to_radians(),
        "bank {}",
        last.euler_rad[2].to_degrees()
    );
}

#[test]
fn cruise_holds_altitude_heading_and_airspeed_in_turbulence() {
    let aircraft = Aircraft::default();
    let config = SimConfig {
        duration_s: 40.0,
        turbulence_w20_mps: Some(3.0),
        seed: 11,
        ..white()
    };
    let r = run(&aircraft, &config).unwrap();
    let tail: Vec<_> = r.samples.iter().filter(|s| s.t_s > 20.0).collect();
    let rms = |f: &dyn Fn(&braver_sim::Sample) -> f64| {
        (tail.iter().map(|s| f(s).powi(2)).sum::<f64>() / tail.len() as f64).sqrt()
    };
    assert!(rms(&|s| -s.pos_ned_m[2] - 50.0) < 2.0);
    assert!(rms(&|s| s.euler_rad[0]) < 5f64.to_radians());
    assert!(rms(&|s| s.airspeed_mps - 7.0) < 0.5);
    // The turbulence was really there.
    assert!(
        tail.iter()
            .any(|s| s.wind_ned_mps.iter().any(|w| w.abs() > 0.1))
    );
}

#[test]
fn climbs_to_a_new_altitude() {
    let config = SimConfig {
        duration_s: 40.0,
        turbulence_w20_mps: None,
        initial_roll_rad: 0.0,
        initial_pitch_offset_rad: 0.0,
        pilot: Pilot::Controller(Mode::Cruise {
            altitude_m: 60.0,
            heading_rad: 0.5,
            airspeed_mps: 7.0,
        }),
        ..white()
    };
    let r = run(&Aircraft::default(), &config).unwrap();
    let last = r.samples.last().unwrap();
    assert!(
        (-last.pos_ned_m[2] - 60.0).abs() < 0.5,
        "altitude {}",
        -last.pos_ned_m[2]
    );
    assert!(
        (last.euler_rad[0] - 0.5).abs() < 0.05,
        "heading {}",
        last.euler_rad[0]
    );
}

#[test]
fn a_diverging_run_stops_with_the_last_state_and_keeps_the_samples() {
    // RK4 at 10 Hz cannot integrate a roll subsidence of ~30 1/s: it blows up (with no
    // ground, which the wild state would otherwise reach first).
    let config = SimConfig {
        physics_rate_hz: 10,
        control_rate_hz: 10,
        ground_altitude_m: f64::NEG_INFINITY,
        ..still_air(Pilot::OpenLoop, 30.0)
    };
    match run(&Aircraft::default(), &config) {
        Err(SimError::Diverged { source, samples }) => {
            assert!(!samples.is_empty());
            let braver_dynamics::DynamicsError::Diverged { last_good, .. } = source;
            assert!(last_good.is_finite());
        }
        other => panic!(
            "expected a divergence, got {:?}",
            other.map(|r| r.samples.len())
        ),
    }
}

#[test]
fn bad_configurations_are_errors() {
    let a = Aircraft::default();
    let bad_rates = SimConfig {
        physics_rate_hz: 1000,
        control_rate_hz: 300,
        ..white()
    };
    assert!(matches!(run(&a, &bad_rates), Err(SimError::Config(_))));
    let too_slow = SimConfig {
        airspeed_mps: 3.0,
        ..white()
    };
    assert!(matches!(run(&a, &too_slow), Err(SimError::Trim(_))));
    let no_time = SimConfig {
        duration_s: -1.0,
        ..white()
    };
    assert!(matches!(run(&a, &no_time), Err(SimError::Config(_))));
}

#[test]
fn the_sensor_path_tracks_the_truth_and_loses_nothing() {
    // The default run flies on the bytes of the simulated GPS, AHRS and Pitot sensor.
    let config = SimConfig {
        duration_s: 20.0,
        ..white()
    };
    assert!(config.sensors.is_some());
    let r = run(&Aircraft::default(), &config).unwrap();
    // Every sample of every device was decoded, none rejected, no framing error.
    assert_eq!(r.nav.gps_fixes, 100);
    assert_eq!(r.nav.ahrs_samples, 2000);
    assert_eq!(r.nav.pitot_samples, 200);
    assert_eq!(r.nav.pitot_rejected + r.nav.gps_no_fix, 0);
    assert_eq!(r.parsers.0.errors() + r.parsers.1.errors(), 0);
    let n = r.samples.len() as f64;
    let rms = |f: &dyn Fn(&braver_sim::Sample) -> f64| {
        (r.samples.iter().map(|s| f(s).powi(2)).sum::<f64>() / n).sqrt()
    };
    // The estimate is the truth plus the sensors' noise and quantisation, and GPS lag.
    assert!(rms(&|s| s.est_euler_rad[2] - s.euler_rad[2]) < 1f64.to_radians());
    assert!(rms(&|s| s.est_euler_rad[1] - s.euler_rad[1]) < 1f64.to_radians());
    assert!(rms(&|s| s.est_altitude_m + s.pos_ned_m[2]) < 2.0);
    assert!(rms(&|s| s.est_airspeed_mps - s.airspeed_mps) < 0.3);
    // And the airplane is flown well on it.
    let last = r.samples.last().unwrap();
    assert!((-last.pos_ned_m[2] - 50.0).abs() < 3.0 && last.euler_rad[2].abs() < 5f64.to_radians());
}

/// A 180° heading change at 7 m/s in still air, from wings level at trim: the samples while
/// the heading is more than 5° from the new one.
fn half_turn(law: braver_flight::AttitudeLaw) -> (braver_sim::SimResult, Vec<braver_sim::Sample>) {
    let aircraft = Aircraft::default();
    let gains = braver_flight::Gains {
        law,
        attitude: law.default_gains(),
        ..Default::default()
    };
    let config = SimConfig {
        duration_s: 30.0,
        turbulence_w20_mps: None,
        initial_roll_rad: 0.0,
        initial_pitch_offset_rad: 0.0,
        gains,
        pilot: Pilot::Controller(Mode::Cruise {
            altitude_m: 50.0,
            heading_rad: std::f64::consts::PI,
            airspeed_mps: 7.0,
        }),
        ..white()
    };
    let r = run(&aircraft, &config).unwrap();
    let turning: Vec<_> = r
        .samples
        .iter()
        .filter(|s| {
            braver_control::attitude::wrap_pi(s.euler_rad[0] - std::f64::consts::PI).abs()
                > 5f64.to_radians()
        })
        .cloned()
        .collect();
    (r, turning)
}

#[test]
fn the_rudder_holds_trim_without_yaw_gains() {
    // Before, the yaw row of the attitude law's body moment went to the rudder: in the main
    // job it was at -25 deg (full travel) at t = 0 and -13.8 deg at 0.1 s, and in this half
    // turn the natural-damping law flew a mean rudder of +2.49 deg with a mean sideslip of
    // +2.70 deg and lost 1.22 m (the paper's law +0.03 deg, +1.43 deg, 0.29 m).
    let r = run(&Aircraft::default(), &SimConfig::default()).unwrap();
    let trim_rudder = r.trim.controls.rudder_rad;
    for s in &r.samples {
        assert_eq!(s.surfaces_rad[2], trim_rudder, "rudder at {} s", s.t_s);
    }
    // The largest deflection is now the aileron's in the recovery, 18.46 deg of its 20.
    let aileron = r
        .samples
        .iter()
        .map(|s| s.surfaces_rad[0].abs())
        .fold(0.0, f64::max);
    assert!((aileron.to_degrees() - 18.46).abs() < 0.05, "{aileron}");
    // Measured after the change: the sideslip is the airplane's own (weathercock stability,
    // adverse yaw), about +1.8 to +1.9 deg under both laws (+2.23 and +2.44 deg, 0.352 and
    // 0.316 m lost, when the estimator's tilt walked as slowly as its heading, so the bank
    // flown kept more of the AHRS's lean; +1.37 and +1.42 deg, 0.373 and 0.295 m lost, before
    // the fin's sidewash, the lifting-line lateral derivatives and Multhopp's fuselage
    // moment); the altitude lost is the pitch loop's.
    let mut measured = Vec::new();
    for (law, beta_deg, lost_m) in [
        // (1.435 deg and 1.037 m while the natural-damping law still damped the turn's own
        // pitch rate.)
        (braver_flight::AttitudeLaw::NaturalDamping, 1.816, 0.383),
        (braver_flight::AttitudeLaw::Paper, 1.936, 0.363),
    ] {
        let (r, turning) = half_turn(law);
        assert!(
            turning.len() > 800,
            "{law:?}: a turn of {} samples",
            turning.len()
        );
        assert!(
            turning
                .iter()
                .all(|s| s.surfaces_rad[2] == r.trim.controls.rudder_rad)
        );
        let n = turning.len() as f64;
        let mean_beta = turning.iter().map(|s| s.beta_rad).sum::<f64>() / n;
        let lost = 50.0
            - r.samples
                .iter()
                .map(|s| -s.pos_ned_m[2])
                .fold(f64::INFINITY, f64::min);
        println!(
            "{law:?}: mean sideslip {:.3} deg, lost {lost:.3} m",
            mean_beta.to_degrees()
        );
        measured.push((law, beta_deg, lost_m, mean_beta.to_degrees(), lost));
    }
    for (law, beta_deg, lost_m, beta, lost) in measured {
        assert!(
            (beta - beta_deg).abs() < 0.05 && (lost - lost_m).abs() < 0.02,
            "{law:?}: mean sideslip {beta} deg, lost {lost} m"
        );
    }
}
