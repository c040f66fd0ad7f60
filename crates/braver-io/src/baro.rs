//! The barometer: a Bosch BMP280 over Linux i2c-dev, its compensation formulas, and the
//! worker thread that reads it away from the real-time loop.
//!
//! **Why the BMP280.** It is register-mapped: one burst of six data registers per sample,
//! the 24 bytes of factory trimming read once, so a read is one repeated-start transfer and
//! the simulator can serve the same register file the driver reads. The MS5611 needs two
//! commanded conversions with a ~9 ms wait each per sample and a PROM CRC; the BMP388 has
//! half the temperature coefficient but a floating-point compensation over 21 trimming
//! values. The BMP280's 1.3 Pa rms noise at 16× oversampling (≈ 0.11 m), ±1.5 Pa/K offset
//! temperature coefficient and ±12 Pa relative accuracy are below what a 50 m altitude hold
//! needs, it is on 1-dollar 3.3 V breakouts at 0x76/0x77, and PX4 (`bmp280`) and ArduPilot
//! (`AP_Baro_BMP280`) fly it.
//!
//! References are to the BMP280 datasheet (Bosch Sensortec BST-BMP280-DS001): the register map
//! (§4.3: `id` 0xD0 = 0x58, `reset` 0xE0, `ctrl_meas` 0xF4, `config` 0xF5, `press` 0xF7–0xF9,
//! `temp` 0xFA–0xFC, 20-bit values left-aligned), the trimming parameters (§3.11.2: `dig_T1` …
//! `dig_P9` at 0x88–0x9F, little-endian, T1 and P1 unsigned) and the compensation (§3.11.3:
//! `bmp280_compensate_T_int32` giving `t_fine` and 0.01 °C, and `bmp280_compensate_P_int64`
//! giving Pa in Q24.8), implemented here to the bit in 32- and 64-bit integers. The worker
//! sets the "indoor navigation" oversampling of table 7 (pressure ×16, temperature ×2, normal
//! mode, 0.5 ms standby: a 43 ms cycle) with an IIR filter of 4 rather than 16 (less lag in a
//! climb) and reads at 20 Hz, so every read is a new conversion.
//!
//! What the loop receives is [`BaroRead`]: the trimming bytes then the data bytes, exactly as
//! they came off the bus, decoded by [`decode`] in the loop (integer arithmetic, no
//! allocation), logged raw and replayed through the same decoder.

use std::io;

use serde::Serialize;

use crate::clock::monotonic_ns;
use crate::device::DeviceError;
use crate::i2c::{Backoff, DeviceJob, I2cBus, LinuxI2c, Worker, WorkerCounters, WorkerStats};

/// The BMP280's 7-bit address with SDO to ground (0x77 with SDO to VDDIO).
pub const BMP280_ADDR: u8 = 0x76;
/// Register `id`.
pub const REG_ID: u8 = 0xD0;
/// What `id` reads on a BMP280.
pub const CHIP_ID: u8 = 0x58;
/// Register `reset` (0xB6 written resets the part).
pub const REG_RESET: u8 = 0xE0;
/// Register `ctrl_meas`: osrs_t (7:5), osrs_p (4:2), mode (1:0).
pub const REG_CTRL_MEAS: u8 = 0xF4;
/// Register `config`: t_sb (7:5), filter (4:2), spi3w_en (0).
pub const REG_CONFIG: u8 = 0xF5;
/// First trimming register (`dig_T1` LSB).
pub const REG_CALIB: u8 = 0x88;
/// First data register (`press_msb`).
pub const REG_DATA: u8 = 0xF7;
/// Bytes of trimming parameters.
pub const CALIB_LEN: usize = 24;
/// Bytes of one data burst (pressure, then temperature, 3 each).
pub const DATA_LEN: usize = 6;
/// Bytes of one read as the loop takes it: trimming then data.
pub const READ_LEN: usize = CALIB_LEN + DATA_LEN;
/// A read: the 24 trimming bytes (0x88–0x9F) then the 6 data bytes (0xF7–0xFC).
pub type BaroRead = [u8; READ_LEN];
/// The 20-bit value a skipped or not yet converted measurement reads (0x80000).
pub const SKIPPED: i32 = 0x80000;
/// `ctrl_meas` of the worker: temperature ×2 (010), pressure ×16 (101), normal mode (11).
pub const CTRL_MEAS: u8 = (0b010 << 5) | (0b101 << 2) | 0b11;
/// `config` of the worker: standby 0.5 ms (000), IIR filter coefficient 4 (010).
pub const CONFIG: u8 = 0b010 << 2;

