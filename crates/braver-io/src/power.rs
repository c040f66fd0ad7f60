//! The battery's voltage and current from a TI INA226 power monitor on I²C.
//!
//! Why the INA226: it is the digital power monitor of the common small-UAV power modules
//! (Holybro PM02D and PM03D, Matek's I²C modules; ArduPilot's `AP_BattMonitor_INA2xx` and PX4's
//! `ina226` drivers), it measures the bus voltage itself up to 36 V (2S to 8S packs, where the
//! INA219 stops at 26 V and an ADS1115 needs a divider and a separate current sensor), with
//! 16 bits and its own averaging, and the current through a low-side or high-side shunt.
//!
//! Register map (TI SBOS547, §7.6; every register 16 bits, most significant byte first; a read
//! writes the register pointer, then reads two bytes):
//!
//! | pointer | register | LSB |
//! | --- | --- | --- |
//! | 0x00 | configuration ([`Ina226::CONFIG`]: 16 averages, 1.1 ms conversions, continuous) | |
//! | 0x01 | shunt voltage, signed | 2.5 µV |
//! | 0x02 | bus voltage, 15 bits | 1.25 mV |
//! | 0x03 | power (needs the calibration register; not used) | |
//! | 0x04 | current (needs the calibration register; not used) | |
//! | 0x05 | calibration | |
//! | 0x06 | mask/enable | |
//! | 0x07 | alert limit | |
//! | 0xFE | manufacturer ID, 0x5449 ("TI") | |
//! | 0xFF | die ID, 0x2260 | |
//!
//! The current is computed here from the shunt voltage and the shunt's resistance, so the
//! calibration register (and its rounding) is not needed. [`I2cPowerReader`] polls the part
//! from a worker thread ([`crate::i2c::spawn_worker`]) and hands readings to the loop through a
//! wait-free queue, as the Pitot reader does.

use std::io;

use serde::Serialize;

use crate::clock::monotonic_ns;
use crate::device::DeviceError;
use crate::i2c::{Backoff, DeviceJob, I2cBus, LinuxI2c, Worker, WorkerCounters, WorkerStats};

/// One reading of the battery.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerReading {
    /// Battery (bus) voltage, V.
    pub voltage_v: f64,
    /// Current drawn, A (positive out of the battery), if the monitor measures it.
    pub current_a: Option<f64>,
}

/// A reading with its CLOCK_MONOTONIC time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerSample {
    /// When the read completed, ns.
    pub t_ns: u64,
    /// What it read.
    pub reading: PowerReading,
}

/// A source of battery readings the loop polls.
pub trait PowerSource {
    /// The oldest reading not yet taken, or `None` at once. Never waits, never allocates.
    fn poll(&mut self) -> Option<PowerSample>;
}

/// The INA226's transfer function with its shunt.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ina226 {
    /// Shunt resistance, Ω (a PM02D-class module: 0.5 mΩ).
    pub shunt_ohm: f64,
}

impl Default for Ina226 {
    fn default() -> Self {
        Self { shunt_ohm: 0.0005 }
    }
}

impl Ina226 {
    /// Its default 7-bit address (A0 and A1 to ground).
    pub const ADDRESS: u16 = 0x40;
    /// Configuration register pointer.
    pub const REG_CONFIG: u8 = 0x00;
    /// Shunt voltage register pointer.
    pub const REG_SHUNT: u8 = 0x01;
    /// Bus voltage register pointer.
    pub const REG_BUS: u8 = 0x02;
    /// Manufacturer ID register pointer.
    pub const REG_MANUFACTURER: u8 = 0xFE;
    /// Die ID register pointer.
    pub const REG_DIE: u8 = 0xFF;
    /// The manufacturer ID ("TI").
    pub const MANUFACTURER_ID: u16 = 0x5449;
    /// The die ID of the INA226.
    pub const DIE_ID: u16 = 0x2260;
    /// Configuration: bit 14 set as at reset, AVG = 16 (0b010), bus and shunt conversions of
    /// 1.1 ms (0b100 each), mode 0b111 (shunt and bus, continuous): a reading every 35 ms.
    pub const CONFIG: u16 = 0x4527;
    /// Bus voltage LSB, V.
    pub const BUS_LSB_V: f64 = 1.25e-3;
    /// Shunt voltage LSB, V.
    pub const SHUNT_LSB_V: f64 = 2.5e-6;

