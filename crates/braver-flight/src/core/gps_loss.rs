//! What the airplane flies without a position: PX4's fixed-wing GPS failure navigation
//! (`navigator/gpsfailure`, parameters `NAV_GPSF_LT`, `NAV_GPSF_R`, `NAV_GPSF_P`,
//! `NAV_GPSF_TR`): an open-loop loiter at a fixed bank, pitch and thrust that keeps the
//! airplane turning about where it lost the GPS instead of flying a heading into the
//! distance, then the flight termination if the GPS has not come back after a time-out.
//!
//! | lost | bank | pitch | throttle | airspeed the law's dynamic pressure uses |
//! | --- | --- | --- | --- | --- |
//! | GPS | `bank_deg` (clockwise) | trim | the airspeed hold on the Pitot | the Pitot's |
//! | GPS and Pitot | `bank_deg` | trim | `blind_throttle`, else the trim throttle | the trim airspeed |
//!
//! With the Pitot lost as well the estimator's airspeed (its velocity minus its wind) is dead
//! reckoning on accelerometers alone and drifts without bound, so it is not flown: the trim
//! pitch with the trim throttle is the combination whose airspeed is known (the trim's in
//! level flight; in the loiter's 15° bank the same pitch holds a smaller angle of attack and
//! the Braver settles at 8.1 m/s against its 7 m/s trim, sinking 0.06 m/s: the closed-loop
//! test in `tests/failsafes.rs`). The law's dynamic pressure then uses the trim airspeed. PX4's
//! default pitch is 0° because its airframes trim near it; the Braver's trim pitch is its own
//! ([`braver_dynamics::trim::Trim::theta_rad`]).
//!
//! A geofence cannot be checked without a position; what it does then is
//! [`GpsLossConfig::fence_without_position`].

/// Whether the GPS loss's loiter and time-out apply to `mode`: to every mode that flies a
/// position or an altitude, not to `level` (wings level on the AHRS, which needs neither, as
/// PX4's GPS failure navigation leaves its stabilised modes alone).
pub fn applies(mode: &crate::core::controller::Mode) -> bool {
    !matches!(mode, crate::core::controller::Mode::Level { .. })
}

/// What a configured geofence does while the position is unknown (the GPS lost).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FenceWithoutPosition {
    /// Nothing more than the GPS loss's own loiter and time-out; a breach already in force
    /// stays in force until a position clears it.
    #[default]
    Loiter,
    /// The terminate action at once: a fence that cannot be checked is taken as breached.
    Terminate,
}

/// The GPS-loss failsafe's settings (`[failsafe.gps_loss]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsLossConfig {
    /// Bank of the open-loop loiter, degrees, clockwise (PX4 `NAV_GPSF_R`, 15°); within the
    /// controller's bank limit.
    pub bank_deg: f64,
    /// Loiter this long for the GPS to come back, then terminate, s (PX4 `NAV_GPSF_LT`, 30 s);
    /// 0 never terminates.
    pub terminate_after_s: f64,
    /// Throttle while the Pitot is lost too, 0..1 (PX4 `NAV_GPSF_TR`); absent: the trim
    /// throttle.
    pub blind_throttle: Option<f64>,
    /// What a geofence does while the position is unknown.
    pub fence_without_position: FenceWithoutPosition,
}

impl Default for GpsLossConfig {
    fn default() -> Self {
        Self {
            bank_deg: 15.0,
            terminate_after_s: 30.0,
            blind_throttle: None,
            fence_without_position: FenceWithoutPosition::Loiter,
        }
    }
}

impl GpsLossConfig {
    /// The first field out of range, with why (dotted names as in the configuration file).
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        if !(self.bank_deg.is_finite() && (0.0..=45.0).contains(&self.bank_deg)) {
            return Some((
                "failsafe.gps_loss.bank_deg",
                format!("must be within 0..=45, got {}", self.bank_deg),
            ));
        }
        if !(self.terminate_after_s.is_finite() && (0.0..=3600.0).contains(&self.terminate_after_s))
        {
            return Some((
                "failsafe.gps_loss.terminate_after_s",
                format!(
                    "must be within 0..=3600 (0: never), got {}",
                    self.terminate_after_s
                ),
            ));
        }
        if let Some(t) = self.blind_throttle {
            if !(t.is_finite() && (0.0..=1.0).contains(&t)) {
                return Some((
                    "failsafe.gps_loss.blind_throttle",
                    format!("must be within 0..=1, got {t}"),
                ));
            }
        }
        None
    }
}

