//! The simulator's options as people give them (degrees, names, the CLI's flags and Python's
//! keyword arguments), converted into a [`Scenario`], which bounds them: `braver sim` and
//! `braver.simulate` accept and refuse exactly the same flights as a scenario file does, and
//! their errors name the flag and the keyword.

use crate::config::{Pilot, SimConfig};
use crate::scenario::{Initial, PilotMode, PilotToml, Rates, Scenario, SensorsToml, WindToml};
use braver_dynamics::multistep::Integrator;
use braver_flight::config::GainsConfig;
use braver_flight::estimator::EstimatorConfig;
use braver_flight::mission::Mission;
use braver_flight::{Gains, Mode};

pub use crate::config::{MAX_DURATION_S, MAX_STREAMED_DURATION_S};

/// A simulation as asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Length, s.
    pub duration_s: f64,
    /// Trim (and held) airspeed, m/s.
    pub airspeed_mps: f64,
    /// Initial bank, degrees.
    pub bank_deg: f64,
    /// Initial pitch away from trim, degrees.
    pub pitch_deg: f64,
    /// `cruise`, `level`, `auto`, `loiter`, `return` or `open-loop`.
    pub pilot: String,
    /// Altitude change to fly to in cruise, m.
    pub climb_m: f64,
    /// Heading to hold, degrees.
    pub heading_deg: f64,
    /// Mean wind north, east, down, m/s.
    pub wind_ned_mps: [f64; 3],
    /// Dryden wind speed at 20 ft, m/s (0: none).
    pub turbulence_w20_mps: f64,
    /// Seed of the turbulence and the sensor noise.
    pub seed: u64,
    /// Physics rate, Hz.
    pub physics_rate_hz: u32,
    /// Control rate, Hz.
    pub control_rate_hz: u32,
    /// How the physics steps (`--integrator`, `integrator=`).
    pub integrator: Integrator,
    /// Fly on the simulated sensors (else the true state).
    pub sensors: bool,
    /// Their error model: `realistic` or `white`.
    pub sensor_model: String,
    /// Also fly the rotational gusts.
    pub rotational_gusts: bool,
    /// The controller's gains (`--config`'s `[gains]`, `--attitude-law`, `--roll-gains`,
    /// `--pitch-gains`; `gains=`).
    pub gains: Gains,
    /// The navigation estimator (`--config`'s `[estimator]`; `estimator=`).
    pub estimator: EstimatorConfig,
    /// The mission (`--mission FILE`, `mission=`): flown in auto, the pilot a mission implies
    /// (`cruise`, the default, is taken as `auto` when there is one).
    pub mission: Option<Mission>,
}

impl Default for SimOptions {
    /// The main job.
    fn default() -> Self {
        Self {
            duration_s: 30.0,
            airspeed_mps: 7.0,
            bank_deg: 30.0,
            pitch_deg: 10.0,
            pilot: "cruise".into(),
            climb_m: 0.0,
            heading_deg: 0.0,
            wind_ned_mps: [0.0; 3],
            turbulence_w20_mps: 3.0,
            seed: 1,
            physics_rate_hz: 1000,
            control_rate_hz: 100,
            integrator: Integrator::Rk4,
            sensors: true,
            sensor_model: "realistic".into(),
            rotational_gusts: false,
            gains: Gains::default(),
            estimator: EstimatorConfig::default(),
            mission: None,
        }
    }
}

/// An option out of bounds, named as both front ends name it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{flag} ({keyword}) {message}")]
pub struct OptionError {
    /// The CLI flag, e.g. `--duration`.
    pub flag: &'static str,
    /// The Python keyword, e.g. `duration_s`.
    pub keyword: &'static str,
    /// What is wrong.
    pub message: String,
}

