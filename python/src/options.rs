//! The flight keywords that `simulate` and `Simulator` share, turned into one flight: either a
//! scenario (a built-in name or a file) or the keywords as [`SimOptions`], which bounds them.
//! The one place Python's flight keywords become a [`SimConfig`].

use braver::sim::SimConfig;
use braver::sim_options::SimOptions;
use braver_dynamics::multistep::Integrator;
use braver_flight::mission::Mission;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
            gains: braver_flight::Gains::default(),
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
