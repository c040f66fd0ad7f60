//! Monte Carlo campaigns: the same seed gives the same runs whatever the workers and the
//! chunking, any run flies again exactly from its recorded parameters, and the CLI's errors.

use braver_dynamics::Aircraft;
use braver_sim::SimConfig;
use braver_sim::metrics::Outcome;
use braver_sim::monte_carlo::{
    Campaign, Control, Dispersions, RunResult, fly, run_config, summarize,
};
use braver_sim::scenario::Scenario;
use std::sync::atomic::Ordering;

/// Upset recovery, cut to 4 s so a campaign is quick in a debug build.
fn short() -> SimConfig {
    let mut s = Scenario::load("upset-recovery").unwrap();
    s.duration_s = 4.0;
    s.config().unwrap()
}

fn dispersions() -> Dispersions {
    let mut d = Dispersions::default();
    for spec in [
        "aero=uniform:0.8:1.2",
        "mass=0.1",
        "cg=0.02",
        "turbulence_seed=1",
    ] {
        d.add_spec(spec).unwrap();
    }
    d
}

fn campaign(range: std::ops::Range<usize>, workers: usize) -> Vec<RunResult> {
    let (a, base, d) = (Aircraft::default(), short(), dispersions());
    let campaign = Campaign {
        aircraft: &a,
        base: &base,
        dispersions: &d,
        seed: 42,
    };
    let control = Control::default();
    let r = campaign
        .fly_range(range.clone(), Some(workers), &control)
        .unwrap();
    assert_eq!(control.done.load(Ordering::Relaxed), range.len());
    r
}

#[test]
fn the_same_seed_gives_the_same_runs_whatever_the_workers_and_chunks() {
    let one = campaign(0..8, 1);
    let two = campaign(0..8, 2);
    assert_eq!(one, two);
    let mut chunked = campaign(0..3, 2);
    chunked.extend(campaign(3..8, 1));
    assert_eq!(one, chunked);
    // Each run drew its own airplane and seed.
    assert!(one.windows(2).all(|w| w[0].params != w[1].params));
    assert!(one.iter().enumerate().all(|(i, r)| r.params.index == i));
    let s = summarize(&one);
    assert_eq!(s.runs, 8);
    assert_eq!(s.outcomes.iter().map(|(_, n)| n).sum::<usize>(), 8);
}

#[test]
fn a_run_flies_again_exactly_from_its_parameters() {
    let runs = campaign(0..4, 2);
    let a = Aircraft::default();
    for r in &runs {
        let again = fly(&a, &run_config(&short(), &r.params)).unwrap();
        assert_eq!(again, r.metrics);
    }
    // Undispersed, a campaign's runs are the scenario's flight.
    let (base, none) = (short(), Dispersions::default());
    let plain = Campaign {
        aircraft: &a,
        base: &base,
        dispersions: &none,
        seed: 42,
    }
    .fly_range(0..2, Some(2), &Control::default())
    .unwrap();
    let nominal = fly(&a, &short()).unwrap();
    assert!(plain.iter().all(|r| r.metrics == nominal));
    // 4 s is too short to settle from the upset: its hold errors are over their bounds.
    assert_eq!(nominal.outcome, Outcome::HoldError);
}

#[test]
fn a_cancelled_campaign_stops() {
    let (a, base, d) = (Aircraft::default(), short(), dispersions());
    let control = Control::default();
    control.cancel.store(true, Ordering::Relaxed);
    let r = Campaign {
        aircraft: &a,
        base: &base,
        dispersions: &d,
        seed: 1,
    }
    .fly_range(0..100, Some(2), &control);
    assert!(matches!(
        r,
        Err(braver_sim::monte_carlo::CampaignError::Interrupted { .. })
    ));
    assert_eq!(control.done.load(Ordering::Relaxed), 0);
}

