//! The flight keywords that `simulate` and `Simulator` share, turned into one flight: either a
//! scenario (a built-in name or a file) or the keywords as [`SimOptions`], which bounds them.
//! The one place Python's flight keywords become a [`SimConfig`].

use braver_dynamics::multistep::Integrator;
use braver_flight::config::GainsConfig;
use braver_flight::estimator::EstimatorConfig;
use braver_flight::mission::Mission;
use braver_sim::SimConfig;
use braver_sim::scenario::options::SimOptions;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

/// The flight keywords of `simulate` and `Simulator`, as Python gives them.
#[derive(Debug, Clone)]
pub struct FlightKeywords<'a> {
    pub duration_s: f64,
    pub airspeed_mps: f64,
    pub bank_deg: f64,
    pub pitch_deg: f64,
    pub pilot: &'a str,
    pub climb_m: f64,
    pub heading_deg: f64,
    pub wind_ned_mps: (f64, f64, f64),
    pub turbulence_w20_mps: f64,
    /// `None`: the default seed, or the scenario's own.
    pub seed: Option<u64>,
    pub physics_rate_hz: u32,
    pub control_rate_hz: u32,
    pub integrator: Integrator,
    pub sensors: bool,
    pub sensor_model: &'a str,
    pub rotational_gusts: bool,
    pub mission: Option<Mission>,
    pub gains: braver_flight::Gains,
    pub estimator: EstimatorConfig,
}

/// A dict of one of the configuration's tables (`[gains]`, `[estimator]`) by the table's own
/// names and units, as the TOML files write it: each entry is read alone first so that a wrong
/// name or type is named by its key (`gains.roll_ks1: ...`).
fn table_arg<T: serde::de::DeserializeOwned>(table: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{table} must be a dict of the [{table}] table's names, got {}",
            obj.get_type().name().map_or("?".into(), |n| n.to_string())
        ))
    })?;
    let mut entries = serde_json::Map::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .cast::<PyString>()
            .map_err(|_| PyTypeError::new_err(format!("{table}: the names must be str")))?
            .to_string();
        let field = format!("{table}.{key}");
        let value = if value.is_instance_of::<PyBool>() {
            serde_json::Value::Bool(value.extract()?)
        } else if let Ok(text) = value.cast::<PyString>() {
            serde_json::Value::String(text.to_string())
        } else if let Ok(x) = value.extract::<f64>() {
            serde_json::Number::from_f64(x)
                .map(serde_json::Value::Number)
                .ok_or_else(|| PyValueError::new_err(format!("{field} must be finite, got {x}")))?
        } else {
            return Err(PyTypeError::new_err(format!(
                "{field} must be a number, a bool or a str"
            )));
        };
        let one = serde_json::Value::Object([(key.clone(), value.clone())].into_iter().collect());
        serde_json::from_value::<T>(one)
            .map_err(|e| PyValueError::new_err(format!("{field}: {e}")))?;
        entries.insert(key, value);
    }
    serde_json::from_value(serde_json::Value::Object(entries))
        .map_err(|e| PyValueError::new_err(format!("{table}: {e}")))
}

/// The `gains` keyword: the controller's gains by the `[gains]` table's names (`None`: the
/// defaults), checked as the table is.
pub fn gains_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<braver_flight::Gains> {
    let Some(obj) = obj else {
        return Ok(braver_flight::Gains::default());
    };
    table_arg::<GainsConfig>("gains", obj)?
        .gains()
        .map_err(|(field, message)| PyValueError::new_err(format!("{field}: {message}")))
}

/// The `estimator` keyword: the navigation estimator by the `[estimator]` table's names
/// (`None`: the defaults), checked as the table is.
pub fn estimator_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<EstimatorConfig> {
    let Some(obj) = obj else {
        return Ok(EstimatorConfig::default());
    };
    let config = table_arg::<EstimatorConfig>("estimator", obj)?;
    match config.first_violation() {
        Some((field, message)) => Err(PyValueError::new_err(format!("{field}: {message}"))),
        None => Ok(config),
    }
}

/// The `integrator` keyword: "rk4" or "adams-bashforth-3".
pub fn integrator_arg(name: &str) -> PyResult<Integrator> {
    name.parse()
        .map_err(|e: String| PyValueError::new_err(format!("integrator {e}")))
}

impl FlightKeywords<'_> {
    /// The keywords as the simulator's options (not yet checked).
    pub fn options(&self) -> SimOptions {
        let (n, e, d) = self.wind_ned_mps;
        SimOptions {
            duration_s: self.duration_s,
            airspeed_mps: self.airspeed_mps,
            bank_deg: self.bank_deg,
            pitch_deg: self.pitch_deg,
            pilot: self.pilot.to_string(),
            climb_m: self.climb_m,
            heading_deg: self.heading_deg,
            wind_ned_mps: [n, e, d],
            turbulence_w20_mps: self.turbulence_w20_mps,
            seed: self.seed.unwrap_or(SimOptions::default().seed),
            physics_rate_hz: self.physics_rate_hz,
            control_rate_hz: self.control_rate_hz,
            integrator: self.integrator,
            sensors: self.sensors,
            sensor_model: self.sensor_model.to_string(),
            rotational_gusts: self.rotational_gusts,
            gains: self.gains,
            estimator: self.estimator,
            mission: self.mission,
        }
    }

    /// The flight: `scenario`'s (whose seed `seed` replaces when given; every other keyword
    /// must then stay at its default), or the keywords'. Errors name the keyword or the
    /// scenario's file, line and field.
    pub fn config(&self, scenario: Option<&str>) -> PyResult<SimConfig> {
        let Some(name) = scenario else {
            return self
                .options()
                .config()
                .map_err(|e| PyValueError::new_err(e.to_string()));
        };
        let seedless = SimOptions {
            seed: SimOptions::default().seed,
            ..self.options()
        };
        if seedless != SimOptions::default() {
            return Err(PyValueError::new_err(
                "scenario gives the whole flight: leave the flight keywords (duration_s, airspeed_mps, ...) at their defaults (seed may be given)",
            ));
        }
        let mut config = crate::monte_carlo::load_scenario(name, false)?
            .config()
            .map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
        if let Some(seed) = self.seed {
            config.seed = seed;
        }
        Ok(config)
    }
}
