//! Pitot airspeed sensors over I2C: Eagle Tree Airspeed MicroSensor V3 and MS4525DO.
//!
//! Each decoder takes the bytes of one I2C read (fixed length, so no framing) and returns the
//! differential pressure in pascals; [`true_airspeed_mps`] and [`indicated_airspeed_mps`] turn
//! it into airspeed. Temperatures are in kelvin (`_k`), pressures in pascals (`_pa`).
//!
//! The Eagle Tree sensor's default output is raw counts with a start-up offset; public drivers
//! disagree on the law (`V = 1.8·√(raw − offset)` m/s, or `raw − offset` as pascals): choose it
//! with [`EagleTreeLaw`].

use serde::Serialize;

use crate::args::{self, InvalidArgument};

/// Specific gas constant of dry air, J/(kg·K).
pub const R_AIR: f64 = 287.05;
/// Sea-level standard density, kg/m³ (used for indicated airspeed).
pub const RHO0: f64 = 1.225;
/// Pascals per psi.
pub const PA_PER_PSI: f64 = 6894.757;
/// 7-bit I2C address of the Eagle Tree MicroSensor V3.
pub const EAGLE_TREE_ADDR: u8 = 0x75;
/// Register to write before reading the Eagle Tree sensor.
pub const EAGLE_TREE_REG: u8 = 0x07;
/// 7-bit I2C address of the MS4525DO.
pub const MS4525_ADDR: u8 = 0x28;

/// Why a reading was rejected, or a conversion refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AirspeedError {
    /// An argument is outside its domain (a pressure span, a static pressure, ...).
    #[error(transparent)]
    Invalid(#[from] InvalidArgument),
    /// The read had the wrong number of bytes.
    #[error("expected {expected} bytes from the airspeed sensor, got {got}")]
    BadLength {
        /// Bytes expected.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// The sensor returned 0: no reading.
    #[error("airspeed sensor returned no reading (0)")]
    NoReading,
    /// MS4525DO status 01: the device is in command mode.
    #[error("MS4525DO is in command mode (status 01)")]
    CommandMode,
    /// MS4525DO status 10: the data was already read.
    #[error("MS4525DO data is stale (status 10)")]
    Stale,
    /// MS4525DO status 11: diagnostic fault.
    #[error("MS4525DO reports a fault (status 11)")]
    Fault,
    /// Pressure counts 0 or 0x3FFF (the sensor's rail values).
    #[error("MS4525DO pressure counts {0:#06x} are invalid")]
    InvalidPressure(u16),
    /// Temperature counts 0 or 0x7FF.
    #[error("MS4525DO temperature counts {0:#05x} are invalid")]
    InvalidTemperature(u16),
    /// An encoder was given a value the sensor cannot represent.
    #[error("value out of the sensor's range: {0}")]
    OutOfRange(&'static str),
}

/// True airspeed from differential pressure, static pressure and static temperature:
/// `√(2 ΔP / ρ)` with `ρ = p / (R T)`. Negative ΔP (noise at rest) gives 0.
///
/// ```
/// let v = braver_io::airspeed::true_airspeed_mps(0.5 * 1.225 * 20.0 * 20.0, 101_325.0, 288.15);
/// assert!((v - 20.0).abs() < 0.01);
/// ```
pub fn true_airspeed_mps(dp_pa: f64, p_static_pa: f64, temp_k: f64) -> f64 {
    let rho = p_static_pa / (R_AIR * temp_k);
    if dp_pa.is_nan() || dp_pa <= 0.0 || rho.is_nan() || rho <= 0.0 {
        return 0.0;
    }
    (2.0 * dp_pa / rho).sqrt()
}

/// [`true_airspeed_mps`] for callers that hand over arbitrary values (tools, Python): ΔP within
/// 0..=100 kPa (a Pitot sensor's range is a few kPa), the static pressure within 1 Pa..=200 kPa
/// and the temperature within 100..=500 K (air anywhere an airplane flies, with margin), else
/// an error naming the argument. The bounds keep the density finite and non-zero: a temperature
/// of 1e308 K would give a density of 0 and an airspeed of 0. (The flight path keeps the total
/// function: a negative ΔP is noise at rest there.)
///
/// ```
/// use braver_io::airspeed::checked_true_airspeed_mps;
/// assert!((checked_true_airspeed_mps(245.0, 101_325.0, 288.15).unwrap() - 20.0).abs() < 0.01);
/// let e = checked_true_airspeed_mps(245.0, 0.0, 288.15).unwrap_err();
/// assert_eq!(e.to_string(), "p_static_pa must be a static pressure within 1..=200000 Pa, got 0");
/// ```
pub fn checked_true_airspeed_mps(
    dp_pa: f64,
    p_static_pa: f64,
    temp_k: f64,
) -> Result<f64, AirspeedError> {
    let dp = "a differential pressure within 0..=100000 Pa";
    args::in_range("dp_pa", dp_pa, 0.0, 1e5, dp)?;
    let p = "a static pressure within 1..=200000 Pa";
    args::in_range("p_static_pa", p_static_pa, 1.0, 2e5, p)?;
    let t = "a temperature within 100..=500 K";
    args::in_range("temp_k", temp_k, 100.0, 500.0, t)?;
    Ok(true_airspeed_mps(dp_pa, p_static_pa, temp_k))
}

/// Indicated (equivalent sea-level) airspeed: `√(2 ΔP / 1.225)`; negative ΔP gives 0.
pub fn indicated_airspeed_mps(dp_pa: f64) -> f64 {
    if dp_pa.is_nan() || dp_pa <= 0.0 {
        return 0.0;
    }
    (2.0 * dp_pa / RHO0).sqrt()
}

/// Conversion law of the Eagle Tree raw counts (sources disagree).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum EagleTreeLaw {
    /// `V = k·√(raw − offset)` m/s, an indicated airspeed (one driver uses k = 1.8).
    Sqrt {
        /// Gain, m/s per √count.
        k: f64,
    },
    /// `raw − offset` is the differential pressure in pascals.
    CountsArePascal,
}

/// Units of the Eagle Tree "third-party" mode, as set with the vendor's tool.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ThirdPartyUnit {
    /// km/h.
    Kmh,
    /// mph.
    Mph,
    /// m/s.
    Mps,
    /// knots.
    Knots,
}

