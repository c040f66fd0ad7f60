//! The onboard program's configuration file (`braver fly --config flight.toml`): devices,
//! control rate, mode and gains, home, failsafes, actuator channels, log and real-time set-up.
//! `configs/flight-example.toml` documents every field; `braver fly --print-config` writes the
//! defaults. Unknown fields are errors; every error names `file:line:col: table.field: message`,
//! as the airframe file's do.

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

/// A serial device.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SerialDevice {
    /// Device path, e.g. `/dev/ttyAMA0`.
    pub path: String,
    /// Baud rate.
    pub baud: u32,
}

/// The RC receiver's port. The baud rate is the protocol's (S.BUS 100 000 8E2, CRSF 420 000
/// 8N1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RcDevice {
    /// Device path, e.g. `/dev/ttyAMA1`.
    pub path: String,
}

/// How the Pitot sensor is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PitotDriver {
    /// An MS4525DO on Linux i2c-dev.
    I2c,
    /// Framed 4-byte reads over a serial port or pseudo-terminal (the hardware-in-the-loop
    /// stand-in for the I²C bus).
    Stream,
}

/// The Pitot sensor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitotDevice {
    /// How it is reached.
    pub driver: PitotDriver,
    /// I²C bus number (`/dev/i2c-N`).
    #[serde(default = "default_i2c_bus")]
    pub bus: u8,
    /// I²C address (the MS4525DO-DS5AI001DP is 0x28).
    #[serde(default = "default_pitot_address")]
    pub address: u8,
    /// Read rate, Hz.
    #[serde(default = "default_pitot_rate")]
    pub rate_hz: f64,
    /// For the `stream` driver: the serial device carrying the framed reads.
    #[serde(default)]
    pub path: Option<String>,
}

/// The barometer: a BMP280 on Linux i2c-dev ([`braver_io::baro`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaroDevice {
    /// I²C bus number (`/dev/i2c-N`).
    #[serde(default = "default_i2c_bus")]
    pub bus: u8,
    /// I²C address (0x76 with SDO to ground, 0x77 with SDO high).
    #[serde(default = "default_baro_address")]
    pub address: u8,
    /// Read rate, Hz (at most the 23 Hz the driver's oversampling converts at).
    #[serde(default = "default_baro_rate")]
    pub rate_hz: f64,
}

fn default_baro_address() -> u8 {
    braver_io::baro::BMP280_ADDR
}
fn default_baro_rate() -> f64 {
    braver_io::baro::BaroReaderConfig::default().rate_hz
}

fn default_i2c_bus() -> u8 {
    1
}
fn default_pitot_address() -> u8 {
    0x28
}
fn default_pitot_rate() -> f64 {
    10.0
}

/// The three sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Devices {
    /// The u-blox GPS.
    pub gps: SerialDevice,
    /// The CHR-6dm AHRS.
    pub ahrs: SerialDevice,
    /// The MS4525DO Pitot sensor.
    pub pitot: PitotDevice,
    /// The RC receiver's serial port (its protocol and channels are the `[rc]` table); absent:
    /// no receiver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc: Option<RcDevice>,
    /// The barometer; absent: none (the GPS holds the altitude alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baro: Option<BaroDevice>,
    /// How long start-up waits for each device's first good frame, s.
    #[serde(default = "default_startup_timeout")]
    pub startup_timeout_s: f64,
}

fn default_startup_timeout() -> f64 {
    10.0
}

/// Which device drives the servos and the ESC.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutputDriver {
    /// A Pololu Maestro over serial (compact protocol).
    Maestro,
    /// A PCA9685 over I²C.
    Pca9685,
}

/// What a channel moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Function {
    /// Ailerons (positive: the law's positive roll moment).
    Aileron,
    /// Elevator.
    Elevator,
    /// Rudder.
    Rudder,
    /// The ESC.
    Throttle,
}

/// One output channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Channel {
    /// What it moves.
    pub function: Function,
    /// Channel number on the output device.
    pub index: u8,
    /// Pulse at the negative end of travel (or zero throttle), µs.
    pub min_us: f64,
    /// Pulse at neutral, µs (surfaces; ignored for the throttle).
    pub center_us: f64,
    /// Pulse at the positive end of travel (or full throttle), µs.
    pub max_us: f64,
    /// Reverse the direction.
    #[serde(default)]
    pub reversed: bool,
    /// Deflection at the end of travel, rad (surfaces; ignored for the throttle).
    #[serde(default = "default_travel")]
    pub travel_rad: f64,
}

