//! Linux I²C from user space, and the background worker that keeps a slow I²C device away from
//! the real-time loop.
//!
//! An I²C transfer on Linux is a blocking system call whose duration depends on the bus (clock
//! stretching, a stuck slave, a kernel driver's time-out of up to a second). The loop must
//! never wait for one, so each I²C device is driven by a worker thread ([`spawn_worker`]) that
//! talks to the loop only through wait-free queues, counts its errors, and when the device fails
//! closes it and reopens it with exponential back-off.
//!
//! The bus is behind the [`I2cBus`] trait so the worker's logic is tested with a fake device;
//! [`LinuxI2c`] is the real one, on `/dev/i2c-N` through the `i2cdev` crate.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use i2cdev::core::I2CDevice;
use i2cdev::linux::LinuxI2CDevice;
use serde::Serialize;

use crate::device::DeviceError;

/// One I²C slave: plain reads and writes at its address.
pub trait I2cBus: Send {
    /// Reads exactly `buf.len()` bytes in one transfer.
    fn read(&mut self, buf: &mut [u8]) -> io::Result<()>;
    /// Writes `data` in one transfer.
    fn write(&mut self, data: &[u8]) -> io::Result<()>;
    /// Writes `data` (a register address) then reads `buf`: a register read. Two transfers
    /// by default; [`LinuxI2c`] makes it one with a repeated start.
    fn write_read(&mut self, data: &[u8], buf: &mut [u8]) -> io::Result<()> {
        self.write(data)?;
        self.read(buf)
    }
}

/// A slave on a Linux I²C adapter (`/dev/i2c-N`, ioctl I2C_SLAVE with the 7-bit address).
pub struct LinuxI2c {
    dev: LinuxI2CDevice,
    path: PathBuf,
    address: u16,
}

impl std::fmt::Debug for LinuxI2c {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinuxI2c")
            .field("path", &self.path)
            .field("address", &self.address)
            .finish_non_exhaustive()
    }
}

/// Opening an I²C device failed.
#[derive(Debug, thiserror::Error)]
#[error("I²C {path} address {address:#04x}: {source}")]
pub struct I2cOpenError {
    /// Adapter path.
    pub path: String,
    /// 7-bit slave address.
    pub address: u16,
    /// Cause.
    #[source]
    pub source: io::Error,
}

impl LinuxI2c {
    /// Opens adapter `path` for the slave at the 7-bit `address`.
    pub fn open(path: impl AsRef<Path>, address: u16) -> Result<LinuxI2c, I2cOpenError> {
        let path = path.as_ref();
        let dev = LinuxI2CDevice::new(path, address).map_err(|e| I2cOpenError {
            path: path.display().to_string(),
            address,
            source: e.into(),
        })?;
        Ok(LinuxI2c {
            dev,
            path: path.to_path_buf(),
            address,
        })
    }

    /// An opener for [`spawn_worker`] and the readers built on it: opens `path` at `address`
    /// each time it is called.
    pub fn opener(
        path: impl Into<PathBuf>,
        address: u16,
    ) -> impl FnMut() -> io::Result<LinuxI2c> + Send + 'static {
        let path = path.into();
        move || LinuxI2c::open(&path, address).map_err(io::Error::other)
    }
}

impl I2cBus for LinuxI2c {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<()> {
        Ok(self.dev.read(buf)?)
    }

    fn write(&mut self, data: &[u8]) -> io::Result<()> {
        Ok(self.dev.write(data)?)
    }

    fn write_read(&mut self, data: &[u8], buf: &mut [u8]) -> io::Result<()> {
        use i2cdev::core::{I2CMessage, I2CTransfer};
        use i2cdev::linux::LinuxI2CMessage;
        // I2C_RDWR: write, repeated start, read, so no other master takes the bus between the
        // register address and its data.
        let mut msgs = [LinuxI2CMessage::write(data), LinuxI2CMessage::read(buf)];
        self.dev.transfer(&mut msgs)?;
        Ok(())
    }
}

/// Exponential back-off between attempts to reopen a failed device.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Backoff {
    /// First delay after a failure, s.
    pub min_s: f64,
    /// Longest delay, s (the delay doubles after each failed reopen up to this).
    pub max_s: f64,
}

