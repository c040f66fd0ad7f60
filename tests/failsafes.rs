//! The failsafes in closed loop on the 6-DOF world with the realistic sensors: a blocked Pitot
//! tube found implausible against the GPS and the wind and flown around, and a battery that
//! drains under the motor's current until the low-battery failsafe returns home, and a
//! barometer stuck, silent or with a wet static port, whose altitude the GPS takes over.

use braver_dynamics::Aircraft;
use braver_flight::core::battery::BatteryConfig;
use braver_flight::core::health::{Event, EventKind, FailsafeConfig};
use braver_flight::core::measurement::Source;
use braver_sim::simulator::Simulator;
use braver_sim::world::baro::{BaroFault, BaroModel};
use braver_sim::world::battery::BatteryModel;
use braver_sim::world::sensor_models::{PitotModel, RealisticModel};
use braver_sim::world::sensors::SensorModel;
use braver_sim::{Sample, SimConfig};

mod support;

/// The main job for `duration_s` at 200 Hz physics on the realistic sensors `model`.
fn on_realistic(duration_s: f64, model: RealisticModel) -> SimConfig {
    SimConfig {
        duration_s,
        physics_rate_hz: 200,
        sensors: Some(SensorModel::Realistic(model)),
        ..SimConfig::default()
    }
}

/// Steps `sim` through the whole flight of `config`, handing `each` the simulator and the
/// sample of every control cycle.
fn fly(sim: &mut Simulator, config: &SimConfig, mut each: impl FnMut(&Simulator, &Sample)) {
    let steps = (config.duration_s * f64::from(config.physics_rate_hz)) as u64;
    for _ in 0..steps {
        if let Some(s) = sim.advance(None, &mut |_| {}).unwrap() {
            each(sim, &s);
        }
    }
}

fn times(events: &[Event], kind: EventKind, source: Option<Source>) -> Vec<f64> {
    events
        .iter()
        .filter(|e| e.kind == kind && (source.is_none() || e.source == source))
        .map(|e| e.t_ns as f64 / 1e9)
        .collect()
}

#[test]
fn a_blocked_pitot_is_implausible_after_22_fixes_and_trusted_again_after_it_clears() {
    let config = on_realistic(
        52.0,
        RealisticModel {
            pitot: PitotModel {
                blockage_start_s: 10.0,
                blockage_duration_s: 8.0,
                ..PitotModel::default()
            },
            ..RealisticModel::default()
        },
    );
    let mut sim = Simulator::new(&Aircraft::default(), &config).unwrap();
    let mut lowest_m = f64::INFINITY;
    fly(&mut sim, &config, |_, s| {
        lowest_m = lowest_m.min(-s.pos_ned_m[2])
    });
    let ev = sim.events();
    let implausible = times(ev, EventKind::PitotImplausible, None);
    let lost = times(ev, EventKind::SourceLost, Some(Source::Pitot));
    let plausible = times(ev, EventKind::PitotPlausible, None);
    let healthy = times(ev, EventKind::SourceHealthy, Some(Source::Pitot));
    println!(
        "implausible {implausible:?}, lost {lost:?}, plausible {plausible:?}, healthy {healthy:?}, lowest {lowest_m:.1} m"
    );
    // The first disagreeing fix is at 10.4 s (p = 0.9³ at 10.8 s); the 22nd in a row
    // (0.2 s apart) marks it: 14.6 s, within one fix.
    assert_eq!(implausible.len(), 1);
    assert!((implausible[0] - 14.6).abs() <= 0.2, "{implausible:?}");
    // Not flown from then: lost one Pitot time-out (0.5 s) after its last usable read.
    assert_eq!(lost.len(), 1);
    assert!(
        (lost[0] - implausible[0] - 0.5).abs() <= 0.11,
        "{lost:?} after {implausible:?}"
    );
    // About 40 disagreeing fixes in all (10 to 18 s): p ≈ 0.9^40; 148 agreeing ones bring it
    // above 0.95 (29.6 s after the tube clears: 47.6 s measured), and the release 1 s later
    // (from the next good read).
    assert_eq!(plausible.len(), 1);
    assert!((plausible[0] - 47.6).abs() <= 0.4, "{plausible:?}");
    assert_eq!(healthy.len(), 1);
    assert!(
        (healthy[0] - plausible[0] - 1.0).abs() <= 0.15,
        "{healthy:?}"
    );
    assert!(times(ev, EventKind::Terminated, None).is_empty());
    assert!(lowest_m > 35.0, "it kept flying: lowest {lowest_m} m");
}

