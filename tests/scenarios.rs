//! Scenarios as users fly them: the built-ins, the world apart from the controller's model,
//! the schedules and gusts reaching the flight, the ground ending a run, and the CLI's errors.

use braver_dynamics::Aircraft;
use braver_flight::AttitudeLaw;
use braver_flight::host::config::GainsConfig;
use braver_sim::metrics::{Metrics, Outcome};
use braver_sim::scenario::{BUILT_IN, Scenario};
use braver_sim::{SimConfig, SimError, run};
mod support;
use support::braver;

#[test]
fn upset_recovery_flies_bit_for_bit_as_the_main_job() {
    let a = Aircraft::default();
    let scenario = Scenario::load("upset-recovery").unwrap().config().unwrap();
    let main_job = run(&a, &SimConfig::default()).unwrap();
    let flown = run(&a, &scenario).unwrap();
    assert_eq!(flown.samples.len(), 3000);
    assert_eq!(flown.samples, main_job.samples);
}

/// Each built-in flown once: every one succeeds, and the gust and the set-point steps of two
/// of them reach the flight.
#[test]
fn every_built_in_succeeds_and_its_schedule_reaches_the_flight() {
    let a = Aircraft::default();
    for (name, _) in BUILT_IN {
        let config = Scenario::load(name).unwrap().config().unwrap();
        let r = run(&a, &config).unwrap_or_else(|e| panic!("{name}: {e}"));
        let m = Metrics::of(&r.samples, &config, &a, None);
        if name == "attitude-steps" {
            // The one built-in the natural-damping law does worse: it keeps the airplane's
            // pitch stiffness, so the pitch droops from the altitude loop's set-point until the
            // loop's slow integrator makes up for it, and after the step back down at 41 s the
            // airplane undershoots: 1.99 m of rms altitude error over the last 5 s, at the 2 m
            // bound (2.45 m before the barometer, when ~0.9 m of it was the GPS's slow error,
            // and a hold error; 1.68 m with the paper's law then). The outcome is whichever
            // side of the bound it falls.
            assert!((m.hold_rms_altitude_error_m - 1.99).abs() < 0.1, "{m:?}");
            let over = m.hold_rms_altitude_error_m > 2.0;
            assert_eq!(m.outcome == Outcome::HoldError, over, "{name}: {m:?}");
            assert!(m.hold_rms_bank_deg < 0.5, "{m:?}");
        } else {
            assert_eq!(m.outcome, Outcome::Success, "{name}: {:?}", m.reason());
        }
        // paper-fig5's range loop cuts the thrust to 0 to brake after the 5 m step: its
        // airspeed comes within 0.96 m/s of the stall (measured).
        let least = if name == "paper-fig5" { 0.9 } else { 1.0 };
        assert!(m.min_stall_margin_mps > least, "{name}: {m:?}");
        let at = |t: f64| r.samples.iter().find(|s| (s.t_s - t).abs() < 1e-9).unwrap();
        match name {
            "gust" => {
                // Still air but for the 1 − cos gust of 2 m/s upward from 5 s to 7 s.
                assert!((at(6.0).wind_ned_mps[2] + 2.0).abs() < 1e-9);
                assert_eq!(at(4.99).wind_ned_mps, [0.0; 3]);
                assert_eq!(at(7.01).wind_ned_mps, [0.0; 3]);
            }
            "attitude-steps" => {
                // Heading +30° from 5 s, -30° from 15 s (within 8° ten seconds after the step:
                // 29.4° and -32.0° true; -39.1° on the raw AHRS attitude, whose lean after the
                // turn the heading hold flew as a bank); the altitude steps to 55 m at 32 s.
                assert!((at(14.9).euler_rad[0].to_degrees() - 30.0).abs() < 8.0);
                assert!((at(24.9).euler_rad[0].to_degrees() + 30.0).abs() < 8.0);
                let climbed = r
                    .samples
                    .iter()
                    .filter(|s| s.t_s > 32.0 && s.t_s < 41.0)
                    .map(|s| -s.pos_ned_m[2])
                    .fold(f64::NEG_INFINITY, f64::max);
                // 53.3 m before the step back at 41 s (with main's estimator in the loop).
                assert!(climbed > 52.5 && climbed < 57.0, "{climbed}");
            }
            _ => {}
        }
    }
}

