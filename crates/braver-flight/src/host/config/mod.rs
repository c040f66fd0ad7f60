//! The onboard program's configuration file (`braver fly --config flight.toml`): devices,
//! control rate, mode and gains, home, failsafes, actuator channels, log and real-time set-up.
//! `configs/flight-example.toml` documents every field; `braver fly --print-config` writes the
//! defaults. Unknown fields are errors; every error names `file:line:col: table.field: message`,
//! as the airframe file's do.
//!
//! By concept: the sensor devices (`devices.rs`), the actuator channels and their driver
//! (`actuators.rs`), the `[gains]` table (`gains.rs`), the checks of every field
//! (`validation.rs`); the control table, the log and the whole file here.

use crate::core::controller::{AttitudeLaw, Gains, Mode};
use crate::core::health::FailsafeConfig;
use crate::core::home::Home;
use crate::core::params::{self, GAINS_TABLE_LEN, PARAMS, Param, Place};
use crate::core::replay::ReplaySetup;
use crate::host::rt::RtConfig;
use braver_dynamics::toml_location::TomlSpot;
use braver_io::airspeed::Ms4525;
use serde::{Deserialize, Serialize};
use std::path::Path;

mod actuators;
mod devices;
mod gains;
#[cfg(test)]
mod tests;
mod validation;

pub use actuators::*;
pub use devices::*;
pub use gains::*;

/// The mode flown once armed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// Control rate, Hz (1..=1000).
    pub rate_hz: u32,
    /// Trim airspeed the controller flies about, m/s.
    pub trim_airspeed_mps: f64,
    /// `cruise` (altitude, heading and airspeed holds) or `level`.
    pub mode: ModeName,
    /// Altitude above home to hold, m.
    pub altitude_m: f64,
    /// Heading to hold, degrees.
    pub heading_deg: f64,
    /// Airspeed to hold, m/s.
    pub airspeed_mps: f64,
}

/// The modes a configuration may name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeName {
    /// Altitude, heading and airspeed holds.
    Cruise,
    /// Wings level, trim pitch and throttle.
    Level,
}

/// The flight log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogConfig {
    /// MCAP file to write (`{t}` is replaced by the start time in seconds since the epoch).
    pub path: String,
}

/// The whole configuration of `braver fly`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlyConfig {
    /// The sensors.
    pub devices: Devices,
    /// Rate, mode and set-points.
    pub control: ControlConfig,
    /// The controller's gains.
    #[serde(default)]
    pub gains: GainsConfig,
    /// The NED origin; absent: the first good GPS fix.
    #[serde(default)]
    pub home: Option<Home>,
    /// Failsafe time-outs and actions.
    #[serde(default)]
    pub failsafe: FailsafeConfig,
    /// Servo and ESC output.
    pub actuators: Actuators,
    /// The flight log; absent: no log.
    #[serde(default)]
    pub log: Option<LogConfig>,
    /// Real-time priority, CPU and memory locking.
    #[serde(default)]
    pub rt: RtConfig,
    /// The MAVLink ground link; absent: none.
    #[serde(default)]
    pub mavlink: Option<crate::host::link_config::MavlinkConfig>,
    /// The navigation estimator's tuning and what the controller flies of it.
    #[serde(default)]
    pub estimator: crate::core::estimator::EstimatorConfig,
    /// The live view's Foxglove server; absent: none.
    #[serde(default)]
    pub foxglove: Option<crate::host::link_config::FoxgloveConfig>,
    /// The safety pilot's RC receiver: protocol, channel map, mode switch, RC loss
    /// ([`crate::core::rc::RcConfig`]); absent: none (its port is `devices.rc`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc: Option<crate::core::rc::RcConfig>,
    /// Set-point steps after the loop starts (`[[setpoint]]`: `t_s` and any of `altitude_m`,
    /// `heading_deg`, `airspeed_mps`), for bench and hardware-in-the-loop tests.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub setpoint: Vec<crate::core::schedule::SetPointToml>,
}

/// A configuration that cannot be used: the file error of every configuration file (its
/// file, line, column and field).
pub type ConfigError = braver_dynamics::toml_location::FileError;