impl ThirdPartyUnit {
    /// One unit in m/s.
    pub fn to_mps(self) -> f64 {
        match self {
            ThirdPartyUnit::Kmh => 1.0 / 3.6,
            ThirdPartyUnit::Mph => 0.44704,
            ThirdPartyUnit::Mps => 1.0,
            ThirdPartyUnit::Knots => 1852.0 / 3600.0,
        }
    }
}

/// Operating mode of the Eagle Tree sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum EagleTreeMode {
    /// Raw counts minus an offset measured at start-up.
    Raw {
        /// The zero-airspeed offset (typically 1450–1750).
        offset: u16,
        /// The conversion law.
        law: EagleTreeLaw,
    },
    /// The sensor returns the speed itself in `unit`.
    ThirdParty {
        /// Units set with the vendor's tool.
        unit: ThirdPartyUnit,
    },
}

/// One decoded airspeed reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AirspeedReading {
    /// Differential (pitot minus static) pressure, Pa.
    pub dp_pa: f64,
    /// Indicated airspeed, m/s (from ΔP with ρ = 1.225 kg/m³).
    pub ias_mps: f64,
    /// Sensor temperature, K, when the sensor reports it.
    pub temp_k: Option<f64>,
}

/// The Eagle Tree Airspeed MicroSensor V3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EagleTreeV3 {
    /// The operating mode.
    pub mode: EagleTreeMode,
}

