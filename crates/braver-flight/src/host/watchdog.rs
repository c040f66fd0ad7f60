//! The output watchdog: a second process that holds the output device, so that the outputs
//! go safe (motor at minimum, surfaces at trim) when the loop's process stops for any reason:
//! killed (SIGKILL, the out-of-memory killer), stopped (SIGSTOP, a debugger), hung, or crashed
//! in a way no handler of its own can catch.
//!
//! `braver fly` starts it before the loop and sends it, over a pipe, first the safe pulses and
//! then each cycle's command (written by the output thread, never by the loop itself). The
//! watchdog writes each command to the device as it comes; when none has come for its time-out
//! it writes the safe pulses, and when the pipe closes (the loop's process ended, however) it
//! writes them at once and exits. If commands come again after a time-out (a stopped process
//! continued), it follows them again and counts the trip.
//!
//! On the wire, a frame is `B` `V`, a kind byte (0 command, 1 safe pulses), the channel count,
//! then that many pulse widths in µs as little-endian f64. The watchdog reports back on its
//! standard output one line per change: `trips N failed N lost N reopened N`.
//!
//! Where the output device has a time-out of its own, set it too: the Pololu Maestro's serial
//! time-out (set with its Control Center over USB, with each channel's home position at the
//! safe pulse) makes the Maestro itself go home when the computer stops sending, which covers
//! the watchdog's own death and a power loss of the computer.

use crate::host::output_thread::{MAX_CHANNELS, Pulses};
use braver_io::DeviceError;
use braver_io::pwm::PwmOutput;
use std::io::{BufRead, Read, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

const MAGIC: [u8; 2] = *b"BV";
const KIND_COMMAND: u8 = 0;
const KIND_SAFE: u8 = 1;
/// The longest frame: 24 channels.
const MAX_FRAME: usize = 4 + 8 * MAX_CHANNELS;

/// A frame of the pipe from the loop's process to the watchdog.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// A cycle's command.
    Command(Pulses),
    /// The safe pulses, written at a time-out and at the end.
    Safe(Pulses),
}

impl Frame {
    /// The frame's bytes in `buf`; returns their count.
    pub fn encode(&self, buf: &mut [u8; MAX_FRAME]) -> usize {
        let (kind, p) = match self {
            Frame::Command(p) => (KIND_COMMAND, p),
            Frame::Safe(p) => (KIND_SAFE, p),
        };
        buf[..2].copy_from_slice(&MAGIC);
        buf[2] = kind;
        buf[3] = p.n as u8;
        for (k, us) in p.as_slice().iter().enumerate() {
            buf[4 + 8 * k..12 + 8 * k].copy_from_slice(&us.to_le_bytes());
        }
        4 + 8 * p.n
    }

    /// Reads the next frame from `r`, skipping bytes until a good header; `None` at the end of
    /// the stream.
    pub fn read(r: &mut impl Read) -> std::io::Result<Option<Frame>> {
        // A 4-byte window slides one byte at a time until it holds a plausible header, so that
        // a false start never swallows the beginning of the frame after it.
        let mut head = [0u8; 4];
        let mut filled = 0;
        let mut b = [0u8; 1];
        loop {
            if r.read(&mut b)? == 0 {
                return Ok(None);
            }
            if filled < 4 {
                head[filled] = b[0];
                filled += 1;
            } else {
                head.copy_within(1.., 0);
                head[3] = b[0];
            }
            if filled == 4
                && head[..2] == MAGIC
                && head[2] <= KIND_SAFE
                && usize::from(head[3]) <= MAX_CHANNELS
            {
                break;
            }
        }
        let (kind, n) = (head[2], usize::from(head[3]));
        let mut body = [0u8; 8 * MAX_CHANNELS];
        if r.read_exact(&mut body[..8 * n]).is_err() {
            return Ok(None);
        }
        let mut p = Pulses {
            n,
            us: [0.0; MAX_CHANNELS],
        };
        for k in 0..n {
            let mut x = [0u8; 8];
            x.copy_from_slice(&body[8 * k..8 * k + 8]);
            p.us[k] = f64::from_le_bytes(x);
        }
        Ok(Some(if kind == KIND_SAFE {
            Frame::Safe(p)
        } else {
            Frame::Command(p)
        }))
    }
}

