//! The simulated barometer: a BMP280's registers as the driver reads them (braver-io's
//! [`braver_io::baro`]: the datasheet's example trimming, the data registers found by
//! inverting its compensation), with the errors of the part and of its installation:
//!
//! - **static pressure** of the air at the airplane, hydrostatic from home's,
//!   p = p_home exp(−g h / (R T)), at the world's air temperature;
//! - **static-port error**: the part sits in the fuselage, whose air is below static by a
//!   fraction of the dynamic pressure, Δp = c_p q (`static_port_cp`; ArduPilot's
//!   `BARO1_WCF_*` coefficients compensate the same effect), so gusts and airspeed changes
//!   move the altitude;
//! - **temperature drift**: the die starts warm from the ground (`ground_heating_k` above the
//!   air) and cools toward `flight_heating_k` above it with `thermal_time_constant_s`; the
//!   pressure offset moves by the part's temperature coefficient (drawn per seed with σ
//!   `tco_sigma_pa_per_k`; datasheet: ±1.5 Pa/K) times the die's change since the zeroing;
//! - **zero error**: what separates home's pressure now from the zero taken on the ground
//!   before the flight (the weather over the minutes between), drawn per seed;
//! - **noise** after the part's IIR filter, and the filter's lag (coefficient 4, applied at each
//!   read);
//! - scripted **faults** for tests: stuck (the registers freeze), lost (no reads), a pressure
//!   step (a wet or blocked port).
//!
//! Its draws come from a stream of their own, so the other sensors' errors of a seed are the
//! same with and without it.

use braver_dynamics::seeded::{SimRng, sim_rng};
use braver_io::baro::{BaroRead, CALIB_LEN, Calibration, READ_LEN};
use rand::Rng;
use rand_distr::StandardNormal;

/// A scripted barometer fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaroFault {
    /// None.
    #[default]
    None,
    /// The data registers keep their last value.
    Stuck,
    /// No reads at all (a dead chip, a cut bus).
    Lost,
    /// The pressure steps by `fault_offset_pa` (a wet or blocked static port).
    Offset,
}

/// The barometer and its installation (the realistic model's `baro`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaroModel {
    /// Whether the airplane has one.
    pub enabled: bool,
    /// White noise of the pressure per read, Pa (1.3 Pa at 16× oversampling, about 0.5 Pa
    /// after the IIR filter of 4: datasheet table 6).
    pub noise_pa: f64,
    /// σ of home's pressure now against the zero taken before the flight, Pa (the weather:
    /// ~1 hPa in 3 h is 3 Pa over ten minutes).
    pub zero_error_sigma_pa: f64,
    /// σ of the part's offset temperature coefficient, Pa/K.
    pub tco_sigma_pa_per_k: f64,
    /// Die above air temperature at the zeroing on the ground, K.
    pub ground_heating_k: f64,
    /// Die above air temperature in flight (cooled by the airflow), K.
    pub flight_heating_k: f64,
    /// Time constant of the die's temperature, s.
    pub thermal_time_constant_s: f64,
    /// Pressure in the fuselage minus static, over the dynamic pressure.
    pub static_port_cp: f64,
    /// A scripted fault.
    pub fault: BaroFault,
    /// When it starts, s (negative: never).
    pub fault_start_s: f64,
    /// How long it lasts, s (0: to the end).
    pub fault_duration_s: f64,
    /// The step of an `offset` fault, Pa.
    pub fault_offset_pa: f64,
}

impl Default for BaroModel {
    fn default() -> Self {
        Self {
            enabled: true,
            noise_pa: 0.5,
            zero_error_sigma_pa: 3.0,
            tco_sigma_pa_per_k: 1.5,
            ground_heating_k: 6.0,
            flight_heating_k: 2.0,
            thermal_time_constant_s: 120.0,
            static_port_cp: -0.05,
            fault: BaroFault::None,
            fault_start_s: -1.0,
            fault_duration_s: 0.0,
            fault_offset_pa: 0.0,
        }
    }
}