    /// The reading of the bus and shunt voltage registers as read (big-endian).
    pub fn decode(&self, bus: [u8; 2], shunt: [u8; 2]) -> PowerReading {
        // The bus register's most significant bit is always 0 (15 bits).
        let bus = u16::from_be_bytes(bus) & 0x7FFF;
        let shunt = i16::from_be_bytes(shunt);
        PowerReading {
            voltage_v: f64::from(bus) * Self::BUS_LSB_V,
            current_a: Some(f64::from(shunt) * Self::SHUNT_LSB_V / self.shunt_ohm),
        }
    }

    /// The register contents a part would give for a voltage and current (the simulated
    /// world's side), saturated at the registers' ranges (bus 0..40.96 V, shunt ±81.92 mV).
    pub fn encode(&self, voltage_v: f64, current_a: f64) -> ([u8; 2], [u8; 2]) {
        let bus = (voltage_v / Self::BUS_LSB_V).round().clamp(0.0, 32767.0) as u16;
        let shunt = (current_a * self.shunt_ohm / Self::SHUNT_LSB_V)
            .round()
            .clamp(-32768.0, 32767.0) as i16;
        (bus.to_be_bytes(), shunt.to_be_bytes())
    }

    /// Whether the shunt's resistance is usable.
    pub fn check(&self) -> Result<(), DeviceError> {
        if self.shunt_ohm.is_finite() && self.shunt_ohm > 0.0 && self.shunt_ohm <= 10.0 {
            Ok(())
        } else {
            Err(DeviceError::Config {
                field: "shunt_ohm",
                message: format!("must be within (0, 10] Ω, got {}", self.shunt_ohm),
            })
        }
    }
}

/// Reads a 16-bit register: the pointer written, then two bytes read.
fn read_register<B: I2cBus>(bus: &mut B, pointer: u8) -> io::Result<[u8; 2]> {
    bus.write(&[pointer])?;
    let mut b = [0u8; 2];
    bus.read(&mut b)?;
    Ok(b)
}

struct PowerJob {
    part: Ina226,
    producer: rtrb::Producer<PowerSample>,
}

impl<B: I2cBus> DeviceJob<B> for PowerJob {
    fn opened(&mut self, bus: &mut B) -> io::Result<()> {
        // Another part at the address (or none) must not be read as a battery.
        let ids = (
            u16::from_be_bytes(read_register(bus, Ina226::REG_MANUFACTURER)?),
            u16::from_be_bytes(read_register(bus, Ina226::REG_DIE)?),
        );
        if ids != (Ina226::MANUFACTURER_ID, Ina226::DIE_ID) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "not an INA226 (manufacturer or die ID)",
            ));
        }
        let [hi, lo] = Ina226::CONFIG.to_be_bytes();
        bus.write(&[Ina226::REG_CONFIG, hi, lo])
    }

    fn cycle(&mut self, bus: &mut B, stopping: bool, counters: &WorkerCounters) -> io::Result<()> {
        if stopping {
            return Ok(());
        }
        let v = read_register(bus, Ina226::REG_BUS)?;
        let i = read_register(bus, Ina226::REG_SHUNT)?;
        let sample = PowerSample {
            t_ns: monotonic_ns(),
            reading: self.part.decode(v, i),
        };
        if self.producer.push(sample).is_err() {
            counters.count_drop();
        }
        Ok(())
    }
}

/// The INA226 polled by a worker thread; the loop takes readings with [`PowerSource::poll`].
#[derive(Debug)]
pub struct I2cPowerReader {
    consumer: rtrb::Consumer<PowerSample>,
    worker: Worker,
}

impl I2cPowerReader {
    /// Starts reading the part on Linux adapter `path` (e.g. `/dev/i2c-1`) at `address` at
    /// `rate_hz`.
    pub fn linux(
        path: &str,
        address: u16,
        part: Ina226,
        rate_hz: f64,
    ) -> Result<I2cPowerReader, DeviceError> {
        Self::spawn(LinuxI2c::opener(path, address), part, rate_hz)
    }

    /// Starts reading a part on any bus that `open` opens (a fake one in tests).
    pub fn spawn<B, O>(open: O, part: Ina226, rate_hz: f64) -> Result<I2cPowerReader, DeviceError>
    where
        B: I2cBus + 'static,
        O: FnMut() -> io::Result<B> + Send + 'static,
    {
        part.check()?;
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= 100.0) {
            return Err(DeviceError::Config {
                field: "rate_hz",
                message: format!("must be within (0, 100], got {rate_hz}"),
            });
        }
        let (producer, consumer) = rtrb::RingBuffer::new(16);
        let worker = crate::i2c::spawn_worker(
            "braver-power",
            open,
            1.0 / rate_hz,
            Backoff::default(),
            PowerJob { part, producer },
        )?;
        Ok(I2cPowerReader { consumer, worker })
    }

    /// The worker's counters.
    pub fn stats(&self) -> WorkerStats {
        self.worker.stats()
    }
}

