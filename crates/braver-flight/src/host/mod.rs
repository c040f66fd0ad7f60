//! The onboard program around the flight core: the configuration file, the devices, the I/O threads
//! that serve their ports and the output watchdog, the real-time clock, the loop of `braver fly` and its timing, the ground
//! station's commands and the mission files it sends. It uses [`crate::core`]; the core never
//! uses it.

pub mod config;
pub mod device_open;
pub mod devices;
pub mod ground;
pub mod link_config;
pub mod mission_file;
pub mod onboard;
pub mod output_thread;
pub mod port_thread;
pub mod rt;
pub mod timing;
pub mod watchdog;
