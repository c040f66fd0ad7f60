//! Errors of the dynamics crate: configuration, trim and integration.

use crate::state::State;

/// Why an airframe file cannot be used: the file error of every configuration file.
pub type AirframeError = crate::toml_location::FileError;

/// Why a trim could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// The request itself is meaningless.
    #[error("invalid trim request: {0}")]
    InvalidRequest(String),
    /// The wing cannot carry the weight at this airspeed without stalling.
    #[error(
        "no trim at {airspeed_mps:.2} m/s: below the stall speed of {stall_speed_mps:.2} m/s \
         (lift coefficient {required_cl:.3} needed, {max_cl:.3} available)"
    )]
    BelowStallSpeed {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Lowest airspeed at which this flight path can be trimmed
        /// ([`crate::trim::stall_speed_mps`]).
        stall_speed_mps: f64,
        /// Lift coefficient the flight path needs at this airspeed (weight normal to the path
        /// over q̄S).
        required_cl: f64,
        /// The same at the stall speed: the most the trimmed airplane's wing gives.
        max_cl: f64,
    },
    /// The propeller cannot give the thrust this flight path needs.
    #[error(
        "no trim at {airspeed_mps:.2} m/s: needs {required_thrust_n:.3} N of thrust, \
         full throttle gives {max_thrust_n:.3} N"
    )]
    BeyondFullThrottle {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Thrust the trim needs.
        required_thrust_n: f64,
        /// Thrust at full throttle at this airspeed.
        max_thrust_n: f64,
    },
    /// The flight path needs less thrust than an idling propeller gives.
    #[error(
        "no trim at {airspeed_mps:.2} m/s: needs {required_thrust_n:.3} N of thrust, below idle"
    )]
    BelowIdle {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Thrust the trim needs.
        required_thrust_n: f64,
    },
    /// The elevator cannot hold the pitching moment within its travel.
    #[error(
        "no trim at {airspeed_mps:.2} m/s: elevator {elevator_deg:.2} deg beyond its travel of ±{travel_deg:.1} deg"
    )]
    ElevatorSaturated {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Elevator the trim needs.
        elevator_deg: f64,
        /// The elevator's travel.
        travel_deg: f64,
    },
    /// Holding the motor's reaction torque needs more aileron than its travel.
    #[error(
        "no trim at {airspeed_mps:.2} m/s: aileron {aileron_deg:.2} deg beyond its travel of ±{travel_deg:.1} deg (the motor's reaction torque)"
    )]
    AileronSaturated {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Aileron the trim needs.
        aileron_deg: f64,
        /// The ailerons' travel.
        travel_deg: f64,
    },
    /// Newton's method did not converge.
    #[error("trim did not converge at {airspeed_mps:.2} m/s (residual {residual:.3e})")]
    NoConvergence {
        /// Requested airspeed.
        airspeed_mps: f64,
        /// Norm of the remaining force and moment residual.
        residual: f64,
    },
    /// The QR iteration of a linearisation's eigenvalues did not converge in its bound.
    #[error(
        "the eigenvalues of the {what} at {airspeed_mps:.2} m/s did not converge in {iterations} QR iterations"
    )]
    EigenvaluesNoConvergence {
        /// Which matrix (the longitudinal or lateral block, the coupled system).
        what: &'static str,
        /// The trim's airspeed.
        airspeed_mps: f64,
        /// The iteration bound.
        iterations: usize,
    },
}

/// A simulation that left the space of finite states.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A state, input or derivative became NaN or infinite.
    #[error("state diverged at t = {time_s:.6} s ({what}); last finite state: {last_good:?}")]
    Diverged {
        /// Simulation time of the step that diverged.
        time_s: f64,
        /// What was found non-finite.
        what: &'static str,
        /// The last state that was finite (the start of the failed step).
        last_good: Box<State>,
    },
}