/// A barometer read that cannot be turned into a pressure.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BaroError {
    /// `dig_T1` or `dig_P1` is zero: an unprogrammed or misread trimming block.
    #[error("trimming parameters are blank (dig_T1 = {t1}, dig_P1 = {p1})")]
    BlankCalibration {
        /// `dig_T1` as read.
        t1: u16,
        /// `dig_P1` as read.
        p1: u16,
    },
    /// A data register holds the skipped value 0x80000 (no conversion yet).
    #[error("the {which} measurement was skipped (raw 0x80000)")]
    Skipped {
        /// `pressure` or `temperature`.
        which: &'static str,
    },
    /// The compensation divides by zero for this temperature (the datasheet returns 0).
    #[error("pressure compensation undefined at t_fine = {t_fine}")]
    Undefined {
        /// The temperature term.
        t_fine: i32,
    },
    /// A value to encode outside what the chip reports (300–1100 hPa, −40–85 °C).
    #[error("{field} = {value} is outside the BMP280's range")]
    OutOfRange {
        /// `pressure_pa` or `temperature_c`.
        field: &'static str,
        /// The value asked for.
        value: f64,
    },
}

/// The factory trimming parameters (datasheet §3.11.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Calibration {
    /// `dig_T1`.
    pub t1: u16,
    /// `dig_T2`, `dig_T3`.
    pub t: [i16; 2],
    /// `dig_P1`.
    pub p1: u16,
    /// `dig_P2` … `dig_P9`.
    pub p: [i16; 8],
}

/// A compensated reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaroReading {
    /// Static pressure, Pa (resolution 1/256 Pa).
    pub pressure_pa: f64,
    /// Die temperature, °C (resolution 0.01 °C).
    pub temperature_c: f64,
    /// The raw 20-bit pressure, for the stuck-sensor check.
    pub adc_p: i32,
    /// The raw 20-bit temperature.
    pub adc_t: i32,
}

impl Calibration {
    /// The example trimming of the datasheet's compensation worked example (§3.12), which
    /// with `adc_T` = 519888 and `adc_P` = 415148 gives 25.08 °C and 100 653.27 Pa; the
    /// simulated chip carries it.
    pub const DATASHEET_EXAMPLE: Calibration = Calibration {
        t1: 27504,
        t: [26435, -1000],
        p1: 36477,
        p: [-10685, 3024, 2855, 140, -7, 15500, -14600, 6000],
    };

    /// The parameters of the 24 trimming bytes.
    pub fn from_bytes(b: &[u8; CALIB_LEN]) -> Result<Calibration, BaroError> {
        let u = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
        let s = |i: usize| i16::from_le_bytes([b[i], b[i + 1]]);
        let c = Calibration {
            t1: u(0),
            t: [s(2), s(4)],
            p1: u(6),
            p: [s(8), s(10), s(12), s(14), s(16), s(18), s(20), s(22)],
        };
        if c.t1 == 0 || c.p1 == 0 {
            return Err(BaroError::BlankCalibration { t1: c.t1, p1: c.p1 });
        }
        Ok(c)
    }

    /// The 24 trimming bytes of these parameters, as the chip holds them.
    pub fn to_bytes(&self) -> [u8; CALIB_LEN] {
        let mut b = [0u8; CALIB_LEN];
        b[0..2].copy_from_slice(&self.t1.to_le_bytes());
        b[2..4].copy_from_slice(&self.t[0].to_le_bytes());
        b[4..6].copy_from_slice(&self.t[1].to_le_bytes());
        b[6..8].copy_from_slice(&self.p1.to_le_bytes());
        for (k, p) in self.p.iter().enumerate() {
            b[8 + 2 * k..10 + 2 * k].copy_from_slice(&p.to_le_bytes());
        }
        b
    }