impl BaroModel {
    /// The first field out of bounds, named as in a scenario file, and its value.
    pub fn first_violation(&self) -> Option<(&'static str, f64)> {
        for (name, v, lo, hi) in [
            ("baro.noise_pa", self.noise_pa, 0.0, 100.0),
            (
                "baro.zero_error_sigma_pa",
                self.zero_error_sigma_pa,
                0.0,
                1000.0,
            ),
            (
                "baro.tco_sigma_pa_per_k",
                self.tco_sigma_pa_per_k,
                0.0,
                100.0,
            ),
            ("baro.ground_heating_k", self.ground_heating_k, -50.0, 50.0),
            ("baro.flight_heating_k", self.flight_heating_k, -50.0, 50.0),
            (
                "baro.thermal_time_constant_s",
                self.thermal_time_constant_s,
                0.1,
                1e5,
            ),
            ("baro.static_port_cp", self.static_port_cp, -2.0, 2.0),
            ("baro.fault_duration_s", self.fault_duration_s, 0.0, 1e5),
            ("baro.fault_offset_pa", self.fault_offset_pa, -1e4, 1e4),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((name, v));
            }
        }
        if !self.fault_start_s.is_finite() {
            return Some(("baro.fault_start_s", self.fault_start_s));
        }
        None
    }
}

/// Reads per second of the simulated part: the driver's 20 Hz.
const PERIOD_NS: u64 = 50_000_000;
/// Gas constant of dry air, J/(kg K).
const R_AIR: f64 = 287.052_87;
const G0_MPS2: f64 = 9.80665;

/// What the barometer's truth is made of at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaroTruth {
    /// Time, ns.
    pub t_ns: u64,
    /// Altitude above home, m.
    pub altitude_m: f64,
    /// Home's static pressure, Pa.
    pub home_pressure_pa: f64,
    /// Air temperature, K.
    pub air_temperature_k: f64,
    /// Dynamic pressure, Pa.
    pub dynamic_pressure_pa: f64,
}

/// The part as it flies.
#[derive(Debug, Clone)]
pub struct BaroState {
    model: BaroModel,
    rng: SimRng,
    calib: [u8; CALIB_LEN],
    zero_error_pa: f64,
    tco_pa_per_k: f64,
    filtered_pa: Option<f64>,
    last: Option<BaroRead>,
    next_ns: u64,
}

impl BaroState {
    /// The part of `model`, its constant errors drawn from a stream seeded by `seed`.
    pub fn new(model: BaroModel, seed: u64) -> Self {
        let mut rng = sim_rng(seed);
        let zero_error_pa = model.zero_error_sigma_pa * rng.sample::<f64, _>(StandardNormal);
        let tco_pa_per_k = model.tco_sigma_pa_per_k * rng.sample::<f64, _>(StandardNormal);
        Self {
            model,
            rng,
            calib: Calibration::DATASHEET_EXAMPLE.to_bytes(),
            zero_error_pa,
            tco_pa_per_k,
            filtered_pa: None,
            last: None,
            next_ns: 0,
        }
    }

