//! The MCAP logger: every record and schema written, drops counted, and a file cut at a random
//! byte read up to its last complete chunk.

use std::time::Duration;

use braver_io::Counters;
use braver_io::mcap_log::{
    self, ActuatorCommands, Attitude, ControllerOutput, CounterRecord, GpsFix, LogConfig,
    LogRecord, Logger, LoopTiming, RawBytes, SensorId, VehicleState,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn records(n: u64) -> Vec<LogRecord> {
    let mut out = Vec::new();
    for i in 0..n {
        let t = 1_000_000_000 + i * 10_000_000;
        let f = i as f64;
        out.push(match i % 8 {
            0 => LogRecord::Gps(GpsFix {
                t_ns: t,
                lat_deg: 47.0 + f * 1e-6,
                lon_deg: 8.5,
                height_m: 500.0 + f,
                h_acc_m: 2.0,
                v_acc_m: 3.0,
                fix_type: 3,
            }),
            1 => LogRecord::Attitude(Attitude::from_euler(t, [f, 2.0, -100.0], 0.1, 0.05, 1.0)),
            2 => LogRecord::State(VehicleState {
                t_ns: t,
                position_ned_m: [f, 0.0, -100.0],
                velocity_ned_mps: [18.0, 0.5, 0.0],
                roll_pitch_yaw_rad: [0.1, 0.05, 1.0],
                body_rates_radps: [0.0, 0.01, 0.0],
                airspeed_mps: 18.2,
            }),
            3 => LogRecord::Controller(ControllerOutput {
                t_ns: t,
                mode: 2,
                roll_cmd_rad: 0.2,
                pitch_cmd_rad: 0.05,
                heading_cmd_rad: 1.1,
                airspeed_cmd_mps: 18.0,
                altitude_cmd_m: 100.0,
                armed: true,
                failsafe: 0,
            }),
            4 => LogRecord::Actuators(ActuatorCommands {
                t_ns: t,
                aileron_rad: 0.01,
                elevator_rad: -0.02,
                rudder_rad: 0.0,
                throttle: 0.6,
            }),
            5 => LogRecord::Timing(LoopTiming {
                t_ns: t,
                cycle: i,
                period_ns: 10_000_000,
                compute_ns: 120_000,
                lateness_ns: 40_000,
                overrun: false,
                missed_periods: 0,
            }),
            6 => LogRecord::Counters(CounterRecord::new(
                t,
                SensorId::Gps,
                &Counters {
                    messages: i,
                    checksum_errors: 1,
                    ..Counters::default()
                },
            )),
            _ => LogRecord::Raw(RawBytes::new(
                t,
                SensorId::Ahrs,
                &[b's', b'n', b'p', i as u8, 0, 0xFF],
            )),
        });
    }
    out
}

fn write_log(
    path: &std::path::Path,
    recs: &[LogRecord],
    interval_ms: u64,
    pause_every: usize,
) -> mcap_log::LogStats {
    let config = LogConfig {
        queue_capacity: 4096,
        chunk_interval: Duration::from_millis(interval_ms),
        chunk_max_messages: 0,
        compress: true,
        log_time_origin_unix_ns: None,
    };
    let mut logger = Logger::create(path, config).unwrap();
    for (i, r) in recs.iter().enumerate() {
        assert!(logger.log(*r));
        if pause_every > 0 && i % pause_every == pause_every - 1 {
            // Let the writer close chunks on its timer, as in flight.
            std::thread::sleep(Duration::from_millis(interval_ms + 5));
        }
    }
    logger.finish().unwrap()
}

#[test]
fn every_record_and_schema_is_read_back() {
    let dir = std::env::temp_dir().join(format!("braver-io-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("all.mcap");
    let recs = records(80);
    let stats = write_log(&path, &recs, 20, 0);
    assert_eq!(stats.written, 80);
    assert_eq!(stats.dropped, 0);
    let log = mcap_log::read_log_file(&path).unwrap();
    assert!(log.complete, "{:?}", log.stopped_by);
    assert_eq!(log.messages.len(), recs.len());
    for (m, r) in log.messages.iter().zip(&recs) {
        assert_eq!(m.topic, r.topic());
        assert_eq!(m.log_time_ns, r.t_ns());
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        assert_eq!(v, r.to_json());
    }
    let schemas: std::collections::BTreeSet<&str> =
        log.messages.iter().map(|m| m.schema.as_str()).collect();
    for name in [
        "foxglove.LocationFix",
        "foxglove.PoseInFrame",
        "braver.VehicleState",
        "braver.ControllerOutput",
        "braver.ActuatorCommands",
        "braver.LoopTiming",
        "braver.ErrorCounters",
        "braver.RawBytes",
    ] {
        assert!(schemas.contains(name), "{name} missing");
    }
    // The raw bytes come back bit for bit.
    let raw = log
        .messages
        .iter()
        .find(|m| m.topic == "/raw/ahrs")
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&raw.data).unwrap();
    assert_eq!(
        mcap_log::base64_decode(v["data"].as_str().unwrap()).unwrap(),
        vec![b's', b'n', b'p', 7, 0, 0xFF]
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn full_queue_counts_drops_without_waiting() {
    let dir = std::env::temp_dir().join(format!("braver-io-drop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = LogConfig {
        queue_capacity: 4,
        chunk_interval: Duration::from_millis(100),
        chunk_max_messages: 0,
        compress: false,
        log_time_origin_unix_ns: None,
    };
    let mut logger = Logger::create(dir.join("drop.mcap"), config).unwrap();
    let rec = records(1)[0];
    let start = std::time::Instant::now();
    let mut accepted = 0u64;
    for _ in 0..10_000 {
        accepted += logger.log(rec) as u64;
    }
    assert!(
        start.elapsed() < Duration::from_millis(500),
        "log() must not wait"
    );
    let dropped = logger.dropped();
    assert_eq!(accepted + dropped, 10_000);
    assert!(dropped > 0);
    let stats = logger.finish().unwrap();
    assert_eq!(stats.written, accepted);
    assert_eq!(stats.dropped, dropped);
    let log = mcap_log::read_log_file(dir.join("drop.mcap")).unwrap();
    assert_eq!(log.messages.len() as u64, accepted);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_config_and_bad_file_are_errors() {
    let err = Logger::with_writer(
        std::io::Cursor::new(Vec::new()),
        LogConfig {
            chunk_interval: Duration::from_secs(2),
            ..LogConfig::default()
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("chunk_interval"));
    assert!(mcap_log::read_log(b"not an mcap file").is_err());
    assert!(mcap_log::read_log(&[]).is_err());
}

#[test]
fn chunks_close_after_max_messages() {
    let buf;
    {
        let config = LogConfig {
            chunk_max_messages: 10,
            ..LogConfig::default()
        };
        let path = std::env::temp_dir().join(format!("braver-io-max-{}.mcap", std::process::id()));
        let mut logger = Logger::create(&path, config).unwrap();
        for r in records(95) {
            assert!(logger.log(r));
        }
        let stats = logger.finish().unwrap();
        assert_eq!(stats.chunks_closed, 10);
        buf = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).ok();
    }
    let summary = mcap::Summary::read(&buf).unwrap().unwrap();
    assert_eq!(summary.chunk_indexes.len(), 10);
    for c in &summary.chunk_indexes[..9] {
        assert_eq!(summary.stream_chunk(&buf, c).unwrap().count(), 10);
    }
}

#[test]
fn damaged_records_stop_the_read_without_panicking() {
    // Found by the fuzzer: a record claiming u64::MAX bytes made the mcap crate overflow.
    let mut file = b"\x89MCAP0\r\n".to_vec();
    file.extend_from_slice(&[0x2a, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff]);
    let log = mcap_log::read_log(&file).unwrap();
    assert!(log.messages.is_empty());
    assert!(!log.complete);
    assert!(log.stopped_by.unwrap().contains("cut short"));
    // A valid log followed by garbage keeps its messages.
    let dir = std::env::temp_dir().join(format!("braver-io-dmg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ok.mcap");
    write_log(&path, &records(16), 10, 0);
    let mut bytes = std::fs::read(&path).unwrap();
    let n = mcap_log::read_log(&bytes).unwrap().messages.len();
    assert_eq!(n, 16);
    bytes.truncate(bytes.len() - 8);
    bytes.extend_from_slice(&[0x05, 0x10, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3]);
    let log = mcap_log::read_log(&bytes).unwrap();
    assert_eq!(log.messages.len(), 16);
    assert!(!log.complete);
    // Two logs concatenated: the first is read whole, and the second is reported, not ignored.
    let one = std::fs::read(&path).unwrap();
    let two = [&one[..], &one[..]].concat();
    let log = mcap_log::read_log(&two).unwrap();
    assert_eq!(log.messages.len(), 16);
    assert!(!log.complete);
    assert_eq!(
        log.stopped_by.as_deref(),
        Some(
            format!(
                "bytes follow the log's end at byte {}, starting with the MCAP magic of another \
                 log: one file holds one log (are two logs concatenated?)",
                one.len()
            )
            .as_str()
        )
    );
    // One stray byte after the end is reported too.
    let mut stray = one.clone();
    stray.push(b'\n');
    let mut reader = mcap_log::LogReader::new(&stray[..]).unwrap();
    assert_eq!(reader.by_ref().count(), 16);
    let end = reader.end().unwrap();
    assert!(matches!(
        end.stopped_by,
        Some(mcap_log::ReadStop::TrailingData { offset, another_log: false }) if offset == one.len() as u64
    ));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn our_reader_agrees_with_the_mcap_crate() {
    let dir = std::env::temp_dir().join(format!("braver-io-agree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("agree.mcap");
    write_log(&path, &records(64), 10, 8);
    let bytes = std::fs::read(&path).unwrap();
    let ours = mcap_log::read_log(&bytes).unwrap();
    let theirs: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert!(ours.complete);
    assert_eq!(ours.messages.len(), theirs.len());
    for (a, b) in ours.messages.iter().zip(&theirs) {
        assert_eq!(a.topic, b.channel.topic);
        assert_eq!(a.schema, b.channel.schema.as_ref().unwrap().name);
        assert_eq!(a.log_time_ns, b.log_time);
        assert_eq!(a.data, b.data.as_ref());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_wall_clock_origin_stamps_the_file_and_our_reader_takes_it_off() {
    const ORIGIN_NS: u64 = 1_766_000_000_123_456_789;
    let recs = records(40);
    let path = std::env::temp_dir().join(format!("braver-io-origin-{}.mcap", std::process::id()));
    let mut logger = Logger::create(
        &path,
        LogConfig {
            chunk_max_messages: 8,
            log_time_origin_unix_ns: Some(ORIGIN_NS),
            ..LogConfig::default()
        },
    )
    .unwrap();
    for r in &recs {
        assert!(logger.log(*r));
    }
    logger.finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let ours = mcap_log::read_log(&bytes).unwrap();
    assert!(ours.complete);
    assert_eq!(ours.log_time_origin_unix_ns, Some(ORIGIN_NS));
    let theirs: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(ours.messages.len(), recs.len());
    assert_eq!(theirs.len(), recs.len());
    for ((a, b), r) in ours.messages.iter().zip(&theirs).zip(&recs) {
        assert_eq!(a.log_time_ns, r.t_ns(), "ours: the flight time");
        assert_eq!(b.log_time, ORIGIN_NS + r.t_ns(), "the file: the wall clock");
        assert_eq!(b.publish_time, b.log_time);
    }
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.metadata_indexes.len(), 1);
    let meta = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(meta.name, mcap_log::TIME_METADATA);
    assert_eq!(
        meta.metadata[mcap_log::TIME_ORIGIN_KEY],
        ORIGIN_NS.to_string()
    );
    // The streaming reader knows the origin before the first message.
    let mut reader = mcap_log::LogReader::new(&bytes[..]).unwrap();
    assert!(reader.next_message().is_some());
    assert_eq!(reader.log_time_origin_unix_ns(), Some(ORIGIN_NS));
}

#[test]
fn base64_round_trip() {
    for n in 0..20 {
        let v: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
        assert_eq!(mcap_log::base64_decode(&mcap_log::base64(&v)).unwrap(), v);
    }
    assert_eq!(mcap_log::base64(b"snp"), "c25w");
    assert_eq!(mcap_log::base64(b"sn"), "c24=");
    // Padding optional on input; anything outside the alphabet refused.
    assert_eq!(mcap_log::base64_decode("c24").unwrap(), b"sn");
    assert_eq!(mcap_log::base64_decode("c2*w"), None);
}

/// Number of messages in the chunks that end at or before `cut`, from the full file's index.
fn messages_in_complete_chunks(full: &[u8], cut: usize) -> usize {
    let summary = mcap::Summary::read(full).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .filter(|c| (c.chunk_start_offset + c.chunk_length) as usize <= cut)
        .map(|c| summary.stream_chunk(full, c).unwrap().count())
        .sum()
}

proptest! {
    #![proptest_config(Config { cases: 64, rng_seed: RngSeed::Fixed(42), failure_persistence: None, ..Config::default() })]

    #[test]
    fn truncated_log_reads_to_last_complete_chunk(cut_frac in 0.0f64..1.0) {
        use std::sync::OnceLock;
        static FULL: OnceLock<(Vec<u8>, Vec<LogRecord>)> = OnceLock::new();
        let (full, recs) = FULL.get_or_init(|| {
            let dir = std::env::temp_dir().join(format!("braver-io-cut-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let path = dir.join("cut.mcap");
            let recs = records(120);
            let stats = write_log(&path, &recs, 10, 15);
            assert!(stats.chunks_closed >= 4, "{stats:?}");
            let bytes = std::fs::read(&path).unwrap();
            std::fs::remove_dir_all(&dir).ok();
            (bytes, recs)
        });
        let _ = &recs;
        let cut = ((full.len() as f64) * cut_frac) as usize;
        let cut = cut.max(8);
        let log = mcap_log::read_log(&full[..cut]).unwrap();
        prop_assert!(!log.complete);
        let expected = messages_in_complete_chunks(full, cut);
        prop_assert_eq!(log.messages.len(), expected);
        for (m, r) in log.messages.iter().zip(recs.iter()) {
            prop_assert_eq!(m.topic.as_str(), r.topic());
            prop_assert_eq!(m.log_time_ns, r.t_ns());
        }
    }

    #[test]
    fn damaged_log_never_invents_messages(flips in proptest::collection::vec((any::<usize>(), 1u8..=255), 1..6), compress in any::<bool>()) {
        use std::sync::OnceLock;
        static LOGS: OnceLock<[(Vec<u8>, Vec<mcap_log::LoggedMessage>); 2]> = OnceLock::new();
        let logs = LOGS.get_or_init(|| {
            let mk = |compress: bool| {
                let path = std::env::temp_dir().join(format!("braver-io-flip-{}-{compress}.mcap", std::process::id()));
                let config = LogConfig { chunk_max_messages: 8, compress, ..LogConfig::default() };
                let mut logger = Logger::create(&path, config).unwrap();
                for r in records(64) {
                    logger.log(r);
                }
                logger.finish().unwrap();
                let bytes = std::fs::read(&path).unwrap();
                std::fs::remove_file(&path).ok();
                let msgs = mcap_log::read_log(&bytes).unwrap().messages;
                (bytes, msgs)
            };
            [mk(false), mk(true)]
        });
        let (full, msgs) = &logs[compress as usize];
        prop_assert_eq!(msgs.len(), 64);
        let mut bytes = full.clone();
        for (at, mask) in &flips {
            let i = 8 + at % (bytes.len() - 8);
            bytes[i] ^= mask;
        }
        let got = mcap_log::read_log(&bytes).unwrap().messages;
        let mut it = msgs.iter();
        prop_assert!(got.iter().all(|g| it.any(|m| m == g)), "a message that was not written");
    }
}

/// A process killed mid-flight (SIGKILL, no destructor runs) leaves a file that still reads:
/// every message that had reached the file before the kill is there after it, in order, and
/// the log says it is incomplete. The test runs itself as the child: with
/// `BRAVER_IO_CRASH_CHILD` set it logs until it is killed. Nothing here depends on how fast
/// either process runs (a loaded machine only makes the child log fewer messages): the parent
/// kills the child once the file holds at least three closed chunks.
#[test]
fn killed_process_leaves_a_readable_log() {
    const CHUNK_MESSAGES: usize = 16;
    if let Ok(path) = std::env::var("BRAVER_IO_CRASH_CHILD") {
        let config = LogConfig {
            chunk_max_messages: CHUNK_MESSAGES,
            ..LogConfig::default()
        };
        let mut logger = Logger::create(&path, config).unwrap();
        let template = records(8);
        let mut stamp = 0u64;
        for i in 0.. {
            let mut r = template[i % 8];
            match &mut r {
                LogRecord::Timing(x) => x.t_ns = stamp,
                LogRecord::State(x) => x.t_ns = stamp,
                _ => continue,
            }
            // A record the queue refused (the writer behind) is not in the file: count only
            // those accepted, so that the stamps in the file run without gaps.
            if logger.log(r) {
                stamp += 1;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        unreachable!();
    }
    let dir = std::env::temp_dir().join(format!("braver-io-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("killed.mcap");
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "killed_process_leaves_a_readable_log",
            "--nocapture",
        ])
        .env("BRAVER_IO_CRASH_CHILD", &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Poll the file as another reader would, until three chunks' worth of messages are in it.
    // (The deadline only stops a broken child from hanging the test.)
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    let seen = loop {
        if let Ok(log) = mcap_log::read_log_file(&path)
            && log.messages.len() >= 3 * CHUNK_MESSAGES
        {
            break log.messages;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the child never logged"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    child.kill().unwrap(); // SIGKILL: no flush, no footer
    child.wait().unwrap();
    let log = mcap_log::read_log_file(&path).unwrap();
    assert!(!log.complete);
    assert!(log.messages.len() >= seen.len(), "messages were lost");
    assert_eq!(&log.messages[..seen.len()], &seen[..]);
    // The stamps are the child's message counter: in order, none skipped.
    let stamps: Vec<u64> = log.messages.iter().map(|m| m.log_time_ns).collect();
    assert!(stamps.windows(2).all(|w| w[1] == w[0] + 1), "{stamps:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn streaming_a_multi_chunk_log_visits_every_message() {
    let path = std::env::temp_dir().join(format!("braver-io-stream-{}.mcap", std::process::id()));
    let recs = records(240);
    let config = LogConfig {
        chunk_max_messages: 16,
        ..LogConfig::default()
    };
    let mut logger = Logger::create(&path, config).unwrap();
    for r in &recs {
        assert!(logger.log(*r));
    }
    let stats = logger.finish().unwrap();
    // 15 by count; the 500 ms timer may close more on a machine that stalls the writer.
    assert!(stats.chunks_closed >= 15, "{stats:?}");
    let bytes = std::fs::read(&path).unwrap();

    // Every message, in order, as the mcap crate reads them.
    let mut reader = mcap_log::LogReader::open(&path).unwrap();
    let streamed: Vec<_> = reader.by_ref().collect();
    let end = reader.end().unwrap();
    assert!(end.complete && end.stopped_by.is_none(), "{end:?}");
    assert_eq!((end.messages, end.chunks), (240, stats.chunks_closed));
    let theirs: Vec<_> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(streamed.len(), theirs.len());
    for ((ours, theirs), r) in streamed.iter().zip(&theirs).zip(&recs) {
        assert_eq!(ours.topic, theirs.channel.topic);
        assert_eq!(ours.topic, r.topic());
        assert_eq!(ours.schema, theirs.channel.schema.as_ref().unwrap().name);
        assert_eq!(ours.log_time_ns, r.t_ns());
        assert_eq!(ours.data, theirs.data.as_ref());
    }

    // Cut in the middle: the stream stops after the last complete chunk, as read_log does.
    let cut = &bytes[..bytes.len() / 2];
    let mut reader = mcap_log::LogReader::new(cut).unwrap();
    let part: Vec<_> = reader.by_ref().collect();
    let end = reader.end().unwrap();
    assert!(!end.complete);
    assert!(
        matches!(end.stopped_by, Some(mcap_log::ReadStop::CutShort { .. })),
        "{end:?}"
    );
    assert_eq!(part.len(), messages_in_complete_chunks(&bytes, cut.len()));
    assert!(end.chunks >= 5, "{end:?}");
    assert_eq!(part, streamed[..part.len()]);
    assert_eq!(mcap_log::read_log(cut).unwrap().messages, part);

    // The visitor's own error stops the read there.
    let mut seen = 0;
    let stopped = mcap_log::LogReader::open(&path).unwrap().visit(|_| {
        seen += 1;
        if seen == 20 { Err("enough") } else { Ok(()) }
    });
    assert_eq!((stopped.unwrap_err(), seen), ("enough", 20));
    std::fs::remove_file(&path).ok();
}
