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
        "-d",
        "gains.roll_ks1=uniform:0.5:2",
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
    // The gain study's factors are a column, drawn per run within their law.
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|c| *c == "gain_scale.roll_ks1")
        .unwrap();
    for line in rows.lines().skip(1) {
        // Counted from the end: a reason may hold a comma, the numbers after it do not.
        let k: f64 = line
            .rsplit(',')
            .nth(header.len() - 1 - col)
            .unwrap()
            .parse()
            .unwrap();
        assert!((0.5..=2.0).contains(&k), "{line}");
    }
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
        (
            vec!["-d", "gains.roll_kp=0.1"],
            "--dispersion: dispersion \"gains.roll_kp\": unknown",
        ),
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

/// Flies `range` of the campaign of `base` with the dispersions `specs`, seeded `seed`.
fn fly_specs(
    base: &SimConfig,
    specs: &[&str],
    seed: u64,
    range: std::ops::Range<usize>,
) -> Result<Vec<RunResult>, braver_sim::monte_carlo::CampaignError> {
    let mut d = Dispersions::default();
    for spec in specs {
        d.add_spec(spec).unwrap();
    }
    Campaign {
        aircraft: &Aircraft::default(),
        base,
        dispersions: &d,
        seed,
    }
    .fly_range(range, Some(2), &Control::default())
}

#[test]
fn a_roll_gain_study_is_a_campaign() {
    use braver_sim::monte_carlo::{parameters, params_from};
    let (a, base) = (Aircraft::default(), short());
    // Seed 17's first four runs draw factors 0.35, 2.74, 3.69 and 1.23: across the range.
    let runs = fly_specs(&base, &["gains.roll_ks1=uniform:0.25:4"], 17, 0..4).unwrap();
    let factor = |r: &RunResult, column: &str| {
        parameters(&r.params)
            .into_iter()
            .find(|(n, _)| n == column)
            .unwrap()
            .1
    };
    let mut study: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            (
                factor(r, "gain_scale.roll_ks1"),
                r.metrics.hold_rms_bank_deg,
            )
        })
        .collect();
    study.sort_by(|x, y| x.0.total_cmp(&y.0));
    eprintln!("roll k_s1 factor, rms bank deg: {study:?}");
    // Only the roll gain differs between the runs (the same turbulence and sensor noise): the
    // stiffer the roll loop, the smaller the bank error, run by run; it levels off at 6.0°
    // from 2.7 times the gain on (measured: 10.63°, 5.82°, 5.32°, 5.30°; 10.50°, 5.79°, 5.30°,
    // 5.28° when the estimator's tilt walked as slowly as its heading; 11.74°, 6.58°, 6.0006°,
    // 6.0000° with the strip-theory lateral derivatives, before the barometer; 0.01° of slack
    // where it is level).
    assert!(
        study.windows(2).all(|w| w[1].1 < w[0].1 + 0.01),
        "the rms bank falls as the gain rises: {study:?}"
    );
    let (weakest, stiffest) = (study[0], study[study.len() - 1]);
    assert!((weakest.1 - 10.63).abs() < 0.1, "{study:?}");
    assert!((stiffest.1 - 5.30).abs() < 0.1, "{study:?}");
    for r in &runs {
        let c = run_config(&base, &r.params);
        let k = factor(r, "gain_scale.roll_ks1");
        assert_eq!(c.gains.attitude.ks1[2], base.gains.attitude.ks1[2] * k);
        assert_eq!(c.gains.attitude.ks1[1], base.gains.attitude.ks1[1]);
        // The row read back by name is the run: it flies again exactly.
        let row = parameters(&r.params);
        let p = params_from(r.params.index, r.params.seed, |name| {
            row.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
        })
        .unwrap();
        assert_eq!(p, r.params);
        assert_eq!(fly(&a, &run_config(&base, &p)).unwrap(), r.metrics);
    }
}

#[test]
fn estimator_settings_are_dispersed_and_checked_by_name() {
    use braver_sim::monte_carlo::{CampaignError, draw, parameters};
    let base = short();
    let specs = [
        "estimator.gps_latency_s=uniform:0.5:1.5",
        "gains.l1_period_s=0.1",
    ];
    let mut d = Dispersions::default();
    for spec in specs {
        d.add_spec(spec).unwrap();
    }
    for i in 0..20 {
        let p = draw(&base, &d, 5, i);
        let c = run_config(&base, &p);
        let k = parameters(&p)
            .into_iter()
            .find(|(n, _)| n == "estimator_scale.gps_latency_s")
            .unwrap()
            .1;
        assert!((0.5..=1.5).contains(&k));
        assert_eq!(c.estimator.gps_latency_s, base.estimator.gps_latency_s * k);
        assert_ne!(c.gains.guidance, base.gains.guidance);
        assert_eq!(c.gains.attitude, base.gains.attitude);
    }
    // A drawn setting the estimator refuses stops the campaign, naming the run and the setting.
    let e = fly_specs(&base, &["estimator.gps_latency_s=uniform:5:6"], 1, 0..2).unwrap_err();
    assert!(matches!(e, CampaignError::Run { index: 0, .. }), "{e}");
    assert!(e.to_string().contains("estimator.gps_latency_s"), "{e}");
    // Without simulated sensors there is no estimator to disperse.
    let mut truth = base.clone();
    truth.sensors = None;
    let e = fly_specs(&truth, &specs, 1, 0..1).unwrap_err();
    assert!(e.to_string().contains("estimator.gps_latency_s"), "{e}");
    // Unknown gains and settings, and the set-points (not gains), are refused by name.
    for bad in [
        "gains.roll_kp",
        "gains.airspeed_mps",
        "estimator.fly_estimated_airspeed",
    ] {
        let e = Dispersions::default()
            .add_spec(&format!("{bad}=0.1"))
            .unwrap_err();
        assert_eq!(e.name, bad);
        assert!(e.message.contains("gains.NAME (roll_ks1,"), "{e}");
    }
}