#[test]
fn the_cli_runs_a_campaign_and_refuses_bad_input_by_name() {
    let braver = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_braver"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.success(),
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let dir = std::env::temp_dir();
    let scenario = dir.join(format!("braver-mc-{}.toml", std::process::id()));
    std::fs::write(&scenario, "duration_s = 2\n").unwrap();
    let csv = dir.join(format!("braver-mc-{}.csv", std::process::id()));
    let s = scenario.to_str().unwrap();
    let (ok, out, err) = braver(&[
        "monte-carlo",
        "--scenario",
        s,
        "-n",
        "4",
        "-d",
        "mass=0.05",
        "--json",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    // Not a terminal: no progress bar on stderr.
    assert!(!err.contains("runs"), "{err}");
    let summary: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(summary["summary"]["runs"], 4);
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(rows.lines().count(), 5);
    assert!(rows.starts_with("index,seed,outcome,reason,"));
    std::fs::remove_file(&csv).ok();
    for (args, expect) in [
        (vec!["-n", "0"], "--runs (-n) must be within"),
        (vec!["-n", "99999999999"], "--runs (-n) must be within"),
        (vec!["--workers", "0"], "--workers must be within"),
        (vec!["-d", "mass=nan"], "--dispersion: dispersion \"mass\""),
        (
            vec!["-d", "wings=0.1"],
            "--dispersion: dispersion \"wings\": unknown",
        ),
        (vec!["-d", "aero=uniform:1.2:0.8"], "uniform needs"),
        (vec!["--scenario", "no-such"], "no scenario \"no-such\""),
        (
            vec!["-n", "1", "--out", "/no/such/dir/runs.parquet"],
            "--out: writing /no/such/dir/runs.parquet",
        ),
    ] {
        let mut full = vec!["monte-carlo"];
        if args[0] != "--scenario" {
            full.extend(["--scenario", s]);
        }
        full.extend(args.iter());
        let (ok, _, err) = braver(&full);
        assert!(!ok && err.contains(expect), "{args:?}: {err}");
    }
    std::fs::remove_file(&scenario).ok();
}

#[test]
fn the_realistic_sensors_are_dispersed_and_each_run_flies_again_exactly() {
    use braver_sim::monte_carlo::{SENSOR_PARAMETERS, parameters, params_from};
    use braver_sim::world::sensors::SensorModel;
    let (a, base) = (Aircraft::default(), short());
    assert!(matches!(base.sensors, Some(SensorModel::Realistic(_))));
    let mut d = Dispersions::default();
    for spec in [
        "sensors=0.3",
        "sensors.pitot.scale=uniform:0.9:1.1",
        "turbulence_seed=1",
    ] {
        d.add_spec(spec).unwrap();
    }
    let runs = Campaign {
        aircraft: &a,
        base: &base,
        dispersions: &d,
        seed: 5,
    }
    .fly_range(0..3, Some(2), &Control::default())
    .unwrap();
    let pitot = SENSOR_PARAMETERS
        .iter()
        .position(|n| *n == "pitot.scale")
        .unwrap();
    for r in &runs {
        let k = &r.params.sensor_scales;
        // Each realistic parameter drew its own factor; the Pitot's scale from its own law;
        // the white model's one factor is not drawn.
        assert!(k.iter().all(|f| *f != 1.0), "{k:?}");
        assert!((0.9..=1.1).contains(&k[pitot]));
        assert_eq!(r.params.sensor_scale, 1.0);
        let c = run_config(&base, &r.params);
        let Some(SensorModel::Realistic(m)) = c.sensors else {
            panic!("the realistic model")
        };
        assert_eq!(m.gps.horizontal_sigma_m, 1.8 * k[0]);
        assert_eq!(m.pitot.scale, 0.95 * k[pitot]);
        // The run's table row, read back by name, is the run: it flies again exactly.
        let row = parameters(&r.params);
        assert!(
            row.iter()
                .any(|(n, _)| n == "sensor_scale.ahrs.gyro_bias_sigma_radps")
        );
        let p = params_from(r.params.index, r.params.seed, |name| {
            row.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
        })
        .unwrap();
        assert_eq!(p, r.params);
        assert_eq!(fly(&a, &run_config(&base, &p)).unwrap(), r.metrics);
    }
    // The dispersed sensors reach the flight.
    assert_ne!(runs[0].metrics, runs[1].metrics);
    // A missing or hostile value is named.
    let row = parameters(&runs[0].params);
    let get = |skip: &str, bad: f64| {
        let row = row.clone();
        let skip = skip.to_string();
        move |name: &str| {
            if name == skip {
                Some(bad)
            } else {
                row.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
            }
        }
    };
    let e = params_from(0, 1, get("sensor_scale.pitot.noise_pa", f64::NAN)).unwrap_err();
    assert!(
        e.starts_with("sensor_scale.pitot.noise_pa out of range"),
        "{e}"
    );
    let e = params_from(0, 1, get("sensor_scale.gps.vertical_sigma_m", 11.0)).unwrap_err();
    assert!(
        e.starts_with("sensor_scale.gps.vertical_sigma_m out of range"),
        "{e}"
    );
    // One parameter of the realistic model needs it; `sensors` needs simulated sensors.
    let mut white = base.clone();
    white.sensors = Some(SensorModel::White(Default::default()));
    let mut one = Dispersions::default();
    one.add_spec("sensors.gps.horizontal_sigma_m=0.2").unwrap();
    let e = Campaign {
        aircraft: &a,
        base: &white,
        dispersions: &one,
        seed: 1,
    }
    .fly_range(0..1, Some(1), &Control::default())
    .unwrap_err()
    .to_string();
    assert!(e.contains("realistic sensor model"), "{e}");
    let mut none = base.clone();
    none.sensors = None;
    let mut all = Dispersions::default();
    all.add_spec("sensors=0.1").unwrap();
    let e = Campaign {
        aircraft: &a,
        base: &none,
        dispersions: &all,
        seed: 1,
    }
    .fly_range(0..1, Some(1), &Control::default())
    .unwrap_err()
    .to_string();
    assert!(e.contains("needs the simulated sensors"), "{e}");
}
