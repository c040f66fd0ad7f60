//! Opening one device: a serial port and the I/O thread that serves it, and the output device
//! of a configuration (the Maestro on its port, the PCA9685 on its I²C worker, or the dry run),
//! each error naming the device and its path. Both processes of `braver fly` open through
//! here: the loop's ([`crate::host::devices`], every device) and the output watchdog's
//! ([`crate::host::watchdog`], the output device alone).

use crate::host::config::{FlyConfig, OutputDriver};
use crate::host::port_thread::{PortHealth, PortThread};
use crate::host::rt::ThreadPolicy;
use braver_io::pwm::{DryRunOutput, MaestroOutput, Pca9685Config, Pca9685Output, PwmOutput};
use braver_io::serial::SerialPort;
use std::sync::Arc;

/// A device that could not be started.
#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    /// Opening failed.
    #[error("{what} on {path}: {message}")]
    Open {
        /// Which device.
        what: &'static str,
        /// Its path.
        path: String,
        /// Why.
        message: String,
    },
    /// No good frame within the time-out.
    #[error("{what} on {path}: no good frame in {timeout_s} s: {arrived}")]
    Silent {
        /// Which device.
        what: &'static str,
        /// Its path.
        path: String,
        /// The time-out, s.
        timeout_s: f64,
        /// What arrived instead.
        arrived: String,
    },
}

pub(crate) fn open_serial(
    what: &'static str,
    path: &str,
    baud: u32,
) -> Result<SerialPort, DeviceError> {
    SerialPort::open(path, baud).map_err(|e| DeviceError::Open {
        what,
        path: path.into(),
        message: e.to_string(),
    })
}

/// Hands `port` to its own I/O thread (named after `what`), which reopens it after a failure
/// and sends `startup` again.
pub(crate) fn port_thread(
    what: &'static str,
    port: SerialPort,
    path: &str,
    baud: u32,
    startup: Vec<u8>,
    policy: ThreadPolicy,
) -> Result<PortThread, DeviceError> {
    PortThread::serial(
        &format!("braver-{}", what.to_lowercase()),
        port,
        path,
        baud,
        startup,
        policy,
    )
    .map_err(|e| DeviceError::Open {
        what,
        path: path.into(),
        message: format!("starting its I/O thread: {e}"),
    })
}

/// An output device, and its port's health where it has a port of its own.
pub type OutputDevice = (Box<dyn PwmOutput + Send>, Option<Arc<PortHealth>>);

/// Opens the output device of `config` (the Maestro's port served by its I/O thread, the
/// PCA9685 by its I²C worker, or nothing with `dry_run`); also returns the port's health where
/// it has a port.
pub fn open_output(config: &FlyConfig, dry_run: bool) -> Result<OutputDevice, DeviceError> {
    let a = &config.actuators;
    let channels = a
        .channel
        .iter()
        .map(|c| usize::from(c.index) + 1)
        .max()
        .unwrap_or(4);
    let open_err = |what: &'static str, path: &str, e: String| DeviceError::Open {
        what,
        path: path.into(),
        message: e,
    };
    if dry_run {
        let out = DryRunOutput::new(channels)
            .map_err(|e| open_err("dry-run output", "-", e.to_string()))?;
        return Ok((Box::new(out), None));
    }
    match a.driver {
        OutputDriver::Maestro => {
            let path = a.path.clone().unwrap_or_default();
            let port = port_thread(
                "Maestro",
                open_serial("Maestro", &path, a.baud)?,
                &path,
                a.baud,
                Vec::new(),
                config.rt.io_policy(),
            )?;
            let health = port.health();
            let out = MaestroOutput::new(port, Default::default(), channels)
                .map_err(|e| open_err("Maestro", &path, e.to_string()))?;
            Ok((Box::new(out), Some(health)))
        }
        OutputDriver::Pca9685 => {
            let path = format!("/dev/i2c-{}", a.bus);
            let out = Pca9685Output::linux(
                &path,
                u16::from(a.address),
                Pca9685Config {
                    channels,
                    ..Pca9685Config::default()
                },
            )
            .map_err(|e| open_err("PCA9685", &path, e.to_string()))?;
            Ok((Box::new(out), None))
        }
    }
}
