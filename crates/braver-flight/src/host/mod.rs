//! The onboard program around the flight core: the configuration file, the devices and the ports
//! that reopen, the real-time clock, the loop of `braver fly` and its timing, the ground
//! station's commands and the mission files it sends. It uses [`crate::core`]; the core never
//! uses it.

pub mod config;
pub mod devices;
pub mod ground;
pub mod link_config;
pub mod mission_file;
pub mod onboard;
pub mod reopen;
pub mod rt;
pub mod timing;
