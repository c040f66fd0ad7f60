//! Braver's world side: the closed-loop simulator that flies the onboard library
//! (`braver-flight`) on the 6-DOF model, the simulated sensors that turn the true state into
//! the devices' bytes, scenarios, Monte Carlo campaigns, hardware in the loop and replay of
//! flight logs.
//!
//! The crates below know nothing of each other's insides: `braver-dynamics` models the
//! airplane, `braver-control` holds the laws, `braver-io` the wire formats, `braver-flight` the
//! onboard program. This crate builds the world around the onboard library; the `braver` binary
//! and the Python module call it.
//!
//! Its modules, bottom up:
//! - [`config`]: one flight's configuration ([`SimConfig`]), its samples and errors.
//! - [`world`]: the true airplane, the air, the simulated sensors.
//! - [`pilot`]: what flies besides the flight controller: set-point and control schedules, the
//!   paper's range loop.
//! - [`simulator`]: the world and the onboard flight core, stepped together.
//! - [`run`](mod@run): a whole flight, kept in memory or streamed.
//! - [`metrics`]: what a flight is judged by.
//! - [`scenario`]: a flight as a TOML file or a built-in name, and the CLI's and Python's
//!   options applied onto it.
//! - [`monte_carlo`]: dispersed flights of a scenario on every core.
//! - [`hil`]: the world at real-time pace with `braver fly` as a child process on
//!   pseudo-terminals.
//! - [`replay`]: a flight log's sensor bytes through the control cycle again (the onboard
//!   library's, here for the world side's users).
//! - `link` (feature `mavlink`): a simulation with a MAVLink ground link.

pub mod config;
pub mod hil;
#[cfg(feature = "mavlink")]
pub mod link;
pub mod metrics;
pub mod monte_carlo;
pub mod pilot;
pub mod run;
pub mod scenario;
pub mod simulator;
pub mod world;

pub use braver_flight::core::replay;

pub use config::{
    ControlTick, MAX_DURATION_S, MAX_STREAMED_DURATION_S, Pilot, SAMPLE_COLUMNS, Sample, SimConfig,
    SimError, SimResult,
};
pub use run::{RunHooks, run, run_interruptible, run_kept, run_observed, run_streamed};
pub use simulator::Simulator;
pub use world::truth::{environment, start, truth, upset};
