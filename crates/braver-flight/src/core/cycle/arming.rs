//! Arming and disarming, inputs applied between cycles: the pre-arm checks of
//! [`crate::core::arming`] against the core's state (the health, the battery, the Pitot's zero,
//! the estimator's convergence, the host's real-time set-up and outputs), each refusal an
//! event naming it, and the disarm that clears a latched termination.

use super::FlightCore;
use crate::core::arming::ArmRefusal;
use crate::core::event::{Event, EventKind};
use crate::core::gps_loss::GpsLoss;

impl FlightCore {
    /// The pre-arm checks at `t_ns` ([`crate::core::arming`]), without arming or an event.
    pub fn arm_check(&self, t_ns: u64) -> Result<(), ArmRefusal> {
        use crate::core::pitot_check::Calibration;
        if self.health.terminated() {
            return Err(ArmRefusal::Terminated);
        }
        if self
            .rc
            .as_ref()
            .is_some_and(|l| l.config().arm_requires_rc && !l.healthy())
        {
            return Err(ArmRefusal::RcLost);
        }
        if let Some((field, _)) = self.config.first_inconsistency() {
            return Err(ArmRefusal::Configuration(field));
        }
        if self.realtime_ok == Some(false) && !self.config.failsafe.arm_without_realtime {
            return Err(ArmRefusal::RealTime);
        }
        if !self.output_ok {
            return Err(ArmRefusal::Output);
        }
        if self.battery.configured() {
            if self.battery.voltage_v(t_ns).is_none() {
                return Err(ArmRefusal::BatterySilent);
            }
            if self.battery.too_low_to_arm(t_ns) {
                return Err(ArmRefusal::BatteryLow);
            }
        }
        // The navigator's own checks apply when the core flies on bytes (not on a measurement
        // given directly).
        match self.nav.pitot_check().calibration() {
            Calibration::Running { .. } if self.fed_bytes => {
                return Err(ArmRefusal::PitotCalibrating);
            }
            Calibration::Failed { .. } => return Err(ArmRefusal::PitotCalibrationFailed),
            _ => {}
        }
        if let Some(s) = self.health.first_unhealthy() {
            return Err(ArmRefusal::Unhealthy(s));
        }
        if self.fed_bytes && !crate::core::arming::estimator_converged(self.nav.estimator()) {
            return Err(ArmRefusal::EstimatorNotConverged);
        }
        Ok(())
    }

    /// Arms if the pre-arm checks pass ([`FlightCore::arm_check`]); a refusal is an event
    /// naming it. The arming event's value is the battery voltage (NaN: no monitor).
    pub fn request_arm(&mut self, t_ns: u64) -> Result<(), ArmRefusal> {
        if self.armed {
            return Ok(());
        }
        if let Err(why) = self.arm_check(t_ns) {
            self.events.push(Event {
                t_ns,
                kind: EventKind::ArmRefused,
                source: match why {
                    ArmRefusal::Unhealthy(s) => Some(s),
                    _ => None,
                },
                value: f64::from(why.code()),
            });
            return Err(why);
        }
        self.armed = true;
        self.controller.reset();
        self.bypassed = false;
        self.gps_loss = GpsLoss::default();
        self.events.push(Event {
            t_ns,
            kind: EventKind::Armed,
            source: None,
            value: self.battery.voltage_v(t_ns).unwrap_or(f64::NAN),
        });
        Ok(())
    }

    /// The host's real-time set-up: whether it succeeded (never told: a host without one,
    /// a simulation or replay, which is no reason to refuse arming).
    pub fn set_realtime(&mut self, ok: bool) {
        self.realtime_ok = Some(ok);
    }

    /// The host's last write to the outputs: whether it succeeded. The first failure of a
    /// run is an event; arming is refused until a write succeeds.
    pub fn set_output_ok(&mut self, ok: bool) {
        if self.output_ok && !ok {
            self.events.push(Event {
                t_ns: self.last_t_ns.unwrap_or(0),
                kind: EventKind::OutputFailed,
                source: None,
                value: f64::NAN,
            });
        }
        self.output_ok = ok;
    }

    /// Disarms (motor to minimum, surfaces to trim) and clears a latched termination.
    pub fn disarm(&mut self, t_ns: u64) {
        if self.armed {
            self.armed = false;
            self.health.clear_termination();
            self.battery.clear();
            self.events.push(Event {
                t_ns,
                kind: EventKind::Disarmed,
                source: None,
                value: f64::NAN,
            });
        }
    }
}
