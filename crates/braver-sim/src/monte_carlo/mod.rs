//! Monte Carlo campaigns: many flights of one scenario, each with the simulated airplane, the
//! wind and the sensors dispersed (the flight controller keeps its nominal model), flown in
//! parallel on every core (rayon), with each run's metrics ([`crate::metrics`]) and the
//! parameters it drew, so that any run can be flown again exactly ([`run_config`]).
//!
//! Run `i` of a campaign with seed `s` draws its parameters from its own generator seeded by
//! `splitmix64(s, i)`: the results do not depend on the number of workers or on how the runs
//! are cut into chunks (Python spreads chunks over a Dask cluster with [`Campaign::fly_range`]).
//!
//! Dispersions, by name (a relative standard deviation `σ` draws a factor `1 + σ·N(0, 1)`;
//! `uniform:LO:HI` draws a factor uniformly in `[LO, HI]`; `normal:SIGMA` is the same as `σ`):
//!
//! | name | what it disperses |
//! | --- | --- |
//! | `mass`, `inertia` | factors on the world's mass, on all its inertias |
//! | `cg` | the C.G. shift aft, in chord fractions: `σ` is absolute, `uniform:LO:HI` a range |
//! | `aero` | every coefficient of [`COEFFICIENTS`] by its own factor |
//! | `aero.NAME` | one coefficient (`aero.c_roll_p`), instead of `aero`'s draw for it |
//! | `wind` | mean wind north and east added, m/s: `σ` absolute, `uniform:LO:HI` a range |
//! | `turbulence` | factor on the Dryden intensity |
//! | `turbulence_seed` | each run its own turbulence and sensor-noise seed (the value is ignored) |
//! | `sensors` | the `white` model: one factor on every noise; the `realistic` model: each of its error parameters ([`SENSOR_PARAMETERS`]: the GPS's Gauss–Markov and white σ, the gyro and accelerometer bias σ and noise, the magnetometer's offset σ and hard iron, the Pitot's scale, offset σ and noise) by its own factor |
//! | `sensors.NAME` | one realistic-model parameter (`sensors.pitot.scale`), instead of `sensors`' draw for it |
//! | `gains.NAME` | factor on one of the controller's gains (`gains.roll_ks1`, a parameter of the `[gains]` table or the L1 guidance), kept within its range ([`controller`]) |
//! | `estimator.NAME` | factor on one of the estimator's settings (`estimator.gps_latency_s`, [`ESTIMATOR_PARAMETERS`]) |
//!
//! The controller flies its nominal model of the airplane, but with the dispersed gains and
//! estimator settings: a gain study is a campaign whose run table holds each run's factors.
//!
//! The realistic model's constant errors (each gyro's and accelerometer's bias, the Pitot's
//! offset, the heading offset) are drawn by the sensor suite from the run's seed with the
//! dispersed σ: a run's factors and seed give them again exactly.

use crate::config::{SimConfig, SimError};
use crate::metrics::{Metrics, Outcome};
use crate::run::run;
use crate::world::sensor_models::RealisticModel;
use crate::world::sensors::SensorModel;
use braver_dynamics::Aircraft;
use braver_dynamics::dispersion::{COEFFICIENTS, Dispersion};
use braver_dynamics::seeded::sim_rng;
use controller::{
    ESTIMATOR_PARAMETERS, GAIN_SLOTS, estimator_index, gain_factors, gain_index, gain_names,
    scale_estimator, scale_gains,
};
use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// The most runs in one campaign.
pub const MAX_RUNS: usize = 10_000_000;

/// How a dispersed quantity is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Distribution {
    /// Normal: a factor `1 + σ·N(0, 1)` (or, for `cg` and `wind`, an offset `σ·N(0, 1)`).
    Normal {
        /// The standard deviation.
        sigma: f64,
    },
    /// Uniform in `[lo, hi]` (a factor, or for `cg` and `wind` an offset).
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// What can be dispersed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Target {
    /// Mass factor.
    Mass,
    /// Inertia factor.
    Inertia,
    /// C.G. shift, chord.
    Cg,
    /// Every coefficient.
    Aero,
    /// One coefficient, by its index in [`COEFFICIENTS`].
    Coefficient(usize),
    /// Mean wind north and east, m/s.
    Wind,
    /// Dryden intensity factor.
    Turbulence,
    /// A seed per run.
    TurbulenceSeed,
    /// Sensor noise factor (white model), or every realistic-model parameter's factor.
    Sensors,
    /// One realistic-model parameter's factor, by its index in [`SENSOR_PARAMETERS`].
    SensorParameter(usize),
    /// One gain's factor, by its index in braver-flight's parameter table.
    Gain(usize),
    /// One estimator setting's factor, by its index in [`ESTIMATOR_PARAMETERS`].
    Estimator(usize),
}

