//! The actuator channels of the fly configuration (`[actuators]`): the output driver, each
//! channel's function, pulse range and travel, the mapping of commands to pulses both ways, and
//! the output watchdog's time-out.

use super::*;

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

pub(super) fn default_travel() -> f64 {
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

pub(super) fn default_watchdog_timeout_s() -> f64 {
    0.1
}

pub(super) fn default_maestro_baud() -> u32 {
    115_200
}
pub(super) fn default_pca_address() -> u8 {
    0x40
}
