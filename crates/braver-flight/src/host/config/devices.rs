//! The sensor devices of the fly configuration (`[devices]`): the serial ports of the GPS,
//! the AHRS and the RC receiver, the Pitot tube (I²C or a serial stream) and their defaults.

use super::*;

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

pub(super) fn default_i2c_bus() -> u8 {
    1
}
pub(super) fn default_pitot_address() -> u8 {
    0x28
}
pub(super) fn default_pitot_rate() -> f64 {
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

pub(super) fn default_startup_timeout() -> f64 {
    10.0
}