/// The realistic sensor model's error parameters that `sensors` disperses, by their names in a
/// scenario's `[sensors]` table.
pub const SENSOR_PARAMETERS: [&str; 15] = [
    "gps.horizontal_sigma_m",
    "gps.vertical_sigma_m",
    "gps.white_horizontal_m",
    "gps.white_vertical_m",
    "gps.velocity_sigma_mps",
    "ahrs.gyro_bias_sigma_radps",
    "ahrs.gyro_noise_radps",
    "ahrs.accel_bias_sigma_mps2",
    "ahrs.accel_noise_mps2",
    "ahrs.heading_offset_sigma_rad",
    "ahrs.heading_hard_iron_rad",
    "ahrs.angle_noise_rad",
    "pitot.scale",
    "pitot.offset_sigma_pa",
    "pitot.noise_pa",
];

/// The realistic-model parameter `SENSOR_PARAMETERS[i]`.
fn sensor_parameter(m: &mut RealisticModel, i: usize) -> &mut f64 {
    match i {
        0 => &mut m.gps.horizontal_sigma_m,
        1 => &mut m.gps.vertical_sigma_m,
        2 => &mut m.gps.white_horizontal_m,
        3 => &mut m.gps.white_vertical_m,
        4 => &mut m.gps.velocity_sigma_mps,
        5 => &mut m.ahrs.gyro_bias_sigma_radps,
        6 => &mut m.ahrs.gyro_noise_radps,
        7 => &mut m.ahrs.accel_bias_sigma_mps2,
        8 => &mut m.ahrs.accel_noise_mps2,
        9 => &mut m.ahrs.heading_offset_sigma_rad,
        10 => &mut m.ahrs.heading_hard_iron_rad,
        11 => &mut m.ahrs.angle_noise_rad,
        12 => &mut m.pitot.scale,
        13 => &mut m.pitot.offset_sigma_pa,
        _ => &mut m.pitot.noise_pa,
    }
}

/// A campaign's dispersions, checked.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Dispersions(Vec<(Target, Distribution)>);

/// A dispersion that cannot be used, naming it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("dispersion {name:?}: {message}")]
pub struct DispersionError {
    /// The dispersion's name.
    pub name: String,
    /// What is wrong.
    pub message: String,
}

impl Dispersions {
    /// Adds the dispersion `name` with `dist`, checking both.
    pub fn add(&mut self, name: &str, dist: Distribution) -> Result<(), DispersionError> {
        let err = |message: String| DispersionError {
            name: name.into(),
            message,
        };
        let target = match name {
            "mass" => Target::Mass,
            "inertia" => Target::Inertia,
            "cg" => Target::Cg,
            "aero" => Target::Aero,
            "wind" => Target::Wind,
            "turbulence" => Target::Turbulence,
            "turbulence_seed" => Target::TurbulenceSeed,
            "sensors" => Target::Sensors,
            _ => match (
                name.strip_prefix("aero.")
                    .and_then(Dispersion::coefficient_index),
                name.strip_prefix("sensors.")
                    .and_then(|n| SENSOR_PARAMETERS.iter().position(|p| *p == n)),
                name.strip_prefix("gains.").and_then(gain_index),
                name.strip_prefix("estimator.").and_then(estimator_index),
            ) {
                (Some(i), ..) => Target::Coefficient(i),
                (_, Some(i), ..) => Target::SensorParameter(i),
                (_, _, Some(i), _) => Target::Gain(i),
                (.., Some(i)) => Target::Estimator(i),
                _ => {
                    return Err(err(format!(
                        "unknown; known: mass, inertia, cg, aero, aero.NAME ({}), wind, turbulence, turbulence_seed, sensors, sensors.NAME ({}), gains.NAME ({}), estimator.NAME ({})",
                        COEFFICIENTS.map(|(n, _)| n).join(", "),
                        SENSOR_PARAMETERS.join(", "),
                        gain_names().map(|(_, n)| n).collect::<Vec<_>>().join(", "),
                        ESTIMATOR_PARAMETERS.join(", ")
                    )));
                }
            },
        };
        let offset = matches!(target, Target::Cg | Target::Wind);
        let bound = match target {
            Target::Cg => 0.5,
            Target::Wind => 30.0,
            _ => 10.0,
        };
        match dist {
            Distribution::Normal { sigma } => {
                let hi = if offset { bound } else { 1.0 };
                if !(sigma.is_finite() && (0.0..=hi).contains(&sigma)) {
                    return Err(err(format!(
                        "the standard deviation must be within 0..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(sigma)
                    )));
                }
            }
            Distribution::Uniform { lo, hi } => {
                let (min, max) = if offset { (-bound, bound) } else { (0.1, 10.0) };
                if !(lo.is_finite() && hi.is_finite() && min <= lo && lo <= hi && hi <= max) {
                    return Err(err(format!(
                        "uniform needs {min} <= lo <= hi <= {max}, got {}..{}",
                        braver_dynamics::toml_location::show_number(lo),
                        braver_dynamics::toml_location::show_number(hi)
                    )));
                }
            }
        }
        if self.0.iter().any(|(t, _)| *t == target) {
            return Err(err("given twice".into()));
        }
        self.0.push((target, dist));
        self.0.sort_by_key(|(t, _)| *t);
        Ok(())
    }

