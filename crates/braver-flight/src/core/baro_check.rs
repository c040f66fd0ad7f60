//! The barometer's zero at home and its health: lost, stuck or implausible, the altitude
//! falls back on the GPS.
//!
//! **Altitude.** The pressure becomes an altitude above home by the hypsometric equation of an
//! isothermal layer, h = (R T / g) ln(p_ref / p), at the outside air temperature the core
//! assumes ([`crate::core::air::AIR_TEMPERATURE_K`]): over the tens of metres a mini airplane
//! climbs the ISA lapse changes h by 0.1 %, while an air temperature wrong by 10 K scales it by
//! 3.4 % (1.7 m at 50 m: the limit of a barometer without an outside-air thermometer).
//!
//! **Zero.** A flight that starts on the ground averages its first `zero_samples` reads there:
//! that pressure is home's (ArduPilot's `AP_Baro::calibrate` at boot). A flight that starts in
//! the air (a simulation) takes the core's static pressure at home as the zero, as if zeroed
//! there before take-off.
//!
//! **Health** (what ArduPilot's `AP_Baro` health and EKF3's height-source fallback do, in
//! three checks):
//! - *lost*: no read that decodes for `timeout_s`;
//! - *stuck*: `stuck_reads` reads in a row with the same raw pressure and temperature
//!   (a 20-bit converter with 1.3 Pa of noise never repeats itself for long; a hung chip, a bus
//!   returning the last transfer, or a frozen driver does);
//! - *implausible*: a pressure outside 30–110 kPa or a die temperature outside −40–85 °C (the
//!   part's range), or the estimator gating every altitude for `implausible_after_s` (a wet or
//!   blocked static port, a step the GPS does not see).
//!
//! While unhealthy the barometer is not fused, so the GPS alone holds the altitude. It is
//! healthy again after `recover_after_s` of good, moving reads that agree with the estimate;
//! after a loss or a stuck spell its bias is re-anchored on the altitude the GPS kept (the
//! part may have drifted while silent). Each change is one transition, which the core turns
//! into an event.

use crate::core::air::{AIR_TEMPERATURE_K, R_AIR};
use crate::core::event::{Event, EventKind};
use braver_io::baro::BaroReading;

/// Standard gravity, m/s².
const G0_MPS2: f64 = 9.80665;

/// The barometer checks' settings (`[failsafe.baro]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaroCheckConfig {
    /// Reads averaged for the zero at home on the ground (20: 1 s at 20 Hz), at least 1.
    pub zero_samples: u32,
    /// No read for this long: lost, s.
    pub timeout_s: f64,
    /// This many identical raw reads in a row: stuck.
    pub stuck_reads: u32,
    /// Every altitude gated for this long: implausible, s.
    pub implausible_after_s: f64,
    /// Good reads for this long: healthy again, s.
    pub recover_after_s: f64,
}

impl Default for BaroCheckConfig {
    fn default() -> Self {
        Self {
            zero_samples: 20,
            timeout_s: 0.5,
            stuck_reads: 10,
            implausible_after_s: 2.0,
            recover_after_s: 2.0,
        }
    }
}

