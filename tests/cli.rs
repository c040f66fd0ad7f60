//! The `braver` binary as a user runs it: the main job, sim → log → replay, and the errors a
//! user sees for bad input.

use std::process::Command;

fn braver(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_braver"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn the_main_job_needs_no_flags() {
    let (ok, out, err) = braver(&[]);
    assert!(ok, "{err}");
    assert!(
        out.contains("Braver simulation: cruise hold on the 6-DOF model"),
        "{out}"
    );
    assert!(out.contains("parser errors: GPS 0, AHRS 0"), "{out}");
    assert!(out.contains("last 5 s: rms altitude error"), "{out}");
}

#[test]
fn a_logged_flight_replays_identically() {
    let dir = std::env::temp_dir();
    let log = dir.join(format!("braver-cli-{}.mcap", std::process::id()));
    let log_s = log.to_str().unwrap();
    let (ok, out, err) = braver(&["sim", "--duration", "3", "--log", log_s, "--json"]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["sensor_path"]["gps_fixes"], 15);
    assert!(err.contains("0 dropped"), "{err}");
    let (ok, out, err) = braver(&["replay", log_s, "--json"]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["cycles"], 300);
    assert!(report["first_difference_s"].is_null(), "{report}");
    let (ok, out, _) = braver(&["replay", log_s, "--roll-gains", "20,8"]);
    assert!(
        ok && out.contains("commands first differ at t = 0.000 s"),
        "{out}"
    );
    std::fs::remove_file(&log).ok();
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = std::env::temp_dir();
    let plane = dir.join(format!("braver-cli-{}.toml", std::process::id()));
    let text = braver_dynamics::airframe::BRAVER_TOML.replace("area_m2 = 0.29 ", "area_m2 = 0.0 ");
    std::fs::write(&plane, &text).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("area_m2 = 0.0"))
        .unwrap()
        + 1;
    let (ok, _, err) = braver(&["trim", "--airframe", plane.to_str().unwrap()]);
    std::fs::remove_file(&plane).ok();
    assert!(!ok);
    assert!(
        err.contains(&format!(":{line}:")) && err.contains("wing.area_m2"),
        "{err}"
    );

    let (ok, _, err) = braver(&["trim", "--airspeed", "3"]);
    assert!(!ok && err.contains("below the stall speed"), "{err}");
    let (ok, _, err) = braver(&["replay", "/nonexistent/flight.mcap"]);
    assert!(!ok && err.contains("/nonexistent/flight.mcap"), "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    let (ok, _, err) = braver(&["sim", "--physics-rate", "1000", "--control-rate", "300"]);
    assert!(!ok && err.contains("must divide"), "{err}");
    let (ok, _, err) = braver(&[
        "sim",
        "--physics-rate",
        "10",
        "--control-rate",
        "10",
        "--pilot",
        "open-loop",
    ]);
    assert!(!ok && err.contains("diverged"), "{err}");
}