#[test]
fn the_main_job_never_finds_its_pitot_implausible() {
    for seed in 1..=4 {
        let config = SimConfig {
            physics_rate_hz: 200,
            seed,
            ..SimConfig::default()
        };
        let r = braver_sim::run(&Aircraft::default(), &config).unwrap();
        let kinds: Vec<_> = r.events.iter().map(|e| e.kind).collect();
        assert!(
            !kinds.contains(&EventKind::PitotImplausible)
                && !kinds.contains(&EventKind::SourceLost),
            "seed {seed}: {kinds:?}"
        );
    }
}

#[test]
fn the_battery_drains_under_the_motor_and_the_failsafe_warns_then_returns_home() {
    let battery = BatteryConfig {
        warn_v: 11.6,
        return_v: 11.2,
        timer_s: 3.0,
    };
    let config = on_realistic(
        60.0,
        RealisticModel {
            battery: BatteryModel {
                capacity_mah: 35.0,
                ..BatteryModel::default()
            },
            ..RealisticModel::default()
        },
    );
    let aircraft = Aircraft::default();
    let failsafe = FailsafeConfig {
        battery: Some(battery),
        ..FailsafeConfig::default()
    };
    let mut sim = Simulator::with_failsafe(&aircraft, &config, failsafe).unwrap();
    // The readings the core took: (time, voltage).
    let mut readings: Vec<(f64, f64)> = Vec::new();
    fly(&mut sim, &config, |sim, _| {
        if let Some((t, r)) = sim.core().battery().last() {
            let t = t as f64 / 1e9;
            if readings.last().is_none_or(|l| l.0 < t) {
                readings.push((t, r.voltage_v));
            }
        }
    });
    println!(
        "readings: {:?} ... {:?}",
        &readings[..3],
        &readings[readings.len() - 3..]
    );
    // When the readings first stayed below a threshold for the timer: the due time, s.
    let due = |threshold: f64| {
        let mut since = None;
        readings.iter().find_map(|&(t, v)| {
            if v < threshold {
                let s = *since.get_or_insert(t);
                (t - s >= battery.timer_s - 1e-9).then_some(t)
            } else {
                since = None;
                None
            }
        })
    };
    let ev = sim.events();
    let low = times(ev, EventKind::BatteryLow, None);
    let ret = times(ev, EventKind::BatteryReturn, None);
    let (warn_due, return_due) = (due(battery.warn_v).unwrap(), due(battery.return_v).unwrap());
    println!(
        "first reading {:.2} V; {} V for 3 s due at {warn_due:.1} s, {} V at {return_due:.1} s; events: low {low:?}, return {ret:?}",
        readings[0].1, battery.warn_v, battery.return_v
    );
    assert!(readings[0].1 > 12.0, "a full 3S pack: {:?}", readings[0]);
    // Each engages at the reading that completes its 3 s below it, and only once.
    assert_eq!(low.len(), 1);
    assert!((low[0] - warn_due).abs() < 1e-6, "{low:?}");
    assert_eq!(ret.len(), 1);
    assert!((ret[0] - return_due).abs() < 1e-6, "{ret:?}");
    assert!(ret[0] < config.duration_s - 5.0);
    // And the mode became return (number 4), at the cruise altitude and airspeed.
    let changed = ev
        .iter()
        .find(|e| e.kind == EventKind::ModeChanged)
        .unwrap();
    assert_eq!((changed.t_ns as f64 / 1e9, changed.value), (ret[0], 4.0));
    assert_eq!(sim.core().config().mode.number(), 4);
}

/// A disarmed core on the realistic sensors of level flight at 7 m/s (GPS horizontal white
/// noise `white_m`): the time the pre-arm checks first pass, s, and the refusal at 1.5 s.
fn first_armable_s(white_m: f64) -> (Option<f64>, Result<(), braver_flight::ArmRefusal>) {
    use braver_dynamics::trim::{TrimRequest, trim};
    use braver_flight::core::pitot_check::PitotCheckConfig;
    use braver_flight::{CoreConfig, FlightCore, Start};
    use braver_sim::world::sensor_models::GpsModel;
    use braver_sim::world::sensors::{Home, SensorBytes, SensorSuite, Truth};
    use nalgebra::Vector3;
    let home = Home::default();
    let model = SensorModel::Realistic(RealisticModel {
        gps: GpsModel {
            white_horizontal_m: white_m,
            ..GpsModel::default()
        },
        ..RealisticModel::default()
    });
    let mut suite = SensorSuite::new(home, model, 5);
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    let config = CoreConfig {
        failsafe: FailsafeConfig {
            // In the air: no zero to take.
            pitot: PitotCheckConfig {
                calibration_samples: 0,
                ..PitotCheckConfig::default()
            },
            ..FailsafeConfig::default()
        },
        ..support::core_config(support::CRUISE, home, *suite.pitot(), Start::Disarmed)
    };
    let mut core = FlightCore::new(aircraft, t, config);
    let mut bytes = SensorBytes::default();
    let mut truth = Truth {
        time_ns: 0,
        pos_ned_m: Vector3::new(0.0, 0.0, -50.0),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        euler_rad: Vector3::new(0.0, 0.06, 0.0),
        omega_body_radps: Vector3::zeros(),
        specific_force_body_mps2: Vector3::new(0.6, 0.0, -9.8),
        dynamic_pressure_pa: 28.3,
        temperature_k: 298.15,
        home_pressure_pa: 98_800.0,
        esc_current_a: 3.0,
    };
    let (mut first, mut at_1_5) = (None, Ok(()));
    for k in 0..3000u64 {
        truth.time_ns = k * 10_000_000;
        truth.pos_ned_m.x = 7.0 * truth.time_ns as f64 / 1e9;
        suite.sample(&truth, &mut bytes);
        core.cycle(&bytes.cycle_input(truth.time_ns));
        let check = core.arm_check(truth.time_ns);
        if k == 150 {
            at_1_5 = check;
        }
        if first.is_none() && check.is_ok() {
            first = Some(truth.time_ns as f64 / 1e9);
        }
    }
    (first, at_1_5)
}

