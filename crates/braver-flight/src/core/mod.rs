//! The flight core: the one control cycle and everything it calls, from the sensor bytes to the
//! commands, and the flight log that records each cycle. It reads no clock and opens no port:
//! the host hands it the time and the bytes, so that the simulator, replay, the
//! hardware-in-the-loop child and `braver fly` run the same code. Nothing here uses
//! [`crate::host`].

pub mod air;
pub mod arming;
pub mod autopilot;
pub mod baro_check;
pub mod battery;
pub mod controller;
pub mod cycle;
pub mod estimator;
pub mod event;
#[cfg(test)]
mod failsafe_tests;
pub mod gps_loss;
pub mod guidance;
pub mod health;
pub mod home;
pub mod log;
pub mod measurement;
pub mod mission;
pub mod mode;
pub mod nav;
pub mod params;
pub mod pitot_check;
pub mod rc;
pub mod replay;
pub mod schedule;
