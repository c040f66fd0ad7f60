//! The simulator's options as people give them (degrees, names, the CLI's flags and Python's
//! keyword arguments), parsed and bounded in one place, so that `braver sim` and
//! `braver.simulate` accept and refuse exactly the same flights.

use crate::sensors::SensorModel;
use crate::sim::{Pilot, SimConfig};
use braver_flight::mission::Mission;
use braver_flight::{Gains, Mode};
use nalgebra::Vector3;

/// The longest simulation, s: its samples are kept in memory (about 200 bytes per control
/// cycle, so an hour at 100 Hz is 72 MB).
pub const MAX_DURATION_S: f64 = 3600.0;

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
    /// Fly on the simulated sensors (else the true state).
    pub sensors: bool,
    /// Their error model: `realistic` or `white`.
    pub sensor_model: String,
    /// Also fly the rotational gusts.
    pub rotational_gusts: bool,
    /// The controller's gains.
    pub gains: Gains,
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
            sensors: true,
            sensor_model: "realistic".into(),
            rotational_gusts: false,
            gains: Gains::default(),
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

fn within(
    flag: &'static str,
    keyword: &'static str,
    v: f64,
    lo: f64,
    hi: f64,
    unit: &str,
) -> Result<f64, OptionError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(OptionError {
            flag,
            keyword,
            message: format!("must be a number within {lo}..={hi} {unit}, got {v}"),
        })
    }
}

impl SimOptions {
    /// The simulation, or the first option out of bounds.
    pub fn config(&self) -> Result<SimConfig, OptionError> {
        let duration_s = within(
            "--duration",
            "duration_s",
            self.duration_s,
            0.0,
            MAX_DURATION_S,
            "s",
        )?;
        if duration_s == 0.0 {
            return Err(OptionError {
                flag: "--duration",
                keyword: "duration_s",
                message: "must be positive".into(),
            });
        }
        let airspeed_mps = within(
            "--airspeed",
            "airspeed_mps",
            self.airspeed_mps,
            1.0,
            60.0,
            "m/s",
        )?;
        let bank = within(
            "--bank-deg",
            "bank_deg",
            self.bank_deg,
            -180.0,
            180.0,
            "degrees",
        )?;
        let pitch = within(
            "--pitch-deg",
            "pitch_deg",
            self.pitch_deg,
            -80.0,
            80.0,
            "degrees",
        )?;
        let climb_m = within("--climb-m", "climb_m", self.climb_m, -1000.0, 1000.0, "m")?;
        let heading = within(
            "--heading-deg",
            "heading_deg",
            self.heading_deg,
            -360.0,
            360.0,
            "degrees",
        )?;
        for w in self.wind_ned_mps {
            within("--wind", "wind_ned_mps", w, -30.0, 30.0, "m/s per axis")?;
        }
        let w20 = within(
            "--turbulence",
            "turbulence_w20_mps",
            self.turbulence_w20_mps,
            0.0,
            30.0,
            "m/s",
        )?;
        let rate_err = |flag, keyword, message: String| OptionError {
            flag,
            keyword,
            message,
        };
        if !(10..=10_000).contains(&self.physics_rate_hz) {
            return Err(rate_err(
                "--physics-rate",
                "physics_rate_hz",
                format!("must be within 10..=10000 Hz, got {}", self.physics_rate_hz),
            ));
        }
        if !(1..=1000).contains(&self.control_rate_hz)
            || self.physics_rate_hz % self.control_rate_hz != 0
        {
            return Err(rate_err(
                "--control-rate",
                "control_rate_hz",
                format!(
                    "must be within 1..=1000 Hz and divide the physics rate {} Hz, got {}",
                    self.physics_rate_hz, self.control_rate_hz
                ),
            ));
        }
        let base = SimConfig::default();
        let heading_rad = heading.to_radians();
        let altitude_m = base.altitude_m + climb_m;
        let pilot = match self.pilot.as_str() {
            "cruise" | "auto" if self.mission.is_some() => {
                Pilot::Controller(Mode::Auto { airspeed_mps })
            }
            "auto" => {
                return Err(OptionError {
                    flag: "--pilot",
                    keyword: "pilot",
                    message: "auto needs a mission (--mission FILE, mission=...)".into(),
                });
            }
            "loiter" => Pilot::Controller(Mode::Loiter {
                altitude_m,
                airspeed_mps,
            }),
            "return" => Pilot::Controller(Mode::Return {
                altitude_m,
                airspeed_mps,
            }),
            "cruise" => Pilot::Controller(Mode::Cruise {
                altitude_m: base.altitude_m + climb_m,
                heading_rad,
                airspeed_mps,
            }),
            "level" => Pilot::Controller(Mode::Level { heading_rad }),
            "open-loop" => Pilot::OpenLoop,
            other => {
                return Err(OptionError {
                    flag: "--pilot",
                    keyword: "pilot",
                    message: format!(
                        "must be cruise, level, auto, loiter, return or open-loop, got {other:?}"
                    ),
                });
            }
        };
        let Some(model) = SensorModel::preset(&self.sensor_model) else {
            return Err(OptionError {
                flag: "--sensors",
                keyword: "sensor_model",
                message: format!("must be realistic or white, got {:?}", self.sensor_model),
            });
        };
        Ok(SimConfig {
            duration_s,
            physics_rate_hz: self.physics_rate_hz,
            control_rate_hz: self.control_rate_hz,
            airspeed_mps,
            initial_roll_rad: bank.to_radians(),
            initial_pitch_offset_rad: pitch.to_radians(),
            wind_ned_mps: Vector3::from(self.wind_ned_mps),
            turbulence_w20_mps: (w20 > 0.0).then_some(w20),
            seed: self.seed,
            rotational_gusts: self.rotational_gusts,
            pilot,
            sensors: self.sensors.then_some(model),
            gains: self.gains,
            mission: self.mission,
            ..base
        })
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
