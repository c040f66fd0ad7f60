//! The live view, seen by a viewer speaking the Foxglove WebSocket protocol (the SDK's
//! subprotocol `foxglove.sdk.v1`, the messages of ws-protocol v1: advertise, subscribe, binary
//! message frames) over a plain tungstenite client: `braver sim --foxglove 0 --realtime --log` serves, message for message
//! and byte for byte, what its MCAP log holds from the moment the viewer subscribed; `/tf`
//! places the airplane at the simulated pose; and a viewer that never reads changes nothing in
//! the flight or the log.

use braver_dynamics::Aircraft;
use braver_flight::core::log::FlightLog;
use braver_io::live::LiveServer;
use braver_io::mcap_log::{CHANNELS, LogContents, read_log_file};
use braver_sim::link::run_linked;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Command, Stdio};

#[path = "support/viewer.rs"]
mod viewer;
use viewer::{Frame, read_until_closed, subscribe};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("braver-live-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `braver sim ARGS --foxglove 0 --realtime --log FILE` with a viewer attached; returns
/// what the viewer got and the log.
fn watch(dir: &std::path::Path, args: &[&str]) -> (Vec<Frame>, LogContents) {
    let log = dir.join("flight.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_braver"))
        .args(["sim", "--foxglove", "0", "--realtime", "--log"])
        .arg(&log)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    let port: u16 = loop {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "no server address"
        );
        if let Some(rest) = line
            .trim()
            .strip_prefix("foxglove: serving the flight on ws://")
        {
            break rest.rsplit_once(':').unwrap().1.parse().unwrap();
        }
    };
    let drain = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap());
    let (mut socket, topics) = subscribe(port);
    let frames = read_until_closed(&mut socket, &topics);
    assert!(child.wait().unwrap().success(), "{}", drain.join().unwrap());
    (frames, read_log_file(&log).unwrap())
}

fn json(b: &[u8]) -> serde_json::Value {
    serde_json::from_slice(b).unwrap()
}

