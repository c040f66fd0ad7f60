//! The outputs leave the loop the way the inputs arrive: the loop writes each cycle's pulses
//! into a triple buffer (wait-free, the newest command wins) and an I/O thread hands them to
//! the device, which may block (a serial write waiting for room, an I²C transfer, the pipe to
//! the output watchdog). The loop never waits for an actuator.

use crate::host::rt::{ThreadPolicy, apply};
use braver_io::DeviceError;
use braver_io::pwm::PwmOutput;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// The most output channels (the Maestro Mini 24's).
pub const MAX_CHANNELS: usize = 24;
/// How often the thread looks for a new command: a tenth of the loop's 10 ms period, the most
/// it adds to the command's latency.
const POLL: Duration = Duration::from_millis(1);

/// One command: the pulse of each channel, µs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulses {
    /// Channels in use.
    pub n: usize,
    /// Pulse widths, µs (the first `n`).
    pub us: [f64; MAX_CHANNELS],
}

impl Pulses {
    /// The first `n` channels of `us`.
    pub fn from_slice(us: &[f64]) -> Pulses {
        let n = us.len().min(MAX_CHANNELS);
        let mut p = Pulses {
            n,
            us: [0.0; MAX_CHANNELS],
        };
        p.us[..n].copy_from_slice(&us[..n]);
        p
    }

    /// The pulses in use.
    pub fn as_slice(&self) -> &[f64] {
        &self.us[..self.n]
    }
}

/// What happened at the outputs, shared by their thread and the loop.
#[derive(Debug, Default)]
pub struct OutputHealth {
    /// Commands the loop published.
    pub published: AtomicU64,
    /// Commands handed to the device.
    pub written: AtomicU64,
    /// Commands the device refused (counted; the next command is tried as usual).
    pub failed: AtomicU64,
    /// Whether the last write failed.
    pub failing: AtomicBool,
    /// Of the published commands, how many are written or superseded by a written one.
    pub delivered: AtomicU64,
    /// Whether the thread has ended (a panic in the device's driver).
    pub ended: AtomicBool,
}

impl OutputHealth {
    /// Waits up to `timeout` until the last command published has been written to the device;
    /// returns whether it has (for the end of the program: the safe outputs leave first).
    pub fn drain(&self, timeout: Duration) -> bool {
        let end = std::time::Instant::now() + timeout;
        let published = self.published.load(Ordering::Acquire);
        while self.delivered.load(Ordering::Acquire) < published {
            if std::time::Instant::now() >= end || self.ended.load(Ordering::Acquire) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        true
    }
}

/// The loop's end of the output thread, a [`PwmOutput`] that only publishes.
pub struct OutputThread {
    input: triple_buffer::Input<Pulses>,
    channels: usize,
    health: Arc<OutputHealth>,
    alive: Arc<AtomicBool>,
}

impl std::fmt::Debug for OutputThread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OutputThread")
            .field("channels", &self.channels)
            .field("health", &self.health)
            .finish_non_exhaustive()
    }
}

impl OutputThread {
    /// Starts the thread that writes to `device` at `policy`.
    pub fn spawn(
        mut device: Box<dyn PwmOutput + Send>,
        policy: ThreadPolicy,
    ) -> std::io::Result<OutputThread> {
        let channels = device.channels().min(MAX_CHANNELS);
        let empty = Pulses {
            n: 0,
            us: [0.0; MAX_CHANNELS],
        };
        let (input, mut output) = triple_buffer::triple_buffer(&empty);
        let health = Arc::new(OutputHealth::default());
        let alive = Arc::new(AtomicBool::new(true));
        let (h, a) = (Arc::clone(&health), Arc::clone(&alive));
        std::thread::Builder::new()
            .name("braver-output".into())
            .spawn(move || {
                struct Ended(Arc<OutputHealth>);
                impl Drop for Ended {
                    fn drop(&mut self) {
                        self.0.ended.store(true, Ordering::Release);
                    }
                }
                let _ended = Ended(Arc::clone(&h));
                if apply(policy).is_err() {
                    let _ = apply(ThreadPolicy::Normal);
                }
                loop {
                    // The loop's last command (its safe outputs) is written before the thread
                    // looks at the stop flag.
                    let published = h.published.load(Ordering::Acquire);
                    if output.update() {
                        let p = *output.output_buffer_mut();
                        let ok = device.write_pulses(p.as_slice()).is_ok();
                        h.written.fetch_add(1, Ordering::Relaxed);
                        h.failed.fetch_add(u64::from(!ok), Ordering::Relaxed);
                        h.failing.store(!ok, Ordering::Relaxed);
                        // Everything published before this read is now on its way (a newer
                        // command supersedes the ones before it).
                        h.delivered.fetch_max(published, Ordering::Release);
                    } else if !a.load(Ordering::Acquire) {
                        break;
                    } else {
                        std::thread::sleep(POLL);
                    }
                }
            })?;
        Ok(OutputThread {
            input,
            channels,
            health,
            alive,
        })
    }

    /// The output's counters.
    pub fn health(&self) -> Arc<OutputHealth> {
        Arc::clone(&self.health)
    }
}

impl Drop for OutputThread {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Release);
    }
}

impl PwmOutput for OutputThread {
    fn channels(&self) -> usize {
        self.channels
    }

    /// Publishes the command; fails only when the thread has ended or the last write failed,
    /// so the loop counts output trouble as it counts input trouble.
    fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), DeviceError> {
        let n = pulses_us.len().min(self.channels);
        let slot = self.input.input_buffer_mut();
        slot.n = n;
        slot.us[..n].copy_from_slice(&pulses_us[..n]);
        self.input.publish();
        self.health.published.fetch_add(1, Ordering::Release);
        if self.health.ended.load(Ordering::Relaxed) || self.health.failing.load(Ordering::Relaxed)
        {
            return Err(DeviceError::WorkerStopped("braver-output"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    /// A device that takes its time and records every write.
    struct Slow(Arc<Mutex<Vec<Vec<f64>>>>);

    impl PwmOutput for Slow {
        fn channels(&self) -> usize {
            4
        }
        fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), DeviceError> {
            std::thread::sleep(Duration::from_millis(20));
            self.0.lock().unwrap().push(pulses_us.to_vec());
            Ok(())
        }
    }

    #[test]
    fn the_newest_command_wins_and_the_last_one_is_written() {
        let writes = Arc::new(Mutex::new(Vec::new()));
        let mut out =
            OutputThread::spawn(Box::new(Slow(Arc::clone(&writes))), ThreadPolicy::Normal).unwrap();
        // A thousand commands against a device that takes 20 ms each: none waits, most are
        // superseded, and the last is the one that stays on the wire.
        for k in 0..1000 {
            out.write_pulses(&[1000.0 + f64::from(k), 1500.0, 1500.0, 1000.0])
                .unwrap();
        }
        let h = out.health();
        drop(out);
        while !h.ended.load(Ordering::Acquire) {
            std::thread::sleep(Duration::from_millis(5));
        }
        let w = writes.lock().unwrap();
        assert!(w.len() < 1000 && !w.is_empty(), "{} writes", w.len());
        assert_eq!(w.last().unwrap(), &vec![1999.0, 1500.0, 1500.0, 1000.0]);
        assert_eq!(h.written.load(Ordering::Relaxed), w.len() as u64);
        // Every write is a whole command, in the order given.
        assert!(w.windows(2).all(|p| p[0][0] < p[1][0]));
    }
}
