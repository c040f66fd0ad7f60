//! The safety pilot in the loop: the hardware-in-the-loop world sends a scripted pilot's
//! receiver frames (S.BUS, CRSF) to the `braver fly` child on a pseudo-terminal of their own.
//! A takeover in the middle of the upset, the mode switch through manual, fbwa and auto, and an
//! RC loss with its failsafe. Behaviour only: events, counts, the logged commands against the
//! logged frames, never wall-clock durations.

use braver_dynamics::Aircraft;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::core::health::flags;
use braver_flight::core::rc::{RcConfig, RcLink, RcMode, manual_controls};
use braver_flight::host::config::FlyConfig;
use braver_flight::host::link_config::MavlinkConfig;
use braver_io::mcap_log::{LogContents, read_log_file};
use braver_io::rc::RcProtocol;
use braver_link::protocol::Inbound;
use braver_sim::hil::{HilConfig, HilReport, Stop, default_world, run};
use braver_sim::pilot::rc::{RcScript, Segment, Signal, Sticks};
use braver_sim::replay::{ReplaySetup, replay};

fn hil(name: &str, duration_s: f64, script: RcScript) -> HilReport {
    hil_linked(name, duration_s, script, None)
}

fn hil_linked(
    name: &str,
    duration_s: f64,
    script: RcScript,
    mavlink: Option<MavlinkConfig>,
) -> HilReport {
    let config = HilConfig {
        world: default_world(duration_s),
        faults: vec![],
        braver_exe: env!("CARGO_BIN_EXE_braver").into(),
        fly_args: vec![],
        work_dir: std::env::temp_dir()
            .join(format!("braver-hil-rc-test-{name}-{}", std::process::id())),
        stop: Stop::Term,
        mavlink,
        foxglove: None,
        airframe_path: None,
        rc: Some(script),
    };
    run(&Aircraft::default(), &config).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn seg(start_s: f64, mode: RcMode, sticks: Sticks, signal: Signal) -> Segment {
    Segment {
        start_s,
        mode,
        sticks,
        signal,
    }
}

/// Right roll and a little down elevator, held.
const UPSET: Sticks = Sticks::Held {
    roll: 0.8,
    pitch: -0.1,
    yaw: 0.0,
    throttle: 0.45,
};

const CENTRED: Sticks = Sticks::Held {
    roll: 0.0,
    pitch: 0.0,
    yaw: 0.0,
    throttle: 0.45,
};

/// The custom modes of the HEARTBEATs that arrive on `gcs` until `done` (each checked by its
/// CRC by the link's own decoder), a repeat of the last left out.
fn heartbeat_modes(gcs: &std::net::UdpSocket, done: &std::sync::atomic::AtomicBool) -> Vec<u32> {
    let mut modes = Vec::new();
    let mut buf = vec![0u8; 65_536];
    let mut got = Vec::new();
    while !done.load(std::sync::atomic::Ordering::Relaxed) {
        let Ok(n) = gcs.recv(&mut buf) else { continue };
        got.clear();
        braver_link::link::decode(&buf[..n], true, &mut got);
        for m in &got {
            if let Inbound::Mav(msg) = &m.body {
                if let Some(custom_mode) = braver_link::telemetry::heartbeat_custom_mode(msg) {
                    if modes.last() != Some(&custom_mode) {
                        modes.push(custom_mode);
                    }
                }
            }
        }
    }
    modes
}

/// The child's log, and its replay through the same flight core with its configuration: every
/// command again, bit for bit (the receiver's bytes are logged and replayed).
fn log_replays_bit_for_bit(r: &HilReport) -> (LogContents, FlyConfig) {
    let config = FlyConfig::from_file(&r.log_path.with_file_name("hil-fly.toml")).unwrap();
    let contents = read_log_file(&r.log_path).unwrap();
    assert!(contents.complete);
    assert!(contents.messages.iter().any(|m| m.topic == "/raw/rc"));
    let report = replay(
        &Aircraft::default(),
        &contents,
        &ReplaySetup::fly(&config, braver_flight::Home::default()).unwrap(),
    )
    .unwrap();
    assert_eq!(report.cycles.len() as u64, r.cycles);
    assert_eq!(
        report.first_difference_t_ns, None,
        "{:?}",
        report.max_abs_difference
    );
    (contents, config)
}

/// Per logged cycle (by time): the receiver's bytes, the commands, the failsafe flags.
struct Cycle {
    t_ns: u64,
    rc: Vec<u8>,
    commands: [f64; 4],
    failsafe: u8,
    armed: bool,
    bank_deg: f64,
}

fn cycles(contents: &LogContents) -> Vec<Cycle> {
    let mut out: Vec<(u64, Cycle)> = Vec::new();
    fn at(out: &mut Vec<(u64, Cycle)>, t: u64) -> usize {
        if out.last().is_none_or(|(lt, _)| *lt != t) {
            out.push((
                t,
                Cycle {
                    t_ns: t,
                    rc: Vec::new(),
                    commands: [f64::NAN; 4],
                    failsafe: 0,
                    armed: false,
                    bank_deg: f64::NAN,
                },
            ));
        }
        out.len() - 1
    }
    for m in &contents.messages {
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        let t = v["t_ns"].as_u64().unwrap_or(m.log_time_ns);
        match m.topic.as_str() {
            "/raw/rc" => {
                let raw: braver_io::mcap_log::RawMessage = serde_json::from_slice(&m.data).unwrap();
                let i = at(&mut out, m.log_time_ns);
                out[i].1.rc.extend(raw.data);
            }
            "/actuators" => {
                let i = at(&mut out, t);
                out[i].1.commands = ["aileron_rad", "elevator_rad", "rudder_rad", "throttle"]
                    .map(|k| v[k].as_f64().unwrap_or(f64::NAN));
            }
            "/state" => {
                let i = at(&mut out, t);
                out[i].1.bank_deg = v["roll_pitch_yaw_rad"][0]
                    .as_f64()
                    .unwrap_or(f64::NAN)
                    .to_degrees();
            }
            "/controller" => {
                let i = at(&mut out, t);
                out[i].1.failsafe = v["failsafe"].as_u64().unwrap_or(0) as u8;
                out[i].1.armed = v["armed"].as_bool().unwrap_or(false);
            }
            _ => {}
        }
    }
    out.into_iter()
        .map(|(_, c)| c)
        .filter(|c| c.commands[0].is_finite())
        .collect()
}

fn rc_modes(r: &HilReport) -> Vec<(f64, u8)> {
    r.transitions
        .iter()
        .filter(|t| t.kind == "rc_mode_changed")
        .map(|t| (t.t_s, t.value.unwrap_or(f64::NAN) as u8))
        .collect()
}

#[test]
fn a_takeover_in_the_upset_the_mode_switch_and_a_bumpless_return_over_sbus() {
    // The world starts in the main job's upset (30° bank, +10° pitch). The pilot switches to
    // manual at 1.2 s of world time, before the controller has finished the recovery, and
    // levels the wings himself; then fbwa with centred sticks; then auto.
    let rc = RcConfig {
        protocol: RcProtocol::Sbus,
        release_s: 0.1,
        ..RcConfig::default()
    };
    let script = RcScript {
        config: rc,
        segments: vec![
            seg(0.0, RcMode::Auto, CENTRED, Signal::Frames),
            // The pilot rolls it into a steep right bank, nose down...
            seg(1.5, RcMode::Manual, UPSET, Signal::Frames),
            // ...gives it to the controller, which starts the recovery...
            seg(2.5, RcMode::Auto, CENTRED, Signal::Frames),
            // ...and takes it back in the middle of it, levelling the wings himself.
            seg(
                2.65,
                RcMode::Manual,
                Sticks::Level { throttle: 0.45 },
                Signal::Frames,
            ),
            seg(5.5, RcMode::Fbwa, CENTRED, Signal::Frames),
            seg(7.5, RcMode::Auto, CENTRED, Signal::Frames),
        ],
    };
    // A ground station listens to the child's link: the heartbeats' modes, as sent.
    let gcs = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    gcs.set_read_timeout(Some(std::time::Duration::from_millis(100)))
        .unwrap();
    let url = format!("udpout:{}", gcs.local_addr().unwrap());
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let listening = {
        let done = done.clone();
        std::thread::spawn(move || heartbeat_modes(&gcs, &done))
    };
    let mavlink = MavlinkConfig {
        url,
        ..MavlinkConfig::default()
    };
    let r = hil_linked("takeover", 10.0, script, Some(mavlink));
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    let heard = listening.join().unwrap();
    // The switch's modes as the child saw them.
    let modes = rc_modes(&r);
    let numbers: Vec<u8> = modes.iter().map(|m| m.1).collect();
    assert_eq!(numbers, [2, 0, 2, 0, 1, 2], "{:?}", r.transitions);
    // And as the ground station saw them, by ArduPlane's numbers: CRUISE (7, the automatic
    // mode), MANUAL (0), CRUISE, MANUAL, FBWA (5), CRUISE, each change in a heartbeat sent at
    // once (the 150 ms of auto in the upset is shorter than the 1 s heartbeat period).
    assert_eq!(heard, [7, 0, 7, 0, 5, 7], "heartbeats' custom modes");
    let (contents, config) = log_replays_bit_for_bit(&r);
    // In manual every command is the sticks of the cycle's newest frame, in that cycle.
    let rc_config = config.rc.unwrap();
    let aircraft = Aircraft::default();
    let t = trim(
        &aircraft,
        &TrimRequest::level(config.control.trim_airspeed_mps),
    )
    .unwrap();
    let travel = aircraft.surface_travel_rad();
    let nose_up = aircraft.surface_moment_per_rad(100.0).y.signum();
    let mut link = RcLink::new(rc_config, false);
    let log = cycles(&contents);
    let (mut manual_cycles, mut matched) = (0, 0);
    let mut steps_at_switch = Vec::new();
    let mut last_mode = None;
    let mut prev = [f64::NAN; 4];
    let mut manual_idx = Vec::new();
    for (k, c) in log.iter().enumerate() {
        link.update(c.t_ns, &c.rc);
        let mode = link.mode();
        if mode == Some(RcMode::Manual) && c.armed {
            manual_idx.push(k);
        }
        if mode == Some(RcMode::Manual) && !c.rc.is_empty() && c.armed {
            manual_cycles += 1;
            let want = manual_controls(link.sticks(), &t.controls, &travel, nose_up);
            let got = c.commands;
            if [
                want.aileron_rad,
                want.elevator_rad,
                want.rudder_rad,
                want.throttle,
            ] == got
            {
                matched += 1;
            }
            assert_eq!(c.failsafe & flags::RC_OVERRIDE, flags::RC_OVERRIDE);
        }
        if last_mode.is_some() && mode != last_mode {
            let step = (0..3)
                .map(|i| (c.commands[i] - prev[i]).abs())
                .fold(0.0f64, f64::max);
            steps_at_switch.push((k, mode, step));
        }
        last_mode = mode;
        prev = c.commands;
    }
    // The takeover happened in the upset, after the controller had flown it for a while: the
    // measured bank (the AHRS's, in the log) at the first manual cycle.
    // The takeover (the second change to manual) happened in the upset, after the controller
    // had flown it for a while: the measured bank (the AHRS's, in the log).
    let changes: Vec<(usize, Option<RcMode>)> =
        steps_at_switch.iter().map(|(k, m, _)| (*k, *m)).collect();
    let handover = changes[1].0;
    let takeover = changes[2].0;
    assert_eq!(changes[2].1, Some(RcMode::Manual));
    let bank_at_handover = log[handover].bank_deg;
    let bank_at_takeover = log[takeover].bank_deg;
    eprintln!(
        "auto from cycle {handover} (bank {bank_at_handover:.1} deg), manual again from cycle {takeover} (bank {bank_at_takeover:.1} deg)"
    );
    // 15 cycles at real-time pace; fewer if the child falls behind the world.
    assert!(takeover >= handover + 5, "auto flew the upset first");
    assert!(bank_at_handover > 30.0, "the upset: {bank_at_handover} deg");
    // Still in it: the fade of the hand-over gives the controller its full authority only
    // after `transition_s` (0.5 s), and the bank goes on growing meanwhile.
    assert!(
        bank_at_takeover > 30.0,
        "still in it: {bank_at_takeover} deg"
    );
    // The pilot levelled the wings: within 5° over the last second of manual.
    let late = &manual_idx[manual_idx.len().saturating_sub(100)..];
    let worst = late
        .iter()
        .map(|k| log[*k].bank_deg.abs())
        .fold(0.0f64, f64::max);
    eprintln!("largest bank over the last second of manual: {worst:.2} deg");
    assert!(worst < 5.0, "{worst} deg");
    // Frames come every 14 ms, cycles every 10 ms: about 5 of 7 manual cycles have a frame
    // (about 280 at real-time pace over the two manual stretches; fewer if the child lags).
    assert!(manual_cycles > 100, "{manual_cycles}");
    assert_eq!(
        matched, manual_cycles,
        "manual commands equal to the sticks"
    );
    // Leaving manual (to fbwa) and fbwa to auto: each surface step is a fiftieth of the fade's
    // offset plus a cycle's own change, never the jump.
    eprintln!("surface steps at the switches: {steps_at_switch:?}");
    // Every change into a controller-flown mode (manual to auto in the upset, manual to fbwa,
    // fbwa to auto) steps the surfaces by a fiftieth of the fade's offset plus the controller's
    // own change in a cycle, which in the 45° upset is the larger part (measured 0.013 rad
    // there, 0.001 and 0.004 rad in level flight); the switches into manual step by 0.3 to
    // 0.4 rad, the pilot's sticks.
    for (k, mode, step) in &steps_at_switch {
        if *mode != Some(RcMode::Manual) {
            assert!(*step < 0.03, "cycle {k}, {mode:?}: {step} rad");
        }
    }
}

#[test]
fn rc_loss_over_crsf_flies_its_failsafe_and_the_link_comes_back() {
    // CRSF at 50 Hz; the pilot in manual; the receiver goes silent at 3 s, then sends frames
    // after an uplink link quality of 0 (its failsafe) from 4.5 s, and good frames from 6 s.
    let rc = RcConfig {
        protocol: RcProtocol::Crsf,
        release_s: 0.1,
        ..RcConfig::default()
    };
    let level = Sticks::Level { throttle: 0.45 };
    let script = RcScript {
        config: rc,
        segments: vec![
            seg(0.0, RcMode::Manual, level, Signal::Frames),
            seg(3.0, RcMode::Manual, level, Signal::Silent),
            seg(4.5, RcMode::Manual, level, Signal::Failsafe),
            seg(6.0, RcMode::Manual, level, Signal::Frames),
        ],
    };
    let r = hil("loss", 8.0, script);
    let kinds: Vec<&str> = r
        .transitions
        .iter()
        .filter(|t| t.kind.starts_with("rc_"))
        .map(|t| t.kind.as_str())
        .collect();
    // The first frames' switch position, the loss, the release (no mode change: the switch
    // stayed at manual, and a lost link selects none).
    assert_eq!(
        kinds,
        ["rc_regained", "rc_mode_changed", "rc_lost", "rc_regained"],
        "{:?}",
        r.transitions
    );
    let (contents, _) = log_replays_bit_for_bit(&r);
    let log = cycles(&contents);
    let lost: Vec<usize> = log
        .iter()
        .enumerate()
        .filter(|(_, c)| c.failsafe & flags::RC_LOST != 0)
        .map(|(k, _)| k)
        .collect();
    // One unbroken stretch, from the first cycle more than `timeout_s` (0.5 s) after the last
    // frame before the silence, to the first cycle `release_s` (0.1 s) after the first good
    // frame after the failsafe frames, on the child's own clock (the world's pace under load
    // changes how many cycles that is, not where the stretch starts and ends).
    let first = lost.iter().copied().find(|k| *k > 100).unwrap();
    let stretch: Vec<usize> = lost.iter().copied().filter(|k| *k >= first).collect();
    let last = *stretch.last().unwrap();
    assert_eq!(stretch.len(), last - first + 1, "unbroken");
    eprintln!("RC lost for {} cycles", stretch.len());
    let mut parser = braver_io::rc::RcParser::new(RcProtocol::Crsf);
    let frames: Vec<(u64, bool)> = log
        .iter()
        .filter_map(|c| parser.feed_latest(&c.rc).map(|f| (c.t_ns, f.failsafe)))
        .collect();
    let s = |t: u64| t as f64 / 1e9;
    let last_before = frames.iter().rfind(|f| f.0 < log[first].t_ns).unwrap().0;
    assert!(s(log[first].t_ns - last_before) > 0.5, "lost too early");
    assert!(s(log[first - 1].t_ns - last_before) <= 0.5, "lost too late");
    let good_after = frames
        .iter()
        .find(|f| f.0 > log[first].t_ns && !f.1)
        .unwrap()
        .0;
    let healthy = log[last + 1].t_ns;
    assert!(s(healthy - good_after) >= 0.1 && s(log[last].t_ns - good_after) < 0.1);
    // Between them, the failsafe frames (LQ 0) kept it lost.
    let failsafe_frames = frames.iter().filter(|f| f.1).count();
    assert!(failsafe_frames > 50, "{failsafe_frames}");
    for k in &stretch {
        assert_eq!(log[*k].failsafe & flags::RC_OVERRIDE, 0, "cycle {k}");
    }
    // The failsafe flew return: the controller's altitude (cruise's 50 m), not the sticks.
    let controller_alt: Vec<f64> = contents
        .messages
        .iter()
        .filter(|m| m.topic == "/controller")
        .map(|m| serde_json::from_slice::<serde_json::Value>(&m.data).unwrap())
        .filter(|v| v["failsafe"].as_u64().unwrap_or(0) as u8 & flags::RC_LOST != 0)
        .map(|v| v["altitude_cmd_m"].as_f64().unwrap_or(f64::NAN))
        .collect();
    assert!(
        controller_alt.iter().all(|a| *a == 50.0),
        "{controller_alt:?}"
    );
}