impl PowerSource for I2cPowerReader {
    fn poll(&mut self) -> Option<PowerSample> {
        self.consumer.pop().ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// An INA226 as registers behind a pointer, as the part answers on the wire.
    #[derive(Clone)]
    struct FakeIna226 {
        regs: Arc<Mutex<[u16; 256]>>,
        pointer: u8,
    }

    impl I2cBus for FakeIna226 {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<()> {
            let v = self.regs.lock().unwrap()[usize::from(self.pointer)];
            buf.copy_from_slice(&v.to_be_bytes()[..buf.len()]);
            Ok(())
        }
        fn write(&mut self, data: &[u8]) -> io::Result<()> {
            self.pointer = data[0];
            if data.len() == 3 {
                self.regs.lock().unwrap()[usize::from(data[0])] =
                    u16::from_be_bytes([data[1], data[2]]);
            }
            Ok(())
        }
    }

    #[test]
    fn the_registers_decode_to_volts_and_amps_and_encode_back() {
        let part = Ina226::default();
        // 12.6 V is 10080 LSB of 1.25 mV; 20 A through 0.5 mΩ is 10 mV, 4000 LSB of 2.5 µV.
        let (bus, shunt) = part.encode(12.6, 20.0);
        assert_eq!(u16::from_be_bytes(bus), 10_080);
        assert_eq!(i16::from_be_bytes(shunt), 4000);
        let r = part.decode(bus, shunt);
        assert!((r.voltage_v - 12.6).abs() < 1e-12);
        assert!((r.current_a.unwrap() - 20.0).abs() < 1e-12);
        // A negative current (charging) and saturation at the registers' ends.
        let (_, shunt) = part.encode(0.0, -1.0);
        assert!((part.decode([0, 0], shunt).current_a.unwrap() + 1.0).abs() < 1e-12);
        let (bus, shunt) = part.encode(99.0, 1e6);
        assert_eq!(u16::from_be_bytes(bus), 32_767);
        assert_eq!(i16::from_be_bytes(shunt), i16::MAX);
        assert!(Ina226 { shunt_ohm: 0.0 }.check().is_err());
    }

    #[test]
    fn the_reader_checks_the_ids_configures_the_part_and_queues_readings() {
        let regs = Arc::new(Mutex::new([0u16; 256]));
        {
            let mut r = regs.lock().unwrap();
            r[0xFE] = Ina226::MANUFACTURER_ID;
            r[0xFF] = Ina226::DIE_ID;
            r[0x02] = 9280; // 11.6 V
            r[0x01] = 1200; // 3 mV: 6 A
        }
        let bus = FakeIna226 {
            regs: regs.clone(),
            pointer: 0,
        };
        let mut reader = I2cPowerReader::spawn(move || Ok(bus.clone()), Ina226::default(), 100.0)
            .expect("spawned");
        let started = std::time::Instant::now();
        let sample = loop {
            if let Some(s) = reader.poll() {
                break s;
            }
            assert!(started.elapsed().as_secs() < 5, "no reading in 5 s");
            std::thread::sleep(std::time::Duration::from_millis(5));
        };
        assert!((sample.reading.voltage_v - 11.6).abs() < 1e-12);
        assert!((sample.reading.current_a.unwrap() - 6.0).abs() < 1e-9);
        assert_eq!(regs.lock().unwrap()[0], Ina226::CONFIG);

        // A part with another die ID is never read.
        let regs = Arc::new(Mutex::new([0u16; 256]));
        regs.lock().unwrap()[0xFE] = Ina226::MANUFACTURER_ID;
        regs.lock().unwrap()[0xFF] = 0x2270;
        let bus = FakeIna226 { regs, pointer: 0 };
        let mut reader = I2cPowerReader::spawn(move || Ok(bus.clone()), Ina226::default(), 100.0)
            .expect("spawned");
        let started = std::time::Instant::now();
        while reader.stats().open_failures < 2 {
            assert!(started.elapsed().as_secs() < 5, "{:?}", reader.stats());
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(reader.poll().is_none());
    }
}