impl BaroCheckConfig {
    /// The first field out of range, with why (dotted names as in the configuration file).
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        for (name, v, lo, hi) in [
            ("failsafe.baro.zero_samples", self.zero_samples, 1, 1000),
            ("failsafe.baro.stuck_reads", self.stuck_reads, 2, 1000),
        ] {
            if !(lo..=hi).contains(&v) {
                return Some((name, format!("must be within {lo}..={hi}, got {v}")));
            }
        }
        for (name, v, lo, hi) in [
            ("failsafe.baro.timeout_s", self.timeout_s, 0.05, 60.0),
            (
                "failsafe.baro.implausible_after_s",
                self.implausible_after_s,
                0.1,
                600.0,
            ),
            (
                "failsafe.baro.recover_after_s",
                self.recover_after_s,
                0.1,
                600.0,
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

/// The barometer's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaroState {
    /// Averaging the zero at home.
    Zeroing,
    /// Fused.
    Healthy,
    /// No read for the time-out.
    Lost,
    /// The same raw read over and over.
    Stuck,
    /// Out of the part's range, or at odds with the estimate.
    Implausible,
}

/// A change of the barometer's state, for the event log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaroTransition {
    /// Zeroed at home (the reference pressure, Pa).
    Zeroed(f64),
    /// Lost (the age of the last read, s).
    Lost(f64),
    /// Stuck (the pressure it repeats, Pa).
    Stuck(f64),
    /// Implausible (the altitude's disagreement with the estimate, m, or the pressure, Pa,
    /// for one out of range).
    Implausible(f64),
    /// Healthy again.
    Healthy,
}

impl BaroTransition {
    /// The event of this change at `t_ns`.
    pub fn event_at(self, t_ns: u64) -> Event {
        let (kind, value) = match self {
            BaroTransition::Zeroed(pa) => (EventKind::BaroZeroed, pa),
            BaroTransition::Lost(s) => (EventKind::BaroLost, s),
            BaroTransition::Stuck(pa) => (EventKind::BaroStuck, pa),
            BaroTransition::Implausible(v) => (EventKind::BaroImplausible, v),
            BaroTransition::Healthy => (EventKind::BaroHealthy, f64::NAN),
        };
        Event {
            t_ns,
            kind,
            source: None,
            value,
        }
    }
}

/// What to do with one read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BaroUse {
    /// Fuse this altitude above home, m.
    Fuse(f64),
    /// Only test it against the estimate (an unhealthy barometer on probation), m.
    Probe(f64),
    /// Nothing (zeroing, stuck, out of range).
    Skip,
}

/// The barometer's zero and health.
#[derive(Debug, Clone)]
pub struct BaroCheck {
    config: BaroCheckConfig,
    state: BaroState,
    reference_pa: f64,
    zero_sum_pa: f64,
    zero_n: u32,
    last_read_ns: Option<u64>,
    last_raw: Option<(i32, i32)>,
    repeats: u32,
    gated_since_ns: Option<u64>,
    good_since_ns: Option<u64>,
    reanchor: bool,
    transition: Option<BaroTransition>,
}

impl BaroCheck {
    /// Checks with `config`; `reference_pa` is the zero of a flight that starts in the air
    /// (`None`: zero on the first reads).
    pub fn new(config: BaroCheckConfig, reference_pa: Option<f64>) -> Self {
        let (state, reference_pa) = match reference_pa {
            Some(p) => (BaroState::Healthy, p),
            None => (BaroState::Zeroing, f64::NAN),
        };
        Self {
            config,
            state,
            reference_pa,
            zero_sum_pa: 0.0,
            zero_n: 0,
            last_read_ns: None,
            last_raw: None,
            repeats: 0,
            gated_since_ns: None,
            good_since_ns: None,
            reanchor: false,
            transition: None,
        }
    }

    /// The state.
    pub fn state(&self) -> BaroState {
        self.state
    }

    /// The pressure at home, Pa (NaN while zeroing).
    pub fn reference_pa(&self) -> f64 {
        self.reference_pa
    }

    /// The last change, once.
    pub fn take_transition(&mut self) -> Option<BaroTransition> {
        self.transition.take()
    }

    /// Whether the estimator should re-anchor the bias before fusing again, once.
    pub fn take_reanchor(&mut self) -> bool {
        std::mem::take(&mut self.reanchor)
    }

    fn go(&mut self, state: BaroState, why: BaroTransition) {
        if self.state != state {
            self.state = state;
            self.transition = Some(why);
            self.good_since_ns = None;
            self.gated_since_ns = None;
        }
    }

    /// The altitude above home of a pressure, m.
    pub fn altitude_m(&self, pressure_pa: f64) -> f64 {
        R_AIR * AIR_TEMPERATURE_K / G0_MPS2 * libm::log(self.reference_pa / pressure_pa)
    }

