//! What the flight core is configured with ([`CoreConfig`]: the mode, the gains, home, the
//! failsafes, the Pitot's transfer function, the estimator, the RC receiver) and the check that
//! holds a core built in code to what a configuration file is
//! ([`CoreConfig::first_inconsistency`], which arming refuses on).

use crate::core::controller::{Gains, Mode};
use crate::core::estimator::EstimatorConfig;
use crate::core::health::FailsafeConfig;
use crate::core::home::Home;
use crate::core::rc::RcConfig;
use braver_io::airspeed::Ms4525;

/// How a flight starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// Already flying: armed, every sensor healthy (a simulation that starts in the air).
    InFlight,
    /// On the ground: disarmed, every sensor waiting for its first samples (`braver fly`).
    Disarmed,
}

/// Everything the core needs besides the airframe and its trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreConfig {
    /// The mode flown when armed and healthy.
    pub mode: Mode,
    /// The controller's gains.
    pub gains: Gains,
    /// The NED origin.
    pub home: Home,
    /// Failsafe time-outs and actions.
    pub failsafe: FailsafeConfig,
    /// The Pitot sensor's transfer function.
    pub pitot: Ms4525,
    /// Static pressure for the true airspeed, Pa.
    pub static_pressure_pa: f64,
    /// Nominal control period, ns (the first cycle's dt).
    pub period_ns: u64,
    /// How the flight starts.
    pub start: Start,
    /// The navigation estimator's tuning and what the controller flies of it.
    pub estimator: EstimatorConfig,
    /// The safety pilot's RC receiver, if there is one ([`crate::core::rc`]).
    pub rc: Option<RcConfig>,
}

impl CoreConfig {
    /// The first field out of range or inconsistent with another, with why: what arming
    /// checks ([`crate::core::arming`]), so that a core built in code is held to what a
    /// configuration file is.
    pub fn first_inconsistency(&self) -> Option<(&'static str, String)> {
        if let Some(v) = self.failsafe.first_violation() {
            return Some(v);
        }
        if let Some(v) = self.estimator.first_violation() {
            return Some(v);
        }
        if !self.mode.is_valid() {
            return Some((
                "control.mode",
                format!("a set-point is not usable: {:?}", self.mode),
            ));
        }
        let bank_limit_deg = self.gains.bank_limit_rad.to_degrees();
        if self.failsafe.gps_loss.bank_deg > bank_limit_deg {
            return Some((
                "failsafe.gps_loss.bank_deg",
                format!(
                    "must be within the bank limit ({bank_limit_deg:.1} deg), got {}",
                    self.failsafe.gps_loss.bank_deg
                ),
            ));
        }
        if let Some(g) = self.failsafe.geofence {
            // Return circles home at the loiter radius: inside the fence, with its margin.
            let loiter = self.gains.guidance.loiter_radius_m;
            if g.radius_m < 2.0 * loiter {
                return Some((
                    "failsafe.geofence.radius_m",
                    format!(
                        "must be at least twice the loiter radius ({loiter} m), got {}",
                        g.radius_m
                    ),
                ));
            }
            let altitude = match self.mode {
                Mode::Cruise { altitude_m, .. }
                | Mode::Loiter { altitude_m, .. }
                | Mode::Return { altitude_m, .. } => Some(altitude_m),
                _ => None,
            };
            if let Some(a) = altitude.filter(|a| *a >= g.ceiling_m - 5.0) {
                return Some((
                    "failsafe.geofence.ceiling_m",
                    format!(
                        "must be more than 5 m above the mode's altitude ({a} m), got {}",
                        g.ceiling_m
                    ),
                ));
            }
        }
        if self.period_ns == 0 {
            return Some(("control.rate_hz", "the control period is zero".into()));
        }
        if !(self.static_pressure_pa.is_finite() && self.static_pressure_pa > 0.0) {
            return Some((
                "static_pressure_pa",
                format!("must be positive, got {}", self.static_pressure_pa),
            ));
        }
        None
    }
}