fn default_travel() -> f64 {
    20f64.to_radians()
}

impl Channel {
    /// The pulse for a command (rad for a surface, 0..1 for the throttle), µs, within
    /// [min_us, max_us].
    pub fn pulse_us(&self, command: f64) -> f64 {
        let pulse = match self.function {
            Function::Throttle => {
                // A NaN command is minimum throttle, never the centre pulse (which a
                // throttle channel does not use).
                let x = if command.is_nan() {
                    0.0
                } else {
                    command.clamp(0.0, 1.0)
                };
                let x = if self.reversed { 1.0 - x } else { x };
                self.min_us + x * (self.max_us - self.min_us)
            }
            _ => {
                let x = (command / self.travel_rad).clamp(-1.0, 1.0);
                let x = if self.reversed { -x } else { x };
                if x >= 0.0 {
                    self.center_us + x * (self.max_us - self.center_us)
                } else {
                    self.center_us + x * (self.center_us - self.min_us)
                }
            }
        };
        if pulse.is_finite() {
            pulse.clamp(self.min_us, self.max_us)
        } else {
            self.center_us
        }
    }

    /// The command a pulse stands for (the inverse of [`Channel::pulse_us`] within travel).
    pub fn command(&self, pulse_us: f64) -> f64 {
        match self.function {
            Function::Throttle => {
                let x = ((pulse_us - self.min_us) / (self.max_us - self.min_us)).clamp(0.0, 1.0);
                if self.reversed { 1.0 - x } else { x }
            }
            _ => {
                let x = if pulse_us >= self.center_us {
                    (pulse_us - self.center_us) / (self.max_us - self.center_us)
                } else {
                    (pulse_us - self.center_us) / (self.center_us - self.min_us)
                };
                let x = if self.reversed { -x } else { x };
                x.clamp(-1.0, 1.0) * self.travel_rad
            }
        }
    }
}

/// The actuator output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuators {
    /// The output device.
    pub driver: OutputDriver,
    /// Maestro: its serial device.
    #[serde(default)]
    pub path: Option<String>,
    /// Maestro: baud rate.
    #[serde(default = "default_maestro_baud")]
    pub baud: u32,
    /// PCA9685: I²C bus number.
    #[serde(default = "default_i2c_bus")]
    pub bus: u8,
    /// PCA9685: I²C address (0x40 by default).
    #[serde(default = "default_pca_address")]
    pub address: u8,
    /// The channels: one per function.
    pub channel: Vec<Channel>,
    /// The output watchdog: a second process holds the output device and writes the safe
    /// outputs when no command has come from the loop for this long, s (the loop stopped,
    /// hung or was killed). 0 turns the watchdog off: the loop's own process writes the device.
    #[serde(default = "default_watchdog_timeout_s")]
    pub watchdog_timeout_s: f64,
}

fn default_watchdog_timeout_s() -> f64 {
    0.1
}

fn default_maestro_baud() -> u32 {
    115_200
}
fn default_pca_address() -> u8 {
    0x40
}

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

/// The `[gains]` table of the fly configuration, of a scenario, of `braver sim --config` and of
/// Python's `gains=`: the law, and every parameter of [`crate::core::params::PARAMS`] that is one
/// of the gains ([`Param::in_gains_table`]) by its name and in its unit, as written and not yet
/// checked ([`GainsConfig::gains`] checks them). An attitude gain left out is the chosen law's
/// own default (roll 100, 4.8 and pitch 20, 4.8 for `natural-damping`; 9, 4.8 on both axes for
/// `paper`); any other gain left out is the controller's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainsConfig {
    /// How the attitude law meets the airframe's moments: `natural-damping` (keeps the
    /// airplane's roll and pitch rate damping; the default) or `paper` (cancels them all, as
    /// the paper's (10); fly it with roll and pitch k_s1 = 9).
    pub attitude_law: AttitudeLaw,
    /// The parameters' values in [`params::gains_table`] order.
    values: [f64; GAINS_TABLE_LEN],
}