#[test]
fn arming_waits_for_the_estimator_to_converge_on_a_poor_receiver() {
    // A good receiver (hAcc 1.9 m): armable once every sensor is healthy (the 1 s release).
    let (good, at) = first_armable_s(0.5);
    assert_eq!(at, Ok(()));
    assert!((good.unwrap() - 1.0).abs() < 0.05, "{good:?}");
    // 20 m of white position noise (hAcc 20 m): healthy but not converged at 1.5 s; the fixes
    // average the position σ below 5 m at 8.2 s (seed 5).
    let (poor, at) = first_armable_s(20.0);
    println!("armable from {good:?} s (hAcc 1.9 m) and {poor:?} s (hAcc 20 m)");
    assert_eq!(at, Err(braver_flight::ArmRefusal::EstimatorNotConverged));
    assert!((poor.unwrap() - 8.2).abs() < 0.3, "{poor:?}");
}

/// The Pitot blocked from 5 s (implausible at 9.6 s), then the GPS out from 12 s to 27 s:
/// from 12.8 s neither is healthy and the airplane flies the blind loiter (15° of bank, the
/// trim pitch and throttle) until the GPS returns; the true airspeed and altitude in it.
#[test]
fn without_gps_and_pitot_the_blind_loiter_holds_the_trim_airspeed() {
    use braver_sim::world::sensor_models::GpsModel;
    let config = on_realistic(
        32.0,
        RealisticModel {
            gps: GpsModel {
                outage_start_s: 12.0,
                outage_duration_s: 15.0,
                ..GpsModel::default()
            },
            pitot: PitotModel {
                blockage_start_s: 5.0,
                blockage_duration_s: 100.0,
                ..PitotModel::default()
            },
            ..RealisticModel::default()
        },
    );
    let mut sim = Simulator::new(&Aircraft::default(), &config).unwrap();
    let (mut v_range, mut v_sum, mut bank_sum, mut n) = ([f64::INFINITY, 0.0f64], 0.0, 0.0, 0);
    let (mut alt_start, mut alt_end) = (f64::NAN, f64::NAN);
    fly(&mut sim, &config, |sim, s| {
        // The blind loiter's steady part: from 3 s after it began until the GPS returns.
        if (16.0..27.0).contains(&s.t_s) {
            let h = sim.core().health();
            assert!(
                !h.healthy(Source::Gps) && !h.healthy(Source::Pitot),
                "t {}",
                s.t_s
            );
            v_range = [
                v_range[0].min(s.airspeed_mps),
                v_range[1].max(s.airspeed_mps),
            ];
            bank_sum += s.euler_rad[2];
            v_sum += s.airspeed_mps;
            n += 1;
            if alt_start.is_nan() {
                alt_start = -s.pos_ned_m[2];
            }
            alt_end = -s.pos_ned_m[2];
        }
    });
    let ev = sim.events();
    let loiter = times(ev, EventKind::GpsLossLoiter, None);
    let mean_bank_deg = (bank_sum / f64::from(n)).to_degrees();
    let mean_v = v_sum / f64::from(n);
    let sink_mps = (alt_start - alt_end) / 11.0;
    println!(
        "loiter from {loiter:?}; true airspeed {:.2}..{:.2} m/s (mean {mean_v:.2}), mean bank {mean_bank_deg:.1} deg, sink {sink_mps:.2} m/s",
        v_range[0], v_range[1]
    );
    // Lost one time-out after the last fix before the outage (11.8 s).
    assert_eq!(loiter.len(), 1);
    assert!((loiter[0] - 12.8).abs() <= 0.02, "{loiter:?}");
    assert!(times(ev, EventKind::Terminated, None).is_empty());
    // At the trim pitch in a 15° bank the angle of attack is less than the trim's (the pitch
    // splits into α cos φ): it settles faster than the trim's 7 m/s, 7.56 m/s on average here
    // (7.1 to 8.0 in the turbulence), far from the stall and from a dive. (7.86 m/s when the
    // estimator's tilt walked as slowly as its heading, so the pitch flown kept more of the
    // AHRS's lean; 8.1 m/s while the attitude law's yaw row still drove the rudder.)
    assert!((mean_v - 7.56).abs() < 0.05, "{mean_v}");
    assert!(v_range[0] > 6.5 && v_range[1] < 9.5, "{v_range:?}");
    assert!((mean_bank_deg - 15.0).abs() < 2.0, "{mean_bank_deg}");
    // The trim pitch at a 15° bank: a slow sink, not a dive.
    assert!(sink_mps.abs() < 1.0, "{sink_mps}");
}