    /// Takes one decoded read at `t_ns`.
    pub fn read(&mut self, t_ns: u64, r: &BaroReading) -> BaroUse {
        self.last_read_ns = Some(t_ns);
        let raw = (r.adc_p, r.adc_t);
        if self.last_raw == Some(raw) {
            self.repeats += 1;
        } else {
            self.repeats = 1;
        }
        self.last_raw = Some(raw);
        let in_range = (30_000.0..=110_000.0).contains(&r.pressure_pa)
            && (-40.0..=85.0).contains(&r.temperature_c);
        if !in_range {
            self.go(
                BaroState::Implausible,
                BaroTransition::Implausible(r.pressure_pa),
            );
            return BaroUse::Skip;
        }
        if self.repeats >= self.config.stuck_reads {
            self.go(BaroState::Stuck, BaroTransition::Stuck(r.pressure_pa));
            return BaroUse::Skip;
        }
        if self.state == BaroState::Zeroing {
            self.zero_sum_pa += r.pressure_pa;
            self.zero_n += 1;
            if self.zero_n >= self.config.zero_samples {
                self.reference_pa = self.zero_sum_pa / f64::from(self.zero_n);
                self.go(
                    BaroState::Healthy,
                    BaroTransition::Zeroed(self.reference_pa),
                );
            }
            return BaroUse::Skip;
        }
        let h = self.altitude_m(r.pressure_pa);
        match self.state {
            BaroState::Healthy => BaroUse::Fuse(h),
            // Out of a loss or a stuck spell the bias is re-anchored, so agreement with the
            // estimate is not asked: moving reads for the recovery time are enough.
            BaroState::Lost | BaroState::Stuck => {
                let since = *self.good_since_ns.get_or_insert(t_ns);
                if ns_to_s(t_ns.saturating_sub(since)) >= self.config.recover_after_s {
                    self.reanchor = true;
                    self.go(BaroState::Healthy, BaroTransition::Healthy);
                    return BaroUse::Fuse(h);
                }
                BaroUse::Skip
            }
            _ => BaroUse::Probe(h),
        }
    }

    /// The estimator's verdict on the last altitude (`passed`: within the gate), at `t_ns`,
    /// with its innovation, m.
    pub fn judged(&mut self, t_ns: u64, passed: bool, innovation_m: f64) {
        match (self.state, passed) {
            (BaroState::Healthy, true) => self.gated_since_ns = None,
            (BaroState::Healthy, false) => {
                let since = *self.gated_since_ns.get_or_insert(t_ns);
                if ns_to_s(t_ns.saturating_sub(since)) >= self.config.implausible_after_s {
                    self.go(
                        BaroState::Implausible,
                        BaroTransition::Implausible(innovation_m),
                    );
                }
            }
            (BaroState::Implausible, true) => {
                let since = *self.good_since_ns.get_or_insert(t_ns);
                if ns_to_s(t_ns.saturating_sub(since)) >= self.config.recover_after_s {
                    self.go(BaroState::Healthy, BaroTransition::Healthy);
                }
            }
            (BaroState::Implausible, false) => self.good_since_ns = None,
            _ => {}
        }
    }

    /// Once per cycle: the loss time-out at `t_ns`.
    pub fn tick(&mut self, t_ns: u64) {
        let Some(last) = self.last_read_ns else {
            return;
        };
        let age = ns_to_s(t_ns.saturating_sub(last));
        if age > self.config.timeout_s && self.state != BaroState::Zeroing {
            self.go(BaroState::Lost, BaroTransition::Lost(age));
        }
    }
}

