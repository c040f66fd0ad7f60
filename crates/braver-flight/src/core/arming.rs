//! The pre-arm checks, as ArduPlane's `AP_Arming` and PX4's commander run them: arming is
//! refused, naming the reason, while anything the flight depends on is not ready. In the order
//! they are checked:
//!
//! 1. the terminate action is latched (disarm first);
//! 2. the configuration is inconsistent (`CoreConfig::first_inconsistency`, in the cycle's configuration);
//! 3. the host's real-time set-up failed, unless `failsafe.arm_without_realtime`;
//! 4. the host's last write to the outputs failed;
//! 5. a configured battery monitor is silent, or below its warning voltage
//!    ([`crate::core::battery`]; ArduPilot checks the battery before the sensors too);
//! 6. the Pitot's zero offset is not taken yet, or was implausible ([`crate::core::pitot_check`]);
//! 7. a sensor is not healthy;
//! 8. the navigation estimator has not converged (when the controller flies on it): not started
//!    on a fix, or a horizontal position or velocity σ above [`MAX_POSITION_SIGMA_M`],
//!    [`MAX_VELOCITY_SIGMA_MPS`] (a cold receiver's first fixes report tens of metres).
//!
//! Each refusal is an `arm_refused` event whose value is [`ArmRefusal::code`] (and whose source is
//! the unhealthy sensor), so the log and the ground station name it too.

use crate::core::measurement::Source;

/// Fixes the estimator must have taken before arming (the first, which starts it, counts): it
/// starts with the fix's own accuracies as its covariance, so the σ bounds below decide.
pub const MIN_GPS_FIXES: u64 = 1;
/// Largest horizontal position σ to arm with, m (the receiver's own slow error is ~2 m).
pub const MAX_POSITION_SIGMA_M: f64 = 5.0;
/// Largest horizontal velocity σ to arm with, m/s. The estimator starts at σ² = sAcc² + 0.1
/// per axis (0.49 m/s horizontal for the u-blox's 0.15 m/s), which the process noise grows
/// between fixes: a bound of 0.5 m/s would refuse or pass by the phase of the fixes.
pub const MAX_VELOCITY_SIGMA_MPS: f64 = 1.0;

/// Why arming was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum ArmRefusal {
    /// A sensor is not healthy.
    #[error("{} is not healthy", .0.name())]
    Unhealthy(Source),
    /// The terminate action is latched; disarm first.
    #[error("the terminate action is engaged; disarm first")]
    Terminated,
    /// The configuration is inconsistent (the field named).
    #[error("the configuration is inconsistent: {0}")]
    Configuration(&'static str),
    /// The host's real-time set-up failed.
    #[error("the real-time set-up failed (failsafe.arm_without_realtime = true arms without it)")]
    RealTime,
    /// The host's last write to the outputs failed.
    #[error("the last write to the outputs failed")]
    Output,
    /// The Pitot's zero offset is still being taken (keep the tube out of the wind).
    #[error("the Pitot's zero offset is still being taken")]
    PitotCalibrating,
    /// The Pitot's zero offset was implausible.
    #[error("the Pitot's zero offset was implausible (wind on the tube, or a blocked port)")]
    PitotCalibrationFailed,
    /// The navigation estimator has not converged.
    #[error("the navigation estimator has not converged")]
    EstimatorNotConverged,
    /// A configured battery monitor gives no reading.
    #[error("the battery monitor gives no reading")]
    BatterySilent,
    /// The battery is below its warning voltage.
    #[error("the battery is below its warning voltage")]
    BatteryLow,
    /// Arming needs the RC link (`rc.arm_requires_rc`) and it is not healthy.
    #[error("the RC link is not healthy")]
    RcLost,
}

impl ArmRefusal {
    /// The number logged as the `arm_refused` event's value.
    pub fn code(self) -> u8 {
        match self {
            ArmRefusal::Unhealthy(_) => 0,
            ArmRefusal::Terminated => 1,
            ArmRefusal::Configuration(_) => 2,
            ArmRefusal::RealTime => 3,
            ArmRefusal::Output => 4,
            ArmRefusal::PitotCalibrating => 5,
            ArmRefusal::PitotCalibrationFailed => 6,
            ArmRefusal::EstimatorNotConverged => 7,
            ArmRefusal::BatterySilent => 8,
            ArmRefusal::BatteryLow => 9,
            ArmRefusal::RcLost => 10,
        }
    }
}

/// The text of an `arm_refused` event from its source and value (a code of [`ArmRefusal::code`];
/// an old log's NaN is the unhealthy source).
pub fn refusal_text(source: Option<Source>, value: f64) -> &'static str {
    let code = if value.is_finite() { value as i64 } else { 0 };
    match (code, source) {
        (0, Some(Source::Gps)) => "gps not healthy",
        (0, Some(Source::Ahrs)) => "ahrs not healthy",
        (0, Some(Source::Pitot)) => "pitot not healthy",
        (1, _) => "the terminate action is engaged; disarm first",
        (2, _) => "the configuration is inconsistent",
        (3, _) => "the real-time set-up failed",
        (4, _) => "the last write to the outputs failed",
        (5, _) => "the Pitot's zero offset is still being taken",
        (6, _) => "the Pitot's zero offset was implausible",
        (7, _) => "the navigation estimator has not converged",
        (8, _) => "the battery monitor gives no reading",
        (9, _) => "the battery is below its warning voltage",
        (10, _) => "the RC link is not healthy",
        _ => "unknown reason",
    }
}

/// Whether the estimator is ready to fly on: started, [`MIN_GPS_FIXES`] fused, and its
/// horizontal position and velocity σ within bounds.
pub fn estimator_converged(e: &crate::core::estimator::Estimator) -> bool {
    use crate::core::estimator::idx;
    let p = e.variances();
    let pos = (p[idx::POS] + p[idx::POS + 1]).sqrt();
    let vel = (p[idx::VEL] + p[idx::VEL + 1]).sqrt();
    e.initialised()
        && e.counters().gps_fused >= MIN_GPS_FIXES
        && pos <= MAX_POSITION_SIGMA_M
        && vel <= MAX_VELOCITY_SIGMA_MPS
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_refusal_has_a_code_whose_text_names_it() {
        let all = [
            ArmRefusal::Unhealthy(Source::Pitot),
            ArmRefusal::Terminated,
            ArmRefusal::Configuration("failsafe.battery.return_v"),
            ArmRefusal::RealTime,
            ArmRefusal::Output,
            ArmRefusal::PitotCalibrating,
            ArmRefusal::PitotCalibrationFailed,
            ArmRefusal::EstimatorNotConverged,
            ArmRefusal::BatterySilent,
            ArmRefusal::BatteryLow,
        ];
        for (k, r) in all.iter().enumerate() {
            assert_eq!(usize::from(r.code()), k);
            let source = match r {
                ArmRefusal::Unhealthy(s) => Some(*s),
                _ => None,
            };
            assert_ne!(refusal_text(source, f64::from(r.code())), "unknown reason");
        }
        assert_eq!(
            refusal_text(Some(Source::Gps), f64::NAN),
            "gps not healthy",
            "a log written before the codes"
        );
    }
}
