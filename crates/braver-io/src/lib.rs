//! Braver's sensor I/O: wire formats, streaming parsers, encoders, serial transport and MCAP
//! flight logs.
//!
//! - [`ubx`], [`nmea`] and [`gps`]: u-blox GPS (UBX binary, NMEA 0183, both on one port).
//! - [`chr6dm`]: the CH Robotics CHR-6dm AHRS.
//! - [`sbus`], [`crsf`] and [`rc`]: an RC receiver's S.BUS or CRSF (ExpressLRS, Crossfire)
//!   channels, with their failsafe and frame-lost flags.
//! - [`airspeed`]: Eagle Tree MicroSensor V3 and MS4525DO Pitot sensors, airspeed.
//! - [`baro`]: the BMP280 barometer: its compensation, the I²C worker that reads it, its register file for simulation.
//! - [`serial`]: a non-blocking byte port trait and its serial-port implementation.
//! - [`mcap_log`]: the flight logger (lock-free queue, writer thread) and a streaming,
//!   crash-tolerant reader in bounded memory.
//! - `live` (feature `foxglove`): the log's channels served live to Foxglove over WebSocket.
//! - [`args`]: the argument checks every front end shares.
//!
//! Devices of the onboard program (`braver fly`), each never blocking the loop:
//! - [`maestro`]: Pololu Maestro servo controller commands and a decoder of its input stream.
//! - [`pca9685`]: NXP PCA9685 PWM controller register writes.
//! - [`pwm`]: the [`pwm::PwmOutput`] trait over a Maestro, a PCA9685 (worker thread) or a dry run.
//! - [`i2c`]: Linux I²C (`i2cdev`) and the worker thread that keeps I²C away from the loop.
//! - [`pitot`]: the [`pitot::PitotSource`] the loop polls, filled by an I²C MS4525DO reader.
//! - [`pitot_link`]: the Pitot sensor's stand-in transport over a pseudo-terminal (HIL tests).
//! - [`device`]: their shared error type; [`clock`]: CLOCK_MONOTONIC in nanoseconds.
//!
//! Every parser is a [`framer::Framer`]: feed any slice, take messages out; fixed buffers, no
//! allocation, no panic, no blocking, and the same output however the stream is chunked.
//! Decoded values are `f64` in SI units, with the unit in each field name (`_m`, `_mps`,
//! `_rad`); GPS latitude, longitude and headings stay in degrees (`_deg`).
//!
//! ```
//! use braver_io::ubx::{UbxMessage, UbxParser};
//! let mut stream = vec![0x00, 0xB5, 0x13]; // garbage, including a stray sync byte
//! stream.extend(UbxMessage::AckAck { class: 6, id: 1 }.to_bytes());
//! let mut parser = UbxParser::default();
//! let mut input = &stream[..];
//! assert_eq!(parser.next(&mut input), Some(UbxMessage::AckAck { class: 6, id: 1 }));
//! assert_eq!(parser.counters().discarded_bytes, 3);
//! ```

pub mod airspeed;
pub mod args;
pub mod baro;
pub mod chr6dm;
pub mod clock;
pub mod crsf;
pub mod device;
pub mod framer;
pub mod gps;
pub mod i2c;
#[cfg(feature = "foxglove")]
pub mod live;
pub mod maestro;
pub mod mcap_log;
pub mod nmea;
pub mod pca9685;
pub mod pitot;
pub mod pitot_link;
pub mod power;
pub mod pwm;
pub mod rc;
pub mod sbus;
pub mod serial;
pub mod ubx;

pub use device::DeviceError;
pub use framer::{Counters, Framer};