#[test]
fn a_viewer_gets_the_logs_messages_from_its_subscription_on() {
    let dir = temp_dir("same");
    let (frames, log) = watch(&dir, &["--duration", "3"]);
    assert!(log.complete);
    let cycles = 300;
    for c in &CHANNELS {
        let logged: Vec<(u64, &[u8])> = log
            .messages
            .iter()
            .filter(|m| m.topic == c.topic)
            .map(|m| (m.log_time_ns, &m.data[..]))
            .collect();
        let live: Vec<(u64, &[u8])> = frames
            .iter()
            .filter(|f| f.0 == c.topic)
            .map(|f| (f.1, &f.2[..]))
            .collect();
        if logged.is_empty() {
            // A device this flight has not (the RC receiver): nothing logged, nothing served.
            assert!(live.is_empty(), "{}", c.topic);
            continue;
        }
        if c.topic == "/events" || c.topic == "/ground" {
            // The flight had no event after the viewer came, and no ground station.
            assert!(live.is_empty(), "{}", c.topic);
            continue;
        }
        let first = live
            .first()
            .unwrap_or_else(|| panic!("nothing on {}", c.topic))
            .0;
        let from = logged.iter().position(|m| m.0 == first).unwrap();
        // Every message from the first the viewer saw, in order, byte for byte.
        assert_eq!(live, logged[from..], "{}", c.topic);
        if ["/state", "/attitude", "/tf", "/controller", "/timing"].contains(&c.topic) {
            assert_eq!(logged.len(), cycles, "{}", c.topic);
            // The viewer came within the first simulated second (real time, so within the
            // first wall-clock second after the server started).
            assert!(live.len() >= 200, "{}: {} of {cycles}", c.topic, live.len());
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Roll, pitch, yaw of a body → NED quaternion (aerospace 3-2-1).
fn euler(q: &serde_json::Value) -> [f64; 3] {
    let (w, x, y, z) = (
        q["w"].as_f64().unwrap(),
        q["x"].as_f64().unwrap(),
        q["y"].as_f64().unwrap(),
        q["z"].as_f64().unwrap(),
    );
    [
        (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
        (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin(),
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
    ]
}

#[test]
fn the_transforms_place_the_airplane_at_its_simulated_pose() {
    let dir = temp_dir("tf");
    let csv = dir.join("truth.csv");
    // Without sensors the controller flies on, and the log records, the true state.
    let (frames, _) = watch(
        &dir,
        &[
            "--duration",
            "2",
            "--no-sensors",
            "--csv",
            csv.to_str().unwrap(),
        ],
    );
    let truth: BTreeMap<u64, Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            ((v[0] * 1e9).round() as u64, v)
        })
        .collect();
    let mut compared = 0;
    let mut worst = [0.0f64; 2];
    for (_, t, b) in frames.iter().filter(|f| f.0 == "/tf") {
        let v = json(b);
        let [world, body] = [&v["transforms"][0], &v["transforms"][1]];
        assert_eq!(
            (&world["parent_frame_id"], &world["child_frame_id"]),
            (&"world".into(), &"ned".into())
        );
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let r = &world["rotation"];
        let r: Vec<f64> = ["x", "y", "z", "w"]
            .map(|k| r[k].as_f64().unwrap())
            .to_vec();
        assert_eq!(r, [h, h, 0.0, 0.0]);
        assert_eq!(
            (&body["parent_frame_id"], &body["child_frame_id"]),
            (&"ned".into(), &"body".into())
        );
        let s = &truth[t];
        let p = &body["translation"];
        let pos = [
            p["x"].as_f64().unwrap(),
            p["y"].as_f64().unwrap(),
            p["z"].as_f64().unwrap(),
        ];
        let rpy = euler(&body["rotation"]);
        // CSV: t, north, east, down, yaw, pitch, roll.
        for k in 0..3 {
            worst[0] = worst[0].max((pos[k] - s[1 + k]).abs());
            worst[1] = worst[1].max((rpy[k] - s[6 - k]).abs());
        }
        compared += 1;
    }
    assert!(compared >= 120, "{compared} transforms of 200");
    // The same state, through a quaternion and back: rounding only.
    assert!(worst[0] < 1e-9, "position off by {} m", worst[0]);
    assert!(worst[1] < 1e-9, "attitude off by {} rad", worst[1]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_viewer_that_never_reads_changes_nothing() {
    let dir = temp_dir("stalled");
    let aircraft = Aircraft::default();
    let config = braver_sim::SimConfig {
        duration_s: 5.0,
        ..braver_sim::SimConfig::default()
    };
    let fly = |log: Option<&mut FlightLog>| {
        let mut log = log;
        let (result, c) = run_linked(
            &aircraft,
            &config,
            None,
            false,
            |tick| {
                if let Some(l) = log.as_deref_mut() {
                    l.record(&tick.record);
                }
            },
            || false,
        )
        .unwrap();
        assert_eq!(c.cycles, 500);
        result
    };
    let alone = fly(None);

    let plain_path = dir.join("plain.mcap");
    let mut plain = FlightLog::create(&plain_path, true).unwrap();
    assert_eq!(fly(Some(&mut plain)).samples, alone.samples);
    let plain_stats = plain.finish().unwrap();

    // A viewer that subscribes to everything and then never reads: its socket fills, the
    // server drops its oldest messages, and the writer goes on.
    let server = LiveServer::start("127.0.0.1", 0).unwrap();
    let (stalled, _) = subscribe(server.port());
    let live_path = dir.join("live.mcap");
    let mut live =
        FlightLog::open(Some(&live_path), Some(Box::new(server.publisher())), true).unwrap();
    assert_eq!(fly(Some(&mut live)).samples, alone.samples);
    let stats = live.finish().unwrap();
    server.stop();
    drop(stalled);

    assert_eq!(stats.dropped, 0);
    assert_eq!(stats.written, plain_stats.written);
    assert_eq!(stats.published, stats.written);
    // 500 cycles of state, attitude, transforms, controller, actuators, timing, estimator,
    // raw AHRS, plus the GPS, Pitot and counter records.
    assert!(stats.written > 500 * 8, "{stats:?}");
    let (a, b) = (
        read_log_file(&plain_path).unwrap(),
        read_log_file(&live_path).unwrap(),
    );
    assert_eq!(a.messages.len(), b.messages.len());
    // Message for message the same log, but for the measured compute time of each cycle.
    let timeless = |data: &[u8]| {
        let mut v = json(data);
        v.as_object_mut().unwrap().remove("compute_ns");
        v
    };
    for (x, y) in a.messages.iter().zip(&b.messages) {
        assert_eq!((&x.topic, x.log_time_ns), (&y.topic, y.log_time_ns));
        assert_eq!(timeless(&x.data), timeless(&y.data), "{}", x.topic);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_bad_or_taken_address_is_a_clear_error() {
    let sim = |addr: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_braver"))
            .args(["sim", "--duration", "1", "--foxglove", addr])
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let e = sim("127.0.0.1:99999");
    assert!(e.contains("--foxglove: must be HOST:PORT or PORT with a port within 0..=65535, got \"127.0.0.1:99999\""), "{e}");
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let e = sim(&port.to_string());
    assert!(
        e.contains(&format!("the Foxglove server on 127.0.0.1:{port}")),
        "{e}"
    );
}