    /// `t_fine` and the temperature in 0.01 °C (`bmp280_compensate_T_int32`). Computed in 64
    /// bits: the datasheet's 32-bit code overflows for trimming no real part has (a corrupted
    /// read), and where it does not the results are the same; out of the 32-bit range they
    /// saturate (and [`Calibration::compensate`] refuses such a temperature).
    pub fn t_fine(&self, adc_t: i32) -> (i32, i32) {
        let (t1, t2, t3) = (
            i64::from(self.t1),
            i64::from(self.t[0]),
            i64::from(self.t[1]),
        );
        let adc_t = i64::from(adc_t);
        let var1 = (((adc_t >> 3) - (t1 << 1)) * t2) >> 11;
        let d = (adc_t >> 4) - t1;
        let var2 = (((d * d) >> 12) * t3) >> 14;
        let sat = |v: i64| v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        let t_fine = var1 + var2;
        (sat(t_fine), sat((t_fine * 5 + 128) >> 8))
    }

    /// The pressure in Q24.8 Pa at `t_fine` (`bmp280_compensate_P_int64`); `None` where the
    /// datasheet's code returns 0 (a zero divisor) or the result is no 32-bit value. In 128
    /// bits, for the same reason as [`Calibration::t_fine`]: the datasheet's 64 bits suffice
    /// for a real part's trimming and temperatures only.
    pub fn pressure_q24_8(&self, t_fine: i32, adc_p: i32) -> Option<u32> {
        let p1 = i128::from(self.p1);
        let [p2, p3, p4, p5, p6, p7, p8, p9] = self.p.map(i128::from);
        let mut var1 = i128::from(t_fine) - 128_000;
        let mut var2 = var1 * var1 * p6;
        var2 += (var1 * p5) << 17;
        var2 += p4 << 35;
        var1 = ((var1 * var1 * p3) >> 8) + ((var1 * p2) << 12);
        var1 = (((1i128 << 47) + var1) * p1) >> 33;
        if var1 == 0 {
            return None;
        }
        let mut p = 1_048_576 - i128::from(adc_p);
        p = (((p << 31) - var2) * 3125) / var1;
        // Beyond any pressure the part reports: refused before the squares below could leave
        // even 128 bits.
        if p.abs() > 1 << 40 {
            return None;
        }
        var1 = (p9 * (p >> 13) * (p >> 13)) >> 25;
        var2 = (p8 * p) >> 19;
        p = ((p + var1 + var2) >> 8) + (p7 << 4);
        u32::try_from(p).ok()
    }

    /// Compensates raw values (20 bits each).
    pub fn compensate(&self, adc_t: i32, adc_p: i32) -> Result<BaroReading, BaroError> {
        if adc_t == SKIPPED {
            return Err(BaroError::Skipped {
                which: "temperature",
            });
        }
        if adc_p == SKIPPED {
            return Err(BaroError::Skipped { which: "pressure" });
        }
        let (t_fine, t_centi) = self.t_fine(adc_t);
        if !(-4000..=8500).contains(&t_centi) {
            return Err(BaroError::OutOfRange {
                field: "temperature_c",
                value: f64::from(t_centi) / 100.0,
            });
        }
        let p = self
            .pressure_q24_8(t_fine, adc_p)
            .ok_or(BaroError::Undefined { t_fine })?;
        Ok(BaroReading {
            pressure_pa: f64::from(p) / 256.0,
            temperature_c: f64::from(t_centi) / 100.0,
            adc_p,
            adc_t,
        })
    }

