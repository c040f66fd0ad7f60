//! `braver analyze`: the binary's numbers are the library's, the paper's claim is reproduced at
//! m ≈ 0.5 kg and not at the airframe's 0.7 kg, and bad input is a clear error.

use braver_control::discretize::{Method, discretize};
use braver_control::range::paper_loop;
use braver_control::{TransferFunction, margins};
use serde_json::Value;
use std::process::{Command, Output};

fn analyze(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_braver"))
        .arg("analyze")
        .args(args)
        .output()
        .expect("the braver binary runs")
}

fn analyze_json(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let out = analyze(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// Equal to the printed precision of JSON (the last bit may not round-trip).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-14 * b.abs().max(1e-300)
}

#[test]
fn default_is_the_airframe_mass_and_matches_the_library() {
    let j = analyze_json(&[]);
    let mass = braver_dynamics::Airframe::default().mass.mass_kg;
    assert_eq!(f(&j["mass_kg"]), mass);
    let m = margins(&paper_loop(mass).unwrap()).unwrap();
    let jm = &j["computed"]["margins"];
    let gc = jm["gain_crossovers"].as_array().unwrap();
    assert_eq!(gc.len(), m.gain_crossovers.len());
    assert!(close(
        f(&gc[0]["phase_margin_deg"]),
        m.gain_crossovers[0].phase_margin_deg
    ));
    let pc = jm["phase_crossovers"].as_array().unwrap();
    assert_eq!(pc.len(), 2, "the loop is conditionally stable");
    for (p, q) in pc.iter().zip(&m.phase_crossovers) {
        assert!(close(f(&p["omega_radps"]), q.omega_radps));
        assert!(close(f(&p["gain_margin_db"]), q.gain_margin_db));
    }
    // The claim needs about half a kilogram.
    let m_claim = f(&j["mass_that_gives_the_claimed_crossover_kg"]);
    assert!((m_claim - 0.5).abs() < 0.01, "{m_claim}");
    let step = &j["computed"]["closed_loop_step"];
    assert!(f(&step["settling_time_s"]) > 0.0 && f(&step["steady_state"]) == 1.0);
}

#[test]
fn half_a_kilogram_gives_the_papers_margins() {
    let j = analyze_json(&["--mass", "0.5"]);
    let jm = &j["computed"]["margins"];
    let gc = &jm["gain_crossovers"][0];
    assert!((f(&gc["omega_radps"]) - f(&j["claimed"]["crossover_radps"])).abs() < 0.05);
    assert!((f(&gc["phase_margin_deg"]) - f(&j["claimed"]["phase_margin_deg"])).abs() < 1.0);
    let upper = &jm["phase_crossovers"][1];
    assert!((f(&upper["gain_margin_db"]) - f(&j["claimed"]["gain_margin_db"])).abs() < 0.5);
    assert!((f(&j["computed"]["phase_at_4_21_radps_deg"]) + 134.0).abs() < 0.5);
}

#[test]
fn text_report_puts_the_claim_beside_the_computed_value() {
    let out = analyze(&["--rate", "100", "--delay-samples", "1"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("paper") && text.contains("computed"));
    assert!(text.contains("m ~ 0.5 kg"), "{text}");
    assert!(text.contains("Discrete loop at 100 Hz"));
    assert!(text.contains("1 sample(s) of delay"));
}

#[test]
fn typed_in_loop_with_a_rate_prints_the_library_discretisation() {
    let j = analyze_json(&[
        "--num", "1,2", "--den", "1,3,2,0", "--rate", "100", "--method", "zoh",
    ]);
    let l = TransferFunction::new(&[1.0, 2.0], &[1.0, 3.0, 2.0, 0.0]).unwrap();
    let d = discretize(&l, 100.0, Method::Zoh).unwrap();
    let num: Vec<f64> = j["discrete"]["loop"]["num"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert_eq!(num.len(), d.num.len());
    assert!(num.iter().zip(&d.num).all(|(a, b)| close(*a, *b)));
    let secs = j["discrete"]["loop"]["sections"].as_array().unwrap();
    let last: Vec<f64> = secs
        .last()
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert_eq!(
        &last[3..],
        &[1.0, -1.0, 0.0],
        "the integrator in its own section"
    );
    let m = margins(&l).unwrap();
    let gc = &j["margins"]["gain_crossovers"][0];
    assert!(close(
        f(&gc["omega_radps"]),
        m.gain_crossovers[0].omega_radps
    ));
}

#[test]
fn bad_input_is_a_clear_error() {
    let out = analyze(&["--num", "1", "--den", "0,1,2"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("leading coefficient"), "{err}");
    for rate in ["0", "-5"] {
        let out = analyze(&["--rate", rate]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--rate"));
    }
    let out = analyze(&[
        "--num", "1", "--den", "1,1", "--rate", "100", "--method", "euler",
    ]);
    assert!(!out.status.success());
}
