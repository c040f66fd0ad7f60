//! Braver's world side: the closed-loop simulator that flies the onboard library
//! (`braver-flight`) on the 6-DOF model, the simulated sensors that turn the true state into
//! the devices' bytes, and replay of flight logs.
//!
//! The crates below know nothing of each other's insides: `braver-dynamics` models the
//! airplane, `braver-control` holds the laws, `braver-io` the wire formats, `braver-flight` the
//! onboard program. This crate builds the world around the onboard library; the `braver` binary
//! and the Python module call it.

pub mod disturbance;
pub mod hil;
pub mod metrics;
pub mod monte_carlo;
pub mod range_pilot;
pub mod replay;
pub mod runs_table;
pub mod scenario;
pub mod schedule;
pub mod scripted;
pub mod sensor_models;
pub mod sensors;
pub mod sim;
#[cfg(feature = "mavlink")]
pub mod sim_link;
pub mod sim_options;
pub mod simulator;
pub mod world;
