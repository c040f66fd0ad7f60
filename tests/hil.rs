//! Hardware in the loop, two processes: the world (this test's process) flies the 6-DOF model
//! at real-time pace and `braver fly` runs as a child on pseudo-terminals. Behaviour only:
//! transitions, counts and bytes, never wall-clock durations.

use braver_dynamics::Aircraft;
use braver_flight::host::config::FlyConfig;
use braver_io::mcap_log::read_log_file;
use braver_sim::hil::{Fault, FaultKind, HilConfig, HilReport, Stop, default_world, run};
use braver_sim::replay::{ReplaySetup, replay};

fn hil(name: &str, duration_s: f64, faults: Vec<Fault>, stop: Stop) -> HilReport {
    let config = HilConfig {
        world: default_world(duration_s),
        faults,
        braver_exe: env!("CARGO_BIN_EXE_braver").into(),
        fly_args: vec![],
        work_dir: std::env::temp_dir()
            .join(format!("braver-hil-test-{name}-{}", std::process::id())),
        stop,
        mavlink: None,
        foxglove: None,
        airframe_path: None,
        rc: None,
    };
    run(&Aircraft::default(), &config).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn at(r: &HilReport, kind: &str, source: Option<&str>) -> Vec<f64> {
    r.transitions
        .iter()
        .filter(|t| t.kind == kind && t.source.as_deref() == source)
        .map(|t| t.t_s)
        .collect()
}

/// Transitions, on the world's clock (the child's start-up after the world's start, measured on
/// the shared CLOCK_MONOTONIC, is added), are checked to ±0.3 s of when the world's bytes make
/// them due.
const SLACK_S: f64 = 0.3;

fn near(times: &[f64], expected_s: f64, what: &str) {
    assert_eq!(times.len(), 1, "{what}: {times:?}");
    assert!(
        (times[0] - expected_s).abs() <= SLACK_S,
        "{what} at {} s, expected {expected_s} ± {SLACK_S} s",
        times[0]
    );
}

#[test]
fn fly_recovers_from_the_upset_holds_cruise_leaves_safe_outputs_and_replays_bit_for_bit() {
    let r = hil("cruise", 20.0, vec![], Stop::Term);
    // Armed once every sensor was healthy, and nothing else happened.
    // (Missed periods are the loop's timing, accounted for below, not a failsafe transition.)
    let kinds: Vec<_> = r
        .transitions
        .iter()
        .map(|t| t.kind.as_str())
        .filter(|k| *k != "missed_periods")
        .collect();
    assert_eq!(
        kinds,
        [
            "source_healthy",
            "source_healthy",
            "source_healthy",
            "armed"
        ],
        "{:?}",
        r.transitions
    );
    assert_threads(&r);
    let cycles = r.cycles;
    assert_eq!(r.fly["report"]["cycles"].as_u64(), Some(cycles));
    assert!(r.lateness_p99_us.is_finite());
    // Every period of the loop's time is accounted for: it ran a cycle, or it was skipped and
    // counted (a loaded machine may make the loop miss some; none may go unreported).
    let missed = r.fly["report"]["missed_periods"].as_u64().unwrap();
    let loop_s = r.fly["report"]["rate_hz"].as_f64().unwrap().recip() * (cycles - 1) as f64;
    // (The first cycle serves the first deadline, one period after the loop's start.)
    let periods = (loop_s * 100.0).round() as u64;
    assert_eq!(cycles + missed, periods, "{cycles} cycles, {missed} missed");
    // 100 Hz for the 20 s less the child's start-up.
    assert!(
        (1900..=2001).contains(&(cycles + missed)),
        "{cycles} cycles"
    );
    assert_eq!(r.fly["armed"], true);
    // Over the last 5 s. The world's sensors are the simulator's (the same seed streams), so
    // seed 1's Pitot scale and offset error is the one `braver sim` flies: the airspeed hold
    // error measured 0.41 m/s here (0.49 m/s over the main job's last 5 s in `sim`). Altitude
    // and bank measured 0.45 m, 0.65° (and 1.20 m, 1.03° in another run: the phase between the
    // two processes varies from run to run).
    assert!(
        r.hold_rms_altitude_error_m < 1.5,
        "{}",
        r.hold_rms_altitude_error_m
    );
    assert!(r.hold_rms_bank_deg < 2.0, "{}", r.hold_rms_bank_deg);
    assert!(
        r.hold_rms_airspeed_error_mps < 0.6,
        "{}",
        r.hold_rms_airspeed_error_mps
    );
    // SIGTERM: the last bytes on the actuator port are the safe outputs (to the Maestro's
    // quarter microsecond).
    for (got, safe) in r.last_pulses_us.iter().zip(&r.safe_pulses_us) {
        assert!(
            (got - safe).abs() <= 0.25,
            "{:?} vs {:?}",
            r.last_pulses_us,
            r.safe_pulses_us
        );
    }
    // The child's log, replayed through the same flight core with its configuration, gives
    // every command it sent, bit for bit.
    let config = FlyConfig::from_file(&r.log_path.with_file_name("hil-fly.toml")).unwrap();
    let contents = read_log_file(&r.log_path).unwrap();
    assert!(contents.complete);
    // Every cycle's timing is logged with its wake-up lateness.
    let timing: Vec<serde_json::Value> = contents
        .messages
        .iter()
        .filter(|m| m.topic == "/timing")
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect();
    assert_eq!(timing.len() as u64, cycles);
    assert!(
        timing
            .iter()
            .all(|t| t["lateness_ns"].is_u64() && t["compute_ns"].is_u64())
    );
    let report = replay(
        &Aircraft::default(),
        &contents,
        &ReplaySetup::fly(&config, braver_flight::Home::default()).unwrap(),
    )
    .unwrap();
    assert_eq!(report.cycles.len() as u64, cycles);
    assert_eq!(
        report.first_difference_t_ns, None,
        "{:?}",
        report.max_abs_difference
    );
}

#[test]
fn each_fault_engages_and_releases_its_failsafe_at_the_right_time() {
    let f = |kind, start_s, duration_s| Fault {
        kind,
        start_s,
        duration_s,
    };
    let r = hil(
        "faults",
        17.5,
        vec![
            f(FaultKind::Gps, 3.0, 2.0),
            f(FaultKind::Pitot, 7.0, 2.0),
            f(FaultKind::Garbage, 10.5, 1.5),
            f(FaultKind::Ahrs, 13.0, 1.5),
            f(FaultKind::Close, 15.0, 1.0),
        ],
        Stop::Term,
    );
    // Lost one time-out after the last good sample before the fault (GPS 1 s after the 2.8 s
    // fix; Pitot 0.5 s after the 6.9 s read; AHRS 0.2 s after the 12.99 s packet), healthy
    // 0.3 s (the release time) after the samples return.
    near(&at(&r, "source_lost", Some("gps"))[..1], 3.8, "GPS lost");
    near(
        &at(&r, "source_healthy", Some("gps"))[1..2],
        5.3,
        "GPS healthy",
    );
    near(&at(&r, "source_lost", Some("pitot")), 7.4, "Pitot lost");
    near(
        &at(&r, "source_healthy", Some("pitot"))[1..],
        9.3,
        "Pitot healthy",
    );
    // Garbage on the GPS port is no GPS: lost 1 s after the 10.4 s fix.
    near(
        &at(&r, "source_lost", Some("gps"))[1..2],
        11.4,
        "GPS lost to garbage",
    );
    near(
        &at(&r, "source_healthy", Some("gps"))[2..3],
        12.3,
        "GPS healthy after garbage",
    );
    near(&at(&r, "source_lost", Some("ahrs")), 13.2, "AHRS lost");
    near(
        &at(&r, "source_healthy", Some("ahrs"))[1..],
        14.8,
        "AHRS healthy",
    );
    // The GPS port disappears at 15 s: dropped at once, the GPS lost 1 s after its last fix,
    // the port reopened in the background within a 0.2 s retry of its return at 16 s, the GPS
    // healthy 0.3 s after the fixes resume.
    near(&at(&r, "port_lost", Some("gps")), 15.0, "GPS port lost");
    near(
        &at(&r, "source_lost", Some("gps"))[2..],
        15.8,
        "GPS lost with its port",
    );
    near(
        &at(&r, "port_reopened", Some("gps")),
        16.1,
        "GPS port reopened",
    );
    near(
        &at(&r, "source_healthy", Some("gps"))[3..],
        16.4,
        "GPS healthy after the reopen",
    );
    // No terminate: never were all three lost.
    assert!(at(&r, "terminated", None).is_empty());
    assert_eq!(r.fly["armed"], true);
}

#[test]
fn after_sigkill_the_log_reads_back_to_within_its_last_chunk_interval() {
    let r = hil("kill", 6.0, vec![], Stop::Kill);
    let contents = read_log_file(&r.log_path).unwrap();
    let last_s = contents
        .messages
        .iter()
        .map(|m| m.log_time_ns)
        .max()
        .unwrap() as f64
        / 1e9;
    // Chunks close at least twice a second: at most 0.5 s of the 6 s, less the child's
    // start-up (until its first command reached the world, within a control period), is lost,
    // and the 0.1 s the writer thread (at the normal scheduler) may wait for a CPU under load.
    let startup_s = r.first_command_s.expect("the child commanded the outputs");
    assert!(
        last_s >= 6.0 - startup_s - 0.5 - 0.1,
        "the log ends at {last_s} s of the child's {} s",
        6.0 - startup_s
    );
    assert!(contents.messages.iter().any(|m| m.topic == "/actuators"));
    // The output watchdog saw the pipe close and wrote the safe outputs.
    assert_safe(&r);
}

/// Only the control thread runs at the loop's SCHED_FIFO priority (80 by default): the I/O
/// threads below it, every other thread at the normal scheduler, whatever started it.
fn assert_threads(r: &HilReport) {
    let threads = r.fly["threads"].as_array().expect("the child's threads");
    let named = |name: &str| threads.iter().filter(|t| t["name"] == name).count();
    assert_eq!(named("braver-control"), 1, "{threads:?}");
    for io in ["braver-gps", "braver-ahrs", "braver-pitot", "braver-output"] {
        assert_eq!(named(io), 1, "{io}: {threads:?}");
    }
    let rt = r.fly["rt_warnings"]
        .as_array()
        .is_some_and(|w| w.is_empty());
    for t in threads {
        let (name, policy, prio) = (
            t["name"].as_str().unwrap(),
            t["policy"].as_str().unwrap(),
            t["priority"].as_i64().unwrap(),
        );
        match name {
            "braver-control" if rt => assert_eq!((policy, prio), ("fifo", 80), "{t}"),
            "braver-gps" | "braver-ahrs" | "braver-pitot" | "braver-output" if rt => {
                assert_eq!((policy, prio), ("fifo", 70), "{t}")
            }
            "braver-control" => {}
            _ => assert_eq!(policy, "other", "{t}"),
        }
    }
}

fn assert_safe(r: &HilReport) {
    assert!(r.safe_after_stop_ms.is_some(), "{:?}", r.last_pulses_us);
    for (got, safe) in r.last_pulses_us.iter().zip(&r.safe_pulses_us) {
        assert!(
            (got - safe).abs() <= 0.25,
            "{:?} vs {:?}",
            r.last_pulses_us,
            r.safe_pulses_us
        );
    }
}

#[test]
fn a_stopped_loop_leaves_the_safe_outputs_by_its_watchdog() {
    // SIGSTOP: the process lives but sends nothing; the watchdog's time-out (0.1 s) passes.
    let r = hil("freeze", 4.0, vec![], Stop::Freeze);
    assert_safe(&r);
    // The motor was running before: the safe outputs are a change the watchdog made.
    assert!(r.commands_received > 100, "{}", r.commands_received);
}

#[path = "support/viewer.rs"]
mod viewer;

/// `braver fly` with a `[foxglove]` table serves its log live: a viewer that subscribes gets,
/// from then on, every message of the child's MCAP log byte for byte.
#[test]
fn fly_serves_its_log_live_to_a_foxglove_viewer() {
    use braver_flight::host::link_config::FoxgloveConfig;
    use std::net::{TcpListener, TcpStream};
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let config = HilConfig {
        world: default_world(8.0),
        faults: vec![],
        braver_exe: env!("CARGO_BIN_EXE_braver").into(),
        fly_args: vec![],
        work_dir: std::env::temp_dir().join(format!("braver-hil-test-live-{}", std::process::id())),
        stop: Stop::Term,
        mavlink: None,
        foxglove: Some(FoxgloveConfig {
            address: format!("127.0.0.1:{port}"),
        }),
        airframe_path: None,
        rc: None,
    };
    let world = std::thread::spawn(move || run(&Aircraft::default(), &config).unwrap());
    // The child listens once it has started.
    let mut tries = 0;
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        tries += 1;
        assert!(tries < 500, "the child never listened on {port}");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let (mut socket, topics) = viewer::subscribe(port);
    let frames = viewer::read_until_closed(&mut socket, &topics);
    let r = world.join().unwrap();
    // The live view's threads (started before the loop) run at the normal scheduler.
    assert_threads(&r);
    let log = read_log_file(&r.log_path).unwrap();
    for topic in [
        "/state",
        "/tf",
        "/controller",
        "/actuators",
        "/timing",
        "/raw/ahrs",
    ] {
        let logged: Vec<(u64, &[u8])> = log
            .messages
            .iter()
            .filter(|m| m.topic == topic)
            .map(|m| (m.log_time_ns, &m.data[..]))
            .collect();
        let live: Vec<(u64, &[u8])> = frames
            .iter()
            .filter(|f| f.0 == topic)
            .map(|f| (f.1, &f.2[..]))
            .collect();
        let first = live
            .first()
            .unwrap_or_else(|| panic!("nothing on {topic}"))
            .0;
        let from = logged.iter().position(|m| m.0 == first).unwrap();
        assert_eq!(live, logged[from..], "{topic}");
        // The viewer subscribed before the loop's first second was over.
        assert!(from <= 100, "{topic}: the first {from} cycles missed");
        if topic != "/raw/ahrs" {
            // One per cycle (the AHRS bytes come when the port has them).
            assert_eq!(logged.len() as u64, r.cycles, "{topic}");
        }
    }
}

/// Children of `pid` whose command line contains `word`, with their state letter.
fn children(pid: u32, word: &str) -> Vec<(u32, char)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(child) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else {
            continue;
        };
        // After the command's closing parenthesis: state, then the parent's pid.
        let Some(rest) = stat.rsplit_once(") ").map(|r| r.1.to_string()) else {
            continue;
        };
        let mut fields = rest.split(' ');
        let state = fields.next().and_then(|s| s.chars().next()).unwrap_or('?');
        let ppid: u32 = fields.next().and_then(|p| p.parse().ok()).unwrap_or(0);
        let cmdline = std::fs::read(e.path().join("cmdline")).unwrap_or_default();
        if ppid == pid && String::from_utf8_lossy(&cmdline).contains(word) {
            out.push((child, state));
        }
    }
    out
}

fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| s.rsplit_once(") ").map(|r| r.1.starts_with('Z')))
        .is_some_and(|zombie| !zombie)
}

/// The child is tied to the world's lifetime: SIGKILL of `braver hil` ends its `braver fly`
/// (SIGTERM on the parent's death, so it still writes the safe outputs), and with it the
/// output watchdog.
#[test]
fn killing_the_world_ends_its_fly_child_and_the_watchdog() {
    let dir = std::env::temp_dir().join(format!("braver-hil-test-orphan-{}", std::process::id()));
    let mut world = std::process::Command::new(env!("CARGO_BIN_EXE_braver"))
        .args(["hil", "--duration", "60", "--work-dir"])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut fly = Vec::new();
    for _ in 0..300 {
        fly = children(world.id(), "fly");
        if !fly.is_empty() && !children(fly[0].0, "fly-watchdog").is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert_eq!(fly.len(), 1, "no fly child started");
    let fly_pid = fly[0].0;
    let watchdog = children(fly_pid, "fly-watchdog");
    assert_eq!(watchdog.len(), 1, "no watchdog started");
    let watchdog_pid = watchdog[0].0;
    world.kill().unwrap();
    world.wait().unwrap();
    // Liveness, not timing: both end (a bound of 20 s only keeps a failure from hanging).
    for _ in 0..400 {
        if !alive(fly_pid) && !alive(watchdog_pid) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    assert!(!alive(fly_pid), "braver fly outlived its world");
    assert!(!alive(watchdog_pid), "the watchdog outlived braver fly");
    std::fs::remove_dir_all(&dir).ok();
}