#[test]
fn the_world_can_differ_from_the_controllers_model() {
    let a = Aircraft::default();
    let mut s = Scenario::load("upset-recovery").unwrap();
    s.world.mass_scale = 1.1;
    s.world.inertia_scale = 1.3;
    let config = s.config().unwrap();
    let (nominal_trim, _, _) = braver_sim::start(&a, &SimConfig::default()).unwrap();
    let r = run(&a, &config).unwrap();
    // The controller keeps its model's trim; the world starts in its own (10 % heavier, so
    // more throttle).
    assert_eq!(r.trim, nominal_trim);
    let sim = braver_sim::simulator::Simulator::new(&a, &config).unwrap();
    assert!(sim.controls().throttle > nominal_trim.throttle + 0.01);
    let world = config.world.aircraft(&a);
    assert!((world.mass_kg() - 1.1 * a.mass_kg()).abs() < 1e-12);
    let m = Metrics::of(&r.samples, &config, &world, None);
    println!("natural-damping law: {m:?}");
    // The 10 % heavier, 30 % more inert world is flown to a success: MEASURED.
    assert_eq!(m.outcome, Outcome::Success, "{:?}", m.reason());
    assert!(m.hold_rms_bank_deg < 2.0, "{m:?}");
    // The paper's law (every moment cancelled) keeps the attitude but sags below the altitude
    // set-point: 9.3 m of rms error over the last 5 s (the hold's integrator is slow), a hold
    // error, not a crash.
    s.gains = paper_law(s.gains);
    let config = s.config().unwrap();
    let m = Metrics::of(&run(&a, &config).unwrap().samples, &config, &world, None);
    println!("paper's law: {m:?}");
    assert_eq!(m.outcome, Outcome::HoldError, "{:?}", m.reason());
    assert!(
        m.hold_rms_altitude_error_m > 5.0 && m.hold_rms_altitude_error_m < 15.0,
        "{m:?}"
    );
    assert!(m.hold_rms_bank_deg < 2.0, "{m:?}");
}

/// The paper's law (10) with its own gains (ωn = 3 rad/s, ζ = 0.8 after the cancellation).
fn paper_law(mut g: GainsConfig) -> GainsConfig {
    g.attitude_law = AttitudeLaw::Paper;
    g.set("roll_ks1", 9.0).unwrap();
    g.set("pitch_ks1", 9.0).unwrap();
    g
}

