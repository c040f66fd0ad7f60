//! Hardware in the loop on scenarios: every built-in scenario flown by the `fly` child on the
//! simulator's world, and one flown by both that agrees. A test binary of its own, so that its
//! real-time runs do not share the machine with those of `tests/hil.rs` (cargo runs test
//! binaries one after another, the tests of one binary side by side).

use braver_dynamics::Aircraft;
use braver_sim::hil::{HilConfig, Stop, run};

#[path = "support/mod.rs"]
mod support;

#[test]
fn every_built_in_scenario_flies_in_hil() {
    for (name, _) in braver_sim::scenario::BUILT_IN {
        let dir = std::env::temp_dir().join(format!(
            "braver-hil-test-scenario-{name}-{}",
            std::process::id()
        ));
        let dir = dir.display().to_string();
        let (ok, stdout, stderr) = support::braver(&[
            "hil",
            "--scenario",
            name,
            "--duration",
            "2",
            "--work-dir",
            &dir,
            "--json",
        ]);
        assert!(ok, "{name}: {stderr}");
        let r: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let scenario = braver_sim::scenario::Scenario::load(name).unwrap();
        // The child ran at the scenario's control rate, for the 2 s less its start-up.
        let rate = f64::from(scenario.rates.control_hz);
        let cycles = r["cycles"].as_u64().unwrap();
        assert!(
            cycles as f64 >= rate && cycles as f64 <= 2.0 * rate + 1.0,
            "{name}: {cycles} cycles at {rate} Hz"
        );
        assert!(r["commands_received"].as_u64().unwrap() > 0, "{name}");
    }
}

/// The set-point schedule of `attitude-steps` (heading +30° at 5 s) flown by the simulator and
/// by the `fly` child on the same world: the two flights agree within 0.3 m of altitude, 4° of
/// heading, 5.5° of bank and 0.5 m/s of airspeed at every 0.1 s (the bank's bound below). They
/// differ by the child's
/// real-time phase against the world's sensor instants (up to a cycle) and its start-up delay
/// (the child's schedule counts from its loop's start).
#[test]
fn a_scenario_flown_by_sim_and_by_hil_agrees() {
    let scenario = braver_sim::scenario::Scenario::load("attitude-steps").unwrap();
    let mut world = braver_sim::hil::without_baro(scenario.config().unwrap());
    world.duration_s = 12.0;
    let aircraft = Aircraft::default();
    let sim = braver_sim::run(&aircraft, &world).unwrap();
    let config = HilConfig {
        world,
        faults: vec![],
        braver_exe: env!("CARGO_BIN_EXE_braver").into(),
        fly_args: vec![],
        work_dir: std::env::temp_dir()
            .join(format!("braver-hil-test-agree-{}", std::process::id())),
        stop: Stop::Term,
        mavlink: None,
        foxglove: None,
        airframe_path: None,
        rc: None,
    };
    let hil = run(&aircraft, &config).unwrap();
    assert_eq!(hil.trace.len(), 120);
    let wrap = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    let mut worst = [0.0f64; 4];
    for p in &hil.trace {
        let s = &sim.samples[(p.t_s * 100.0).round() as usize];
        assert!((s.t_s - p.t_s).abs() < 1e-9);
        let d = [
            (-s.pos_ned_m[2] - p.altitude_m).abs(),
            wrap(s.euler_rad[0] - p.euler_rad[0]).abs().to_degrees(),
            wrap(s.euler_rad[2] - p.euler_rad[2]).abs().to_degrees(),
            (s.airspeed_mps - p.airspeed_mps).abs(),
        ];
        for (w, x) in worst.iter_mut().zip(d) {
            *w = w.max(x);
        }
    }
    eprintln!(
        "sim against hil, worst: altitude {:.3} m, heading {:.2} deg, bank {:.2} deg, airspeed {:.3} m/s",
        worst[0], worst[1], worst[2], worst[3]
    );
    // The heading step reached the child: both end near +30°.
    let last = hil.trace.last().unwrap();
    assert!(
        (last.euler_rad[0].to_degrees() - 30.0).abs() < 5.0,
        "{last:?}"
    );
    assert!(worst[0] <= 0.3, "altitude {worst:?}");
    assert!(worst[1] <= 4.0, "heading {worst:?}");
    // Bank differs most while the heading steps roll the airplane, by the roll rate times the
    // real-time offset between the two runs. The lifting line's roll damping (C_lp −0.51
    // against strip theory's −0.73) makes the roll rate per aileron 1.43 times what it was:
    // measured 2.30°, 2.49° and 2.51° in three runs on an idle machine, 4.20° and 4.37° in two
    // on one loaded by other builds, where the child starts later against the world (2.02° in
    // one run before). The bound is the loaded machine's, since CI's may be.
    assert!(worst[2] <= 5.5, "bank {worst:?}");
    assert!(worst[3] <= 0.5, "airspeed {worst:?}");
}