/// What the GPS-loss failsafe asks of this cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GpsLossStep {
    /// The GPS is healthy (or the airplane disarmed): nothing.
    Inactive,
    /// Fly the open-loop loiter.
    Loiter,
    /// Terminate now (the time-out ran out, or a fence cannot be checked).
    Terminate,
}

/// The GPS loss's state across cycles: when it began.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpsLoss {
    since_ns: Option<u64>,
    terminate_asked: bool,
}

impl GpsLoss {
    /// One cycle at `now_ns`: whether the GPS is healthy, whether armed, and whether a geofence
    /// is configured.
    pub fn update(
        &mut self,
        config: &GpsLossConfig,
        now_ns: u64,
        gps_healthy: bool,
        armed: bool,
        fence: bool,
    ) -> GpsLossStep {
        if gps_healthy || !armed {
            *self = Self::default();
            return GpsLossStep::Inactive;
        }
        let since = *self.since_ns.get_or_insert(now_ns);
        let timed_out = config.terminate_after_s > 0.0
            && now_ns.saturating_sub(since) >= (config.terminate_after_s * 1e9).round() as u64;
        let fence_terminates =
            fence && config.fence_without_position == FenceWithoutPosition::Terminate;
        if (timed_out || fence_terminates) && !self.terminate_asked {
            // Asked once: the health monitor latches it.
            self.terminate_asked = true;
            return GpsLossStep::Terminate;
        }
        GpsLossStep::Loiter
    }

    /// When the loss began (on the loop's clock, ns), if the GPS is lost while armed.
    pub fn since_ns(&self) -> Option<u64> {
        self.since_ns
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    #[test]
    fn it_loiters_then_terminates_once_at_the_time_out_and_a_returning_gps_ends_it() {
        let cfg = GpsLossConfig {
            terminate_after_s: 5.0,
            ..GpsLossConfig::default()
        };
        let mut g = GpsLoss::default();
        assert_eq!(g.update(&cfg, 0, true, true, false), GpsLossStep::Inactive);
        let ms = S / 1000;
        let mut terminated_at = Vec::new();
        for k in 1..=800u64 {
            let t = k * 10 * ms;
            if g.update(&cfg, t, false, true, false) == GpsLossStep::Terminate {
                terminated_at.push(t);
            }
        }
        // Lost at 0.01 s: terminate at 5.01 s and only then.
        assert_eq!(terminated_at, [5010 * ms]);
        assert_eq!(g.since_ns(), Some(10 * ms));
        // The GPS back: inactive, and a new loss starts a new time-out.
        assert_eq!(
            g.update(&cfg, 9 * S, true, true, false),
            GpsLossStep::Inactive
        );
        assert_eq!(
            g.update(&cfg, 10 * S, false, true, false),
            GpsLossStep::Loiter
        );
        assert_eq!(g.since_ns(), Some(10 * S));
    }

    #[test]
    fn zero_never_terminates_and_a_fence_without_position_can_terminate_at_once() {
        let never = GpsLossConfig {
            terminate_after_s: 0.0,
            ..GpsLossConfig::default()
        };
        let mut g = GpsLoss::default();
        for k in 0..10_000u64 {
            assert_eq!(
                g.update(&never, k * S, false, true, true),
                GpsLossStep::Loiter
            );
        }
        let strict = GpsLossConfig {
            fence_without_position: FenceWithoutPosition::Terminate,
            ..GpsLossConfig::default()
        };
        let mut g = GpsLoss::default();
        assert_eq!(
            g.update(&strict, S, false, true, true),
            GpsLossStep::Terminate
        );
        // Without a fence the same setting is only the loiter.
        let mut g = GpsLoss::default();
        assert_eq!(
            g.update(&strict, S, false, true, false),
            GpsLossStep::Loiter
        );
        // Disarmed: nothing.
        assert_eq!(
            g.update(&strict, S, false, false, true),
            GpsLossStep::Inactive
        );
    }

    #[test]
    fn out_of_range_settings_are_named() {
        let bad = GpsLossConfig {
            bank_deg: 60.0,
            ..GpsLossConfig::default()
        };
        assert_eq!(
            bad.first_violation().map(|v| v.0),
            Some("failsafe.gps_loss.bank_deg")
        );
        let bad = GpsLossConfig {
            blind_throttle: Some(f64::NAN),
            ..GpsLossConfig::default()
        };
        assert_eq!(
            bad.first_violation().map(|v| v.0),
            Some("failsafe.gps_loss.blind_throttle")
        );
        assert!(GpsLossConfig::default().first_violation().is_none());
    }
}