impl Default for Backoff {
    /// 10 ms doubling to 1 s: a loose connector is retried at once, a missing device costs the
    /// bus one attempt a second.
    fn default() -> Self {
        Backoff {
            min_s: 0.01,
            max_s: 1.0,
        }
    }
}

impl Backoff {
    fn check(&self) -> Result<(), DeviceError> {
        if !(self.min_s > 0.0 && self.min_s.is_finite()) {
            return Err(DeviceError::Config {
                field: "backoff.min_s",
                message: format!("must be positive and finite, got {}", self.min_s),
            });
        }
        if !(self.max_s >= self.min_s && self.max_s.is_finite()) {
            return Err(DeviceError::Config {
                field: "backoff.max_s",
                message: format!("must be finite and at least min_s, got {}", self.max_s),
            });
        }
        Ok(())
    }
}

/// Counters of one device worker, readable from any thread at any time.
#[derive(Debug, Default)]
pub struct WorkerCounters {
    cycles: AtomicU64,
    errors: AtomicU64,
    opens: AtomicU64,
    open_failures: AtomicU64,
    dropped: AtomicU64,
}

/// A snapshot of [`WorkerCounters`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct WorkerStats {
    /// Cycles of work done on an open device.
    pub cycles: u64,
    /// Transfers that failed (each closes the device for a reopen).
    pub errors: u64,
    /// Successful opens, the first included (so reopens are `opens − 1`).
    pub opens: u64,
    /// Failed attempts to open (and configure) the device.
    pub open_failures: u64,
    /// Items lost because a queue was full.
    pub dropped: u64,
}

impl WorkerCounters {
    /// The counters now.
    pub fn snapshot(&self) -> WorkerStats {
        WorkerStats {
            cycles: self.cycles.load(Ordering::Relaxed),
            errors: self.errors.load(Ordering::Relaxed),
            opens: self.opens.load(Ordering::Relaxed),
            open_failures: self.open_failures.load(Ordering::Relaxed),
            dropped: self.dropped.load(Ordering::Relaxed),
        }
    }

    /// Counts one item lost to a full queue.
    pub fn count_drop(&self) {
        self.dropped.fetch_add(1, Ordering::Relaxed);
    }
}

/// The work a device worker does with its bus.
pub trait DeviceJob<B>: Send + 'static {
    /// Configures a freshly opened device; an error closes it and counts an open failure.
    fn opened(&mut self, bus: &mut B) -> io::Result<()>;
    /// One periodic cycle; `stopping` is true for the last cycle, run once after a stop
    /// request so that a final command still reaches the device. An error closes the device.
    fn cycle(&mut self, bus: &mut B, stopping: bool, counters: &WorkerCounters) -> io::Result<()>;
}

/// A running device worker thread. Dropping it stops the thread (after one last cycle) and
/// joins it.
#[derive(Debug)]
pub struct Worker {
    name: &'static str,
    stop: Arc<AtomicBool>,
    counters: Arc<WorkerCounters>,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// The worker's counters now.
    pub fn stats(&self) -> WorkerStats {
        self.counters.snapshot()
    }

    /// The shared counters (the loop side counts its own queue drops into them).
    pub fn counters(&self) -> &WorkerCounters {
        &self.counters
    }

    /// Whether the thread is still running (false after a panic in the job).
    pub fn is_running(&self) -> bool {
        self.thread.as_ref().is_some_and(|t| !t.is_finished())
    }

    /// The thread's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            // A panic in the job has already been reported by the panic hook.
            let _ = t.join();
        }
    }
}