/// The option each scenario field is given by: (scenario field prefix, flag, keyword).
const FIELDS: [(&str, &str, &str); 17] = [
    ("duration_s", "--duration", "duration_s"),
    ("rates.physics_hz", "--physics-rate", "physics_rate_hz"),
    ("rates.control_hz", "--control-rate", "control_rate_hz"),
    ("initial.airspeed_mps", "--airspeed", "airspeed_mps"),
    ("pilot.airspeed_mps", "--airspeed", "airspeed_mps"),
    ("initial.bank_deg", "--bank-deg", "bank_deg"),
    ("initial.pitch_deg", "--pitch-deg", "pitch_deg"),
    ("pilot.altitude_m", "--climb-m", "climb_m"),
    ("pilot.heading_deg", "--heading-deg", "heading_deg"),
    ("wind.mean_ned_mps", "--wind", "wind_ned_mps"),
    (
        "wind.turbulence_w20_mps",
        "--turbulence",
        "turbulence_w20_mps",
    ),
    ("gains.roll", "--roll-gains", "roll_gains"),
    ("gains.pitch", "--pitch-gains", "pitch_gains"),
    ("gains.", "--config", "gains"),
    ("estimator.", "--config", "estimator"),
    ("sensors.model", "--sensors", "sensor_model"),
    ("", "--scenario", "scenario"),
];

impl SimOptions {
    /// The scenario these options describe (not yet checked).
    pub fn scenario(&self) -> Scenario {
        let base = Scenario::default();
        let mode = match self.pilot.as_str() {
            "cruise" => Some(PilotMode::Cruise),
            "level" => Some(PilotMode::Level),
            "open-loop" => Some(PilotMode::OpenLoop),
            _ => None,
        };
        Scenario {
            name: "options".into(),
            description: "braver sim's flags or braver.simulate's keywords".into(),
            duration_s: self.duration_s,
            seed: self.seed,
            rates: Rates {
                physics_hz: self.physics_rate_hz,
                control_hz: self.control_rate_hz,
                integrator: self.integrator,
            },
            initial: Initial {
                airspeed_mps: self.airspeed_mps,
                bank_deg: self.bank_deg,
                pitch_deg: self.pitch_deg,
                ..base.initial
            },
            pilot: PilotToml {
                mode: mode.unwrap_or(PilotMode::Cruise),
                altitude_m: Some(base.initial.altitude_m + self.climb_m),
                heading_deg: self.heading_deg,
                airspeed_mps: None,
                ..base.pilot
            },
            gains: GainsConfig::from_gains(&self.gains),
            estimator: self.estimator,
            wind: WindToml {
                mean_ned_mps: self.wind_ned_mps,
                turbulence_w20_mps: self.turbulence_w20_mps,
                rotational_gusts: self.rotational_gusts,
                ..base.wind
            },
            sensors: SensorsToml {
                simulated: self.sensors,
                model: self.sensor_model.clone(),
                ..base.sensors
            },
            ..base
        }
    }

    /// The simulation, or the first option out of bounds (checked by [`Scenario`], named
    /// here by flag and keyword).
    pub fn config(&self) -> Result<SimConfig, OptionError> {
        let pilot_error = |message: String| OptionError {
            flag: "--pilot",
            keyword: "pilot",
            message,
        };
        let guided = match self.pilot.as_str() {
            "cruise" if self.mission.is_some() => Some("auto"),
            "auto" if self.mission.is_none() => {
                return Err(pilot_error(
                    "auto needs a mission (--mission FILE, mission=...)".into(),
                ));
            }
            "auto" | "loiter" | "return" => Some(self.pilot.as_str()),
            "cruise" | "level" | "open-loop" => None,
            other => {
                return Err(pilot_error(format!(
                    "must be cruise, level, auto, loiter, return or open-loop, got {other:?}"
                )));
            }
        };
        if !(self.climb_m.is_finite() && self.climb_m.abs() <= 1000.0) {
            return Err(OptionError {
                flag: "--climb-m",
                keyword: "climb_m",
                message: format!(
                    "must be a number within -1000..=1000 m, got {}",
                    self.climb_m
                ),
            });
        }
        let mut config = self
            .scenario()
            .config_with(None)
            .map_err(|(field, message)| named(&field, message))?;
        // The guided modes take the cruise set-points the scenario checked.
        if let (
            Some(guided),
            Pilot::Controller(Mode::Cruise {
                altitude_m,
                airspeed_mps,
                ..
            }),
        ) = (guided, config.pilot)
        {
            config.pilot = Pilot::Controller(match guided {
                "auto" => Mode::Auto { airspeed_mps },
                "loiter" => Mode::Loiter {
                    altitude_m,
                    airspeed_mps,
                },
                _ => Mode::Return {
                    altitude_m,
                    airspeed_mps,
                },
            });
        }
        config.mission = self.mission;
        Ok(config)
    }
}

