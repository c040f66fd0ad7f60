//! Missions flown end to end: a four-waypoint 150 m square in light turbulence on the simulated
//! sensors (L1 guidance, the sequencer, the item altitudes), from a QGroundControl `.plan` file
//! through the library and the `braver sim --mission` command, and the errors of bad files.

use braver_flight::Home;
use braver_flight::core::health::EventKind;
use braver_flight::host::mission_file;
use braver_sim::{Sample, run};
mod support;
use support::braver;

const SIDE_M: f64 = 150.0;
const ACCEPT_M: f64 = 15.0;

/// The square north, east, south, west from home, as QGroundControl writes a `.plan`.
fn square_plan() -> String {
    let home = Home::default();
    let corners = [(SIDE_M, 0.0), (SIDE_M, SIDE_M), (0.0, SIDE_M), (0.0, 0.0)];
    let items: Vec<String> = corners
        .iter()
        .enumerate()
        .map(|(k, &(n, e))| {
            let (lat, lon) = home.lat_lon_deg(n, e);
            format!(
                r#"{{"type": "SimpleItem", "command": 16, "frame": 3, "doJumpId": {},
                    "autoContinue": true, "params": [0, {ACCEPT_M}, 0, null, {lat}, {lon}, 50]}}"#,
                k + 1
            )
        })
        .collect();
    format!(
        r#"{{"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
  "mission": {{"cruiseSpeed": 7, "firmwareType": 0, "vehicleType": 1, "version": 2,
    "plannedHomePosition": [{}, {}, {}],
    "items": [
      {}
    ]}},
  "geoFence": {{"circles": [], "polygons": [], "version": 2}},
  "rallyPoints": {{"points": [], "version": 2}}}}"#,
        home.lat_deg,
        home.lon_deg,
        home.h_msl_m,
        items.join(",\n      ")
    )
}

fn corners() -> [[f64; 2]; 4] {
    [[SIDE_M, 0.0], [SIDE_M, SIDE_M], [0.0, SIDE_M], [0.0, 0.0]]
}

#[test]
fn a_150_m_square_is_flown_within_its_acceptance_radii_in_light_turbulence() {
    let mission = mission_file::parse(&square_plan(), "square.plan", &Home::default()).unwrap();
    assert_eq!(mission.len(), 4);
    let mut scenario = braver_sim::scenario::Scenario {
        duration_s: 90.0,
        ..Default::default()
    };
    scenario.initial.bank_deg = 0.0;
    scenario.initial.pitch_deg = 0.0;
    scenario.wind.turbulence_w20_mps = 3.0;
    let config = scenario
        .config_with(braver_sim::scenario::Loaded {
            mission: Some(mission),
            ..Default::default()
        })
        .unwrap();
    let r = run(&braver_dynamics::Aircraft::default(), &config).unwrap();
    let reached: Vec<(usize, f64)> = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::WaypointReached)
        .map(|e| (e.value as usize, e.t_ns as f64 / 1e9))
        .collect();
    assert_eq!(
        reached.iter().map(|r| r.0).collect::<Vec<_>>(),
        [0, 1, 2, 3],
        "{reached:?}"
    );
    // The true track's closest approach to each corner, from the start of its leg to the end of
    // the next (the sequencer decides on the estimate, which is up to a GPS error off).
    let mut closest = [f64::INFINITY; 4];
    for (k, corner) in corners().iter().enumerate() {
        let from = if k == 0 { 0.0 } else { reached[k - 1].1 };
        let until = reached.get(k + 1).map_or(reached[k].1 + 20.0, |r| r.1);
        for s in r.samples.iter().filter(|s| s.t_s > from && s.t_s <= until) {
            let d = (s.pos_ned_m[0] - corner[0]).hypot(s.pos_ned_m[1] - corner[1]);
            closest[k] = closest[k].min(d);
        }
    }
    // The cross-track error to the current leg (from the previous corner, home for the first).
    let mut xtrack = Vec::new();
    let mut leg_start = [0.0, 0.0];
    for s in &r.samples {
        let Some(k) = reached.iter().position(|&(_, t)| s.t_s <= t) else {
            break;
        };
        if k > 0 {
            leg_start = corners()[k - 1];
        }
        let to = corners()[k];
        let [n, e] = [s.pos_ned_m[0], s.pos_ned_m[1]];
        xtrack.push(cross_track(leg_start, to, [n, e]));
    }
    for (k, d) in closest.iter().enumerate() {
        assert!(*d < ACCEPT_M, "corner {k} missed: closest {d:.2} m");
        // Measured 1.1 to 5.7 m (on the EKF estimate merged from main; 3.1 to 4.2 m before).
        assert!(*d < 7.0, "corner {k}: closest {d:.2} m");
    }
    let rms = (xtrack.iter().map(|x| x * x).sum::<f64>() / xtrack.len() as f64).sqrt();
    let max = xtrack.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    eprintln!("closest approach {closest:.2?} m; cross-track rms {rms:.2} m, max {max:.2} m");
    // Measured: closest 2.3, 3.1, 5.7, 1.1 m; rms 4.5 m, max 17.0 m (the overshoot out of
    // each 90° corner, which L1 cuts from 25 m before it with a 10.7 m turn radius).
    assert!(rms < 5.5, "cross-track rms {rms:.2} m");
    assert!(max < 20.0, "cross-track max {max:.2} m");
    // The item altitude (50 m) is held through the turns.
    let alt_err = worst(&r.samples, |s| (-s.pos_ned_m[2] - 50.0).abs());
    // Measured 2.17 m at worst (on the EKF estimate merged from main).
    assert!(alt_err < 3.0, "altitude error {alt_err:.2} m");
}

