//! Braver's ground link: MAVLink 2 (common message set) between the flight core and a ground
//! station such as QGroundControl.
//!
//! - [`snapshot`]: what the control loop hands over each cycle, and the wait-free queues
//!   (`rtrb`) both ways; the loop's end never waits and never allocates.
//! - [`telemetry`]: a snapshot as HEARTBEAT (an ArduPlane to ground stations), SYS_STATUS,
//!   EXTENDED_SYS_STATE, ATTITUDE, GLOBAL_POSITION_INT, GPS_RAW_INT, VFR_HUD, SERVO_OUTPUT_RAW
//!   and NAV_CONTROLLER_OUTPUT.
//! - [`protocol`]: commands and their acknowledgements to the sender, ArduPlane's modes (the
//!   safety pilot's MANUAL and FBWA included) and the standard-modes protocol, the home a
//!   ground station moves, the mission (home as item 0) and parameter protocols, the streams'
//!   rates, STATUSTEXT (in chunks past 50 characters) for the loop's events.
//! - [`params`]: the gains and set-points as MAVLink parameters.
//! - [`link`]: the transport (every UDP ground station heard recently), the frames and the
//!   thread; [`url`]: `udpout:`, `udpin:` and `serial:`.
//!
//! The crate boundaries: braver-flight knows nothing of MAVLink (it takes
//! [`braver_flight::host::ground::GroundCommand`]s and decides link loss itself on its own clock);
//! braver-io knows nothing of flight. The host (the simulator, `braver fly`) drains the
//! commands between cycles and publishes a snapshot after each:
//!
//! ```
//! use braver_link::snapshot::{queues, Snapshot};
//! let (mut loop_end, mut link_end) = queues();
//! loop_end.publish(&Snapshot::default());           // after a cycle: wait-free
//! assert!(loop_end.command().is_none());            // before one: nothing asked
//! assert!(link_end.snapshots.pop().is_ok());        // the link thread takes it
//! ```

pub mod hook;
pub mod link;
pub mod params;
pub mod protocol;
pub mod snapshot;
pub mod telemetry;
pub mod url;

pub use link::{Link, LinkConfig, LinkError, LinkStats};
pub use url::{DEFAULT_URL, LinkUrl};