    /// The read due at `truth.t_ns`, if one is.
    pub fn sample(&mut self, truth: &BaroTruth) -> Option<BaroRead> {
        if !self.model.enabled || truth.t_ns < self.next_ns {
            return None;
        }
        self.next_ns += PERIOD_NS;
        let m = &self.model;
        let t_s = truth.t_ns as f64 / 1e9;
        let faulty = m.fault != BaroFault::None
            && m.fault_start_s >= 0.0
            && t_s >= m.fault_start_s
            && (m.fault_duration_s == 0.0 || t_s < m.fault_start_s + m.fault_duration_s);
        // The die cools from its ground temperature toward its flight one.
        let cooling = 1.0 - libm::exp(-t_s / m.thermal_time_constant_s);
        let die_above_air_k =
            m.ground_heating_k + (m.flight_heating_k - m.ground_heating_k) * cooling;
        let die_c = truth.air_temperature_k - 273.15 + die_above_air_k;
        let drift_pa = self.tco_pa_per_k * (die_above_air_k - m.ground_heating_k);
        let static_pa = truth.home_pressure_pa
            * libm::exp(-G0_MPS2 * truth.altitude_m / (R_AIR * truth.air_temperature_k));
        let mut p = static_pa
            + m.static_port_cp * truth.dynamic_pressure_pa
            + self.zero_error_pa
            + drift_pa
            + m.noise_pa * self.rng.sample::<f64, _>(StandardNormal);
        if faulty && m.fault == BaroFault::Offset {
            p += m.fault_offset_pa;
        }
        // The part's IIR filter (coefficient 4).
        let filtered = match self.filtered_pa {
            Some(f) => f + (p - f) / 4.0,
            None => p,
        };
        self.filtered_pa = Some(filtered);
        if faulty {
            match m.fault {
                BaroFault::Lost => return None,
                BaroFault::Stuck => {
                    if let Some(last) = self.last {
                        return Some(last);
                    }
                }
                _ => {}
            }
        }
        let data = Calibration::DATASHEET_EXAMPLE
            .encode(filtered, die_c)
            .ok()?;
        let mut read = [0u8; READ_LEN];
        read[..CALIB_LEN].copy_from_slice(&self.calib);
        read[CALIB_LEN..].copy_from_slice(&data);
        self.last = Some(read);
        Some(read)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(t_ns: u64, altitude_m: f64) -> BaroTruth {
        BaroTruth {
            t_ns,
            altitude_m,
            home_pressure_pa: 98_800.0,
            air_temperature_k: 298.15,
            dynamic_pressure_pa: 28.0,
        }
    }

    #[test]
    fn an_ideal_part_reads_the_hydrostatic_pressure_through_the_driver() {
        let model = BaroModel {
            noise_pa: 0.0,
            zero_error_sigma_pa: 0.0,
            tco_sigma_pa_per_k: 0.0,
            static_port_cp: 0.0,
            ..BaroModel::default()
        };
        let mut b = BaroState::new(model, 1);
        let read = b.sample(&truth(0, 50.0)).unwrap();
        let r = braver_io::baro::decode(&read).unwrap();
        let want = 98_800.0 * libm::exp(-G0_MPS2 * 50.0 / (R_AIR * 298.15));
        assert!(
            (r.pressure_pa - want).abs() < 0.2,
            "{} vs {want}",
            r.pressure_pa
        );
        // The die 6 K above the air at first.
        assert!((r.temperature_c - 31.0).abs() < 0.02, "{}", r.temperature_c);
        // 20 Hz.
        assert!(b.sample(&truth(49_000_000, 50.0)).is_none());
        assert!(b.sample(&truth(50_000_000, 50.0)).is_some());
    }

    #[test]
    fn stuck_repeats_the_registers_and_lost_sends_nothing() {
        let stuck = BaroModel {
            fault: BaroFault::Stuck,
            fault_start_s: 0.1,
            ..BaroModel::default()
        };
        let mut b = BaroState::new(stuck, 2);
        let before = b.sample(&truth(50_000_000, 50.0)).unwrap();
        assert_eq!(b.sample(&truth(100_000_000, 51.0)), Some(before));
        assert_eq!(b.sample(&truth(150_000_000, 52.0)), Some(before));
        let lost = BaroModel {
            fault: BaroFault::Lost,
            fault_start_s: 0.1,
            fault_duration_s: 0.1,
            ..BaroModel::default()
        };
        let mut b = BaroState::new(lost, 2);
        assert!(b.sample(&truth(50_000_000, 50.0)).is_some());
        assert!(b.sample(&truth(100_000_000, 50.0)).is_none());
        assert!(b.sample(&truth(150_000_000, 50.0)).is_none());
        assert!(b.sample(&truth(200_000_000, 50.0)).is_some());
    }
}
