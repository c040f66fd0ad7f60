//! The simulated battery and its INA226 power monitor: a LiPo pack whose open-circuit voltage
//! falls with the charge drawn, sagging by its internal resistance under the current of the
//! ESC (braver-dynamics' motor model) and the avionics; read at 10 Hz through the INA226's
//! registers (braver-io's encoder and decoder, so the reading carries the part's 1.25 mV and
//! 2.5 µV quantisation).
//!
//! The open-circuit voltage per cell against the state of charge is the usual LiPo discharge
//! curve at low rate (4.20 V full, 3.82 V at half, 3.50 V at 5 %), linear between the points.
//! The motor model itself runs on the airframe's fixed battery voltage: the sag is seen by the
//! monitor, not by the thrust.

use braver_io::power::{Ina226, PowerReading};

/// State of charge and open-circuit cell voltage, V (a LiPo cell at low rate).
const CELL_OCV: [(f64, f64); 8] = [
    (0.0, 3.27),
    (0.05, 3.50),
    (0.10, 3.60),
    (0.20, 3.70),
    (0.50, 3.82),
    (0.80, 3.98),
    (0.95, 4.12),
    (1.0, 4.20),
];

/// Open-circuit voltage of one cell at a state of charge (clamped to 0..1), V.
pub fn cell_ocv_v(charge: f64) -> f64 {
    let c = charge.clamp(0.0, 1.0);
    for w in CELL_OCV.windows(2) {
        let ((c0, v0), (c1, v1)) = (w[0], w[1]);
        if c <= c1 {
            return v0 + (v1 - v0) * (c - c0) / (c1 - c0);
        }
    }
    CELL_OCV[CELL_OCV.len() - 1].1
}

/// The pack and its monitor (a scenario's `[sensors.battery]`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BatteryModel {
    /// Cells in series (the Braver's 11.1 V pack: 3).
    pub cells: u32,
    /// Capacity, mAh.
    pub capacity_mah: f64,
    /// State of charge at the start, 0..1.
    pub initial_charge: f64,
    /// Internal resistance of the pack, Ω.
    pub internal_resistance_ohm: f64,
    /// Current of the avionics (computer, receiver, servos at rest), A.
    pub avionics_current_a: f64,
    /// The monitor's shunt, Ω.
    pub shunt_ohm: f64,
}

impl Default for BatteryModel {
    fn default() -> Self {
        Self {
            cells: 3,
            capacity_mah: 1300.0,
            initial_charge: 1.0,
            internal_resistance_ohm: 0.05,
            avionics_current_a: 0.6,
            shunt_ohm: Ina226::default().shunt_ohm,
        }
    }
}

impl BatteryModel {
    /// The first field out of bounds, named as in a scenario file, and its value.
    pub fn first_violation(&self) -> Option<(&'static str, f64)> {
        for (name, v, lo, hi) in [
            ("battery.cells", f64::from(self.cells), 1.0, 14.0),
            ("battery.capacity_mah", self.capacity_mah, 1.0, 1e6),
            ("battery.initial_charge", self.initial_charge, 0.0, 1.0),
            (
                "battery.internal_resistance_ohm",
                self.internal_resistance_ohm,
                0.0,
                10.0,
            ),
            (
                "battery.avionics_current_a",
                self.avionics_current_a,
                0.0,
                100.0,
            ),
            ("battery.shunt_ohm", self.shunt_ohm, 1e-5, 10.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((name, v));
            }
        }
        None
    }
}

/// Reads per second of the simulated monitor.
const PERIOD_NS: u64 = 100_000_000;

/// The pack as it discharges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryState {
    model: BatteryModel,
    part: Ina226,
    used_as: f64,
    last_ns: Option<u64>,
    next_read_ns: u64,
}

impl BatteryState {
    /// A pack at its initial charge.
    pub fn new(model: BatteryModel) -> Self {
        Self {
            model,
            part: Ina226 {
                shunt_ohm: model.shunt_ohm,
            },
            used_as: 0.0,
            last_ns: None,
            next_read_ns: 0,
        }
    }

    /// The state of charge now, 0..1.
    pub fn charge(&self) -> f64 {
        let capacity_as = self.model.capacity_mah * 3.6;
        (self.model.initial_charge - self.used_as / capacity_as).max(0.0)
    }

    /// The terminal voltage at a current, V.
    pub fn voltage_v(&self, current_a: f64) -> f64 {
        f64::from(self.model.cells) * cell_ocv_v(self.charge())
            - current_a * self.model.internal_resistance_ohm
    }

    /// Draws the ESC's current (plus the avionics') up to `t_ns`; returns the monitor's
    /// reading when one is due.
    pub fn sample(&mut self, t_ns: u64, esc_current_a: f64) -> Option<PowerReading> {
        let current = esc_current_a.max(0.0) + self.model.avionics_current_a;
        if let Some(last) = self.last_ns {
            self.used_as += current * t_ns.saturating_sub(last) as f64 / 1e9;
        }
        self.last_ns = Some(t_ns);
        if t_ns < self.next_read_ns {
            return None;
        }
        self.next_read_ns += PERIOD_NS;
        let (bus, shunt) = self.part.encode(self.voltage_v(current), current);
        Some(self.part.decode(bus, shunt))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pack_sags_under_load_and_falls_with_the_charge_drawn() {
        assert_eq!(cell_ocv_v(1.0), 4.20);
        assert!((cell_ocv_v(0.35) - 3.76).abs() < 1e-12);
        let model = BatteryModel {
            capacity_mah: 100.0,
            ..BatteryModel::default()
        };
        let mut b = BatteryState::new(model);
        let first = b.sample(0, 9.4).unwrap();
        // 12.6 V full, less 10 A × 0.05 Ω; quantised to the part's 1.25 mV and 2.5 µV·0.5 mΩ.
        assert!((first.voltage_v - 12.1).abs() < 1.25e-3, "{first:?}");
        assert!((first.current_a.unwrap() - 10.0).abs() < 5e-3, "{first:?}");
        // 18 s at 10 A is 180 A·s, half of the 360 A·s pack: 3 × 3.82 − 0.5 V.
        let mut last = first;
        for k in 1..=180u64 {
            if let Some(r) = b.sample(k * PERIOD_NS, 9.4) {
                last = r;
            }
        }
        assert!((b.charge() - 0.5).abs() < 1e-9, "{}", b.charge());
        assert!(
            (last.voltage_v - (3.0 * 3.82 - 0.5)).abs() < 1.25e-3,
            "{last:?}"
        );
        assert!(BatteryModel::default().first_violation().is_none());
        let bad = BatteryModel {
            cells: 0,
            ..BatteryModel::default()
        };
        assert_eq!(bad.first_violation(), Some(("battery.cells", 0.0)));
    }
}