fn ns_to_s(ns: u64) -> f64 {
    ns as f64 / 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(p: f64, adc: i32) -> BaroReading {
        BaroReading {
            pressure_pa: p,
            temperature_c: 30.0,
            adc_p: adc,
            adc_t: 500_000,
        }
    }

    #[test]
    fn the_zero_is_the_mean_of_the_first_reads_and_altitude_follows_the_hypsometric_law() {
        let mut c = BaroCheck::new(BaroCheckConfig::default(), None);
        for k in 0..20 {
            let p = 95_000.0 + if k % 2 == 0 { 1.0 } else { -1.0 };
            assert_eq!(c.read(k * 50_000_000, &reading(p, k as i32)), BaroUse::Skip);
        }
        assert_eq!(c.take_transition(), Some(BaroTransition::Zeroed(95_000.0)));
        assert_eq!(c.state(), BaroState::Healthy);
        // 50 m up at 298.15 K: p = p0 exp(−g h / (R T)) = 94 446.6 Pa.
        let p50 = 95_000.0 * libm::exp(-G0_MPS2 * 50.0 / (R_AIR * 298.15));
        let BaroUse::Fuse(h) = c.read(1_100_000_000, &reading(p50, 99)) else {
            panic!("not fused");
        };
        assert!((h - 50.0).abs() < 1e-9, "{h}");
    }

    #[test]
    fn repeated_raw_reads_are_stuck_and_moving_ones_recover_with_a_re_anchor() {
        let mut c = BaroCheck::new(BaroCheckConfig::default(), Some(95_000.0));
        for k in 0..9u64 {
            assert!(matches!(
                c.read(k * 50_000_000, &reading(94_500.0, 7)),
                BaroUse::Fuse(_)
            ));
        }
        // The tenth identical read.
        assert_eq!(c.read(450_000_000, &reading(94_500.0, 7)), BaroUse::Skip);
        assert_eq!(c.take_transition(), Some(BaroTransition::Stuck(94_500.0)));
        // Moving again: 2 s of reads before it is trusted, then re-anchored.
        let mut t = 500_000_000;
        let mut k = 0;
        while c.state() != BaroState::Healthy {
            c.read(t, &reading(94_500.0, 100 + k));
            t += 50_000_000;
            k += 1;
        }
        assert_eq!(k, 41, "reads until healthy (the first starts the 2 s)");
        assert_eq!(c.take_transition(), Some(BaroTransition::Healthy));
        assert!(c.take_reanchor());
        assert!(!c.take_reanchor());
    }

    #[test]
    fn silence_is_a_loss_and_an_out_of_range_pressure_is_implausible() {
        let mut c = BaroCheck::new(BaroCheckConfig::default(), Some(95_000.0));
        c.read(0, &reading(94_500.0, 1));
        c.tick(500_000_000);
        assert_eq!(c.state(), BaroState::Healthy);
        c.tick(501_000_000);
        assert_eq!(c.state(), BaroState::Lost);
        assert!(
            matches!(c.take_transition(), Some(BaroTransition::Lost(a)) if (a - 0.501).abs() < 1e-9)
        );
        c.read(600_000_000, &reading(20_000.0, 2));
        assert_eq!(
            c.take_transition(),
            Some(BaroTransition::Implausible(20_000.0))
        );
    }

    #[test]
    fn gated_altitudes_for_two_seconds_are_implausible() {
        let mut c = BaroCheck::new(BaroCheckConfig::default(), Some(95_000.0));
        c.judged(0, false, 17.0);
        c.judged(1_999_000_000, false, 17.0);
        assert_eq!(c.state(), BaroState::Healthy);
        c.judged(2_000_000_000, false, 17.0);
        assert_eq!(c.take_transition(), Some(BaroTransition::Implausible(17.0)));
        assert!(matches!(
            c.read(2_050_000_000, &reading(94_500.0, 3)),
            BaroUse::Probe(_)
        ));
        c.judged(2_050_000_000, true, 0.1);
        c.judged(4_050_000_000, true, 0.1);
        assert_eq!(c.take_transition(), Some(BaroTransition::Healthy));
    }

    #[test]
    fn out_of_range_settings_are_named() {
        let c = BaroCheckConfig {
            stuck_reads: 1,
            ..BaroCheckConfig::default()
        };
        assert_eq!(
            c.first_violation(),
            Some((
                "failsafe.baro.stuck_reads",
                "must be within 2..=1000, got 1".into()
            ))
        );
    }
}