impl Default for GainsConfig {
    fn default() -> Self {
        Self::from_gains(&Gains::default())
    }
}

impl GainsConfig {
    /// The gains by name (the inverse of [`GainsConfig::gains`], which checks them).
    pub fn from_gains(g: &Gains) -> Self {
        let mut values = [f64::NAN; GAINS_TABLE_LEN];
        for (v, p) in values.iter_mut().zip(params::gains_table()) {
            *v = p.get(g).unwrap_or(f64::NAN);
        }
        Self {
            attitude_law: g.law,
            values,
        }
    }

    /// The table of `law` with the values given, the others the law's or the controller's
    /// defaults.
    fn given(law: AttitudeLaw, given: [Option<f64>; GAINS_TABLE_LEN]) -> Self {
        let defaults = Self::from_gains(&law_defaults(law));
        let mut values = defaults.values;
        for (v, g) in values.iter_mut().zip(given) {
            *v = g.unwrap_or(*v);
        }
        Self {
            attitude_law: law,
            values,
        }
    }

    /// Every parameter of the table with its value.
    pub fn entries(&self) -> impl Iterator<Item = (&'static Param, f64)> + '_ {
        params::gains_table().zip(self.values.iter().copied())
    }

    /// The value of the parameter `name`, in its unit.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.entries().find(|(p, _)| p.name == name).map(|(_, v)| v)
    }

    /// Sets the parameter `name` to `v`, in its unit, unchecked.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), String> {
        let i = params::gains_table()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("no gain {name:?} in the [gains] table"))?;
        self.values[i] = v;
        Ok(())
    }

    /// The controller's gains, or the first field out of range.
    pub fn gains(&self) -> Result<Gains, (String, String)> {
        let mut g = law_defaults(self.attitude_law);
        for (p, v) in self.entries() {
            p.set(&mut g, v);
        }
        // Checked once all are set, so that the refusal of an attitude gain gives its pair as
        // written.
        for (p, v) in self.entries() {
            p.check(v, &g)
                .map_err(|e| (format!("gains.{}", p.name), e))?;
        }
        Ok(g)
    }
}

/// The controller's default gains flying `law`, with the law's own attitude gains.
fn law_defaults(law: AttitudeLaw) -> Gains {
    Gains {
        law,
        attitude: law.default_gains(),
        ..Gains::default()
    }
}

/// The law's key in the `[gains]` table.
const LAW_KEY: &str = "attitude_law";

/// Every key of the `[gains]` table, the law's first, as an unknown key's error lists them.
static GAINS_TABLE_KEYS: [&str; GAINS_TABLE_LEN + 1] = {
    let mut keys = [LAW_KEY; GAINS_TABLE_LEN + 1];
    let (mut i, mut k) = (0, 1);
    while i < PARAMS.len() {
        if matches!(PARAMS[i].place, Place::Gains { .. }) {
            keys[k] = PARAMS[i].name;
            k += 1;
        }
        i += 1;
    }
    keys
};

impl Serialize for GainsConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut table = s.serialize_struct("GainsConfig", GAINS_TABLE_KEYS.len())?;
        table.serialize_field(LAW_KEY, &self.attitude_law)?;
        for (p, v) in self.entries() {
            table.serialize_field(p.name, &v)?;
        }
        table.end()
    }
}

/// A key of the `[gains]` table: the law, or a parameter by its place in the table.
enum GainsKey {
    Law,
    Gain(usize),
}

impl<'de> Deserialize<'de> for GainsKey {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl serde::de::Visitor<'_> for KeyVisitor {
            type Value = GainsKey;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a key of the [gains] table")
            }
            fn visit_str<E: serde::de::Error>(self, key: &str) -> Result<GainsKey, E> {
                if key == LAW_KEY {
                    return Ok(GainsKey::Law);
                }
                params::gains_table()
                    .position(|p| p.name == key)
                    .map(GainsKey::Gain)
                    .ok_or_else(|| E::unknown_field(key, &GAINS_TABLE_KEYS))
            }
        }
        // The key is read through its own visitor so that the error of an unknown one is
        // placed at the key, as a derived table's is.
        d.deserialize_identifier(KeyVisitor)
    }
}