impl EagleTreeV3 {
    /// The raw-mode offset from start-up samples taken at rest (the mean, rounded); zero
    /// samples (no reading) are skipped. `None` when no sample is usable.
    ///
    /// ```
    /// use braver_io::airspeed::EagleTreeV3;
    /// assert_eq!(EagleTreeV3::offset_from_samples(&[1600, 0, 1602, 1604]), Some(1602));
    /// ```
    pub fn offset_from_samples(samples: &[u16]) -> Option<u16> {
        let (sum, n) = samples
            .iter()
            .filter(|&&s| s != 0)
            .fold((0u64, 0u64), |(s, n), &x| (s + x as u64, n + 1));
        (n > 0).then(|| ((sum + n / 2) / n) as u16)
    }

    /// Decodes one 2-byte little-endian read.
    ///
    /// ```
    /// use braver_io::airspeed::{EagleTreeLaw, EagleTreeMode, EagleTreeV3};
    /// let s = EagleTreeV3 { mode: EagleTreeMode::Raw { offset: 1600, law: EagleTreeLaw::CountsArePascal } };
    /// let r = s.decode(&(1850u16).to_le_bytes()).unwrap();
    /// assert_eq!(r.dp_pa, 250.0);
    /// ```
    pub fn decode(&self, bytes: &[u8]) -> Result<AirspeedReading, AirspeedError> {
        let [lo, hi] = bytes else {
            return Err(AirspeedError::BadLength {
                expected: 2,
                got: bytes.len(),
            });
        };
        let raw = u16::from_le_bytes([*lo, *hi]);
        if raw == 0 {
            return Err(AirspeedError::NoReading);
        }
        let (dp_pa, ias_mps) = match self.mode {
            EagleTreeMode::Raw { offset, law } => {
                let d = raw as f64 - offset as f64;
                match law {
                    EagleTreeLaw::CountsArePascal => (d, indicated_airspeed_mps(d)),
                    EagleTreeLaw::Sqrt { k } => {
                        let v = k * d.max(0.0).sqrt();
                        (0.5 * RHO0 * v * v * d.signum().max(0.0), v)
                    }
                }
            }
            EagleTreeMode::ThirdParty { unit } => {
                let v = raw as f64 * unit.to_mps();
                (0.5 * RHO0 * v * v, v)
            }
        };
        Ok(AirspeedReading {
            dp_pa,
            ias_mps,
            temp_k: None,
        })
    }

    /// Encodes the read that gives indicated airspeed `ias_mps` (the inverse of
    /// [`EagleTreeV3::decode`], rounded to the nearest count). A speed that would read as 0
    /// (which the sensor uses for "no reading") or overflow is out of range.
    pub fn encode(&self, ias_mps: f64) -> Result<[u8; 2], AirspeedError> {
        let raw = match self.mode {
            EagleTreeMode::Raw { offset, law } => {
                let d = match law {
                    EagleTreeLaw::CountsArePascal => 0.5 * RHO0 * ias_mps * ias_mps,
                    EagleTreeLaw::Sqrt { k } => (ias_mps / k).powi(2),
                };
                offset as f64 + d
            }
            EagleTreeMode::ThirdParty { unit } => ias_mps / unit.to_mps(),
        }
        .round();
        if !(1.0..=65535.0).contains(&raw) {
            return Err(AirspeedError::OutOfRange("Eagle Tree counts"));
        }
        Ok((raw as u16).to_le_bytes())
    }
}

/// MS4525DO output type: the span of counts that maps to Pmin..Pmax.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Ms4525Type {
    /// Type A: 10 % to 90 % of 16383.
    A,
    /// Type B: 5 % to 95 % of 16383.
    B,
}

/// The MS4525DO digital pressure sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ms4525 {
    /// Output type.
    pub output_type: Ms4525Type,
    /// Pressure at the lower end of the span, psi (e.g. −1 for a ±1 psi part).
    pub p_min_psi: f64,
    /// Pressure at the upper end of the span, psi.
    pub p_max_psi: f64,
}

impl Default for Ms4525 {
    /// The ±1 psi type A part common on Pitot kits (MS4525DO-DS5AI001DP).
    fn default() -> Self {
        Ms4525 {
            output_type: Ms4525Type::A,
            p_min_psi: -1.0,
            p_max_psi: 1.0,
        }
    }
}