/// Flies the main job for `duration_s` at 200 Hz physics with the barometer's `fault`; the
/// events, the barometer altitudes fused, and the rms true altitude error of the last 5 s.
fn baro_fault(fault: BaroModel, duration_s: f64) -> (Vec<Event>, u64, f64) {
    let config = on_realistic(
        duration_s,
        RealisticModel {
            baro: fault,
            ..RealisticModel::default()
        },
    );
    let mut sim = Simulator::new(&Aircraft::default(), &config).unwrap();
    let (mut sq, mut n) = (0.0, 0);
    fly(&mut sim, &config, |_, s| {
        if s.t_s > duration_s - 5.0 {
            sq += (-s.pos_ned_m[2] - config.altitude_m).powi(2);
            n += 1;
        }
    });
    let fused = sim.core().nav().estimator().counters().baro_fused;
    (sim.events().to_vec(), fused, (sq / f64::from(n)).sqrt())
}

#[test]
fn a_stuck_or_silent_barometer_hands_the_altitude_to_the_gps_and_is_re_anchored_when_back() {
    // Stuck from 10 s: the read of 9.95 s repeats, the tenth time at 10.40 s.
    let (ev, fused, _) = baro_fault(
        BaroModel {
            fault: BaroFault::Stuck,
            fault_start_s: 10.0,
            ..BaroModel::default()
        },
        14.0,
    );
    let stuck = times(&ev, EventKind::BaroStuck, None);
    println!("stuck at {stuck:?}, {fused} altitudes fused");
    assert_eq!(stuck.len(), 1);
    assert!((stuck[0] - 10.4).abs() <= 0.011, "{stuck:?}");
    // 20 reads a second until the stuck ones (the first 9 of them fused as they came).
    assert!((208..=210).contains(&fused), "{fused}");
    // Silent from 10 s for 5 s: lost one time-out after the last read, healthy again 2 s after
    // the reads come back (15.0 s), its bias re-anchored on the altitude the GPS held.
    let (ev, _, alt_err) = baro_fault(
        BaroModel {
            fault: BaroFault::Lost,
            fault_start_s: 10.0,
            fault_duration_s: 5.0,
            ..BaroModel::default()
        },
        25.0,
    );
    let lost = times(&ev, EventKind::BaroLost, None);
    let healthy = times(&ev, EventKind::BaroHealthy, None);
    println!("lost at {lost:?}, healthy at {healthy:?}, rms altitude error {alt_err:.2} m");
    assert_eq!(lost.len(), 1);
    assert!((lost[0] - 10.46).abs() <= 0.011, "{lost:?}");
    assert_eq!(healthy.len(), 1);
    assert!((healthy[0] - 17.0).abs() <= 0.011, "{healthy:?}");
    // Re-anchored on the GPS-held altitude, the error is the GPS's drift over the 7 s without
    // the barometer (σ 3 m over 30 s), not the barometer's.
    assert!(alt_err < 3.0, "{alt_err}");
}

#[test]
fn a_wet_static_port_is_gated_then_implausible_and_the_gps_holds_the_altitude() {
    // +60 Pa from 10 s: the barometer says 5 m lower. Gated from the first read, implausible
    // 2 s later; flown on it, the airplane would have climbed 5 m.
    let (ev, _, alt_err) = baro_fault(
        BaroModel {
            fault: BaroFault::Offset,
            fault_start_s: 10.0,
            fault_offset_pa: 60.0,
            ..BaroModel::default()
        },
        20.0,
    );
    let implausible = times(&ev, EventKind::BaroImplausible, None);
    println!("implausible at {implausible:?}, rms altitude error {alt_err:.2} m");
    assert_eq!(implausible.len(), 1);
    assert!((implausible[0] - 12.0).abs() <= 0.2, "{implausible:?}");
    assert!(alt_err < 2.0, "{alt_err}");
}