    /// Parses `NAME=SIGMA`, `NAME=normal:SIGMA` or `NAME=uniform:LO:HI` (the CLI's form).
    pub fn add_spec(&mut self, spec: &str) -> Result<(), DispersionError> {
        let (name, value) = spec.split_once('=').ok_or_else(|| DispersionError {
            name: spec.into(),
            message: "expected NAME=SIGMA, NAME=normal:SIGMA or NAME=uniform:LO:HI".into(),
        })?;
        let bad = |what: &str| DispersionError {
            name: name.into(),
            message: format!("cannot read {what:?} as a number in {value:?}"),
        };
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad(s));
        let parts: Vec<&str> = value.split(':').collect();
        let dist = match parts.as_slice() {
            [sigma] => Distribution::Normal { sigma: num(sigma)? },
            ["normal", sigma] => Distribution::Normal { sigma: num(sigma)? },
            ["uniform", lo, hi] => Distribution::Uniform {
                lo: num(lo)?,
                hi: num(hi)?,
            },
            _ => {
                return Err(DispersionError {
                    name: name.into(),
                    message: format!(
                        "expected SIGMA, normal:SIGMA or uniform:LO:HI, got {value:?}"
                    ),
                });
            }
        };
        self.add(name.trim(), dist)
    }
}

/// What one run drew.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunParams {
    /// The run's index in its campaign.
    pub index: usize,
    /// The turbulence and sensor-noise seed it flew.
    pub seed: u64,
    /// The world's dispersion (on top of the scenario's own `[world]`).
    pub dispersion: Dispersion,
    /// Mean wind north and east added, m/s.
    pub wind_ne_mps: [f64; 2],
    /// Factor on the Dryden intensity.
    pub turbulence_scale: f64,
    /// Factor on every sensor noise (the white sensor model).
    pub sensor_scale: f64,
    /// Factors on the realistic sensor model's parameters, in the order of
    /// [`SENSOR_PARAMETERS`].
    pub sensor_scales: [f64; SENSOR_PARAMETERS.len()],
    /// Factors on the controller's gains, in the order of braver-flight's parameter table
    /// (the set-points' stay 1).
    pub gain_scales: [f64; GAIN_SLOTS],
    /// Factors on the estimator's settings, in the order of [`ESTIMATOR_PARAMETERS`].
    pub estimator_scales: [f64; ESTIMATOR_PARAMETERS.len()],
}

impl RunParams {
    /// Run `index` flying `seed` with nothing dispersed.
    pub fn nominal(index: usize, seed: u64) -> RunParams {
        RunParams {
            index,
            seed,
            dispersion: Dispersion::default(),
            wind_ne_mps: [0.0; 2],
            turbulence_scale: 1.0,
            sensor_scale: 1.0,
            sensor_scales: [1.0; SENSOR_PARAMETERS.len()],
            gain_scales: [1.0; GAIN_SLOTS],
            estimator_scales: [1.0; ESTIMATOR_PARAMETERS.len()],
        }
    }
}

