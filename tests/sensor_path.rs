//! The sensor path across crates: the simulated devices' bytes (world side) read back by the
//! onboard navigator (braver-flight) to the truth within the wire formats' resolution, and
//! garbage or corrupt frames counted and skipped.

use braver_dynamics::Airframe;
use braver_flight::Measurement;
use braver_flight::core::nav::Navigator;
use braver_sim::world::sensors::{Home, SensorBytes, SensorNoise, SensorSuite, Truth};
use nalgebra::Vector3;

fn initial() -> Measurement {
    Measurement {
        t_ns: 0,
        sources: Default::default(),
        euler_rad: Vector3::zeros(),
        omega_body_radps: Vector3::zeros(),
        altitude_m: 0.0,
        climb_rate_mps: 0.0,
        airspeed_mps: 7.0,
        rotor_speed_radps: 400.0,
        specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.8),
        pos_ned_m: Vector3::zeros(),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
    }
}

fn truth() -> Truth {
    Truth {
        time_ns: 0,
        pos_ned_m: Vector3::new(120.0, -40.0, -35.0),
        vel_ned_mps: Vector3::new(6.0, 2.0, -0.5),
        euler_rad: Vector3::new(0.3, 0.05, -0.2),
        omega_body_radps: Vector3::new(0.1, -0.02, 0.05),
        specific_force_body_mps2: Vector3::new(0.4, 0.1, -9.7),
        dynamic_pressure_pa: 28.3,
        temperature_k: 298.15,
        home_pressure_pa: 98_800.0,
        esc_current_a: 0.0,
    }
}

#[test]
fn noiseless_sensors_decode_to_the_truth() {
    let home = Home::default();
    let quiet = SensorNoise {
        gps_position_m: 0.0,
        gps_velocity_mps: 0.0,
        ahrs_angle_rad: 0.0,
        ahrs_rate_radps: 0.0,
        ahrs_accel_mps2: 0.0,
        pitot_pa: 0.0,
    };
    let mut suite = SensorSuite::new(home, quiet, 1);
    // The AHRS's own attitude: the decoding is under test, and the first Pitot update already
    // turns the estimated heading by 2.3 mrad towards this truth's air velocity.
    let raw_attitude = braver_flight::core::estimator::EstimatorConfig {
        fly_estimated_attitude: false,
        ..Default::default()
    };
    let mut nav = Navigator::new(
        home,
        *suite.pitot(),
        &initial(),
        Airframe::default().propulsion,
        1.1549,
        raw_attitude,
    );
    let mut bytes = SensorBytes::default();
    suite.sample(&truth(), &mut bytes);
    nav.feed_gps(0, &bytes.gps[..bytes.gps_len]);
    nav.feed_ahrs(0, &bytes.ahrs[..bytes.ahrs_len]);
    let rho = 1.1549;
    assert!(nav.feed_pitot(0, &bytes.pitot.unwrap(), rho * 287.052_87 * 298.15));
    let m = nav.measurement();
    let t = truth();
    // Within the wire formats' resolution: 1 mm, 1 mm/s, 0.011°, 0.018°/s, 0.1 mg, 1 count.
    // The estimator starts on the fix carried forward over the receiver latency it assumes
    // (0.15 s at 0.5 m/s of climb).
    let latency_s = nav.estimator().config().gps_latency_s;
    assert!((m.altitude_m - (35.0 + 0.5 * latency_s)).abs() < 2e-3);
    assert!((m.climb_rate_mps - 0.5).abs() < 2e-3);
    assert!((m.euler_rad - t.euler_rad).amax() < 1e-4);
    assert!((m.omega_body_radps - t.omega_body_radps).amax() < 2e-4);
    assert!((m.specific_force_body_mps2 - t.specific_force_body_mps2).amax() < 2e-3);
    assert!((m.airspeed_mps - (2.0 * 28.3 / rho).sqrt()).abs() < 0.1);
    assert_eq!(nav.counters().gps_fixes, 1);
}

#[test]
fn garbage_and_corrupt_frames_are_counted_and_skipped() {
    let home = Home::default();
    let mut suite = SensorSuite::new(home, SensorNoise::default(), 2);
    let mut nav = Navigator::new(
        home,
        *suite.pitot(),
        &initial(),
        Airframe::default().propulsion,
        1.1549,
        Default::default(),
    );
    let mut bytes = SensorBytes::default();
    suite.sample(&truth(), &mut bytes);
    let good = &bytes.ahrs[..bytes.ahrs_len];
    let mut corrupt = good.to_vec();
    corrupt[10] ^= 0x40; // breaks the checksum
    let mut stream = vec![0x13, b's', 0x00, 0xFF];
    stream.extend_from_slice(&corrupt);
    stream.extend_from_slice(good);
    nav.feed_ahrs(0, &stream);
    assert_eq!(nav.counters().ahrs_samples, 1);
    let (_, ahrs) = nav.parser_counters();
    assert_eq!(ahrs.checksum_errors, 1);
    assert!(ahrs.discarded_bytes >= 4);
    // A Pitot read with the fault status is rejected and counted, the airspeed kept.
    let before = nav.measurement().airspeed_mps;
    assert!(!nav.feed_pitot(0, &[0xC0, 0, 0, 0], 97_000.0));
    assert_eq!(nav.counters().pitot_rejected, 1);
    assert_eq!(nav.measurement().airspeed_mps, before);
}
