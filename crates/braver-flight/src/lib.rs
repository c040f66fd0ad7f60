//! Braver's onboard library: everything that flies the airplane, and nothing of the world the
//! simulator builds around it.
//!
//! Two folders, as PX4 keeps its libraries apart from its modules: [`core`] is the
//! one control cycle and everything it calls, which reads no clock and opens no port, so that
//! every host runs it the same way; [`host`] is the onboard program around it, with its
//! configuration, devices, clock and ground link. The host uses the core; nothing in the core
//! uses the host.
//!
//! [`core`]:
//! - [`cycle`](crate::core::cycle): the one control cycle that the simulator, replay, the
//!   hardware-in-the-loop child and `braver fly` all call.
//! - [`nav`](crate::core::nav): the navigator, sensor bytes in (braver-io's parsers), a
//!   timestamped [`Measurement`] out.
//! - [`estimator`](crate::core::estimator): the error-state Kalman filter of position,
//!   velocity, wind and sensor errors behind the navigator.
//! - [`measurement`](crate::core::measurement): what the controller knows of the airplane in one
//!   cycle, with the time of each source's last good sample.
//! - [`health`](crate::core::health): per-sensor health with time-outs and hysteresis, and the
//!   failsafes.
//! - [`rc`](crate::core::rc): the safety pilot's RC receiver: channel map, mode switch, the
//!   manual and stabilised modes that override the automatic ones, RC loss and its action.
//! - [`controller`](crate::core::controller): the paper's saturated attitude law (15) with the
//!   feedback linearisation (10), inside altitude, heading and airspeed holds.
//! - [`guidance`](crate::core::guidance): L1 waypoint and loiter guidance.
//! - [`mission`](crate::core::mission): the mission items, their store and their sequencer.
//! - [`autopilot`](crate::core::autopilot): the guided modes (auto, loiter, return) that fly
//!   the mission.
//! - [`home`](crate::core::home): the home point, origin of the local NED frame.
//! - [`params`](crate::core::params): the controller's tunable parameters, each declared once
//!   (name, MAVLink id, unit, range, default), which the configuration, the ground link and the
//!   log read.
//! - [`schedule`](crate::core::schedule): set-point steps over time, flown alike by the
//!   simulator's scenarios and `braver fly`.
//! - [`log`](crate::core::log): every cycle to an MCAP flight log, and the ground's changes
//!   read back from one.
//! - [`replay`](crate::core::replay): a flight log's sensor bytes through the control cycle
//!   again, and its commands compared with the logged ones.
//!
//! [`host`]:
//! - [`onboard`](crate::host::onboard): the loop of `braver fly`, one step per control period.
//! - [`devices`](crate::host::devices): opening and starting the GPS, the AHRS, the Pitot sensor
//!   and the actuator outputs.
//! - [`port_thread`](crate::host::port_thread): each serial port served by an I/O thread of
//!   its own (blocking reads and writes, reopening after a failure) through wait-free queues.
//! - [`output_thread`](crate::host::output_thread): the outputs handed from the loop to their
//!   device, newest command first.
//! - [`watchdog`](crate::host::watchdog): the output watchdog's process, which sets the
//!   outputs safe when the loop's commands stop.
//! - [`rt`](crate::host::rt): the real-time set-up, the threads' policies and the loop's clock.
//! - [`timing`](crate::host::timing): the loop's timing histograms, overruns and missed periods.
//! - [`config`](crate::host::config): the onboard program's configuration file.
//! - [`link_config`](crate::host::link_config): the ground link's settings, shared with the
//!   simulator's flags.
//! - [`ground`](crate::host::ground): a ground station's commands as the core takes them, and
//!   the heartbeat watchdog.
//! - [`mission_file`](crate::host::mission_file): mission files (QGroundControl `.plan` and
//!   `QGC WPL 110`) read into a mission.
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
//!     rc: None,
//! });
//! let angles = [0.1, 0.05, 0.0, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., -9.8];
//! let packet = Chr6dmMessage::SensorData(SensorData::from_si(
//!     braver_flight::host::devices::AHRS_MASK, &angles, &Chr6dmConfig::default()));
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

pub mod core;
pub mod host;

pub use self::core::controller::{
    AirspeedGains, AltitudeGains, AttitudeLaw, FlightController, Gains, Mode, Status, Targets,
};
pub use self::core::cycle::{ArmRefusal, CoreConfig, CycleInput, CycleRecord, FlightCore, Start};
pub use self::core::home::Home;
pub use self::core::measurement::{Measurement, Source, SourceTimes};