/// One run: what it drew and what it achieved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunResult {
    /// What it drew.
    pub params: RunParams,
    /// What it achieved.
    pub metrics: Metrics,
}

/// Why a campaign stopped.
#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    /// A run could not start (no trim of the controller's model, a bad configuration).
    #[error("run {index}: {source}")]
    Run {
        /// Which run.
        index: usize,
        /// Why.
        source: SimError,
    },
    /// The caller asked to stop.
    #[error("interrupted after {done} runs")]
    Interrupted {
        /// Runs finished.
        done: usize,
    },
    /// A dispersion the scenario cannot take.
    #[error("{0}")]
    Unsupported(String),
    /// The worker pool could not be built.
    #[error("workers: {0}")]
    Pool(String),
}

/// The seed of run `index` of a campaign seeded `seed` (SplitMix64 of both).
pub fn run_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    for _ in 0..2 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

/// The parameters run `index` draws.
pub fn draw(base: &SimConfig, dispersions: &Dispersions, seed: u64, index: usize) -> RunParams {
    let mut rng = sim_rng(run_seed(seed, index));
    let mut p = RunParams::nominal(index, base.seed);
    let realistic = matches!(base.sensors, Some(SensorModel::Realistic(_)));
    let mut sample = |d: &Distribution, offset: bool| -> f64 {
        match *d {
            Distribution::Normal { sigma } => {
                let n: f64 = rng.sample(StandardNormal);
                // A factor stays within the model's bounds (0.1..=10) even in a far tail.
                if offset {
                    sigma * n
                } else {
                    (1.0 + sigma * n).clamp(0.1, 10.0)
                }
            }
            Distribution::Uniform { lo, hi } => lo + (hi - lo) * rng.random::<f64>(),
        }
    };
    for (target, d) in &dispersions.0 {
        match target {
            Target::Mass => p.dispersion.mass_scale = sample(d, false),
            Target::Inertia => p.dispersion.inertia_scale = sample(d, false),
            Target::Cg => p.dispersion.cg_shift_chord = sample(d, true).clamp(-0.5, 0.5),
            Target::Aero => {
                for k in p.dispersion.aero_scale.iter_mut() {
                    *k = sample(d, false);
                }
            }
            Target::Coefficient(i) => p.dispersion.aero_scale[*i] = sample(d, false),
            Target::Wind => {
                p.wind_ne_mps = [sample(d, true), sample(d, true)].map(|w| w.clamp(-30.0, 30.0))
            }
            Target::Turbulence => p.turbulence_scale = sample(d, false),
            Target::TurbulenceSeed => p.seed = run_seed(seed ^ 0x7E5E_ED00, index),
            Target::Sensors if realistic => {
                for k in p.sensor_scales.iter_mut() {
                    *k = sample(d, false);
                }
            }
            Target::Sensors => p.sensor_scale = sample(d, false),
            Target::SensorParameter(i) => p.sensor_scales[*i] = sample(d, false),
            Target::Gain(i) => p.gain_scales[*i] = sample(d, false),
            Target::Estimator(i) => p.estimator_scales[*i] = sample(d, false),
        }
    }
    p
}

/// The configuration a run flies: `base` with its parameters applied (a run is flown again
/// exactly by flying this).
pub fn run_config(base: &SimConfig, p: &RunParams) -> SimConfig {
    let mut c = base.clone();
    let d = &mut c.world.dispersion;
    d.mass_scale *= p.dispersion.mass_scale;
    d.inertia_scale *= p.dispersion.inertia_scale;
    d.cg_shift_chord += p.dispersion.cg_shift_chord;
    for (k, f) in d.aero_scale.iter_mut().zip(p.dispersion.aero_scale) {
        *k *= f;
    }
    c.wind_ned_mps.x += p.wind_ne_mps[0];
    c.wind_ned_mps.y += p.wind_ne_mps[1];
    c.turbulence_w20_mps = c.turbulence_w20_mps.map(|w| w * p.turbulence_scale);
    if let Some(SensorModel::White(n)) = c.sensors.as_mut() {
        let k = p.sensor_scale;
        n.gps_position_m *= k;
        n.gps_velocity_mps *= k;
        n.ahrs_angle_rad *= k;
        n.ahrs_rate_radps *= k;
        n.ahrs_accel_mps2 *= k;
        n.pitot_pa *= k;
    }
    if let Some(SensorModel::Realistic(m)) = c.sensors.as_mut() {
        for (i, k) in p.sensor_scales.iter().enumerate() {
            *sensor_parameter(m, i) *= k;
        }
        // The Pitot's scale is a factor itself, kept within the model's bounds.
        m.pitot.scale = m.pitot.scale.clamp(0.5, 2.0);
    }
    scale_gains(&mut c.gains, &p.gain_scales);
    scale_estimator(&mut c.estimator, &p.estimator_scales);
    c.seed = p.seed;
    c
}