/// A scenario field's violation, named by the option that sets it.
pub fn named(field: &str, message: String) -> OptionError {
    let (_, flag, keyword) = FIELDS
        .iter()
        .find(|(prefix, _, _)| field.starts_with(prefix))
        .copied()
        .unwrap_or(("", "--scenario", "scenario"));
    let message = if flag == "--scenario" || flag == "--config" {
        format!("{field}: {message}")
    } else {
        message
    };
    OptionError {
        flag,
        keyword,
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_the_main_job() {
        assert_eq!(
            SimOptions::default().config().unwrap(),
            SimConfig::default()
        );
    }

    #[test]
    fn every_hostile_value_is_refused_by_name() {
        type Set = fn(&mut SimOptions, f64);
        let cases: [(&str, Set, &[f64]); 9] = [
            (
                "--duration (duration_s)",
                |o, v| o.duration_s = v,
                &[0.0, -1.0, 1e7, 1e308, f64::NAN, f64::INFINITY],
            ),
            (
                "--airspeed (airspeed_mps)",
                |o, v| o.airspeed_mps = v,
                &[0.0, -7.0, 1e308, f64::NAN],
            ),
            (
                "--bank-deg (bank_deg)",
                |o, v| o.bank_deg = v,
                &[1e308, f64::NAN, 181.0],
            ),
            (
                "--pitch-deg (pitch_deg)",
                |o, v| o.pitch_deg = v,
                &[90.0, f64::NAN],
            ),
            (
                "--climb-m (climb_m)",
                |o, v| o.climb_m = v,
                &[f64::NAN, f64::INFINITY, 1e308],
            ),
            (
                "--heading-deg (heading_deg)",
                |o, v| o.heading_deg = v,
                &[f64::NAN, 1e9],
            ),
            (
                "--wind (wind_ned_mps)",
                |o, v| o.wind_ned_mps[1] = v,
                &[f64::NAN, 100.0],
            ),
            (
                "--turbulence (turbulence_w20_mps)",
                |o, v| o.turbulence_w20_mps = v,
                &[-1.0, f64::NAN, 1e3],
            ),
            (
                "--control-rate (control_rate_hz)",
                |o, v| o.control_rate_hz = v as u32,
                &[0.0, 300.0, 2000.0],
            ),
        ];
        for (name, set, values) in cases {
            for &v in values {
                let mut o = SimOptions::default();
                set(&mut o, v);
                let e = o.config().unwrap_err().to_string();
                assert!(e.starts_with(name), "{name} = {v}: {e}");
            }
        }
        let o = SimOptions {
            pilot: "autopilot".into(),
            ..SimOptions::default()
        };
        assert_eq!(
            o.config().unwrap_err().to_string(),
            "--pilot (pilot) must be cruise, level, auto, loiter, return or open-loop, got \"autopilot\""
        );
        for bad in ["", "gaussian", "WHITE"] {
            let o = SimOptions {
                sensor_model: bad.into(),
                ..SimOptions::default()
            };
            assert_eq!(
                o.config().unwrap_err().to_string(),
                format!("--sensors (sensor_model) must be realistic or white, got {bad:?}")
            );
        }
    }
}
