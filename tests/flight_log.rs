//! A simulated flight logged to MCAP is complete, and replays bit for bit: the raw sensor
//! bytes read back from the file, fed through a fresh flight core, give exactly the estimate
//! and the commands that were logged.

use braver_dynamics::Aircraft;
use braver_flight::Gains;
use braver_flight::core::log::FlightLog;
use braver_io::mcap_log::read_log_file;
use braver_sim::replay::{ReplaySetup, replay};
use braver_sim::{SimConfig, run_observed};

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
    let result = run_observed(&aircraft, &config, |tick| log.record(&tick.record)).unwrap();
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
        "/estimator",
    ] {
        assert_eq!(count(topic), cycles, "{topic}");
    }
    assert_eq!(count("/gps/fix"), 25);
    assert_eq!(count("/raw/airspeed"), 50);

    // Replay: the logged raw bytes through a fresh flight core give, cycle by cycle, exactly
    // the estimate that was logged.
    let report = replay(
        &aircraft,
        &contents,
        &ReplaySetup::sim(Gains::default(), config.airspeed_mps),
    )
    .unwrap();
    let states: Vec<_> = contents
        .messages
        .iter()
        .filter(|m| m.topic == "/state")
        .map(|m| (m.log_time_ns, json(&m.data)))
        .collect();
    assert_eq!(states.len(), report.cycles.len());
    for ((t, logged), cycle) in states.iter().zip(&report.cycles) {
        assert_eq!(*t, cycle.t_ns);
        let m = &cycle.estimate;
        let e = f64s(&logged["roll_pitch_yaw_rad"]);
        assert_eq!(
            e,
            vec![m.euler_rad[2], m.euler_rad[1], m.euler_rad[0]],
            "t {t}"
        );
        assert_eq!(
            f64s(&logged["body_rates_radps"]),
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
    }
    assert_eq!(report.first_difference_t_ns, None);
    assert!(result.events.is_empty(), "{:?}", result.events);
}

#[test]
fn replay_through_the_same_controller_reproduces_every_command() {
    let path = std::env::temp_dir().join(format!("braver-replay-{}.mcap", std::process::id()));
    let aircraft = Aircraft::default();
    let config = SimConfig {
        duration_s: 6.0,
        ..SimConfig::default()
    };
    let mut log = FlightLog::create(&path, true).unwrap();
    let result = run_observed(&aircraft, &config, |tick| log.record(&tick.record)).unwrap();
    log.finish().unwrap();
    let contents = read_log_file(&path).unwrap();
    std::fs::remove_file(&path).ok();

    let same = replay(
        &aircraft,
        &contents,
        &ReplaySetup::sim(Gains::default(), config.airspeed_mps),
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
        &ReplaySetup::sim(stiffer, config.airspeed_mps),
    )
    .unwrap();
    assert_eq!(changed.first_difference_t_ns, Some(0));
    assert!(changed.max_abs_difference[0] > 1e-3);
}

/// A card that fills after 64 KiB: every write past it fails, as a full file system's does.
struct FillsUp(std::io::Cursor<Vec<u8>>);

impl std::io::Write for FillsUp {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.0.get_ref().len() + buf.len() > 64 * 1024 {
            return Err(std::io::ErrorKind::StorageFull.into());
        }
        self.0.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl std::io::Seek for FillsUp {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

/// A log writer that fails (the card is full) is an event, and the flight goes on: every cycle
/// runs and commands the outputs, the records are dropped and counted.
#[test]
fn a_failing_log_writer_is_an_event_and_the_flight_goes_on() {
    use braver_flight::core::health::EventKind;
    let log =
        braver_flight::core::log::FlightLog::with_writer(FillsUp(Default::default())).unwrap();
    let (mut onboard, writes) =
        braver_sim::world::scripted::scripted_onboard(300, Some(log), Some(1.0));
    // The writer finds out at its first chunk's close (at most half a second of wall time).
    for k in 0..300u64 {
        onboard.step(k * 10_000_000, 0, false, 0);
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let failed: Vec<_> = onboard
        .events()
        .filter(|e| e.kind == EventKind::LogFailed)
        .collect();
    assert_eq!(
        failed.len(),
        1,
        "{:?}",
        onboard.events().collect::<Vec<_>>()
    );
    assert_eq!(onboard.cycles(), 300);
    assert_eq!(writes.load(std::sync::atomic::Ordering::Relaxed), 300);
    assert!(onboard.core().armed());
    assert!(onboard.finish_log().unwrap().is_err());
}