impl Default for FlyConfig {
    /// The Braver as wired in docs/onboard.md: GPS on the Pi's UART, AHRS on a USB adapter, the
    /// Pitot sensor on I²C bus 1, a Maestro on a second USB adapter.
    fn default() -> Self {
        let surface = |function, index| Channel {
            function,
            index,
            min_us: 1000.0,
            center_us: 1500.0,
            max_us: 2000.0,
            reversed: false,
            travel_rad: default_travel(),
        };
        Self {
            devices: Devices {
                gps: SerialDevice {
                    path: "/dev/ttyAMA0".into(),
                    baud: 115_200,
                },
                ahrs: SerialDevice {
                    path: "/dev/ttyUSB0".into(),
                    baud: 115_200,
                },
                pitot: PitotDevice {
                    driver: PitotDriver::I2c,
                    bus: 1,
                    address: 0x28,
                    rate_hz: 10.0,
                    path: None,
                },
                startup_timeout_s: default_startup_timeout(),
                rc: None,
                baro: None,
            },
            control: ControlConfig {
                rate_hz: 100,
                trim_airspeed_mps: 7.0,
                mode: ModeName::Cruise,
                altitude_m: 50.0,
                heading_deg: 0.0,
                airspeed_mps: 7.0,
            },
            gains: GainsConfig::default(),
            home: None,
            failsafe: FailsafeConfig::default(),
            actuators: Actuators {
                driver: OutputDriver::Maestro,
                path: Some("/dev/ttyACM0".into()),
                baud: default_maestro_baud(),
                bus: 1,
                address: default_pca_address(),
                watchdog_timeout_s: default_watchdog_timeout_s(),
                channel: vec![
                    surface(Function::Aileron, 0),
                    surface(Function::Elevator, 1),
                    surface(Function::Rudder, 2),
                    Channel {
                        function: Function::Throttle,
                        index: 3,
                        min_us: 1000.0,
                        center_us: 1000.0,
                        max_us: 2000.0,
                        reversed: false,
                        travel_rad: 0.0,
                    },
                ],
            },
            log: Some(LogConfig {
                path: "braver-{t}.mcap".into(),
            }),
            rt: RtConfig::default(),
            mavlink: None,
            estimator: Default::default(),
            foxglove: None,
            rc: None,
            setpoint: Vec::new(),
        }
    }
}

impl FlyConfig {
    /// Reads and validates a configuration file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = braver_dynamics::toml_location::read_text(path)?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, ConfigError> {
        let invalid = |at: TomlSpot| ConfigError::at(origin, at);
        let config: FlyConfig =
            toml::from_str(text).map_err(|err| invalid(TomlSpot::of_parse_error(text, &err)))?;
        if let Some((field, message)) = config.first_violation() {
            return Err(invalid(TomlSpot::of_field(text, field, message)));
        }
        Ok(config)
    }

    /// The defaults as TOML (`braver fly --print-config`).
    pub fn defaults_toml() -> String {
        FlyConfig::default().to_toml()
    }

    /// This configuration as TOML that [`FlyConfig::from_toml_str`] reads back.
    pub fn to_toml(&self) -> String {
        // Plain data of strings, numbers, booleans, tables and arrays: always serialisable.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The `[[setpoint]]` steps, checked (times within a month of flight, in order).
    pub fn setpoints(&self) -> Result<Vec<crate::core::schedule::SetPointStep>, (String, String)> {
        crate::core::schedule::check("setpoint", &self.setpoint, 30.0 * 86_400.0)
    }

    /// The mode it flies once armed.
    pub fn mode(&self) -> Mode {
        let c = &self.control;
        let heading_rad = c.heading_deg.to_radians();
        match c.mode {
            ModeName::Cruise => Mode::Cruise {
                altitude_m: c.altitude_m,
                heading_rad,
                airspeed_mps: c.airspeed_mps,
            },
            ModeName::Level => Mode::Level { heading_rad },
        }
    }

    /// The channel of a function.
    pub fn channel(&self, f: Function) -> Option<&Channel> {
        self.actuators.channel.iter().find(|c| c.function == f)
    }

    /// The pulses of `controls` on every output channel up to the highest one used, µs
    /// (channels no function uses sit at 1500 µs).
    pub fn pulses_us(&self, controls: &braver_dynamics::Controls) -> Vec<f64> {
        let n = self
            .actuators
            .channel
            .iter()
            .map(|c| usize::from(c.index) + 1)
            .max()
            .unwrap_or(4)
            .min(24);
        let mut pulses = vec![1500.0; n];
        let commands = [
            (Function::Aileron, controls.aileron_rad),
            (Function::Elevator, controls.elevator_rad),
            (Function::Rudder, controls.rudder_rad),
            (Function::Throttle, controls.throttle),
        ];
        for (f, cmd) in commands {
            if let Some(c) = self.channel(f) {
                if let Some(p) = pulses.get_mut(usize::from(c.index)) {
                    *p = c.pulse_us(cmd);
                }
            }
        }
        pulses
    }

    /// The safe pulses for a flight trimmed at `trim`: motor at minimum, surfaces at trim.
    pub fn safe_pulses_us(&self, trim: &braver_dynamics::trim::Trim) -> Vec<f64> {
        self.pulses_us(&crate::core::cycle::FlightCore::safe_for(trim))
    }
}

// Beside the configuration rather than in the replay, so that the core never reads the host's
// file.
impl ReplaySetup {
    /// The setup of a `braver fly` flight from its configuration (the home point it flew
    /// about: the configured one, else `home`, the first fix it took).
    pub fn fly(config: &FlyConfig, home: Home) -> Result<ReplaySetup, String> {
        Ok(ReplaySetup {
            gains: config
                .gains
                .gains()
                .map_err(|(field, message)| format!("{field}: {message}"))?,
            airspeed_mps: config.control.trim_airspeed_mps,
            home: config.home.unwrap_or(home),
            failsafe: config.failsafe,
            pitot: Ms4525::default(),
            estimator: config.estimator,
            rc: config.rc,
        })
    }
}
