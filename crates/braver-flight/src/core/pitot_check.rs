//! The Pitot sensor's zero at start-up and its plausibility in flight.
//!
//! **Zero offset.** An MS4525DO reads a few to some tens of pascals at rest (its total error
//! band is ±1.5 % of the 1 psi span, about ±100 Pa), which at the Braver's 7 m/s (30 Pa of
//! dynamic pressure) would be an airspeed error of metres per second. As ArduPilot does at boot
//! (`AP_Airspeed::calibrate`), the first `calibration_samples` reads on the ground are averaged
//! and that mean is taken off every later read. Until it is done the sensor gives no airspeed
//! and arming is refused; a mean beyond `max_offset_pa` (wind on the tube, a blocked or
//! swapped port, a broken sensor) fails the calibration and arming is refused, naming it.
//!
//! **Plausibility.** ArduPilot's `AP_Airspeed::check_sensor_ahrs_wind_max_failures`: at each
//! GPS fix (5 Hz, ArduPilot's own 5 Hz), the airspeed times the estimated Pitot scale is
//! compared with what the GPS velocity and the estimated wind give (`|v_ground − ŵ|`,
//! horizontal), the wind and scale as the estimator had them before any doubt
//! ([`PitotCheck::reference_wind`]). A health probability decays by
//! 0.9 on a disagreement beyond `max_error_mps` and grows by 0.98·p + 0.02 on an agreement; below
//! 0.1 the sensor is unhealthy (22 disagreeing fixes in a row from full health: 4.4 s) and above
//! 0.95 healthy again (from 0.1: 143 agreeing fixes, 29 s; ArduPilot's `ARSPD_OPTIONS` bits 0 and 1, disable and re-enable). While
//! unhealthy its reads are neither flown nor fused, so the health monitor sees the Pitot lost
//! and the Pitot-loss failsafe flies. A blocked tube is found 22 fixes after its first
//! disagreeing one and trusted again 148 agreeing fixes after it clears (`tests/failsafes.rs`).

/// The Pitot checks' settings (`[failsafe.pitot]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PitotCheckConfig {
    /// Reads averaged for the zero offset at start-up (20: 2 s at 10 Hz); 0 takes no offset
    /// (a flight that starts in the air, where the tube is never at rest).
    pub calibration_samples: u32,
    /// The largest plausible zero offset, Pa.
    pub max_offset_pa: f64,
    /// A disagreement with the GPS velocity less the wind beyond this is implausible, m/s;
    /// 0 turns the check off.
    pub max_error_mps: f64,
}

impl Default for PitotCheckConfig {
    fn default() -> Self {
        Self {
            calibration_samples: 20,
            max_offset_pa: 100.0,
            max_error_mps: 3.0,
        }
    }
}

impl PitotCheckConfig {
    /// The first field out of range, with why (dotted names as in the configuration file).
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        if self.calibration_samples > 1000 {
            return Some((
                "failsafe.pitot.calibration_samples",
                format!("must be at most 1000, got {}", self.calibration_samples),
            ));
        }
        for (name, v, lo, hi) in [
            (
                "failsafe.pitot.max_offset_pa",
                self.max_offset_pa,
                0.0,
                1000.0,
            ),
            (
                "failsafe.pitot.max_error_mps",
                self.max_error_mps,
                0.0,
                50.0,
            ),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((
                    name,
                    format!(
                        "must be within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                ));
            }
        }
        None
    }
}

/// Where the zero-offset calibration is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Calibration {
    /// Averaging: reads so far and their sum, Pa.
    Running {
        /// Reads taken.
        n: u32,
        /// Their sum, Pa.
        sum_pa: f64,
    },
    /// Done: the offset taken off every read, Pa.
    Done {
        /// The offset, Pa.
        offset_pa: f64,
    },
    /// The mean was beyond the plausible offset; the sensor gives no airspeed.
    Failed {
        /// The mean read, Pa.
        offset_pa: f64,
    },
}

/// A change of the Pitot checks, for the core to turn into an event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PitotTransition {
    /// The calibration finished (value: the offset, Pa).
    Calibrated(f64),
    /// The calibration failed (value: the mean read, Pa).
    CalibrationFailed(f64),
    /// The airspeed disagrees with the GPS and the wind (value: the last disagreement, m/s).
    Implausible(f64),
    /// It agrees again.
    Plausible,
}