    /// The data bytes the chip reads for a pressure and temperature (the simulator's chip):
    /// the raw values whose compensation is nearest, found by bisection (the compensation is
    /// monotonic in each: rising in `adc_T`, falling in `adc_P`).
    pub fn encode(
        &self,
        pressure_pa: f64,
        temperature_c: f64,
    ) -> Result<[u8; DATA_LEN], BaroError> {
        if !(30_000.0..=110_000.0).contains(&pressure_pa) {
            return Err(BaroError::OutOfRange {
                field: "pressure_pa",
                value: pressure_pa,
            });
        }
        if !(-40.0..=85.0).contains(&temperature_c) {
            return Err(BaroError::OutOfRange {
                field: "temperature_c",
                value: temperature_c,
            });
        }
        // Raw values stay clear of 0 and of the 20-bit top, where the formulas are not
        // meant to be used.
        let (mut lo, mut hi) = (1i32, 0xF_FFFE);
        let want_t = temperature_c * 100.0;
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if f64::from(self.t_fine(mid).1) < want_t {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let adc_t = hi;
        let (t_fine, _) = self.t_fine(adc_t);
        let want_p = pressure_pa * 256.0;
        let (mut lo, mut hi) = (1i32, 0xF_FFFE);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            let p = self
                .pressure_q24_8(t_fine, mid)
                .ok_or(BaroError::Undefined { t_fine })?;
            if f64::from(p) > want_p {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let adc_p = hi;
        let (p, t) = (adc_p << 4, adc_t << 4);
        Ok([
            (p >> 16) as u8,
            (p >> 8) as u8,
            p as u8,
            (t >> 16) as u8,
            (t >> 8) as u8,
            t as u8,
        ])
    }
}

/// The raw 20-bit pressure and temperature of a data burst (`adc_P`, `adc_T`).
pub fn raw_values(data: &[u8]) -> (i32, i32) {
    let v = |i: usize| {
        (i32::from(data[i]) << 12) | (i32::from(data[i + 1]) << 4) | (i32::from(data[i + 2]) >> 4)
    };
    (v(0), v(3))
}

/// A read of the trimming and data bytes, compensated.
///
/// ```
/// use braver_io::baro::{Calibration, decode, READ_LEN};
/// let cal = Calibration::DATASHEET_EXAMPLE;
/// let mut read = [0u8; READ_LEN];
/// read[..24].copy_from_slice(&cal.to_bytes());
/// // adc_P = 415148, adc_T = 519888, left-aligned in 20 bits of 3 bytes.
/// let (p, t) = (415148i32 << 4, 519888i32 << 4);
/// read[24..].copy_from_slice(&[(p >> 16) as u8, (p >> 8) as u8, p as u8,
///                              (t >> 16) as u8, (t >> 8) as u8, t as u8]);
/// let r = decode(&read).unwrap();
/// assert_eq!(r.temperature_c, 25.08);
/// assert!((r.pressure_pa - 100_653.27).abs() < 0.02);
/// ```
pub fn decode(read: &BaroRead) -> Result<BaroReading, BaroError> {
    let mut calib = [0u8; CALIB_LEN];
    calib.copy_from_slice(&read[..CALIB_LEN]);
    let cal = Calibration::from_bytes(&calib)?;
    let (adc_p, adc_t) = raw_values(&read[CALIB_LEN..]);
    cal.compensate(adc_t, adc_p)
}

/// One read with the time it completed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BaroSample {
    /// When the data burst completed, ns on CLOCK_MONOTONIC.
    pub t_ns: u64,
    /// Trimming then data bytes.
    pub read: BaroRead,
}

/// A source of barometer reads that the loop polls.
pub trait BaroSource {
    /// The oldest read not yet taken, or `None`. Never waits, never allocates.
    fn poll(&mut self) -> Option<BaroSample>;
}

/// Settings of [`I2cBaroReader`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BaroReaderConfig {
    /// Reads per second: 20 Hz, below the 23 Hz the worker's oversampling converts at, so
    /// no read repeats the last one (which the stuck-sensor check would count).
    pub rate_hz: f64,
    /// Reads the queue holds for the loop before new ones are dropped (and counted).
    pub queue_capacity: usize,
    /// Reopen back-off.
    pub backoff: Backoff,
}

impl Default for BaroReaderConfig {
    fn default() -> Self {
        BaroReaderConfig {
            rate_hz: 20.0,
            queue_capacity: 32,
            backoff: Backoff::default(),
        }
    }
}

struct BaroJob {
    producer: rtrb::Producer<BaroSample>,
    calib: [u8; CALIB_LEN],
}

