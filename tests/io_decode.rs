//! `braver decode` end to end: a captured dump in, one JSON line per message and the counters
//! out; bad input gives a clear error and a non-zero exit, never a panic.

use std::process::Command;

use braver_io::chr6dm::{Chr6dmConfig, Chr6dmMessage, SensorData};
use braver_io::ubx::{UbxMessage, write_frame};

fn dump(name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("braver-decode-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn decode(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_braver"))
        .arg("decode")
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// `braver decode --json` of a dump: its lines, each parsed.
fn json_lines(path: &std::path::Path) -> Vec<serde_json::Value> {
    let (ok, stdout, stderr) = decode(&[path.to_str().unwrap(), "--json"]);
    assert!(ok, "{stderr}");
    stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn gps_dump_to_json_lines_and_counters() {
    let mut bytes =
        b"\x00\x13$GPGGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,48.0,M,,*5B\r\n"
            .to_vec();
    let mut pvt = [0u8; 92];
    pvt[28..32].copy_from_slice(&473_456_789i32.to_le_bytes());
    let mut frame = [0u8; 100];
    write_frame(1, 7, &pvt, &mut frame).unwrap();
    bytes.extend_from_slice(&frame);
    let mut bad = UbxMessage::AckAck { class: 6, id: 1 }.to_bytes();
    bad[7] ^= 1;
    bytes.extend_from_slice(&bad);
    let path = dump("gps.bin", &bytes);
    let lines = json_lines(&path);
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0]["protocol"], "nmea");
    assert_eq!(lines[0]["message"], "GGA");
    assert_eq!(lines[0]["num_sv"], 8);
    assert_eq!(lines[1]["message"], "NAV-PVT");
    assert!((lines[1]["lat_deg"].as_f64().unwrap() - 47.3456789).abs() < 1e-12);
    let c = &lines[2]["counters"];
    assert_eq!(lines[2]["protocol"], "gps");
    assert_eq!(c["messages"], 2);
    assert_eq!(c["checksum_errors"], 1);
    assert_eq!(
        c["frame_bytes"].as_u64().unwrap() + c["discarded_bytes"].as_u64().unwrap(),
        bytes.len() as u64
    );
    // The same dump as text: one line per message, then a summary.
    let (ok, text, _) = decode(&[path.to_str().unwrap()]);
    assert!(ok);
    assert!(text.lines().next().unwrap().contains("GGA"));
    assert!(text.lines().last().unwrap().contains("1 checksum errors"));
}

#[test]
fn chr6dm_dump_is_detected_and_scaled() {
    let cfg = Chr6dmConfig::default();
    let mut raw = [0i16; 15];
    raw[14] = 9362;
    let bytes: Vec<u8> = (0..5)
        .flat_map(|_| Chr6dmMessage::SensorData(SensorData::from_raw(0x000E, raw, &cfg)).to_bytes())
        .collect();
    let path = dump("ahrs.bin", &bytes);
    let lines = json_lines(&path);
    assert_eq!(lines.len(), 6);
    assert_eq!(lines[0]["message"], "SENSOR_DATA");
    assert!((lines[0]["accel_z_mps2"].as_f64().unwrap() - 9.806).abs() < 0.01);
    assert_eq!(lines[5]["protocol"], "chr6dm");
    // The other accelerometer scale, chosen on the command line.
    let (ok, stdout, _) = decode(&[
        path.to_str().unwrap(),
        "--json",
        "--protocol",
        "chr6dm",
        "--accel-scale-mg",
        "0.15387",
    ]);
    assert!(ok);
    let first: serde_json::Value = serde_json::from_str(stdout.lines().next().unwrap()).unwrap();
    assert!((first["accel_z_mps2"].as_f64().unwrap() - 9362.0 * 0.15387e-3 * 9.80665).abs() < 1e-9);
}

#[test]
fn missing_file_and_bad_arguments_are_clear_errors() {
    let (ok, _, stderr) = decode(&["/nonexistent/dump.bin"]);
    assert!(!ok);
    assert!(stderr.contains("/nonexistent/dump.bin"), "{stderr}");
    assert!(!stderr.contains("panicked"));
    let path = dump("empty.bin", b"");
    let (ok, _, stderr) = decode(&[path.to_str().unwrap(), "--accel-scale-mg", "-1"]);
    assert!(!ok);
    assert!(stderr.contains("accel-scale-mg"), "{stderr}");
    let (ok, stdout, _) = decode(&[path.to_str().unwrap(), "--protocol", "nmea"]);
    assert!(ok);
    assert!(stdout.contains("0 bytes as nmea: 0 messages"));
    // An RC receiver's port at another rate than its protocol's: refused before it is opened.
    let (ok, _, stderr) = decode(&["/dev/null", "--protocol", "sbus", "--baud", "115200"]);
    assert!(!ok);
    assert!(
        stderr.contains("--baud must be 100000 for --protocol sbus, got 115200"),
        "{stderr}"
    );
}

#[test]
fn an_sbus_capture_is_detected_and_its_frames_printed() {
    use braver_io::sbus::SbusFrame;
    let mut frame = SbusFrame::default();
    frame.channels[2] = 172;
    frame.frame_lost = true;
    let bytes: Vec<u8> = (0..20).flat_map(|_| frame.to_bytes()).collect();
    let lines = json_lines(&dump("sbus.bin", &bytes));
    assert_eq!(lines.len(), 21);
    assert_eq!(lines[0]["protocol"], "sbus");
    assert_eq!(lines[0]["message"], "FRAME");
    assert_eq!(lines[0]["channels"][2], 172);
    assert_eq!(lines[0]["frame_lost"], true);
    assert_eq!(lines[20]["protocol"], "sbus");
    assert_eq!(lines[20]["counters"]["messages"], 20);
}