/// What the watchdog did, as it reports it.
#[derive(Debug, Default)]
pub struct WatchdogHealth {
    /// Times it wrote the safe outputs because no command came in time.
    pub trips: AtomicU64,
    /// Device writes that failed.
    pub failed: AtomicU64,
    /// Times the device's port was lost.
    pub lost: AtomicU64,
    /// Times it was opened again.
    pub reopened: AtomicU64,
    /// Whether the watchdog still runs.
    pub running: AtomicBool,
}

impl WatchdogHealth {
    fn store_line(&self, line: &str) {
        let mut words = line.split_whitespace();
        while let (Some(key), Some(value)) = (words.next(), words.next()) {
            let Ok(v) = value.parse::<u64>() else {
                continue;
            };
            match key {
                "trips" => self.trips.store(v, Ordering::Relaxed),
                "failed" => self.failed.store(v, Ordering::Relaxed),
                "lost" => self.lost.store(v, Ordering::Relaxed),
                "reopened" => self.reopened.store(v, Ordering::Relaxed),
                _ => {}
            }
        }
    }
}

/// The loop's process's end of the watchdog: the device the output thread writes to.
pub struct WatchdogLink {
    child: std::process::Child,
    stdin: Option<std::process::ChildStdin>,
    channels: usize,
    health: Arc<WatchdogHealth>,
    buf: [u8; MAX_FRAME],
}

impl std::fmt::Debug for WatchdogLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WatchdogLink")
            .field("pid", &self.child.id())
            .field("health", &self.health)
            .finish_non_exhaustive()
    }
}

impl WatchdogLink {
    /// Starts the watchdog process `command` (which must run [`serve`]) for an output of
    /// `channels` channels, and sends it the `safe` pulses.
    pub fn spawn(
        mut command: std::process::Command,
        channels: usize,
        safe: &[f64],
    ) -> std::io::Result<WatchdogLink> {
        use std::process::Stdio;
        let mut child = command
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            let _ = child.kill();
            return Err(std::io::Error::other("the watchdog's pipes were not made"));
        };
        let health = Arc::new(WatchdogHealth::default());
        health.running.store(true, Ordering::Relaxed);
        let h = Arc::clone(&health);
        std::thread::Builder::new()
            .name("braver-wd-status".into())
            .spawn(move || {
                let mut lines = std::io::BufReader::new(stdout);
                let mut line = String::new();
                while lines.read_line(&mut line).is_ok_and(|n| n > 0) {
                    h.store_line(&line);
                    line.clear();
                }
                h.running.store(false, Ordering::Relaxed);
            })?;
        let mut link = WatchdogLink {
            child,
            stdin: Some(stdin),
            channels: channels.min(MAX_CHANNELS),
            health,
            buf: [0; MAX_FRAME],
        };
        link.send(Frame::Safe(Pulses::from_slice(safe)))
            .map_err(std::io::Error::other)?;
        Ok(link)
    }

    /// The watchdog's counters.
    pub fn health(&self) -> Arc<WatchdogHealth> {
        Arc::clone(&self.health)
    }

    fn send(&mut self, frame: Frame) -> Result<(), DeviceError> {
        let n = frame.encode(&mut self.buf);
        match self.stdin.as_mut() {
            Some(pipe) => pipe
                .write_all(&self.buf[..n])
                .map_err(|e| DeviceError::Port(e.into())),
            None => Err(DeviceError::WorkerStopped("watchdog")),
        }
    }
}

impl Drop for WatchdogLink {
    fn drop(&mut self) {
        // Closing the pipe tells the watchdog to write the safe outputs and exit.
        drop(self.stdin.take());
        let _ = self.child.wait();
    }
}

impl PwmOutput for WatchdogLink {
    fn channels(&self) -> usize {
        self.channels
    }

    fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), DeviceError> {
        self.send(Frame::Command(Pulses::from_slice(pulses_us)))
    }
}

/// What a watchdog run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WatchdogReport {
    /// Commands written to the device.
    pub commands: u64,
    /// Times the safe outputs were written for want of a command.
    pub trips: u64,
    /// Device writes that failed.
    pub failed: u64,
}

/// Serves `device` from the frames on `input` until it closes: each command is written; after
/// `timeout` without one, and at the end, the safe pulses. One status line goes to `status`
/// whenever a count changes. `port` gives the device port's loss and reopen counts, if any.
pub fn supervise(
    device: &mut dyn PwmOutput,
    input: impl Read + Send + 'static,
    mut status: impl Write,
    timeout: Duration,
    port: Option<Arc<crate::host::port_thread::PortHealth>>,
) -> WatchdogReport {
    let (tx, rx) = std::sync::mpsc::sync_channel::<Frame>(64);
    // The reader blocks in the pipe; the timing lives here, on recv_timeout.
    let _reader = std::thread::Builder::new()
        .name("braver-wd-pipe".into())
        .spawn(move || {
            let mut input = std::io::BufReader::new(input);
            while let Ok(Some(f)) = Frame::read(&mut input) {
                if tx.send(f).is_err() {
                    break;
                }
            }
        });
    let mut safe: Option<Pulses> = None;
    let mut report = WatchdogReport::default();
    let mut tripped = false;
    let mut last_counts = None;
    let write = |device: &mut dyn PwmOutput, p: &Pulses, report: &mut WatchdogReport| {
        if device.write_pulses(p.as_slice()).is_err() {
            report.failed += 1;
        }
    };
    loop {
        match rx.recv_timeout(timeout) {
            Ok(Frame::Safe(p)) => safe = Some(p),
            Ok(Frame::Command(p)) => {
                write(device, &p, &mut report);
                report.commands += 1;
                tripped = false;
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if let Some(p) = safe {
                    write(device, &p, &mut report);
                    if !tripped && report.commands > 0 {
                        report.trips += 1;
                    }
                    tripped = true;
                }
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                if let Some(p) = safe {
                    write(device, &p, &mut report);
                }
                break;
            }
        }
        let (lost, reopened) = port.as_ref().map_or((0, 0), |h| {
            (
                h.lost.load(Ordering::Relaxed),
                h.reopened.load(Ordering::Relaxed),
            )
        });
        let counts = (report.trips, report.failed, lost, reopened);
        if last_counts != Some(counts) {
            let _ = writeln!(
                status,
                "trips {} failed {} lost {lost} reopened {reopened}",
                report.trips, report.failed
            );
            let _ = status.flush();
            last_counts = Some(counts);
        }
    }
    report
}