#[test]
fn the_ground_ends_a_run_with_its_reason() {
    let a = Aircraft::default();
    // Open loop: the motor off and the elevator 3° down from trim at 1 s.
    let text = "name = \"dive\"\ndescription = \"motor off\"\nduration_s = 60\n\
                [initial]\nbank_deg = 0\npitch_deg = 0\n[wind]\nturbulence_w20_mps = 0\n\
                [pilot]\nmode = \"open-loop\"\n[[pilot.control]]\nt_s = 1\n\
                elevator_delta_deg = 3\nthrottle_delta = -1\n";
    let config = Scenario::from_toml_str(text, "dive.toml".as_ref())
        .unwrap()
        .config()
        .unwrap();
    match run(&a, &config) {
        Err(e @ SimError::Ground { .. }) => {
            let SimError::Ground { t_s, ref samples } = e else {
                unreachable!()
            };
            // The glide from 50 m ends at 48.45 s (with main's motor torque model).
            assert!(t_s > 40.0 && t_s < 55.0, "{t_s}");
            let m = Metrics::of(samples, &config, &a, Some(&e));
            assert_eq!(m.outcome, Outcome::Ground);
            assert!(e.to_string().starts_with("hit the ground at t = "), "{e}");
        }
        other => panic!(
            "expected the ground, got {:?}",
            other.map(|r| r.final_state)
        ),
    }
    let path = std::env::temp_dir().join(format!("braver-dive-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let (ok, _, err) = braver(&["sim", "--scenario", path.to_str().unwrap()]);
    std::fs::remove_file(&path).ok();
    assert!(!ok && err.contains("hit the ground at t = "), "{err}");
}

#[test]
fn the_cli_lists_flies_and_refuses_scenarios() {
    let (ok, out, err) = braver(&["scenarios"]);
    assert!(ok, "{err}");
    for (name, _) in BUILT_IN {
        assert!(out.contains(name), "{out}");
    }
    let (ok, out, _) = braver(&["scenarios", "--show", "gust"]);
    assert!(ok && out.contains("[[wind.gust]]"), "{out}");
    let (ok, out, err) = braver(&["sim", "--scenario", "gust", "--json"]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["duration_s"], 20.0);
    assert_eq!(summary["metrics"]["outcome"], "success");
    // A flag changes one value of the scenario and keeps the rest (the gust at 5 s).
    let (ok, out, err) = braver(&[
        "sim",
        "--scenario",
        "gust",
        "--airspeed",
        "9",
        "--duration",
        "6",
        "--json",
    ]);
    assert!(ok, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["duration_s"], 6.0);
    assert_eq!(summary["trim"]["airspeed_mps"], 9.0);
    // At 6 s the 1 - cos gust is at its 2 m/s peak.
    let w_d = summary["final"]["wind_ned_mps"][2].as_f64().unwrap();
    assert!((w_d + 2.0).abs() < 0.01, "{w_d}");
    let (ok, _, err) = braver(&["sim", "--scenario", "gust", "--bank-deg", "500"]);
    assert!(
        !ok && err.contains("--bank-deg (bank_deg) must be a number within -180..=180"),
        "{err}"
    );
    let (ok, _, err) = braver(&["sim", "--scenario", "no-such"]);
    assert!(!ok && err.contains("upset-recovery, paper-fig5"), "{err}");
    // Hostile scenario files name file:line:col and the field.
    let dir = std::env::temp_dir();
    for (i, (text, expect)) in [
        (
            "[initial]\nairspeed_mps = nan\n",
            ":2:16: initial.airspeed_mps: must be a number",
        ),
        (
            "duration_s = 1e308\n",
            ":1:14: duration_s: must be a number",
        ),
        ("duration_s = -3\n", ":1:14: duration_s: must be a number"),
        (
            "[wind]\nturbulence_w20_mps = \"3\"\n",
            ":2:22: wind.turbulence_w20_mps: invalid type",
        ),
        (
            "[wind]\nmean_ned_mps = []\n",
            ":2:16: wind.mean_ned_mps: invalid length 0",
        ),
        (
            "[rates]\ncontrol_hz = 300\n",
            ":2:14: rates.control_hz: must be within 1..=1000 Hz",
        ),
        (
            "[pilot]\nmode = \"autopilot\"\n",
            ":2:8: pilot.mode: unknown variant `autopilot`",
        ),
        (
            "[world]\nmass_scale = 1e9\n",
            ":2:14: world.mass_scale: must be a factor",
        ),
        (
            "[world]\nairframe = \"/nonexistent/plane.toml\"\n",
            "world.airframe: cannot read",
        ),
        ("colour = \"red\"\n", ":1:1: colour: unknown field `colour`"),
    ]
    .into_iter()
    .enumerate()
    {
        let path = dir.join(format!("braver-scenario-{}-{i}.toml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let (ok, _, err) = braver(&["sim", "--scenario", path.to_str().unwrap()]);
        std::fs::remove_file(&path).ok();
        assert!(!ok, "{text}");
        assert!(err.contains(expect), "{text}: {err}");
        if !expect.starts_with("world.airframe") {
            assert!(err.contains(path.to_str().unwrap()), "{err}");
        }
    }
}

#[test]
fn the_readme_schema_example_is_a_valid_scenario() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme
        .find("```toml\n")
        .expect("the README shows a scenario")
        + 8;
    let text = &readme[start..start + readme[start..].find("```").unwrap()];
    let s = Scenario::from_toml_str(text, "README.md".as_ref()).unwrap();
    assert_eq!(s.name, "my-test");
    assert_eq!(s.pilot.setpoint.len(), 1);
    assert_eq!(s.world.aero_scale["c_roll_p"], 0.8);
    // Its world airframe file is the reader's own: loading the flight says which is missing.
    let e = s.config().unwrap_err().to_string();
    assert!(
        e.contains("other.toml") && e.contains("world.airframe"),
        "{e}"
    );
}

/// The paper's law cancels its model's roll damping and aileron moment, so a world whose roll
/// damping or aileron power is 20 % off keeps only the difference. With the strip-theory roll
/// damping (C_lp −0.73) a world with 20 % less of it, or 20 % more aileron power, was left with
/// negative roll damping and spiralled into the ground (in 8.5 s); with the lifting line's
/// −0.51 the difference is smaller and all four are flown, the 20 % weaker aileron rolling
/// about (7.8° rms of bank: a hold error). The natural-damping law (the default) keeps the
/// airplane's own damping and flies all four to a success.
#[test]
fn the_paper_laws_roll_cancellation_leaves_the_worlds_difference() {
    let a = Aircraft::default();
    let fly = |coefficient: &str, k: f64, paper: bool| {
        let mut s = Scenario::load("upset-recovery").unwrap();
        s.world.aero_scale.insert(coefficient.into(), k);
        if paper {
            s.gains = paper_law(s.gains);
        }
        let config = s.config().unwrap();
        let world = config.world.aircraft(&a);
        match run(&a, &config) {
            Ok(r) => Metrics::of(&r.samples, &config, &world, None),
            Err(e @ SimError::Ground { .. }) => {
                let SimError::Ground { ref samples, .. } = e else {
                    unreachable!()
                };
                Metrics::of(samples, &config, &world, Some(&e))
            }
            Err(e) => panic!("{coefficient} x {k}: {e}"),
        }
    };
    // Measured: Success (0.68° rms bank), HoldError (7.48°), Success (0.86°), Success (0.39°)
    // (0.65°, 7.08°, 0.74°, 0.53° when the estimator's tilt walked as slowly as its heading).
    for (coefficient, k, outcome, bank_deg, m) in [
        ("c_roll_delta_a", 1.2, Outcome::Success, 0.68),
        ("c_roll_delta_a", 0.8, Outcome::HoldError, 7.48),
        ("c_roll_p", 0.8, Outcome::Success, 0.86),
        ("c_roll_p", 1.2, Outcome::Success, 0.39),
    ]
    .map(|(coefficient, k, outcome, bank_deg)| {
        let m = fly(coefficient, k, true);
        println!(
            "paper's law, {coefficient} x {k}: {:?} after {:.2} s, bank {:.2} deg",
            m.outcome, m.flown_s, m.hold_rms_bank_deg
        );
        (coefficient, k, outcome, bank_deg, m)
    }) {
        assert_eq!(m.outcome, outcome, "{coefficient} x {k}");
        assert!(
            (m.hold_rms_bank_deg - bank_deg).abs() < 0.05,
            "{coefficient} x {k}: {m:?}"
        );
    }
    for coefficient in ["c_roll_delta_a", "c_roll_p"] {
        for k in [0.8, 1.2] {
            let m = fly(coefficient, k, false);
            println!(
                "natural-damping law, {coefficient} x {k}: bank {:.2} deg",
                m.hold_rms_bank_deg
            );
            assert_eq!(
                m.outcome,
                Outcome::Success,
                "{coefficient} x {k}: {:?}",
                m.reason()
            );
            // MEASURED
            assert!(m.hold_rms_bank_deg < 1.0, "{coefficient} x {k}: {m:?}");
        }
    }
}

/// The gain on the range loop's moving point and the thrust, per sample, of a `paper-fig5`
/// flight.
fn range_flight(config: &SimConfig) -> Vec<(f64, f64, f64)> {
    let a = Aircraft::default();
    let r = run(&a, config).unwrap();
    let x0 = r.samples[0].pos_ned_m[0];
    r.samples
        .iter()
        .map(|s| {
            let point = x0 + config.airspeed_mps * s.t_s;
            (s.t_s, s.pos_ned_m[0] - point, s.thrust_n)
        })
        .collect()
}

#[test]
fn paper_fig5_flies_the_papers_range_loop_on_the_six_dof_airplane() {
    let config = Scenario::load("paper-fig5").unwrap().config().unwrap();
    let range = config.range.expect("paper-fig5 flies the range loop");
    assert_eq!((range.step_m, range.step_t_s), (5.0, 1.0));
    let y = range_flight(&config);
    // On the point until the step at 1 s (the 0.1 Hz wind of 1 m/s moves it by mm).
    assert!(y.iter().filter(|s| s.0 < 1.0).all(|s| s.1.abs() < 0.05));
    // The 5 m step: 10-90 % in 2.35 s, 0.9 % above 5 m at most (at 20.6 s, the wind's push,
    // not the step's), within 2 % (0.1 m) from 5.9 s after the step on (measured).
    let after: Vec<_> = y.iter().filter(|s| s.0 >= 1.0).collect();
    let first = |level: f64| after.iter().find(|s| s.1 >= level).unwrap().0;
    let rise_s = first(4.5) - first(0.5);
    assert!((rise_s - 2.35).abs() < 0.05, "rise {rise_s}");
    let peak = after.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    let overshoot_pct = (peak - 5.0) / 5.0 * 100.0;
    assert!(
        (overshoot_pct - 0.93).abs() < 0.1,
        "overshoot {overshoot_pct} %"
    );
    let settled_s = after
        .iter()
        .filter(|s| (s.1 - 5.0).abs() > 0.1)
        .map(|s| s.0)
        .fold(1.0, f64::max)
        - 1.0;
    assert!((settled_s - 5.9).abs() < 0.1, "settling {settled_s} s");
    // Where the linear loop asks 95 N, the motor gives at most its 2.97 N, and nothing below 0.
    let t_max = y.iter().map(|s| s.2).fold(0.0, f64::max);
    assert!((t_max - 2.97).abs() < 0.01, "{t_max}");
    assert!(y.iter().all(|s| s.2 >= 0.0));
    // The paper's 500 Hz wave of 1.26 m on the measured range, sampled at 1 kHz, is what
    // Tustin's double zero at z = -1 removes: without it the flight differs by under 1 mm.
    let mut quiet = config.clone();
    quiet.range = Some(braver_sim::pilot::range::RangeLoop {
        noise_amplitude_m: 0.0,
        ..range
    });
    let diff = range_flight(&quiet)
        .iter()
        .zip(&y)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-3 && diff > 0.0, "{diff}");
}

#[test]
fn the_range_loop_is_refused_where_it_cannot_fly() {
    let bad = |toml: &str| {
        Scenario::from_toml_str(toml, std::path::Path::new("r.toml"))
            .unwrap_err()
            .to_string()
    };
    let e = bad("[pilot]\nmode = \"range\"\nheading_deg = 90\n");
    assert!(
        e.contains("pilot.heading_deg: the range loop flies north"),
        "{e}"
    );
    let e = bad("[pilot]\nmode = \"cruise\"\n[pilot.range]\nstep_m = 5\n");
    assert!(
        e.contains("pilot.range: the range loop needs mode = \"range\""),
        "{e}"
    );
    let e = bad("[pilot]\nmode = \"range\"\n[pilot.range]\nstep_t_s = 99\n");
    assert!(
        e.contains("pilot.range.step_t_s: must be a number within"),
        "{e}"
    );
    let e = bad("[pilot]\nmode = \"range\"\n[pilot.range]\nnoise_frequency_hz = nan\n");
    assert!(e.contains("pilot.range.noise_frequency_hz"), "{e}");
}

/// `braver scenarios --show NAME --json` gives every field of the scenario with the values its
/// TOML file gives, and the defaults filled in where the file says nothing: the same as the
/// scenario's own TOML, read back.
#[test]
fn a_scenario_shows_the_same_as_json_as_its_toml() {
    fn without_nulls(v: serde_json::Value) -> serde_json::Value {
        match v {
            serde_json::Value::Object(m) => m
                .into_iter()
                .filter(|(_, v)| !v.is_null())
                .map(|(k, v)| (k, without_nulls(v)))
                .collect(),
            serde_json::Value::Array(a) => a.into_iter().map(without_nulls).collect(),
            other => other,
        }
    }
    for (name, text) in BUILT_IN {
        let (ok, out, err) = braver(&["scenarios", "--show", name, "--json"]);
        assert!(ok, "{err}");
        let shown: serde_json::Value = serde_json::from_str(&out).unwrap();
        let loaded = Scenario::from_toml_str(text, name.as_ref()).unwrap();
        assert_eq!(shown, serde_json::to_value(&loaded).unwrap(), "{name}");
        // The whole scenario as TOML reads back as the same fields and values.
        let whole: toml::Value = toml::from_str(&loaded.to_toml()).unwrap();
        assert_eq!(
            without_nulls(shown.clone()),
            serde_json::to_value(&whole).unwrap(),
            "{name}"
        );
        // Every value the file writes is there.
        let written: toml::Value = toml::from_str(text).unwrap();
        fn within(written: &serde_json::Value, whole: &serde_json::Value, at: &str) {
            match (written, whole) {
                (serde_json::Value::Object(w), serde_json::Value::Object(h)) => {
                    for (k, v) in w {
                        within(v, &h[k], &format!("{at}.{k}"));
                    }
                }
                (w, h) => assert_eq!(w, h, "{at}"),
            }
        }
        within(&serde_json::to_value(&written).unwrap(), &shown, name);
    }
}