const BAD_DECAY: f64 = 0.90;
const GOOD_GROWTH: f64 = 0.98;
const UNHEALTHY_BELOW: f64 = 0.1;
const HEALTHY_ABOVE: f64 = 0.95;

/// Fixes of wind history the comparison looks back (5 s at 5 Hz).
pub const WIND_LOOKBACK: usize = 25;

/// The calibration and plausibility state of one Pitot sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitotCheck {
    config: PitotCheckConfig,
    calibration: Calibration,
    probability: f64,
    plausible: bool,
    transition: Option<PitotTransition>,
    winds: [[f64; 3]; WIND_LOOKBACK],
    winds_len: usize,
    winds_next: usize,
}

impl PitotCheck {
    /// A check that calibrates first (`calibrate`), or starts calibrated with no offset.
    pub fn new(config: PitotCheckConfig, calibrate: bool) -> Self {
        Self {
            config,
            calibration: if calibrate && config.calibration_samples > 0 {
                Calibration::Running { n: 0, sum_pa: 0.0 }
            } else {
                Calibration::Done { offset_pa: 0.0 }
            },
            probability: 1.0,
            plausible: true,
            transition: None,
            winds: [[0.0; 3]; WIND_LOOKBACK],
            winds_len: 0,
            winds_next: 0,
        }
    }

    /// The wind and Pitot scale to compare with, given the estimator's now (wind north, east,
    /// m/s, and the scale: true airspeed over the sensor's): the estimate of [`WIND_LOOKBACK`]
    /// fixes ago, kept while the sensor is trusted (p > 0.95) and frozen while it is suspect.
    /// A faulty tube's first reads pass the estimator's gate before the check can tell (in the
    /// blocked-tube test the wind estimate moved 2.7 m/s in 0.4 s), and once excluded the Pitot
    /// no longer corrects it: compared with that wind the check would agree with the fault and
    /// never trust the sensor again. The scale goes with the wind because in straight flight
    /// the estimator can trade one for the other (only turns separate them): the pair agrees
    /// with the airspeed, each alone need not (a 1000 s calm flight drifted them apart by more
    /// than 3 m/s of airspeed).
    pub fn reference_wind(&mut self, wind_now: [f64; 3]) -> [f64; 3] {
        if self.probability > HEALTHY_ABOVE {
            self.winds[self.winds_next] = wind_now;
            self.winds_next = (self.winds_next + 1) % WIND_LOOKBACK;
            self.winds_len = (self.winds_len + 1).min(WIND_LOOKBACK);
        }
        if self.winds_len == 0 {
            return wind_now;
        }
        // The oldest kept.
        let oldest = (self.winds_next + WIND_LOOKBACK - self.winds_len) % WIND_LOOKBACK;
        self.winds[oldest]
    }

    /// Takes one read's differential pressure, Pa: the corrected pressure once calibrated,
    /// `None` while calibrating or after a failed calibration.
    pub fn correct(&mut self, dp_pa: f64) -> Option<f64> {
        match &mut self.calibration {
            Calibration::Done { offset_pa } => Some(dp_pa - *offset_pa),
            Calibration::Failed { .. } => None,
            Calibration::Running { n, sum_pa } => {
                *n += 1;
                *sum_pa += dp_pa;
                if *n >= self.config.calibration_samples {
                    let mean = *sum_pa / f64::from(*n);
                    if mean.abs() <= self.config.max_offset_pa {
                        self.calibration = Calibration::Done { offset_pa: mean };
                        self.transition = Some(PitotTransition::Calibrated(mean));
                    } else {
                        self.calibration = Calibration::Failed { offset_pa: mean };
                        self.transition = Some(PitotTransition::CalibrationFailed(mean));
                    }
                }
                None
            }
        }
    }

    /// One comparison of the airspeed with the GPS velocity less the wind (both m/s).
    pub fn compare(&mut self, airspeed_mps: f64, ground_minus_wind_mps: f64) {
        if self.config.max_error_mps <= 0.0
            || !(airspeed_mps.is_finite() && ground_minus_wind_mps.is_finite())
        {
            return;
        }
        let error = (airspeed_mps - ground_minus_wind_mps).abs();
        self.probability = if error > self.config.max_error_mps {
            BAD_DECAY * self.probability
        } else {
            GOOD_GROWTH * self.probability + (1.0 - GOOD_GROWTH)
        };
        if self.plausible && self.probability < UNHEALTHY_BELOW {
            self.plausible = false;
            self.transition = Some(PitotTransition::Implausible(error));
        } else if !self.plausible && self.probability > HEALTHY_ABOVE {
            self.plausible = true;
            self.transition = Some(PitotTransition::Plausible);
        }
    }

