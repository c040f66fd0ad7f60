//! A simulated flight logged to MCAP is complete, and replays bit for bit: the raw sensor
//! bytes read back from the file, fed through a fresh navigator with the logged commands,
//! give exactly the estimate that was logged.

use braver::flight::Measurement;
use braver::flight_log::FlightLog;
use braver::nav::Navigator;
use braver::sensors::Home;
use braver::sim::{SimConfig, run_observed, static_pressure_pa};
use braver_dynamics::Aircraft;
use braver_io::airspeed::Ms4525;
use braver_io::mcap_log::{base64_decode, read_log_file};
use std::collections::BTreeMap;

fn json(data: &[u8]) -> serde_json::Value {
    serde_json::from_slice(data).expect("every logged message is JSON")
}

fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn logged_flight_is_complete_and_replays_bit_for_bit() {
    let path = std::env::temp_dir().join(format!("braver-flight-{}.mcap", std::process::id()));
    let aircraft = Aircraft::default();
    let config = SimConfig {
        duration_s: 5.0,
        ..SimConfig::default()
    };
    let mut log = FlightLog::create(&path, true).unwrap();
    let result = run_observed(&aircraft, &config, |tick| log.record(tick)).unwrap();
    let stats = log.finish().unwrap();
    assert_eq!(stats.dropped, 0);

    let contents = read_log_file(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert!(contents.complete);
    assert_eq!(contents.messages.len() as u64, stats.written);
    let count = |topic: &str| {
        contents
            .messages
            .iter()
            .filter(|m| m.topic == topic)
            .count()
    };
    let cycles = result.samples.len();
    for topic in [
        "/state",
        "/attitude",
        "/controller",
        "/actuators",
        "/timing",
        "/raw/ahrs",
    ] {
        assert_eq!(count(topic), cycles, "{topic}");
    }
    assert_eq!(count("/gps/fix"), 25);
    assert_eq!(count("/raw/airspeed"), 50);

    // Replay: per cycle, raw bytes in, compare with the logged estimate, propagate with the
    // logged throttle.
    let mut raw: BTreeMap<(u64, String), Vec<u8>> = BTreeMap::new();
    let mut states = Vec::new();
    let mut throttles = BTreeMap::new();
    for m in &contents.messages {
        let v = json(&m.data);
        match m.topic.as_str() {
            "/raw/gps" | "/raw/ahrs" | "/raw/airspeed" => raw
                .entry((m.log_time_ns, m.topic.clone()))
                .or_default()
                .extend(base64_decode(v["data"].as_str().unwrap()).unwrap()),
            "/state" => states.push((m.log_time_ns, v)),
            "/actuators" => {
                throttles.insert(m.log_time_ns, v["throttle"].as_f64().unwrap());
            }
            _ => {}
        }
    }
    let prop = &aircraft.airframe().propulsion;
    let blank = Measurement {
        euler_rad: Default::default(),
        omega_body_radps: Default::default(),
        altitude_m: 0.0,
        climb_rate_mps: 0.0,
        airspeed_mps: 0.0,
        rotor_speed_radps: 0.0,
        specific_force_body_mps2: Default::default(),
        pos_ned_m: Default::default(),
        vel_ned_mps: Default::default(),
    };
    let mut nav = Navigator::new(
        Home::default(),
        Ms4525::default(),
        &blank,
        prop.max_rotor_speed_radps,
        prop.motor_time_constant_s,
    );
    let p_static = static_pressure_pa(aircraft.atmosphere().density_kgpm3(0.0));
    for (t, logged) in &states {
        if let Some(b) = raw.get(&(*t, "/raw/gps".to_string())) {
            nav.feed_gps(b);
        }
        if let Some(b) = raw.get(&(*t, "/raw/ahrs".to_string())) {
            nav.feed_ahrs(b);
        }
        if let Some(b) = raw.get(&(*t, "/raw/airspeed".to_string())) {
            nav.feed_pitot(b, p_static).unwrap();
        }
        let m = nav.measurement();
        let e = f64s(&logged["euler_rad"]);
        assert_eq!(
            e,
            vec![m.euler_rad[2], m.euler_rad[1], m.euler_rad[0]],
            "t {t}"
        );
        assert_eq!(
            f64s(&logged["body_rates_rps"]),
            m.omega_body_radps.iter().copied().collect::<Vec<_>>()
        );
        assert_eq!(
            f64s(&logged["position_ned_m"]),
            m.pos_ned_m.iter().copied().collect::<Vec<_>>()
        );
        assert_eq!(
            f64s(&logged["velocity_ned_mps"]),
            m.vel_ned_mps.iter().copied().collect::<Vec<_>>()
        );
        assert_eq!(logged["airspeed_mps"].as_f64().unwrap(), m.airspeed_mps);
        nav.propagate(0.01, throttles[t]);
    }
    assert_eq!(nav.counters().gps_fixes, 25);
}

#[test]
fn replay_through_the_same_controller_reproduces_every_command() {
    use braver::flight::Gains;
    use braver::replay::replay;
    let path = std::env::temp_dir().join(format!("braver-replay-{}.mcap", std::process::id()));
    let aircraft = Aircraft::default();
    let config = SimConfig {
        duration_s: 6.0,
        ..SimConfig::default()
    };
    let mut log = FlightLog::create(&path, true).unwrap();
    let result = run_observed(&aircraft, &config, |tick| log.record(tick)).unwrap();
    log.finish().unwrap();
    let contents = read_log_file(&path).unwrap();
    std::fs::remove_file(&path).ok();

    let same = replay(
        &aircraft,
        &contents,
        Gains::default(),
        config.airspeed_mps,
        Home::default(),
    )
    .unwrap();
    assert_eq!(same.cycles.len(), result.samples.len());
    assert_eq!(
        same.first_difference_t_ns, None,
        "{:?}",
        same.max_abs_difference
    );
    assert_eq!(same.max_abs_difference, [0.0; 4]);

    // A stiffer roll loop commands different ailerons from the first cycle of the upset.
    let mut stiffer = Gains::default();
    stiffer.attitude.ks1.z *= 2.0;
    let changed = replay(
        &aircraft,
        &contents,
        stiffer,
        config.airspeed_mps,
        Home::default(),
    )
    .unwrap();
    assert_eq!(changed.first_difference_t_ns, Some(0));
    assert!(changed.max_abs_difference[0] > 1e-3);
}
