//! `braver modes --handling`: the sweep's table and JSON, and its bad input named.

mod support;
use support::braver;

#[test]
fn the_sweep_gives_both_phases_at_every_airspeed() {
    let (ok, out, err) = braver(&["modes", "--handling", "--airspeeds", "7:12:2.5", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["rows"].as_array().unwrap();
    // 7, 9.5, 12 m/s, phases B and C.
    assert_eq!(rows.len(), 6);
    assert_eq!(rows[0]["airspeed_mps"], 7.0);
    assert_eq!(rows[1]["phase"], "C");
    assert_eq!(rows[5]["airspeed_mps"], 12.0);
    assert_eq!(rows[0]["checks"].as_array().unwrap().len(), 9);
    assert_eq!(
        rows[0]["checks"][1]["requirement"]["clause"],
        "3.2.2.1.1, CAP"
    );
    assert_eq!(rows[0]["checks"][1]["level"], 3);
    // Beside the verdict, the same modes as a Froude-scaled model of a 10 m airplane: the
    // short period's CAP of about 20 at 7 m/s (Level 3) is about 2.7 scaled, Level 1.
    let scaled = &rows[0]["froude_scaled"];
    assert_eq!(scaled["reference_span_m"], 10.0);
    assert_eq!(scaled["short_period_frequency_level"], 1);
    let cap = rows[0]["cap_per_g_s2"].as_f64().unwrap();
    let cap_scaled = scaled["cap_per_g_s2"].as_f64().unwrap();
    assert!(
        (cap_scaled / cap - 0.132).abs() < 1e-9,
        "{cap} {cap_scaled}"
    );
    let (ok, out, _) = braver(&["modes", "--handling", "--airspeeds", "10:10:1"]);
    assert!(
        ok && out.contains("scaled") && out.contains("Froude-scaled model"),
        "{out}"
    );
    let (ok, out, _) = braver(&["modes", "--handling", "--airspeeds", "4:6:1"]);
    assert!(ok && out.contains("no trim at 4 m/s"), "{out}");
    assert!(out.contains("MIL-F-8785C"), "{out}");
}

#[test]
fn bad_sweeps_are_named() {
    for (sweep, expect) in [
        ("7:12", "FROM:TO:STEP"),
        ("nan:12:1", "not finite"),
        ("7:12:0", "STEP must be positive"),
        ("7:12:-1", "STEP must be positive"),
        ("7:1e9:1", "within 1..=100"),
        ("12:7:1", "FROM <= TO"),
        ("1:100:0.001", "at most 1000"),
        ("a:b:c", "is not a number"),
    ] {
        let (ok, _, err) = braver(&["modes", "--handling", "--airspeeds", sweep]);
        assert!(
            !ok && err.contains("--airspeeds") && err.contains(expect),
            "{sweep}: {err}"
        );
    }
    let (ok, _, err) = braver(&["modes", "--airspeeds", "7:9:1"]);
    assert!(!ok && err.contains("--handling"), "{err}");
}