    /// Whether its reads may be flown and fused: calibrated and plausible.
    pub fn usable(&self) -> bool {
        self.plausible && matches!(self.calibration, Calibration::Done { .. })
    }

    /// Whether the airspeed agrees with the GPS and the wind.
    pub fn plausible(&self) -> bool {
        self.plausible
    }

    /// The health probability (1 at start).
    pub fn probability(&self) -> f64 {
        self.probability
    }

    /// Where the calibration is.
    pub fn calibration(&self) -> Calibration {
        self.calibration
    }

    /// The last change, once.
    pub fn take_transition(&mut self) -> Option<PitotTransition> {
        self.transition.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_of_the_first_reads_is_the_offset_and_an_implausible_one_fails() {
        let mut c = PitotCheck::new(PitotCheckConfig::default(), true);
        for k in 0..19 {
            assert_eq!(c.correct(12.0 + f64::from(k % 3) - 1.0), None);
            assert!(!c.usable());
        }
        assert_eq!(c.correct(12.0), None, "the 20th read completes it");
        let Calibration::Done { offset_pa } = c.calibration() else {
            panic!("{:?}", c.calibration());
        };
        // Reads of 11, 12, 13, ... (seven 11s, six 12s, six 13s) and one of 12: 239 / 20.
        assert!((offset_pa - 11.95).abs() < 1e-12, "{offset_pa}");
        assert_eq!(
            c.take_transition(),
            Some(PitotTransition::Calibrated(offset_pa))
        );
        assert!(c.usable());
        assert_eq!(c.correct(42.0), Some(42.0 - offset_pa));

        let mut c = PitotCheck::new(PitotCheckConfig::default(), true);
        for _ in 0..20 {
            c.correct(150.0);
        }
        assert_eq!(c.calibration(), Calibration::Failed { offset_pa: 150.0 });
        assert_eq!(
            c.take_transition(),
            Some(PitotTransition::CalibrationFailed(150.0))
        );
        assert_eq!(c.correct(0.0), None);
        // Started in the air: no calibration, no offset.
        let mut c = PitotCheck::new(PitotCheckConfig::default(), false);
        assert_eq!(c.correct(30.0), Some(30.0));
    }

    #[test]
    fn a_sustained_disagreement_is_implausible_after_22_fixes_and_recovers_on_agreement() {
        let mut c = PitotCheck::new(PitotCheckConfig::default(), false);
        // Agreeing within 3 m/s: stays plausible.
        for _ in 0..100 {
            c.compare(7.0, 9.5);
        }
        assert!(c.plausible());
        assert!((c.probability() - 1.0).abs() < 1e-12);
        // A blocked tube reads 0 at 7 m/s: 0.9^22 = 0.098 < 0.1 < 0.9^21.
        let mut implausible_at = None;
        for k in 1..=40 {
            c.compare(0.0, 7.0);
            if implausible_at.is_none() && !c.plausible() {
                implausible_at = Some(k);
            }
        }
        assert_eq!(implausible_at, Some(22));
        assert_eq!(c.take_transition(), Some(PitotTransition::Implausible(7.0)));
        assert!(!c.usable());
        // From 0.9^40 back above 0.95 on agreeing fixes.
        let mut plausible_at = None;
        for k in 1..=300 {
            c.compare(7.0, 7.2);
            if plausible_at.is_none() && c.plausible() {
                plausible_at = Some(k);
            }
        }
        // 1 − p = (1 − 0.9^40)·0.98^k < 0.05: k = 148.
        assert_eq!(plausible_at, Some(148));
        assert_eq!(c.take_transition(), Some(PitotTransition::Plausible));
    }

    #[test]
    fn out_of_range_settings_are_named() {
        let bad = PitotCheckConfig {
            max_error_mps: -1.0,
            ..PitotCheckConfig::default()
        };
        assert_eq!(
            bad.first_violation().map(|v| v.0),
            Some("failsafe.pitot.max_error_mps")
        );
    }
}