/// Why a run's configuration cannot be flown: a dispersed estimator setting outside the
/// estimator's check, naming it.
pub fn run_config_violation(config: &SimConfig) -> Option<String> {
    config
        .estimator
        .first_violation()
        .map(|(field, message)| format!("{field}: {message}"))
}

/// Flies one configuration to its metrics (a ground hit or a divergence is an outcome; a
/// run that cannot start is an error).
pub fn fly(aircraft: &Aircraft, config: &SimConfig) -> Result<Metrics, SimError> {
    let world = config.world.aircraft(aircraft);
    match run(aircraft, config) {
        Ok(r) => Ok(Metrics::of(&r.samples, config, &world, None)),
        Err(e @ (SimError::Ground { .. } | SimError::Diverged { .. })) => {
            let samples = match &e {
                SimError::Ground { samples, .. } | SimError::Diverged { samples, .. } => {
                    samples.as_slice()
                }
                _ => &[],
            };
            Ok(Metrics::of(samples, config, &world, Some(&e)))
        }
        Err(e) => Err(e),
    }
}

/// A campaign: a scenario's flight, flown by the controller's model `aircraft`, with
/// `dispersions` drawn from `seed`.
#[derive(Debug, Clone, Copy)]
pub struct Campaign<'a> {
    /// The controller's model (and the world's before dispersion).
    pub aircraft: &'a Aircraft,
    /// The scenario's flight.
    pub base: &'a SimConfig,
    /// What is dispersed.
    pub dispersions: &'a Dispersions,
    /// The campaign's seed.
    pub seed: u64,
}

/// Progress and cancellation shared with the caller: `done` counts finished runs as they
/// finish (for a progress bar); setting `cancel` stops the campaign at the next run.
#[derive(Debug, Default)]
pub struct Control {
    /// Runs finished.
    pub done: AtomicUsize,
    /// Stop at the next run.
    pub cancel: AtomicBool,
}

impl Campaign<'_> {
    /// Runs `range` of the campaign (all of it on one machine; a chunk on a cluster worker)
    /// on `workers` threads (`None`: every core), in index order.
    pub fn fly_range(
        &self,
        range: std::ops::Range<usize>,
        workers: Option<usize>,
        control: &Control,
    ) -> Result<Vec<RunResult>, CampaignError> {
        for (t, _) in &self.dispersions.0 {
            match (t, &self.base.sensors) {
                (Target::Sensors, None) => {
                    return Err(CampaignError::Unsupported(
                        "dispersion \"sensors\" needs the simulated sensors: the scenario has [sensors] simulated = false".into(),
                    ));
                }
                (Target::Estimator(i), None) => {
                    return Err(CampaignError::Unsupported(format!(
                        "dispersion \"estimator.{}\" needs the simulated sensors (the estimator flies on them): the scenario has [sensors] simulated = false",
                        ESTIMATOR_PARAMETERS[*i]
                    )));
                }
                (Target::SensorParameter(i), s)
                    if !matches!(s, Some(SensorModel::Realistic(_))) =>
                {
                    return Err(CampaignError::Unsupported(format!(
                        "dispersion \"sensors.{}\" is a parameter of the realistic sensor model: give the scenario [sensors] model = \"realistic\"",
                        SENSOR_PARAMETERS[*i]
                    )));
                }
                _ => {}
            }
        }
        let mut pool = rayon::ThreadPoolBuilder::new();
        if let Some(n) = workers {
            pool = pool.num_threads(n.max(1));
        }
        let pool = pool
            .build()
            .map_err(|e| CampaignError::Pool(e.to_string()))?;
        let results: Vec<Result<RunResult, CampaignError>> = pool.install(|| {
            range
                .into_par_iter()
                .map(|index| {
                    if control.cancel.load(Ordering::Relaxed) {
                        return Err(CampaignError::Interrupted {
                            done: control.done.load(Ordering::Relaxed),
                        });
                    }
                    let params = draw(self.base, self.dispersions, self.seed, index);
                    let config = run_config(self.base, &params);
                    if let Some(message) = run_config_violation(&config) {
                        return Err(CampaignError::Run {
                            index,
                            source: SimError::Config(message),
                        });
                    }
                    let metrics = fly(self.aircraft, &config)
                        .map_err(|source| CampaignError::Run { index, source })?;
                    control.done.fetch_add(1, Ordering::Relaxed);
                    Ok(RunResult { params, metrics })
                })
                .collect()
        });
        results.into_iter().collect()
    }
}