fn cross_track(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len = ab[0].hypot(ab[1]);
    ((p[0] - a[0]) * ab[1] - (p[1] - a[1]) * ab[0]) / len
}

fn worst(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    samples.iter().map(f).fold(0.0, f64::max)
}

#[test]
fn braver_sim_flies_a_mission_file_and_names_what_is_wrong_in_a_bad_one() {
    let dir = std::env::temp_dir();
    let plan = dir.join(format!("braver-square-{}.plan", std::process::id()));
    std::fs::write(&plan, square_plan()).unwrap();
    let p = plan.to_str().unwrap();
    let (ok, out, err) = braver(&[
        "sim",
        "--mission",
        p,
        "--duration",
        "45",
        "--bank-deg",
        "0",
        "--pitch-deg",
        "0",
        "--json",
    ]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    let reached = summary["mission_items_reached"].as_array().unwrap();
    // 45 s at 7 m/s: the first two corners (reached at about 19 s and 40 s).
    assert_eq!(reached.len(), 2, "{summary}");
    assert_eq!(reached[1]["item"], 1.0);

    let bad = dir.join(format!("braver-bad-{}.waypoints", std::process::id()));
    let b = bad.to_str().unwrap();
    for (text, want) in [
        (
            "QGC WPL 110\n1\t0\t3\t16\t0\t15\t0\t0\t25.7\t-100.3\t50\t1\n2\t0\t3\t31\t0\t0\t0\t0\t25.7\t-100.3\t50\t1\n",
            ":3: command: 31 is not one Braver flies",
        ),
        (
            "QGC WPL 110\n1\t0\t3\t16\t0\t15\t0\t0\t25.7\t-100.3\tinf\t1\n",
            ":2: altitude: must be finite, got inf",
        ),
        (
            "QGC WPL 110\n1\t0\t3\t16\t0\t15\t0\n",
            ":2: line: expected 12 columns, got 7",
        ),
        ("", ":0: file: empty"),
    ] {
        std::fs::write(&bad, text).unwrap();
        let (ok, _, err) = braver(&["sim", "--mission", b]);
        assert!(!ok && err.contains(&format!("{b}{want}")), "{want}: {err}");
    }
    std::fs::write(&bad, vec![b' '; 2 << 20]).unwrap();
    let (ok, _, err) = braver(&["sim", "--mission", b]);
    assert!(!ok && err.contains("more than the 1048576"), "{err}");
    // A device that never ends is refused without being held.
    let (ok, _, err) = braver(&["sim", "--mission", "/dev/zero"]);
    assert!(
        !ok && err.contains("/dev/zero:0: file: more than the 1048576 bytes"),
        "{err}"
    );
    let (ok, _, err) = braver(&["sim", "--mission", "/nonexistent/m.plan"]);
    assert!(
        !ok && err.contains("/nonexistent/m.plan:0: file: cannot read"),
        "{err}"
    );
    let (ok, _, err) = braver(&["sim", "--pilot", "auto"]);
    assert!(
        !ok && err.contains("--pilot (pilot) auto needs a mission"),
        "{err}"
    );
    std::fs::remove_file(&plan).ok();
    std::fs::remove_file(&bad).ok();
}