impl<B: I2cBus> DeviceJob<B> for BaroJob {
    fn opened(&mut self, bus: &mut B) -> io::Result<()> {
        let mut id = [0u8];
        bus.write_read(&[REG_ID], &mut id)?;
        if id[0] != CHIP_ID {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("chip id {:#04x}, a BMP280 reads {CHIP_ID:#04x}", id[0]),
            ));
        }
        // A soft reset puts a part left in an unknown state back to its defaults; it
        // reloads the trimming in 2 ms (the datasheet's start-up time).
        bus.write(&[REG_RESET, 0xB6])?;
        std::thread::sleep(std::time::Duration::from_millis(3));
        // config first: the datasheet says writes to it in normal mode may be ignored.
        bus.write(&[REG_CONFIG, CONFIG])?;
        bus.write(&[REG_CTRL_MEAS, CTRL_MEAS])?;
        bus.write_read(&[REG_CALIB], &mut self.calib)?;
        Calibration::from_bytes(&self.calib)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
        Ok(())
    }

    fn cycle(&mut self, bus: &mut B, stopping: bool, counters: &WorkerCounters) -> io::Result<()> {
        if stopping {
            return Ok(());
        }
        let mut read = [0u8; READ_LEN];
        read[..CALIB_LEN].copy_from_slice(&self.calib);
        bus.write_read(&[REG_DATA], &mut read[CALIB_LEN..])?;
        let sample = BaroSample {
            t_ns: monotonic_ns(),
            read,
        };
        if self.producer.push(sample).is_err() {
            counters.count_drop();
        }
        Ok(())
    }
}

/// The BMP280 read over I²C by a worker thread (`braver-baro`); the loop takes the reads with
/// [`BaroSource::poll`], a pop from a wait-free queue.
#[derive(Debug)]
pub struct I2cBaroReader {
    consumer: rtrb::Consumer<BaroSample>,
    worker: Worker,
}

impl I2cBaroReader {
    /// Starts reading the chip on Linux adapter `path` (e.g. `/dev/i2c-1`) at the 7-bit
    /// `address` ([`BMP280_ADDR`] or 0x77).
    pub fn linux(
        path: &str,
        address: u16,
        config: BaroReaderConfig,
    ) -> Result<I2cBaroReader, DeviceError> {
        Self::spawn(LinuxI2c::opener(path, address), config)
    }

    /// Starts reading a chip on any bus that `open` opens (a simulated one in tests).
    pub fn spawn<B, O>(open: O, config: BaroReaderConfig) -> Result<I2cBaroReader, DeviceError>
    where
        B: I2cBus + 'static,
        O: FnMut() -> io::Result<B> + Send + 'static,
    {
        let (consumer, worker) = crate::i2c::spawn_reader(
            "braver-baro",
            open,
            config.rate_hz,
            config.queue_capacity,
            config.backoff,
            |producer| BaroJob {
                producer,
                calib: [0; CALIB_LEN],
            },
        )?;
        Ok(I2cBaroReader { consumer, worker })
    }

    /// The worker's counters: reads, errors, reopens, reads dropped.
    pub fn stats(&self) -> WorkerStats {
        self.worker.stats()
    }

    /// Whether the worker thread still runs.
    pub fn is_running(&self) -> bool {
        self.worker.is_running()
    }
}

impl BaroSource for I2cBaroReader {
    fn poll(&mut self) -> Option<BaroSample> {
        self.consumer.pop().ok()
    }
}

/// The BMP280's register file as a bus (the simulated chip of tests and benches): reads at
/// the register last written, auto-incrementing; `id`, trimming and data as set.
#[derive(Debug, Clone)]
pub struct SimulatedBmp280 {
    regs: [u8; 256],
    pointer: u8,
}

impl SimulatedBmp280 {
    /// A chip with trimming `calibration` whose data registers read `data`.
    pub fn new(calibration: &Calibration, data: [u8; DATA_LEN]) -> Self {
        let mut regs = [0u8; 256];
        regs[usize::from(REG_ID)] = CHIP_ID;
        let c = usize::from(REG_CALIB);
        regs[c..c + CALIB_LEN].copy_from_slice(&calibration.to_bytes());
        let d = usize::from(REG_DATA);
        regs[d..d + DATA_LEN].copy_from_slice(&data);
        SimulatedBmp280 { regs, pointer: 0 }
    }