/// Starts a thread named `name` that opens the device with `open`, configures it with
/// `job.opened`, then runs `job.cycle` every `period_s` seconds. On any error it closes the
/// device (drops the bus) and reopens it after a back-off that doubles from `backoff.min_s` to
/// `backoff.max_s` while errors continue, and returns to `min_s` after a successful cycle.
pub fn spawn_worker<B, O, J>(
    name: &'static str,
    mut open: O,
    period_s: f64,
    backoff: Backoff,
    mut job: J,
) -> Result<Worker, DeviceError>
where
    B: I2cBus + 'static,
    O: FnMut() -> io::Result<B> + Send + 'static,
    J: DeviceJob<B>,
{
    if !(period_s > 0.0 && period_s.is_finite()) {
        return Err(DeviceError::Config {
            field: "period_s",
            message: format!("must be positive and finite, got {period_s}"),
        });
    }
    backoff.check()?;
    let period = Duration::from_secs_f64(period_s);
    let (min, max) = (
        Duration::from_secs_f64(backoff.min_s),
        Duration::from_secs_f64(backoff.max_s),
    );
    let stop = Arc::new(AtomicBool::new(false));
    let counters = Arc::new(WorkerCounters::default());
    let (stop_w, c) = (stop.clone(), counters.clone());
    let thread = std::thread::Builder::new()
        .name(name.to_string())
        .spawn(move || {
            let mut bus: Option<B> = None;
            let mut delay = min;
            let mut next = Instant::now();
            loop {
                let stopping = stop_w.load(Ordering::Acquire);
                if bus.is_none() && !stopping {
                    let opened = open().and_then(|mut b| job.opened(&mut b).map(|()| b));
                    match opened {
                        Ok(b) => {
                            c.opens.fetch_add(1, Ordering::Relaxed);
                            bus = Some(b);
                        }
                        Err(_) => {
                            c.open_failures.fetch_add(1, Ordering::Relaxed);
                            std::thread::park_timeout(delay);
                            delay = (delay * 2).min(max);
                            continue;
                        }
                    }
                }
                if let Some(b) = bus.as_mut() {
                    match job.cycle(b, stopping, &c) {
                        Ok(()) => {
                            c.cycles.fetch_add(1, Ordering::Relaxed);
                            delay = min;
                        }
                        Err(_) => {
                            c.errors.fetch_add(1, Ordering::Relaxed);
                            // Close the file descriptor and reopen after the back-off. An
                            // unplugged slave does not fail the open (I2C_SLAVE only records
                            // the address), only the transfers, so the back-off is reset by a
                            // good transfer, not by a good open.
                            bus = None;
                            if !stopping {
                                std::thread::park_timeout(delay);
                                delay = (delay * 2).min(max);
                                continue;
                            }
                        }
                    }
                }
                if stopping {
                    return;
                }
                // Absolute deadlines, so the rate does not drift with the transfer time; after
                // a stall, start afresh rather than run a burst of late cycles.
                next += period;
                let now = Instant::now();
                if next < now {
                    next = now;
                }
                // Unparked early by a stop request; a spurious wake-up only runs a cycle early.
                std::thread::park_timeout(next - now);
            }
        })
        .map_err(|source| DeviceError::Spawn { name, source })?;
    Ok(Worker {
        name,
        stop,
        counters,
        thread: Some(thread),
    })
}

/// A worker that polls a sensor `rate_hz` times a second and queues its reads for the loop
/// (at most `queue_capacity`): checks the settings (naming the field), makes the queue, builds
/// the job on its producer with `job`, starts the thread. The reader keeps the consumer.
pub fn spawn_reader<B, O, J, T>(
    name: &'static str,
    open: O,
    rate_hz: f64,
    queue_capacity: usize,
    backoff: Backoff,
    job: impl FnOnce(rtrb::Producer<T>) -> J,
) -> Result<(rtrb::Consumer<T>, Worker), DeviceError>
where
    B: I2cBus + 'static,
    O: FnMut() -> io::Result<B> + Send + 'static,
    J: DeviceJob<B>,
{
    if !(rate_hz > 0.0 && rate_hz.is_finite()) {
        return Err(DeviceError::Config {
            field: "rate_hz",
            message: format!("must be positive and finite, got {rate_hz}"),
        });
    }
    if queue_capacity == 0 {
        return Err(DeviceError::Config {
            field: "queue_capacity",
            message: "must be at least 1".into(),
        });
    }
    let (producer, consumer) = rtrb::RingBuffer::new(queue_capacity);
    let worker = spawn_worker(name, open, 1.0 / rate_hz, backoff, job(producer))?;
    Ok((consumer, worker))
}
