//! Pitot sensor reads handed to the real-time loop without ever stalling it.
//!
//! [`PitotSource::poll`] is what the loop calls: it returns the next 4-byte MS4525DO read with
//! its CLOCK_MONOTONIC timestamp, or `None` at once. [`I2cPitotReader`] fills it from a worker
//! thread polling the sensor over I²C; [`crate::pitot_link::StandInPitot`] fills it from a
//! serial stand-in when there is no I²C bus (hardware in the loop). Decoding the bytes stays with
//! [`crate::airspeed::Ms4525`], so both sources feed the same parser as in flight.

use std::io;

use serde::Serialize;

use crate::airspeed::MS4525_ADDR;
use crate::clock::monotonic_ns;
use crate::device::DeviceError;
use crate::i2c::{Backoff, DeviceJob, I2cBus, LinuxI2c, Worker, WorkerCounters, WorkerStats};

/// One read of the sensor as it came off the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PitotSample {
    /// When the read completed, ns on CLOCK_MONOTONIC.
    pub t_ns: u64,
    /// The 4 bytes of the MS4525DO read (status and pressure, temperature).
    pub bytes: [u8; 4],
}

/// A source of Pitot reads that the loop polls.
pub trait PitotSource {
    /// The oldest read not yet taken, or `None` when there is none. Never waits, never
    /// allocates.
    fn poll(&mut self) -> Option<PitotSample>;
}

/// Settings of [`I2cPitotReader`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PitotReaderConfig {
    /// Reads per second (the MS4525DO converts in about 2 ms; 10 Hz is the Pitot's bandwidth
    /// in the paper, more only averages noise).
    pub rate_hz: f64,
    /// Reads the queue holds for the loop before new ones are dropped (and counted).
    pub queue_capacity: usize,
    /// Send a measurement request (one 0x00 byte) after each read, as PX4's ms4525 driver
    /// does, so parts in sleep mode convert again; parts in update mode ignore it.
    pub measure_request: bool,
    /// Reopen back-off.
    pub backoff: Backoff,
}

impl Default for PitotReaderConfig {
    fn default() -> Self {
        PitotReaderConfig {
            rate_hz: 50.0,
            queue_capacity: 64,
            measure_request: true,
            backoff: Backoff::default(),
        }
    }
}

struct PitotJob {
    producer: rtrb::Producer<PitotSample>,
    measure_request: bool,
}

impl<B: I2cBus> DeviceJob<B> for PitotJob {
    fn opened(&mut self, bus: &mut B) -> io::Result<()> {
        if self.measure_request {
            bus.write(&[0])?;
        }
        Ok(())
    }

    fn cycle(&mut self, bus: &mut B, stopping: bool, counters: &WorkerCounters) -> io::Result<()> {
        if stopping {
            return Ok(());
        }
        let mut bytes = [0u8; 4];
        bus.read(&mut bytes)?;
        let sample = PitotSample {
            t_ns: monotonic_ns(),
            bytes,
        };
        if self.producer.push(sample).is_err() {
            counters.count_drop();
        }
        if self.measure_request {
            bus.write(&[0])?;
        }
        Ok(())
    }
}

/// The MS4525DO polled over I²C by a worker thread; the loop takes the reads with
/// [`PitotSource::poll`], a pop from a wait-free queue.
#[derive(Debug)]
pub struct I2cPitotReader {
    consumer: rtrb::Consumer<PitotSample>,
    worker: Worker,
}

impl I2cPitotReader {
    /// Starts reading the sensor on Linux adapter `path` (e.g. `/dev/i2c-1`) at the 7-bit
    /// `address` ([`MS4525_ADDR`] = 0x28; 0x36 and 0x46 for other variants).
    pub fn linux(
        path: &str,
        address: u16,
        config: PitotReaderConfig,
    ) -> Result<I2cPitotReader, DeviceError> {
        Self::spawn(LinuxI2c::opener(path, address), config)
    }

    /// Starts reading the sensor at the default address on adapter `path`.
    pub fn linux_default(path: &str, config: PitotReaderConfig) -> Result<Self, DeviceError> {
        Self::linux(path, MS4525_ADDR as u16, config)
    }

    /// Starts reading a sensor on any bus that `open` opens (a fake one in tests).
    pub fn spawn<B, O>(open: O, config: PitotReaderConfig) -> Result<I2cPitotReader, DeviceError>
    where
        B: I2cBus + 'static,
        O: FnMut() -> io::Result<B> + Send + 'static,
    {
        let measure_request = config.measure_request;
        let (consumer, worker) = crate::i2c::spawn_reader(
            "braver-pitot",
            open,
            config.rate_hz,
            config.queue_capacity,
            config.backoff,
            |producer| PitotJob {
                producer,
                measure_request,
            },
        )?;
        Ok(I2cPitotReader { consumer, worker })
    }

    /// The worker's counters: reads, errors, reopens, reads dropped because the loop did not
    /// take them.
    pub fn stats(&self) -> WorkerStats {
        self.worker.stats()
    }

    /// Whether the worker thread still runs.
    pub fn is_running(&self) -> bool {
        self.worker.is_running()
    }
}

impl PitotSource for I2cPitotReader {
    fn poll(&mut self) -> Option<PitotSample> {
        self.consumer.pop().ok()
    }
}
