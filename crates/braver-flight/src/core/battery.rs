//! The battery monitor and the low-battery failsafe, as ArduPilot's `AP_BattMonitor` does
//! them: two voltage thresholds, each engaged once the voltage has stayed below it for a
//! time (`BATT_LOW_TIMER`, so that the sag of a climb at full throttle does not trip it),
//! each latched until disarmed:
//!
//! | below | for | does | ArduPilot |
//! | --- | --- | --- | --- |
//! | `warn_v` | `timer_s` | an event (the ground station's warning) | `BATT_LOW_VOLT`, `BATT_FS_LOW_ACT` = 0 |
//! | `return_v` | `timer_s` | the flown mode becomes return (home, at the mode's altitude) | `BATT_CRT_VOLT`, `BATT_FS_CRT_ACT` = RTL |
//!
//! Arming is refused below `warn_v` (ArduPilot's `BATT_ARM_VOLT`) and while a configured
//! monitor has given no reading for [`BATTERY_SILENT_S`]. Without a `[failsafe.battery]` table
//! there is no monitor, and the arming event says so.

use braver_io::power::PowerReading;

/// A configured monitor whose last reading is older than this is silent (arming refused), s.
pub const BATTERY_SILENT_S: f64 = 1.0;

/// The low-battery failsafe's settings (`[failsafe.battery]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryConfig {
    /// Below this (for `timer_s`): warn, V; arming is refused below it.
    pub warn_v: f64,
    /// Below this (for `timer_s`): return home, V.
    pub return_v: f64,
    /// How long the voltage must stay below a threshold, s (ArduPilot's 10 s).
    #[serde(default = "default_timer")]
    pub timer_s: f64,
}

fn default_timer() -> f64 {
    10.0
}

impl BatteryConfig {
    /// The first field out of range or inconsistent, with why.
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        for (name, v, lo, hi) in [
            ("failsafe.battery.warn_v", self.warn_v, 1.0, 60.0),
            ("failsafe.battery.return_v", self.return_v, 1.0, 60.0),
            ("failsafe.battery.timer_s", self.timer_s, 0.0, 120.0),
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
        if self.return_v >= self.warn_v {
            return Some((
                "failsafe.battery.return_v",
                format!(
                    "must be below warn_v ({} V), got {} V",
                    self.warn_v, self.return_v
                ),
            ));
        }
        None
    }
}

/// How low the battery is (latched until disarmed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum BatteryLevel {
    /// Above both thresholds (or no monitor).
    #[default]
    Ok,
    /// Below `warn_v` for `timer_s`.
    Low,
    /// Below `return_v` for `timer_s`: returning.
    Return,
}

/// The monitor's state across cycles.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Battery {
    config: Option<BatteryConfig>,
    last: Option<(u64, PowerReading)>,
    below_warn_since_ns: Option<u64>,
    below_return_since_ns: Option<u64>,
    level: BatteryLevel,
}

impl Battery {
    /// A monitor with these thresholds (`None`: no monitor).
    pub fn new(config: Option<BatteryConfig>) -> Self {
        Self {
            config,
            ..Self::default()
        }
    }

    /// Takes a reading at `t_ns`; a non-finite voltage is not taken (the caller counts it).
    /// Returns the level newly reached, if any.
    pub fn update(&mut self, t_ns: u64, reading: Option<PowerReading>) -> Option<BatteryLevel> {
        let cfg = self.config?;
        if let Some(r) = reading.filter(|r| r.voltage_v.is_finite()) {
            self.last = Some((t_ns, r));
            let below = |since: &mut Option<u64>, threshold: f64| {
                if r.voltage_v < threshold {
                    let s = *since.get_or_insert(t_ns);
                    t_ns.saturating_sub(s) >= (cfg.timer_s * 1e9).round() as u64
                } else {
                    *since = None;
                    false
                }
            };
            let warn = below(&mut self.below_warn_since_ns, cfg.warn_v);
            let ret = below(&mut self.below_return_since_ns, cfg.return_v);
            let level = if ret {
                BatteryLevel::Return
            } else if warn {
                BatteryLevel::Low
            } else {
                BatteryLevel::Ok
            };
            if level > self.level {
                self.level = level;
                return Some(level);
            }
        }
        None
    }

    /// Clears the latched level (on disarming).
    pub fn clear(&mut self) {
        self.level = BatteryLevel::Ok;
    }

    /// The latched level.
    pub fn level(&self) -> BatteryLevel {
        self.level
    }

    /// Whether a monitor is configured.
    pub fn configured(&self) -> bool {
        self.config.is_some()
    }

    /// The last reading and its time, ns.
    pub fn last(&self) -> Option<(u64, PowerReading)> {
        self.last
    }

    /// The voltage to report at `now_ns`: the last reading's if not silent.
    pub fn voltage_v(&self, now_ns: u64) -> Option<f64> {
        let (t, r) = self.last?;
        (now_ns.saturating_sub(t) <= (BATTERY_SILENT_S * 1e9) as u64).then_some(r.voltage_v)
    }

    /// Whether the battery is too low to arm (below `warn_v`).
    pub fn too_low_to_arm(&self, now_ns: u64) -> bool {
        match (self.config, self.voltage_v(now_ns)) {
            (Some(c), Some(v)) => v < c.warn_v,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    fn reading(v: f64) -> Option<PowerReading> {
        Some(PowerReading {
            voltage_v: v,
            current_a: Some(4.0),
        })
    }

    #[test]
    fn each_threshold_engages_after_its_timer_and_a_sag_shorter_than_it_does_not() {
        let mut b = Battery::new(Some(BatteryConfig {
            warn_v: 10.5,
            return_v: 10.0,
            timer_s: 2.0,
        }));
        let mut changes = Vec::new();
        // 10 Hz readings: 11.1 V, a 1.5 s sag to 9.8 V at 1 s, then 10.4 V from 5 s, 9.9 V from
        // 10 s.
        for k in 0..150u64 {
            let t = k * 100 * MS;
            let v = match t / MS {
                1000..2500 => 9.8,
                0..5000 => 11.1,
                5000..10_000 => 10.4,
                _ => 9.9,
            };
            if let Some(level) = b.update(t, reading(v)) {
                changes.push((t / MS, level));
            }
        }
        assert_eq!(
            changes,
            [(7000, BatteryLevel::Low), (12_000, BatteryLevel::Return)]
        );
        assert!(b.too_low_to_arm(14_900 * MS));
        // A reading older than 1 s is silent.
        assert_eq!(b.voltage_v(16_000 * MS), None);
        b.clear();
        assert_eq!(b.level(), BatteryLevel::Ok);
    }

    #[test]
    fn without_a_monitor_nothing_happens_and_nan_is_not_taken() {
        let mut b = Battery::new(None);
        assert_eq!(b.update(0, reading(1.0)), None);
        assert!(!b.configured() && !b.too_low_to_arm(0));
        let mut b = Battery::new(Some(BatteryConfig {
            warn_v: 10.5,
            return_v: 10.0,
            timer_s: 0.0,
        }));
        assert_eq!(b.update(0, reading(f64::NAN)), None);
        assert_eq!(b.last(), None);
        assert_eq!(b.update(0, reading(9.0)), Some(BatteryLevel::Return));
    }

    #[test]
    fn inconsistent_thresholds_are_named() {
        let c = BatteryConfig {
            warn_v: 10.0,
            return_v: 10.5,
            timer_s: 10.0,
        };
        assert_eq!(
            c.first_violation().map(|v| v.0),
            Some("failsafe.battery.return_v")
        );
    }
}