impl<'de> Deserialize<'de> for GainsConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct TableVisitor;
        impl<'de> serde::de::Visitor<'de> for TableVisitor {
            type Value = GainsConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("the [gains] table")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<GainsConfig, A::Error> {
                let mut law = None;
                let mut given = [None; GAINS_TABLE_LEN];
                while let Some(key) = map.next_key::<GainsKey>()? {
                    let (name, duplicate) = match key {
                        GainsKey::Law => (LAW_KEY, law.replace(map.next_value()?).is_some()),
                        GainsKey::Gain(i) => (
                            GAINS_TABLE_KEYS[i + 1],
                            given[i].replace(map.next_value()?).is_some(),
                        ),
                    };
                    if duplicate {
                        return Err(serde::de::Error::duplicate_field(name));
                    }
                }
                Ok(GainsConfig::given(law.unwrap_or_default(), given))
            }
        }
        d.deserialize_map(TableVisitor)
    }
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

    /// The first field out of range, with why.
    pub fn first_violation(&self) -> Option<(String, String)> {
        if let Err(v) = self.setpoints() {
            return Some(v);
        }
        let c = &self.control;
        if !(1..=1000).contains(&c.rate_hz) {
            return Some((
                "control.rate_hz".into(),
                format!("must be within 1..=1000 Hz, got {}", c.rate_hz),
            ));
        }
        for (name, v, lo, hi) in [
            ("control.trim_airspeed_mps", c.trim_airspeed_mps, 1.0, 60.0),
            ("control.airspeed_mps", c.airspeed_mps, 1.0, 60.0),
            ("control.altitude_m", c.altitude_m, -100.0, 3000.0),
            ("control.heading_deg", c.heading_deg, -360.0, 360.0),
            (
                "devices.startup_timeout_s",
                self.devices.startup_timeout_s,
                0.1,
                600.0,
            ),
            (
                "devices.pitot.rate_hz",
                self.devices.pitot.rate_hz,
                1.0,
                200.0,
            ),
            (
                "devices.baro.rate_hz",
                self.devices.baro.as_ref().map_or(20.0, |b| b.rate_hz),
                1.0,
                23.0,
            ),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((name.into(), format!("must be within {lo}..={hi}, got {v}")));
            }
        }
        for (name, d) in [
            ("devices.gps", &self.devices.gps),
            ("devices.ahrs", &self.devices.ahrs),
        ] {
            if d.path.is_empty() {
                return Some((format!("{name}.path"), "must not be empty".into()));
            }
            if !(1200..=4_000_000).contains(&d.baud) {
                return Some((
                    format!("{name}.baud"),
                    format!("must be within 1200..=4000000, got {}", d.baud),
                ));
            }
        }
        if self.devices.pitot.driver == PitotDriver::Stream && self.devices.pitot.path.is_none() {
            return Some((
                "devices.pitot.path".into(),
                "the stream driver needs a path".into(),
            ));
        }
        if let Err(e) = self.gains.gains() {
            return Some(e);
        }
        if let Some(h) = &self.home {
            if !h.is_valid() {
                return Some((
                    "home.lat_deg".into(),
                    format!("not a usable home point: {h:?}"),
                ));
            }
        }
        if let Some((field, message)) = self.estimator.first_violation() {
            return Some((field.into(), message));
        }
        if let Some((field, message)) = self.failsafe.first_violation() {
            return Some((field.into(), message));
        }
        match (&self.rc, &self.devices.rc) {
            (Some(rc), Some(dev)) => {
                if let Some(v) = rc.first_violation() {
                    return Some(v);
                }
                if dev.path.is_empty() {
                    return Some(("devices.rc.path".into(), "must not be empty".into()));
                }
            }
            (Some(_), None) => {
                return Some((
                    "rc".into(),
                    "an [rc] table needs its port, devices.rc.path".into(),
                ));
            }
            (None, Some(_)) => {
                return Some((
                    "devices.rc".into(),
                    "a receiver port needs its [rc] table (protocol, channels)".into(),
                ));
            }
            (None, None) => {}
        }
        if let Some((field, message)) = self.mavlink.as_ref().and_then(|m| m.first_violation()) {
            return Some((format!("mavlink.{field}"), message));
        }
        if let Some(Err(message)) = self.foxglove.as_ref().map(|f| f.host_port()) {
            return Some(("foxglove.address".into(), message));
        }
        let a = &self.actuators;
        if !(a.watchdog_timeout_s.is_finite() && (0.0..=10.0).contains(&a.watchdog_timeout_s)) {
            return Some((
                "actuators.watchdog_timeout_s".into(),
                format!(
                    "must be within 0..=10 s (0: no watchdog), got {}",
                    a.watchdog_timeout_s
                ),
            ));
        }
        if a.watchdog_timeout_s > 0.0
            && a.watchdog_timeout_s < 2.0 / f64::from(self.control.rate_hz.max(1))
        {
            return Some((
                "actuators.watchdog_timeout_s".into(),
                format!(
                    "{} s is shorter than two control periods at {} Hz: the watchdog would trip on every late cycle",
                    a.watchdog_timeout_s, self.control.rate_hz
                ),
            ));
        }
        if a.driver == OutputDriver::Maestro && a.path.is_none() {
            return Some((
                "actuators.path".into(),
                "the maestro driver needs a path".into(),
            ));
        }
        for f in [
            Function::Aileron,
            Function::Elevator,
            Function::Rudder,
            Function::Throttle,
        ] {
            let n = a.channel.iter().filter(|c| c.function == f).count();
            if n != 1 {
                return Some((
                    "actuators.channel".into(),
                    format!("needs exactly one {f:?} channel, got {n}").to_lowercase(),
                ));
            }
        }
        for (k, ch) in a.channel.iter().enumerate() {
            let ok_pulse = |p: f64| p.is_finite() && (500.0..=2500.0).contains(&p);
            let ordered = if ch.function == Function::Throttle {
                ch.min_us < ch.max_us
            } else {
                ch.min_us < ch.center_us && ch.center_us < ch.max_us
            };
            if !(ok_pulse(ch.min_us) && ok_pulse(ch.max_us) && ok_pulse(ch.center_us) && ordered) {
                return Some((
                    "actuators.channel.min_us".into(),
                    format!(
                        "channel {k}: pulses must be within 500..=2500 µs with min < centre < max, got {} / {} / {}",
                        ch.min_us, ch.center_us, ch.max_us
                    ),
                ));
            }
            if ch.function != Function::Throttle
                && !(ch.travel_rad.is_finite() && ch.travel_rad > 0.0 && ch.travel_rad < 1.6)
            {
                return Some((
                    "actuators.channel.travel_rad".into(),
                    format!(
                        "channel {k}: must be within (0, 1.6) rad, got {}",
                        ch.travel_rad
                    ),
                ));
            }
            // Beyond the largest output (a Mini Maestro 24, a PCA9685's 16 are checked when it
            // opens) a channel would never be driven.
            if ch.index > 23 {
                return Some((
                    "actuators.channel.index".into(),
                    format!("channel {k}: index must be within 0..=23, got {}", ch.index),
                ));
            }
            if a.channel.iter().filter(|c| c.index == ch.index).count() > 1 {
                return Some((
                    "actuators.channel.index".into(),
                    format!("channel index {} used twice", ch.index),
                ));
            }
        }
        // 7-bit I²C addresses outside the reserved blocks.
        for (field, addr) in [
            ("devices.pitot.address", self.devices.pitot.address),
            (
                "devices.baro.address",
                self.devices.baro.as_ref().map_or(0x76, |b| b.address),
            ),
            ("actuators.address", a.address),
        ] {
            if !(0x08..=0x77).contains(&addr) {
                return Some((
                    field.into(),
                    format!("must be a 7-bit I²C address within 0x08..=0x77, got {addr:#04x}"),
                ));
            }
        }
        if self.rt.priority > 99 {
            return Some((
                "rt.priority".into(),
                format!("must be within 0..=99, got {}", self.rt.priority),
            ));
        }
        let rt = &self.rt;
        if rt.io_priority != 0 && rt.priority != 0 && rt.io_priority >= rt.priority {
            // An I/O thread at or above the loop's priority could delay the loop it serves.
            return Some((
                "rt.io_priority".into(),
                format!(
                    "must be below rt.priority ({}) or 0 (normal scheduler), got {}",
                    rt.priority, rt.io_priority
                ),
            ));
        }
        None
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

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../configs/flight-example.toml"
        ))
        .expect("configs/flight-example.toml")
    }

    #[test]
    fn the_example_and_the_printed_defaults_parse() {
        let c = FlyConfig::from_toml_str(&example(), Path::new("flight-example.toml")).unwrap();
        assert_eq!(c.control.rate_hz, 100);
        let d =
            FlyConfig::from_toml_str(&FlyConfig::defaults_toml(), Path::new("defaults")).unwrap();
        assert_eq!(d, FlyConfig::default());
    }

    #[test]
    fn an_attitude_gain_left_out_is_the_laws_own() {
        let table = |t: &str| toml::from_str::<GainsConfig>(t).unwrap();
        let value = |c: &GainsConfig, name| c.get(name).unwrap();
        let paper = table("attitude_law = \"paper\"\nroll_ks2 = 5.0\n");
        assert_eq!(
            (
                value(&paper, "roll_ks1"),
                value(&paper, "roll_ks2"),
                value(&paper, "pitch_ks1"),
                value(&paper, "pitch_ks2")
            ),
            (9.0, 5.0, 9.0, 4.8)
        );
        assert_eq!(paper.gains().unwrap().attitude.ks1[2], 9.0);
        let natural = table("bank_limit_deg = 20.0\n");
        assert_eq!(
            (
                value(&natural, "roll_ks1"),
                value(&natural, "pitch_ks1"),
                value(&natural, "bank_limit_deg")
            ),
            (100.0, 20.0, 20.0)
        );
        assert_eq!(table(""), GainsConfig::default());
        // Written out and read back, a table is itself.
        let text = toml::to_string(&paper).unwrap();
        assert_eq!(table(&text), paper);
        let e = toml::from_str::<GainsConfig>("roll_ks3 = 1.0\n").unwrap_err();
        assert!(e.message().contains("unknown field `roll_ks3`"), "{e}");
    }

    #[test]
    fn errors_name_file_line_column_and_field() {
        let text = example().replace("rate_hz = 100", "rate_hz = 5000");
        let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.toml:")
                && e.contains(": control.rate_hz: must be within 1..=1000 Hz, got 5000"),
            "{e}"
        );
        let line = text
            .lines()
            .position(|l| l.starts_with("rate_hz = 5000"))
            .unwrap()
            + 1;
        assert!(e.starts_with(&format!("f.toml:{line}:11:")), "{e}");
        let text = example().replace("[control]", "[control]\nrate_hx = 3");
        let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("control.rate_hx") && e.contains("unknown field"),
            "{e}"
        );
        let text = example().replace("roll_ks1 = 100.0", "roll_ks1 = -9.0");
        let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("gains.roll_ks1: roll gains must be"), "{e}");
        for (from, to, msg) in [
            (
                "reset_after_s = 5.0",
                "reset_after_s = 0.0",
                "estimator.reset_after_s: must be within 0.2..=600, got 0",
            ),
            (
                "attitude_law = \"natural-damping\"",
                "attitude_law = \"cancel\"",
                "gains.attitude_law: unknown variant `cancel`",
            ),
            (
                "io_priority = 70",
                "io_priority = 90",
                "rt.io_priority: must be below rt.priority (80) or 0 (normal scheduler), got 90",
            ),
            (
                "watchdog_timeout_s = 0.1",
                "watchdog_timeout_s = nan",
                "actuators.watchdog_timeout_s: must be within 0..=10 s (0: no watchdog), got NaN",
            ),
            (
                "watchdog_timeout_s = 0.1",
                "watchdog_timeout_s = -1.0",
                "actuators.watchdog_timeout_s: must be within 0..=10 s (0: no watchdog), got -1",
            ),
            (
                "watchdog_timeout_s = 0.1",
                "watchdog_timeout_s = 0.01",
                "actuators.watchdog_timeout_s: 0.01 s is shorter than two control periods at 100 Hz",
            ),
            (
                "index = 3",
                "index = 200",
                "actuators.channel.index: channel 3: index must be within 0..=23, got 200",
            ),
            (
                "address = 40",
                "address = 200",
                "devices.pitot.address: must be a 7-bit I²C address within 0x08..=0x77, got 0xc8",
            ),
        ] {
            let e = FlyConfig::from_toml_str(&example().replace(from, to), Path::new("f.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(msg), "{e}");
        }
        // The [mavlink] table, documented commented out in the example: it reads, and a bad
        // rate is named with its line and column.
        let with_link: String = example()
            .lines()
            .map(|l| {
                let after = l.strip_prefix("# ").unwrap_or(l);
                if after.starts_with("[mavlink]")
                    || after.starts_with("url = \"udpout")
                    || after.contains("_hz = ")
                    || after.starts_with("link_loss")
                {
                    after.to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let c = FlyConfig::from_toml_str(&with_link, Path::new("f.toml")).unwrap();
        assert_eq!(
            c.mavlink,
            Some(crate::host::link_config::MavlinkConfig::default())
        );
        let bad = with_link.replace("attitude_hz = 10.0", "attitude_hz = 1e308");
        let line = bad
            .lines()
            .position(|l| l.starts_with("attitude_hz"))
            .unwrap()
            + 1;
        let e = FlyConfig::from_toml_str(&bad, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!(
                "f.toml:{line}:15: mavlink.attitude_hz: must be within"
            )),
            "{e}"
        );
        let text = example().replace("gps_timeout_s = 1.0", "gps_timeout_s = nan");
        let e = FlyConfig::from_toml_str(&text, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("failsafe.gps_timeout_s: must be within"), "{e}");
    }

    #[test]
    fn the_examples_rc_tables_are_the_defaults_and_need_each_other() {
        // Uncomment the example's [devices.rc] and [rc] tables (every line after them up to
        // the next blank line).
        let mut on = false;
        let text: String = example()
            .lines()
            .map(|l| {
                let after = l.strip_prefix("# ");
                if matches!(after, Some("[devices.rc]") | Some("[rc]")) {
                    on = true;
                }
                if l.is_empty() {
                    on = false;
                }
                match after {
                    Some(a) if on => a.to_string(),
                    _ => l.to_string(),
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let c = FlyConfig::from_toml_str(&text, Path::new("f.toml")).unwrap();
        assert_eq!(c.rc, Some(crate::core::rc::RcConfig::default()));
        assert_eq!(c.devices.rc.as_ref().unwrap().path, "/dev/ttyAMA1");
        // Either alone is an error naming the other.
        let no_port = text.replace("[devices.rc]\npath = \"/dev/ttyAMA1\"", "");
        let e = FlyConfig::from_toml_str(&no_port, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("rc: an [rc] table needs its port, devices.rc.path"),
            "{e}"
        );
        let bad = text.replace("mode_channel = 8", "mode_channel = 0");
        let e = FlyConfig::from_toml_str(&bad, Path::new("f.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("rc.mode_channel: must be within 1..=16, got 0"),
            "{e}"
        );
        // Printed and read back, the tables are themselves.
        let again = FlyConfig::from_toml_str(&c.to_toml(), Path::new("again")).unwrap();
        assert_eq!(again, c);
    }

    #[test]
    fn pulses_map_travel_to_the_configured_range_both_ways() {
        let c = FlyConfig::default();
        let ail = *c.channel(Function::Aileron).unwrap();
        assert_eq!(ail.pulse_us(0.0), 1500.0);
        assert_eq!(ail.pulse_us(ail.travel_rad), 2000.0);
        assert_eq!(ail.pulse_us(-2.0 * ail.travel_rad), 1000.0);
        assert_eq!(ail.pulse_us(f64::NAN), 1500.0);
        let rev = Channel {
            reversed: true,
            center_us: 1400.0,
            ..ail
        };
        assert_eq!(rev.pulse_us(ail.travel_rad / 2.0), 1200.0);
        assert!((rev.command(1200.0) - ail.travel_rad / 2.0).abs() < 1e-12);
        let thr = *c.channel(Function::Throttle).unwrap();
        assert_eq!(thr.pulse_us(0.25), 1250.0);
        assert_eq!(thr.command(1250.0), 0.25);
        assert_eq!(thr.pulse_us(7.0), 2000.0);
        // NaN is minimum throttle whatever the (unused) centre, reversed or not.
        let thr = Channel {
            center_us: 1500.0,
            ..thr
        };
        assert_eq!(thr.pulse_us(f64::NAN), 1000.0);
        let rev = Channel {
            reversed: true,
            ..thr
        };
        assert_eq!(rev.pulse_us(f64::NAN), 2000.0);
        assert_eq!(rev.pulse_us(0.0), 2000.0);
    }
}