    /// Sets the data registers (a new conversion).
    pub fn set_data(&mut self, data: [u8; DATA_LEN]) {
        let d = usize::from(REG_DATA);
        self.regs[d..d + DATA_LEN].copy_from_slice(&data);
    }

    /// A register's value.
    pub fn register(&self, reg: u8) -> u8 {
        self.regs[usize::from(reg)]
    }
}

impl I2cBus for SimulatedBmp280 {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<()> {
        for b in buf.iter_mut() {
            *b = self.regs[usize::from(self.pointer)];
            self.pointer = self.pointer.wrapping_add(1);
        }
        Ok(())
    }

    fn write(&mut self, data: &[u8]) -> io::Result<()> {
        let Some((&reg, values)) = data.split_first() else {
            return Ok(());
        };
        self.pointer = reg;
        for &v in values {
            // `id`, trimming and data are read-only.
            if matches!(self.pointer, REG_RESET | REG_CTRL_MEAS | REG_CONFIG) {
                self.regs[usize::from(self.pointer)] =
                    if self.pointer == REG_RESET { 0 } else { v };
            }
            self.pointer = self.pointer.wrapping_add(1);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAL: Calibration = Calibration::DATASHEET_EXAMPLE;

    /// The datasheet's floating-point compensation (`bmp280_compensate_P_double`), an
    /// independent form of the same polynomial.
    fn pressure_double(c: &Calibration, t_fine: i32, adc_p: i32) -> f64 {
        let [p2, p3, p4, p5, p6, p7, p8, p9] = c.p.map(f64::from);
        let mut var1 = f64::from(t_fine) / 2.0 - 64000.0;
        let mut var2 = var1 * var1 * p6 / 32768.0;
        var2 += var1 * p5 * 2.0;
        var2 = var2 / 4.0 + p4 * 65536.0;
        var1 = (p3 * var1 * var1 / 524_288.0 + p2 * var1) / 524_288.0;
        var1 = (1.0 + var1 / 32768.0) * f64::from(c.p1);
        let mut p = 1_048_576.0 - f64::from(adc_p);
        p = (p - var2 / 4096.0) * 6250.0 / var1;
        var1 = p9 * p * p / 2_147_483_648.0;
        var2 = p * p8 / 32768.0;
        p + (var1 + var2 + p7) / 16.0
    }

    #[test]
    fn the_datasheet_example_compensates_to_its_published_values() {
        let (t_fine, t) = CAL.t_fine(519_888);
        // 25.08 °C, t_fine 128 422 in the datasheet's worked example.
        assert_eq!((t_fine, t), (128_422, 2508));
        // 100 653.27 Pa there (the floating-point form); the 64-bit integer form gives
        // 25 767 233 / 256 = 100 653.254 Pa.
        let p = f64::from(CAL.pressure_q24_8(t_fine, 415_148).unwrap()) / 256.0;
        assert!((p - 100_653.27).abs() < 0.02, "{p}");
        // Over the chip's range the two forms agree to a few hundredths of a pascal.
        for adc_t in [400_000, 519_888, 600_000] {
            let (t_fine, _) = CAL.t_fine(adc_t);
            for adc_p in [250_000, 415_148, 600_000] {
                let int = f64::from(CAL.pressure_q24_8(t_fine, adc_p).unwrap()) / 256.0;
                let dbl = pressure_double(&CAL, t_fine, adc_p);
                assert!((int - dbl).abs() < 0.05, "{adc_t} {adc_p}: {int} vs {dbl}");
            }
        }
    }

    #[test]
    fn trimming_bytes_round_trip_and_blank_ones_are_refused() {
        assert_eq!(Calibration::from_bytes(&CAL.to_bytes()), Ok(CAL));
        let e = Calibration::from_bytes(&[0; CALIB_LEN]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "trimming parameters are blank (dig_T1 = 0, dig_P1 = 0)"
        );
    }

    #[test]
    fn encoding_inverts_the_compensation_to_its_resolution() {
        for (p, t) in [
            (101_325.0, 15.0),
            (95_000.0, 35.5),
            (70_000.0, -10.0),
            (100_653.27, 25.08),
        ] {
            let data = CAL.encode(p, t).unwrap();
            let mut read = [0u8; READ_LEN];
            read[..CALIB_LEN].copy_from_slice(&CAL.to_bytes());
            read[CALIB_LEN..].copy_from_slice(&data);
            let r = decode(&read).unwrap();
            // One count of adc_T is ~0.005 °C; of adc_P ~0.16 Pa at 16× (20 bits).
            assert!(
                (r.temperature_c - t).abs() <= 0.011,
                "{t}: {}",
                r.temperature_c
            );
            assert!((r.pressure_pa - p).abs() < 0.2, "{p}: {}", r.pressure_pa);
        }
        let e = CAL.encode(20_000.0, 15.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "pressure_pa = 20000 is outside the BMP280's range"
        );
    }

    #[test]
    fn no_read_panics_whatever_its_bytes() {
        // xorshift64: every byte of trimming and data, 20 000 times (a corrupted bus).
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut decoded = 0;
        for _ in 0..20_000 {
            let mut read = [0u8; READ_LEN];
            for b in read.iter_mut() {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                *b = x as u8;
            }
            if let Ok(r) = decode(&read) {
                assert!(r.pressure_pa.is_finite() && r.temperature_c.is_finite());
                decoded += 1;
            }
        }
        assert!(decoded < 20_000);
    }

    #[test]
    fn a_skipped_measurement_is_an_error() {
        let mut read = [0u8; READ_LEN];
        read[..CALIB_LEN].copy_from_slice(&CAL.to_bytes());
        read[CALIB_LEN..].copy_from_slice(&[0x80, 0, 0, 0x80, 0, 0]);
        assert_eq!(
            decode(&read),
            Err(BaroError::Skipped {
                which: "temperature"
            })
        );
    }

    #[test]
    fn the_worker_configures_the_chip_and_reads_its_registers() {
        use std::sync::{Arc, Mutex};
        struct Shared(Arc<Mutex<SimulatedBmp280>>);
        impl I2cBus for Shared {
            fn read(&mut self, buf: &mut [u8]) -> io::Result<()> {
                self.0.lock().unwrap().read(buf)
            }
            fn write(&mut self, data: &[u8]) -> io::Result<()> {
                self.0.lock().unwrap().write(data)
            }
        }
        let data = CAL.encode(99_000.0, 20.0).unwrap();
        let chip = Arc::new(Mutex::new(SimulatedBmp280::new(&CAL, data)));
        let c = chip.clone();
        let mut reader = I2cBaroReader::spawn(
            move || Ok(Shared(c.clone())),
            BaroReaderConfig {
                rate_hz: 200.0,
                ..BaroReaderConfig::default()
            },
        )
        .unwrap();
        let sample = loop {
            if let Some(s) = reader.poll() {
                break s;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        };
        let r = decode(&sample.read).unwrap();
        assert!((r.pressure_pa - 99_000.0).abs() < 0.2, "{r:?}");
        assert!((r.temperature_c - 20.0).abs() <= 0.011, "{r:?}");
        let chip = chip.lock().unwrap();
        assert_eq!(chip.register(REG_CTRL_MEAS), CTRL_MEAS);
        assert_eq!(chip.register(REG_CONFIG), CONFIG);
        assert_eq!(reader.stats().open_failures, 0);
    }

    #[test]
    fn another_chip_at_the_address_is_refused_naming_its_id() {
        let mut chip = SimulatedBmp280::new(&CAL, [0; DATA_LEN]);
        chip.regs[usize::from(REG_ID)] = 0x60; // a BME280
        let mut job = BaroJob {
            producer: rtrb::RingBuffer::new(1).0,
            calib: [0; CALIB_LEN],
        };
        let e = job.opened(&mut chip).unwrap_err();
        assert_eq!(e.to_string(), "chip id 0x60, a BMP280 reads 0x58");
    }
}