impl Ms4525 {
    /// Checks the pressure span: both ends finite, `p_min_psi` below `p_max_psi`.
    pub fn validate(&self) -> Result<(), AirspeedError> {
        if !self.p_min_psi.is_finite() {
            return Err(InvalidArgument {
                name: "p_min_psi",
                expected: "a finite pressure, psi",
                got: self.p_min_psi,
            }
            .into());
        }
        if !(self.p_max_psi.is_finite() && self.p_max_psi > self.p_min_psi) {
            return Err(InvalidArgument {
                name: "p_max_psi",
                expected: "a finite pressure above p_min_psi, psi",
                got: self.p_max_psi,
            }
            .into());
        }
        Ok(())
    }

    fn span(&self) -> (f64, f64) {
        match self.output_type {
            Ms4525Type::A => (0.1 * 16383.0, 0.8 * 16383.0),
            Ms4525Type::B => (0.05 * 16383.0, 0.9 * 16383.0),
        }
    }

    /// Decodes one 4-byte read: status must be normal, pressure and temperature valid, and the
    /// span valid (see [`Ms4525::validate`]).
    ///
    /// ```
    /// use braver_io::airspeed::Ms4525;
    /// let s = Ms4525::default();
    /// let bytes = s.encode(100.0, 293.15).unwrap();
    /// let r = s.decode(&bytes).unwrap();
    /// assert!((r.dp_pa - 100.0).abs() < 0.6);
    /// assert!((r.temp_k.unwrap() - 293.15).abs() < 0.1);
    /// ```
    pub fn decode(&self, bytes: &[u8]) -> Result<AirspeedReading, AirspeedError> {
        self.validate()?;
        let [b0, b1, b2, b3] = bytes else {
            return Err(AirspeedError::BadLength {
                expected: 4,
                got: bytes.len(),
            });
        };
        match b0 >> 6 {
            0 => {}
            1 => return Err(AirspeedError::CommandMode),
            2 => return Err(AirspeedError::Stale),
            _ => return Err(AirspeedError::Fault),
        }
        let p = ((*b0 as u16 & 0x3F) << 8) | *b1 as u16;
        let t = ((*b2 as u16) << 8 | *b3 as u16) >> 5;
        if p == 0 || p == 0x3FFF {
            return Err(AirspeedError::InvalidPressure(p));
        }
        if t == 0 || t == 0x7FF {
            return Err(AirspeedError::InvalidTemperature(t));
        }
        let (lo, span) = self.span();
        let psi = (p as f64 - lo) * (self.p_max_psi - self.p_min_psi) / span + self.p_min_psi;
        let dp_pa = psi * PA_PER_PSI;
        let temp_c = t as f64 * 200.0 / 2047.0 - 50.0;
        Ok(AirspeedReading {
            dp_pa,
            ias_mps: indicated_airspeed_mps(dp_pa),
            temp_k: Some(temp_c + 273.15),
        })
    }

    /// Encodes a normal-status read of `dp_pa` and `temp_k` (rounded to the nearest counts;
    /// values that would hit the invalid rail codes are out of range).
    pub fn encode(&self, dp_pa: f64, temp_k: f64) -> Result<[u8; 4], AirspeedError> {
        self.validate()?;
        let (lo, span) = self.span();
        let psi = dp_pa / PA_PER_PSI;
        let p = ((psi - self.p_min_psi) * span / (self.p_max_psi - self.p_min_psi) + lo).round();
        if !(1.0..=16382.0).contains(&p) {
            return Err(AirspeedError::OutOfRange("MS4525DO pressure"));
        }
        let t = ((temp_k - 273.15 + 50.0) * 2047.0 / 200.0).round();
        if !(1.0..=2046.0).contains(&t) {
            return Err(AirspeedError::OutOfRange("MS4525DO temperature"));
        }
        let (p, t) = (p as u16, (t as u16) << 5);
        Ok([(p >> 8) as u8, p as u8, (t >> 8) as u8, t as u8])
    }
}
