//! The `braver` binary as a user runs it: the main job, sim → log → replay, and the errors a
//! user sees for bad input.

mod support;
use std::process::Command;
use support::braver;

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
    assert!(out.contains("wind estimate at the end:"), "{out}");
}

#[test]
fn the_main_job_flies_without_its_barometer_on_the_gps_altitude() {
    let (ok, out, err) = braver(&["sim", "--no-baro"]);
    assert!(ok, "{err}");
    assert!(out.contains(", 0 barometer reads (BMP280"), "{out}");
    let (ok, json, err) = braver(&["sim", "--no-baro", "--json"]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&json).unwrap();
    let alt = summary["hold_rms_altitude_error_m"].as_f64().unwrap();
    // Measured 1.21 m (seed 1): the GPS's slow vertical error (σ 3 m, 30 s) is the altitude
    // now, against 0.34 m on the barometer.
    assert!((alt - 1.21).abs() < 0.02, "{alt}");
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
    let wind = summary["wind_estimate_ne_mps"].as_array().unwrap();
    assert!(wind.len() == 2 && wind.iter().all(|w| w.as_f64().unwrap().abs() < 5.0));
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

    // An output over an input is refused before the input is destroyed.
    std::fs::write(&plane, braver_dynamics::airframe::BRAVER_TOML).unwrap();
    let p = plane.to_str().unwrap();
    let (ok, _, err) = braver(&["sim", "--duration", "1", "--airframe", p, "--log", p]);
    assert!(
        !ok && err.contains(&format!(
            "--log {p} and --airframe {p} are one file: --log would overwrite it"
        )),
        "{err}"
    );
    let (ok, _, err) = braver(&["sim", "--duration", "1", "--airframe", p, "--csv", p]);
    assert!(!ok && err.contains("--csv"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&plane).unwrap(),
        braver_dynamics::airframe::BRAVER_TOML
    );
    // Two logs concatenated into one file: refused, not the first replayed in silence.
    let log = dir.join(format!("braver-cli-{}.mcap", std::process::id()));
    let (ok, _, err) = braver(&["sim", "--duration", "1", "--log", log.to_str().unwrap()]);
    assert!(ok, "{err}");
    let one = std::fs::read(&log).unwrap();
    std::fs::write(&log, [&one[..], &one[..]].concat()).unwrap();
    let (ok, _, err) = braver(&["replay", log.to_str().unwrap()]);
    std::fs::remove_file(&log).ok();
    std::fs::remove_file(&plane).ok();
    assert!(
        !ok && err.contains("bytes follow the log's end") && err.contains("another log"),
        "{err}"
    );

    let (ok, _, err) = braver(&["trim", "--airspeed", "3"]);
    assert!(!ok && err.contains("below the stall speed"), "{err}");
    let (ok, _, err) = braver(&["replay", "/nonexistent/flight.mcap"]);
    assert!(!ok && err.contains("/nonexistent/flight.mcap"), "{err}");
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    let (ok, _, err) = braver(&["sim", "--physics-rate", "1000", "--control-rate", "300"]);
    assert!(
        !ok && err.contains("--control-rate") && err.contains("divide the physics rate"),
        "{err}"
    );
    let (ok, _, err) = braver(&[
        "sim",
        "--physics-rate",
        "10",
        "--control-rate",
        "10",
        "--pilot",
        "open-loop",
    ]);
    // A 10 Hz step flies open loop into the ground (it diverged while the strip-theory roll
    // damping put the roll mode at dt λ = −2.9, past RK4's −2.785; the lifting line's −2.05
    // is inside it).
    assert!(!ok && err.contains("hit the ground at t = 3.70 s"), "{err}");
    // Hostile values name the flag, as Python names its keyword (one check for both).
    for (flag, value) in [
        ("--duration", "1e7"),
        ("--duration", "1e308"),
        ("--climb-m", "nan"),
        ("--heading-deg", "nan"),
        ("--turbulence", "-1"),
        ("--bank-deg", "1e308"),
        ("--bank-deg", "nan"),
        ("--sensors", "gaussian"),
        ("--sensors", ""),
        ("--sensors", "nan"),
    ] {
        let (ok, _, err) = braver(&["sim", flag, value]);
        assert!(
            !ok && err.contains(&format!("{flag} (")),
            "{flag} {value}: {err}"
        );
    }
    // The ground link's and the mission's flags name themselves too.
    for (args, want) in [
        (
            &["--mavlink", "tcp:1.2.3.4:5"][..],
            "--mavlink: must be udpout:",
        ),
        (
            &["--mavlink", "udpout:127.0.0.1:0"],
            "--mavlink: link address",
        ),
        (&["--mavlink", "udpout:127.0.0.1:99999"], "port \"99999\""),
        (
            &["--link-loss-s", "nan"],
            "--link-loss-s: must be within 1..=600 s",
        ),
        (&["--link-loss-s", "1e308"], "--link-loss-s: must be within"),
        (&["--link-loss-s", "-1"], "--link-loss-s: must be within"),
        (
            &[
                "--mavlink",
                "udpout:127.0.0.1:9",
                "--telemetry",
                "attitude_hz=nan",
            ],
            "--telemetry attitude_hz: must be within 0..=50 Hz",
        ),
        (
            &[
                "--mavlink",
                "udpout:127.0.0.1:9",
                "--telemetry",
                "attitude_hz=1e308",
            ],
            "--telemetry attitude_hz: must be within",
        ),
        (
            &[
                "--mavlink",
                "udpout:127.0.0.1:9",
                "--telemetry",
                "heartbeat_hz=0",
            ],
            "--telemetry heartbeat_hz: must be within 0.2..=50 Hz",
        ),
        (
            &[
                "--mavlink",
                "udpout:127.0.0.1:9",
                "--telemetry",
                "wind_hz=1",
            ],
            "--telemetry: unknown stream \"wind_hz\"",
        ),
        (
            &["--mission", "/nonexistent/m.plan"],
            "--mission: /nonexistent/m.plan:0: file",
        ),
        (&["--mission", ""], "--mission"),
    ] {
        let mut all = vec!["sim", "--duration", "1"];
        all.extend_from_slice(args);
        let (ok, _, err) = braver(&all);
        assert!(!ok && err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn fly_and_hil_reject_bad_input_with_the_field_or_flag_named() {
    // The printed defaults are a configuration `fly` reads back.
    let (ok, defaults, err) = braver(&["fly", "--print-config"]);
    assert!(ok, "{err}");
    let dir = std::env::temp_dir();
    let good = dir.join(format!("braver-fly-defaults-{}.toml", std::process::id()));
    std::fs::write(&good, &defaults).unwrap();
    let parsed = braver_flight::host::config::FlyConfig::from_file(&good).unwrap();
    assert_eq!(parsed, braver_flight::host::config::FlyConfig::default());
    // The output watchdog started by hand on a configuration that turns it off refuses,
    // naming the field (it would otherwise write the safe outputs in a busy loop).
    let off = dir.join(format!("braver-fly-nowatchdog-{}.toml", std::process::id()));
    std::fs::write(
        &off,
        defaults.replace("watchdog_timeout_s = 0.1", "watchdog_timeout_s = 0.0"),
    )
    .unwrap();
    let (ok, _, err) = braver(&[
        "fly-watchdog",
        "--dry-run",
        "--config",
        off.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains(
            "actuators.watchdog_timeout_s must be within (0, 10] s for the watchdog, got 0"
        ),
        "{err}"
    );
    // A configuration error names file, line, column and field.
    let bad = dir.join(format!("braver-fly-bad-{}.toml", std::process::id()));
    std::fs::write(&bad, defaults.replace("rate_hz = 100", "rate_hz = 0")).unwrap();
    let (ok, _, err) = braver(&["fly", "--config", bad.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains(bad.to_str().unwrap())
            && err.contains("control.rate_hz: must be within 1..=1000 Hz, got 0"),
        "{err}"
    );
    // Devices that are not there: the port is named.
    let (ok, _, err) = braver(&["fly", "--config", good.to_str().unwrap(), "--dry-run"]);
    assert!(!ok && err.contains("GPS on /dev/ttyAMA0"), "{err}");
    std::fs::remove_file(&good).ok();
    std::fs::remove_file(&bad).ok();
    let (ok, _, err) = braver(&["fly", "--config", "/nonexistent/flight.toml"]);
    assert!(!ok && err.contains("/nonexistent/flight.toml"), "{err}");
    for (flag, value) in [
        ("--arm-after", "nan"),
        ("--duration", "-1"),
        ("--timing-test", "1e9"),
    ] {
        let (ok, _, err) = braver(&["fly", "--config", "x", flag, value]);
        assert!(!ok && err.contains(flag), "{flag} {value}: {err}");
    }
    let (ok, _, err) = braver(&["fly", "--timing-test", "1", "--rate", "0"]);
    assert!(!ok && err.contains("--rate"), "{err}");
    let (ok, _, err) = braver(&["hil", "--fault", "wind:1:2"]);
    assert!(!ok && err.contains("unknown fault kind \"wind\""), "{err}");
    let (ok, _, err) = braver(&["hil", "--fault", "gps:nan:2"]);
    assert!(!ok && err.contains("fault start"), "{err}");
    let (ok, _, err) = braver(&["hil", "--duration", "0"]);
    assert!(!ok && err.contains("--duration"), "{err}");
}

/// A reader that has gone (`braver scenarios | head -0`) ends the program by SIGPIPE, as it ends
/// any Unix tool, not with a panic and its backtrace. The pipe's read end is closed before the
/// program starts, so its first write finds no reader: no race.
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    use std::os::unix::process::ExitStatusExt;
    for args in [
        &["scenarios"][..],
        &["airframe"],
        &["trim", "--airspeed", "7"],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = Command::new(env!("CARGO_BIN_EXE_braver"))
            .args(args)
            .stdout(writer)
            .stderr(std::process::Stdio::piped())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert_eq!(out.status.signal(), Some(13), "{args:?}: {:?}", out.status);
    }
}

#[test]
fn a_flight_longer_than_memory_holds_streams_to_its_csv() {
    // 3 700 s is past the 3 600 s whose samples can be kept in memory: `braver sim` streams
    // each sample to the CSV file and the summary instead (a coarse 20 Hz physics step keeps
    // this quick in a debug build).
    let csv = std::env::temp_dir().join(format!("braver-long-{}.csv", std::process::id()));
    let (ok, out, err) = braver(&[
        "sim",
        "--duration",
        "3700",
        "--physics-rate",
        "20",
        "--control-rate",
        "10",
        "--no-sensors",
        "--turbulence",
        "0",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["metrics"]["outcome"], "success");
    assert!((summary["metrics"]["flown_s"].as_f64().unwrap() - 3699.9).abs() < 1e-6);
    let text = std::fs::read_to_string(&csv).unwrap();
    std::fs::remove_file(&csv).ok();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 37_000);
    assert!(lines[0].starts_with("t_s,north_m"));
    assert_eq!(
        lines[0].split(',').count(),
        lines[37_000].split(',').count()
    );
    assert!(lines[37_000].starts_with("3699.9"), "{}", lines[37_000]);
    // The summary's final sample is the file's last row.
    let north: f64 = lines[37_000].split(',').nth(1).unwrap().parse().unwrap();
    assert_eq!(north, summary["final"]["pos_ned_m"][0].as_f64().unwrap());
    // Past the week a streamed flight may last, the flag is named.
    let (ok, _, err) = braver(&["sim", "--duration", "604801"]);
    assert!(!ok && err.contains("--duration ("), "{err}");
}

/// The JSON summary of `braver sim --json` with `args`.
fn summary(args: &[&str]) -> serde_json::Value {
    let all: Vec<&str> = ["sim", "--json"].iter().chain(args).copied().collect();
    let (ok, out, err) = braver(&all);
    assert!(ok, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn the_simulator_flies_a_fly_configurations_gains_and_an_attitude_law() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/flight-example.toml");
    let text = std::fs::read_to_string(example).unwrap();
    let bank = |s: &serde_json::Value| s["hold_rms_bank_deg"].as_f64().unwrap();
    // The example's gains and estimator are the defaults (within the degrees' round trip).
    let plain = summary(&["--duration", "3"]);
    let example_flown = summary(&["--duration", "3", "--config", example]);
    assert!((bank(&plain) - bank(&example_flown)).abs() < 1e-9 * bank(&plain));
    // Its bank limit is flown: a 90° heading change banks to 22.9° under the default 25° and
    // to 10.0° under 10° (22.3° with the strip-theory lateral derivatives; 23.2° and 10.3°
    // while the natural-damping law still damped the turn's own roll and pitch rates).
    let dir = std::env::temp_dir();
    let limited = dir.join(format!("braver-cli-bank10-{}.toml", std::process::id()));
    std::fs::write(
        &limited,
        text.replace("bank_limit_deg = 25.0", "bank_limit_deg = 10.0"),
    )
    .unwrap();
    let max_bank = |extra: &[&str]| {
        let turn = "--duration 8 --bank-deg 0 --pitch-deg 0 --heading-deg 90 --turbulence 0";
        let args: Vec<&str> = turn.split(' ').chain(["--no-sensors"]).collect();
        let args: Vec<&str> = args.iter().chain(extra).copied().collect();
        summary(&args)["metrics"]["max_bank_deg"].as_f64().unwrap()
    };
    let (wide, narrow) = (
        max_bank(&[]),
        max_bank(&["--config", limited.to_str().unwrap()]),
    );
    println!("largest bank {wide} deg, {narrow} deg with the 10 deg limit");
    assert!((wide - 22.94).abs() < 0.05, "{wide}");
    assert!((narrow - 10.00).abs() < 0.05, "{narrow}");
    // A flight flown with a configuration replays identically with it.
    let log = dir.join(format!("braver-cli-bank10-{}.mcap", std::process::id()));
    let (log_s, limited_s) = (log.to_str().unwrap(), limited.to_str().unwrap());
    summary(&["--duration", "3", "--config", limited_s, "--log", log_s]);
    let (ok, out, err) = braver(&["replay", log_s, "--config", limited_s, "--json"]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap_or_default();
    assert!(ok && report["first_difference_s"].is_null(), "{err} {out}");
    std::fs::remove_file(&log).ok();
    // The paper's law flies its own gains (9, 4.8 on both axes) unless others are given.
    let paper = summary(&["--duration", "3", "--attitude-law", "paper"]);
    let own = ["--roll-gains", "9,4.8", "--pitch-gains", "9,4.8"];
    let paper_gains =
        summary(&[&["--duration", "3", "--attitude-law", "paper"], &own[..]].concat());
    assert_eq!(paper, paper_gains);
    println!(
        "rms bank of the 3 s flights: paper's law {:.2} deg, natural-damping {:.2} deg",
        bank(&paper),
        bank(&plain)
    );
    // 13.01 and 7.29 when the estimator's tilt walked as slowly as its heading (the attitude
    // flown is the AHRS's corrected by it); 13.63 with the strip-theory lateral derivatives;
    // 13.67 and 8.48 while the rudder flew the attitude law's yaw row (and the natural-damping
    // law damped the turn's rates).
    assert!((bank(&paper) - 13.16).abs() < 0.01, "{}", bank(&paper));
    // 7.32 before the barometer held the altitude; 8.28 with it and the strip-theory lateral
    // derivatives, 8.31 with neither.
    assert!((bank(&plain) - 7.34).abs() < 0.01, "{}", bank(&plain));
    // Bad input is named: the law, the file's line and field, a scenario beside them.
    let (ok, _, err) = braver(&["sim", "--attitude-law", "cancel"]);
    assert!(
        !ok && err.contains("unknown attitude law \"cancel\" (paper or natural-damping)"),
        "{err}"
    );
    let bad = dir.join(format!("braver-cli-badgain-{}.toml", std::process::id()));
    std::fs::write(&bad, text.replace("roll_ks1 = 100.0", "roll_ks1 = -9.0")).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("roll_ks1 = 100.0"))
        .unwrap()
        + 1;
    let (ok, _, err) = braver(&["sim", "--config", bad.to_str().unwrap()]);
    assert!(
        !ok && err.contains(&format!(":{line}:12: gains.roll_ks1: roll gains must be")),
        "{err}"
    );
    // The gain flags replace a scenario's gains as they replace the default ones.
    let (ok, _, err) = braver(&[
        "sim",
        "--scenario",
        "gust",
        "--attitude-law",
        "paper",
        "--duration",
        "1",
    ]);
    assert!(ok, "{err}");
    std::fs::remove_file(&limited).ok();
    std::fs::remove_file(&bad).ok();
}

/// The hostile sweep of the second round: each row is a command line that hung, aborted, ran
/// out of memory, flew in silence or failed with an error naming nothing, and the words its
/// error must now hold (the argument or `file:line:col: field`, and the value). Every row
/// fails fast, before any flight.
#[test]
fn the_hostile_sweep_names_the_argument_and_the_value() {
    let dir = std::env::temp_dir().join(format!("braver-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    // The Braver with one value changed.
    let plane = |name: &str, from: &str, to: &str| {
        file(
            name,
            &braver_dynamics::airframe::BRAVER_TOML.replace(from, to),
        )
    };
    let fin = plane("fin.toml", "height_m = 0.10 ", "height_m = 1e308 ");
    let tall_fin = plane("tallfin.toml", "height_m = 0.10 ", "height_m = 5.0 ");
    let dihedral = plane(
        "dihedral.toml",
        "dihedral_deg = 3.66 ",
        "dihedral_deg = 45 ",
    );
    let tiny = plane("tiny.toml", "span_m = 1.32 ", "span_m = 5e-324 ");
    let wind4 = file("wind4.toml", "[wind]\nmean_ned_mps = [0, 0, 0, 99]\n");
    let wind4s = file("wind4s.toml", "[wind]\nmean_ned_mps = [0, 0, 0, \"x\"]\n");
    let below = file(
        "below.toml",
        "[[pilot.setpoint]]\nt_s = 1.0\naltitude_m = -100.0\n",
    );
    let empty = file("empty.toml", "# nothing\n");
    let world = file("world.toml", "[world]\nairframe = \"/dev/zero\"\n");
    // A mission item in frame 0 (altitude above mean sea level) at 50 m: 490 m under home.
    let mission = file(
        "below.waypoints",
        "QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t25.7250\t-100.3130\t540\t1\n\
         1\t0\t0\t16\t0\t0\t0\t0\t25.7260\t-100.3130\t50\t1\n",
    );
    let (_, defaults, _) = braver(&["fly", "--print-config"]);
    let lon = file(
        "lon.toml",
        &format!("{defaults}\n[home]\nlat_deg = 25.7\nlon_deg = 1e308\nh_msl_m = 540.0\n"),
    );
    let log = dir.join("flight.mcap");
    let log = log.to_str().unwrap();
    let same = dir.join("same.out");
    let same = same.to_str().unwrap();
    let den_1000 = vec!["1"; 1000].join(",");
    let den_20000 = vec!["1"; 20_000].join(",");
    // A FIFO fed forever: the reader must stop at its limit.
    let fifo = dir.join("fifo");
    nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).unwrap();
    let feeder = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            let mut w = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
            // Ends when the reader closes its end (EPIPE: the test ignores SIGPIPE).
            while w.write_all(&[b'x'; 4096]).is_ok() {}
        })
    };
    let fifo = fifo.to_str().unwrap();
    // Each row: the category before this round (hang: no answer in 20 s; unclear: an error
    // naming neither the argument nor the value; silent: accepted; clear), the command line ({name} is a file made above), and the
    // words its error must hold, separated by "; ".
    let table = r#"
hang    | modes --airframe {fin}                              | vertical_tail.height_m; got 1e308
hang    | analyze --mass 1e-200                               | --mass; got 1e-200
hang    | analyze --mass 1e-300                               | --mass; got 1e-300
hang    | analyze --num 1 --den {den_1000}                    | --den; 1000 coefficients; degree 64
hang    | analyze --num 1 --den {den_20000}                   | --den; 20000 coefficients
unclear | sim --duration 1 --scenario {fifo}                  | --scenario; fifo:1:1: file: more than the 1048576 bytes
unclear | sim --duration 1 --airframe {fin}                   | --airframe; vertical_tail.height_m; got 1e308
silent  | trim --airframe {dihedral}                          | wing.dihedral_deg; [-30, 30] deg, got 45
unclear | trim --airframe {tiny}                              | wing.span_m; got 5e-324
silent  | trim --airframe {tall_fin}                          | vertical_tail.height_m; more than the fin span
unclear | fly --dry-run --config {lon}                        | home.lon_deg; got 1e308
unclear | analyze --mass 1e308                                | --mass; got 1e308
unclear | sim --duration 1 --config /dev/zero                 | --config; /dev/zero; more than the 1048576 bytes
unclear | sim --duration 1 --scenario /dev/zero               | --scenario; /dev/zero; more than the 1048576 bytes
unclear | sim --duration 1 --airframe /dev/urandom            | --airframe; /dev/urandom; more than the 1048576 bytes
clear   | sim --duration 1 --mission /dev/zero                | --mission; /dev/zero; more than the 1048576 bytes
unclear | modes --airframe /proc/self/maps                    | --airframe; /proc/self/maps:1:
clear   | sim --duration 1 --scenario {world}                 | --scenario; world.airframe; more than the 1048576 bytes
unclear | fly --dry-run --config /dev/zero                    | --config; /dev/zero; more than the 1048576 bytes
silent  | sim --duration 1 --scenario {wind4}                 | wind4.toml:2:; wind.mean_ned_mps; invalid length 4
silent  | sim --duration 1 --scenario {wind4s}                | wind.mean_ned_mps; invalid length 4
silent  | sim --duration 1 --log {same} --csv {same}          | --log; --csv; one file
silent  | sim --duration 1 --telemetry attitude_hz=5          | --mavlink; --telemetry
silent  | sim --duration 1 --sensors white --no-sensors       | --sensors white; --no-sensors
silent  | sim --duration 1 --pilot cruise --mission {mission} | --pilot cruise; --mission
silent  | analyze --delay-samples 2                           | --rate; --delay-samples
silent  | analyze --prewarp 10                                | --rate; --prewarp
silent  | analyze --rate 100 --prewarp 10 --method zoh        | --prewarp 10; --method zoh
silent  | sim --duration 1 --climb-m -51                      | --climb-m; below the ground; got -1 m
silent  | sim --duration 1 --scenario {below}                 | below.toml:1:1: pilot.setpoint; got -100 m
silent  | sim --duration 1 --mission {mission}                | --mission; item 1 is at -490 m above home
silent  | sim --duration 1 --roll-gains 1e-300,1e-300         | --roll-gains; 0.01..=1000; got (1e-300, 1e-300)
silent  | hil --fault gps:5:1 --duration 2                    | --fault gps:5:1; starts at 5 s; --duration
silent  | fly --timing-test 0                                 | --timing-test; got 0
silent  | sim --scenario {empty}                              | --scenario; empty.toml:1:1: file: the scenario file is empty
unclear | sim --duration 1e-9                                 | --duration; one control period; got 1e-9 s
unclear | trim --airspeed 1e308                               | --airspeed 1e308; within (0, 100] m/s
unclear | modes --airspeed 1e308                              | --airspeed 1e308; within (0, 100] m/s
unclear | trim --airspeed nan                                 | --airspeed NaN; got NaN
unclear | trim --climb-deg 89                                 | --climb-deg 89; ±69 deg
unclear | analyze --rate 1e308                                | --rate; got 1e308
unclear | analyze --rate 1e-300                               | --rate; got 1e-300
unclear | analyze --num 1e308 --den 1,1                       | --num/--den; non-finite
unclear | analyze --rate 100 --prewarp 1e308                  | --prewarp 1e308; Nyquist
unclear | analyze --rate 100 --prewarp -1                     | --prewarp -1; Nyquist
unclear | sim --duration 1 --seed -1                          | --seed; '-1'
silent  | replay {log} --csv {log}                            | --csv; is the log being replayed
unclear | hil --duration 1 --seed -1                          | --seed; '-1'
clear   | replay {log} --airspeed 1e308                       | --airspeed; got 1e308
clear   | monte-carlo --runs 2 --dispersion mass=1e308        | --dispersion; "mass"; got 1e308
clear   | fly --config {lon} --arm-after 1e308                | --arm-after; got 1e308
"#;
    let files = [
        ("{fin}", fin.as_str()),
        ("{tall_fin}", tall_fin.as_str()),
        ("{dihedral}", dihedral.as_str()),
        ("{tiny}", tiny.as_str()),
        ("{wind4}", wind4.as_str()),
        ("{wind4s}", wind4s.as_str()),
        ("{below}", below.as_str()),
        ("{empty}", empty.as_str()),
        ("{world}", world.as_str()),
        ("{mission}", mission.as_str()),
        ("{lon}", lon.as_str()),
        ("{same}", same),
        ("{den_1000}", den_1000.as_str()),
        ("{den_20000}", den_20000.as_str()),
        ("{fifo}", fifo),
        ("{log}", log),
    ];
    let rows: Vec<(&str, Vec<&str>, Vec<&str>)> = table
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let [before, args, want] = l.split('|').map(str::trim).collect::<Vec<_>>()[..] else {
                panic!("a row of three columns: {l}")
            };
            let args = args
                .split_whitespace()
                .map(|a| files.iter().find(|(k, _)| *k == a).map_or(a, |(_, v)| *v))
                .collect();
            (before, args, want.split("; ").collect())
        })
        .collect();
    assert_eq!(rows.len(), 51);
    for (before, args, want) in &rows {
        let (ok, _, err) = braver(args);
        assert!(!ok, "{before}: {args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        for w in want {
            assert!(err.contains(w), "{before}: {args:?}: wants {w:?} in {err}");
        }
    }
    feeder.join().unwrap();
    std::fs::remove_dir_all(&dir).ok();
}
