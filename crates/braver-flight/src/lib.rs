//! Braver's onboard library: everything that flies the airplane, and nothing of the world the
//! simulator builds around it.
//!
//! - [`nav`]: the navigator, sensor bytes in (braver-io's parsers), a timestamped
//!   [`measurement::Measurement`] out.
//! - [`health`]: per-sensor health with time-outs and hysteresis, and the failsafes.
//! - [`controller`]: the paper's saturated attitude law (15) with the feedback linearisation
//!   (10), inside altitude, heading and airspeed holds.
//! - [`guidance`], [`mission`], [`autopilot`]: L1 waypoint and loiter guidance, the mission
//!   items and their sequencer, and the guided modes (auto, loiter, return) they make.
//! - [`cycle`]: the one control cycle that the simulator, replay, the hardware-in-the-loop child
//!   and `braver fly` all call.
//! - [`params`]: the controller's tunable parameters, each declared once (name, MAVLink id,
//!   unit, range, default), which the configuration, the ground link and the log read.
//! - [`log`]: every cycle to an MCAP flight log.
//! - [`config`], [`timing`], [`rt`], [`onboard`]: the onboard program's configuration file,
//!   its timing histogram, the real-time set-up and clock, and the loop itself.
//!
//! One cycle, as every host runs it (here on an AHRS packet and nothing else, so the health
//! monitor of a flight that starts on the ground keeps it disarmed):
//!
//! ```
//! use braver_dynamics::{Aircraft, trim::{trim, TrimRequest}};
//! use braver_flight::{CoreConfig, CycleInput, FlightCore, Gains, Home, Mode, Start};
//! use braver_io::chr6dm::{Chr6dmConfig, Chr6dmMessage, SensorData};
//!
//! let aircraft = Aircraft::default();
//! let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
//! let mut core = FlightCore::new(aircraft, t, CoreConfig {
//!     mode: Mode::Level { heading_rad: 0.0 },
//!     gains: Gains::default(),
//!     home: Home::default(),
//!     failsafe: Default::default(),
//!     pitot: Default::default(),
//!     static_pressure_pa: 98_800.0,
//!     period_ns: 10_000_000,
//!     start: Start::Disarmed,
//!     estimator: Default::default(),
//! });
//! let angles = [0.1, 0.05, 0.0, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., -9.8];
//! let packet = Chr6dmMessage::SensorData(SensorData::from_si(
//!     braver_flight::devices::AHRS_MASK, &angles, &Chr6dmConfig::default()));
//! let bytes = packet.to_bytes();
//! let controls = core.cycle(&CycleInput { t_ns: 0, ahrs: &bytes, ..CycleInput::default() });
//! assert_eq!(core.nav_counters().ahrs_samples, 1);
//! assert!(!core.armed());
//! assert_eq!(controls, core.safe_controls()); // motor at minimum, surfaces at trim
//! ```
//!
//! The crate depends on braver-dynamics (the airframe model whose moments the controller
//! evaluates), braver-control (the laws) and braver-io (wire formats); the simulator depends on it,
//! never the reverse.

pub mod autopilot;
pub mod config;
pub mod controller;
pub mod cycle;
pub mod devices;
pub mod estimator;
pub mod ground;
pub mod guidance;
pub mod health;
pub mod home;
pub mod link_config;
pub mod log;
pub mod measurement;
pub mod mission;
pub mod mission_file;
pub mod nav;
pub mod onboard;
pub mod params;
pub mod reopen;
pub mod rt;
pub mod schedule;
pub mod timing;

pub use controller::{
    AirspeedGains, AltitudeGains, AttitudeLaw, FlightController, Gains, Mode, Status, Targets,
};
pub use cycle::{CoreConfig, CycleInput, CycleRecord, FlightCore, Start};
pub use home::Home;
pub use measurement::{Measurement, Source, SourceTimes};