/// The watchdog process's whole job, for `config`'s output device (nothing is written with
/// `dry_run`): frames from standard input, status lines to standard output, until the loop's
/// process closes the pipe. SIGINT and SIGTERM are ignored: a Ctrl-C reaches the whole process
/// group, and the loop's process must be the one to end the flight (it sends the safe outputs,
/// then closes the pipe).
pub fn serve(
    config: &crate::host::config::FlyConfig,
    dry_run: bool,
) -> Result<WatchdogReport, String> {
    for sig in [
        nix::sys::signal::Signal::SIGINT,
        nix::sys::signal::Signal::SIGTERM,
    ] {
        // SAFETY: SIG_IGN installs no handler code, so no async-signal-safety question arises.
        unsafe { nix::sys::signal::signal(sig, nix::sys::signal::SigHandler::SigIgn) }
            .map_err(|e| format!("ignoring {sig}: {e}"))?;
    }
    let timeout_s = config.actuators.watchdog_timeout_s;
    if !(timeout_s.is_finite() && timeout_s > 0.0 && timeout_s <= 10.0) {
        return Err(format!(
            "actuators.watchdog_timeout_s must be within (0, 10] s for the watchdog, got {timeout_s}"
        ));
    }
    let (mut device, port) =
        crate::host::device_open::open_output(config, dry_run).map_err(|e| e.to_string())?;
    if crate::host::rt::apply(config.rt.io_policy()).is_err() {
        let _ = crate::host::rt::apply(crate::host::rt::ThreadPolicy::Normal);
    }
    let timeout = Duration::from_secs_f64(timeout_s);
    let report = supervise(
        device.as_mut(),
        std::io::stdin(),
        std::io::stdout(),
        timeout,
        port.clone(),
    );
    // The safe outputs, written last, leave before the process does.
    if let Some(p) = port {
        p.drain(Duration::from_millis(500));
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    struct Recorder(Arc<Mutex<Vec<Vec<f64>>>>);

    impl PwmOutput for Recorder {
        fn channels(&self) -> usize {
            4
        }
        fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), DeviceError> {
            self.0.lock().unwrap().push(pulses_us.to_vec());
            Ok(())
        }
    }

    fn frame(f: Frame) -> Vec<u8> {
        let mut buf = [0u8; MAX_FRAME];
        let n = f.encode(&mut buf);
        buf[..n].to_vec()
    }

    #[test]
    fn frames_round_trip_and_garbage_before_a_frame_is_skipped() {
        let cmd = Frame::Command(Pulses::from_slice(&[1500.0, 1250.5, 1000.0]));
        let safe = Frame::Safe(Pulses::from_slice(&[1500.0; 24]));
        let mut bytes = b"xxBVB".to_vec();
        bytes.extend(frame(cmd));
        bytes.extend(b"B\xFF\x09");
        bytes.extend(frame(safe));
        let mut r = &bytes[..];
        assert_eq!(Frame::read(&mut r).unwrap(), Some(cmd));
        assert_eq!(Frame::read(&mut r).unwrap(), Some(safe));
        assert_eq!(Frame::read(&mut r).unwrap(), None);
    }

    #[test]
    fn commands_pass_a_silence_trips_to_safe_and_the_end_writes_safe() {
        let writes = Arc::new(Mutex::new(Vec::new()));
        let mut device = Recorder(Arc::clone(&writes));
        let (r, mut w) = std::os::unix::net::UnixStream::pair().unwrap();
        let safe = [1500.0, 1500.0, 1500.0, 1000.0];
        let feeder = std::thread::spawn(move || {
            w.write_all(&frame(Frame::Safe(Pulses::from_slice(&safe))))
                .unwrap();
            for k in 0..5 {
                let c = [1400.0 + f64::from(k), 1500.0, 1500.0, 1420.0];
                w.write_all(&frame(Frame::Command(Pulses::from_slice(&c))))
                    .unwrap();
            }
            // Silence, as from a stopped process: the watchdog trips once, however long it is.
            std::thread::sleep(Duration::from_millis(300));
            w.write_all(&frame(Frame::Command(Pulses::from_slice(&[
                1450.0, 1500.0, 1500.0, 1300.0,
            ]))))
            .unwrap();
            // The writer's end closes (the process died).
        });
        let mut status = Vec::new();
        let report = supervise(&mut device, r, &mut status, Duration::from_millis(50), None);
        feeder.join().unwrap();
        assert_eq!(report.commands, 6);
        assert_eq!(report.trips, 1);
        assert_eq!(report.failed, 0);
        let w: Vec<Vec<f64>> = writes.lock().unwrap().clone();
        assert_eq!(
            w[..5].iter().map(|p| p[0]).collect::<Vec<_>>(),
            [1400.0, 1401.0, 1402.0, 1403.0, 1404.0]
        );
        // Then safe (at least once during the 300 ms), the resumed command, and safe at the end.
        let resumed = w.iter().position(|p| p[0] == 1450.0).unwrap();
        assert!(resumed > 5);
        assert!(w[5..resumed].iter().all(|p| p[..] == safe[..]));
        assert_eq!(w.last().unwrap()[..], safe[..]);
        let status = String::from_utf8(status).unwrap();
        assert!(
            status
                .lines()
                .any(|l| l == "trips 1 failed 0 lost 0 reopened 0"),
            "{status}"
        );
    }
}