/// A campaign's result in a few numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Runs.
    pub runs: usize,
    /// Share of successes.
    pub success_rate: f64,
    /// Runs per outcome: success, hold_error, ground, diverged.
    pub outcomes: [(&'static str, usize); 4],
    /// Each dispersed parameter's correlation with failure (1 failed, 0 succeeded), largest
    /// magnitude first: which parameter matters most.
    pub failure_correlation: Vec<(String, f64)>,
}

/// Every dispersed parameter of a run, by name, to read or to set (the one list that
/// [`parameters`] and [`params_from`] share).
fn fields(p: &mut RunParams) -> Vec<(String, &mut f64)> {
    let d = &mut p.dispersion;
    let mut out: Vec<(String, &mut f64)> = vec![
        ("mass_scale".to_string(), &mut d.mass_scale),
        ("inertia_scale".to_string(), &mut d.inertia_scale),
        ("cg_shift_chord".to_string(), &mut d.cg_shift_chord),
    ];
    for ((name, _), k) in COEFFICIENTS.iter().zip(d.aero_scale.iter_mut()) {
        out.push((format!("aero_scale.{name}"), k));
    }
    let [n, e] = &mut p.wind_ne_mps;
    out.push(("wind_n_mps".into(), n));
    out.push(("wind_e_mps".into(), e));
    out.push(("turbulence_scale".into(), &mut p.turbulence_scale));
    out.push(("sensor_scale".into(), &mut p.sensor_scale));
    for (name, k) in SENSOR_PARAMETERS.iter().zip(p.sensor_scales.iter_mut()) {
        out.push((format!("sensor_scale.{name}"), k));
    }
    for (name, k) in gain_factors(&mut p.gain_scales) {
        out.push((format!("gain_scale.{name}"), k));
    }
    for (name, k) in ESTIMATOR_PARAMETERS
        .iter()
        .zip(p.estimator_scales.iter_mut())
    {
        out.push((format!("estimator_scale.{name}"), k));
    }
    out
}

/// The dispersed parameters of a run by name (what [`Summary::failure_correlation`] ranks).
pub fn parameters(p: &RunParams) -> Vec<(String, f64)> {
    fields(&mut p.clone())
        .into_iter()
        .map(|(name, v)| (name, *v))
        .collect()
}

/// A run's parameters from their values by name (the columns of [`parameters`], e.g. one row of
/// a campaign's table) and its seed: what [`run_config`] needs to fly it again. A missing or
/// out-of-range value is an error naming it.
pub fn params_from(
    index: usize,
    seed: u64,
    value: impl Fn(&str) -> Option<f64>,
) -> Result<RunParams, String> {
    let mut p = RunParams::nominal(index, seed);
    for (name, slot) in fields(&mut p) {
        let v = value(&name).ok_or_else(|| format!("needs {name} (a number)"))?;
        let (lo, hi) = if name.starts_with("wind") {
            (-60.0, 60.0)
        } else if name.starts_with("sensor_scale")
            || name.starts_with("gain_scale")
            || name.starts_with("estimator_scale")
            || name == "turbulence_scale"
        {
            (0.0, 10.0)
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
        if !(v.is_finite() && (lo..=hi).contains(&v)) {
            return Err(format!(
                "{name} out of range, got {}",
                braver_dynamics::toml_location::show_number(v)
            ));
        }
        *slot = v;
    }
    if let Some((field, message)) = p.dispersion.first_violation() {
        return Err(format!("{field}: {message}"));
    }
    Ok(p)
}

/// The summary of a campaign's runs.
pub fn summarize(runs: &[RunResult]) -> Summary {
    let n = runs.len();
    let failed: Vec<f64> = runs
        .iter()
        .map(|r| f64::from(u8::from(r.metrics.outcome != Outcome::Success)))
        .collect();
    let count = |o: Outcome| runs.iter().filter(|r| r.metrics.outcome == o).count();
    let mut corr = Vec::new();
    if let Some(first) = runs.first() {
        for (j, (name, _)) in parameters(&first.params).into_iter().enumerate() {
            let x: Vec<f64> = runs.iter().map(|r| parameters(&r.params)[j].1).collect();
            if let Some(c) = correlation(&x, &failed) {
                corr.push((name, c));
            }
        }
    }
    corr.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    Summary {
        runs: n,
        success_rate: count(Outcome::Success) as f64 / n.max(1) as f64,
        outcomes: [
            Outcome::Success,
            Outcome::HoldError,
            Outcome::Ground,
            Outcome::Diverged,
        ]
        .map(|o| (o.name(), count(o))),
        failure_correlation: corr,
    }
}

/// Pearson's correlation, `None` when either side does not vary.
fn correlation(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

pub mod controller;
pub mod runs_table;
pub use runs_table::{Column, table, to_csv};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_hostile_ones_are_refused_by_name() {
        let mut d = Dispersions::default();
        d.add_spec("mass=0.1").unwrap();
        d.add_spec("aero=uniform:0.8:1.2").unwrap();
        d.add_spec("aero.c_roll_p=normal:0.05").unwrap();
        d.add_spec("turbulence_seed=1").unwrap();
        assert_eq!(d.0.len(), 4);
        for bad in [
            "mass",
            "mass=nan",
            "mass=-0.1",
            "mass=1e308",
            "mass=uniform:1.2:0.8",
            "mass=uniform:0:2",
            "cg=0.9",
            "wind=uniform:-1e9:1",
            "aero.c_nope=0.1",
            "colour=0.1",
            "mass=gamma:2",
            "mass=uniform:a:b",
        ] {
            let mut d = Dispersions::default();
            let e = d.add_spec(bad).unwrap_err();
            let name = bad.split('=').next().unwrap();
            assert_eq!(e.name, name, "{bad}: {e}");
        }
        let mut d = Dispersions::default();
        d.add_spec("mass=0.1").unwrap();
        assert!(
            d.add_spec("mass=0.2")
                .unwrap_err()
                .message
                .contains("twice")
        );
    }

    #[test]
    fn draws_are_per_run_and_within_their_law() {
        let base = SimConfig::default();
        let mut d = Dispersions::default();
        d.add_spec("aero=uniform:0.8:1.2").unwrap();
        d.add_spec("mass=0.1").unwrap();
        d.add_spec("turbulence_seed=1").unwrap();
        let a = draw(&base, &d, 7, 3);
        assert_eq!(a, draw(&base, &d, 7, 3));
        assert_ne!(a, draw(&base, &d, 7, 4));
        assert_ne!(a.seed, draw(&base, &d, 7, 4).seed);
        let mut masses = Vec::new();
        for i in 0..2000 {
            let p = draw(&base, &d, 1, i);
            assert!(
                p.dispersion
                    .aero_scale
                    .iter()
                    .all(|k| (0.8..=1.2).contains(k))
            );
            masses.push(p.dispersion.mass_scale);
        }
        let mean = masses.iter().sum::<f64>() / 2000.0;
        let sd = (masses.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 1999.0).sqrt();
        // 2000 draws: the mean within 4 standard errors of 1, the sd within 5 % of 0.1.
        assert!((mean - 1.0).abs() < 4.0 * 0.1 / 2000f64.sqrt(), "{mean}");
        assert!((sd - 0.1).abs() < 0.005, "{sd}");
        // Without turbulence_seed every run flies the scenario's seed.
        let mut d = Dispersions::default();
        d.add_spec("mass=0.1").unwrap();
        assert_eq!(draw(&base, &d, 7, 4).seed, base.seed);
    }
}
