//! A serial port served by its own I/O thread, as ArduPilot's Linux HAL serves its UARTs: the
//! thread blocks in `read` and `write`, and the control loop only pushes and pops bytes on two
//! wait-free queues ([`rtrb`]). The loop therefore makes no system call for its devices: a tty
//! layer that makes a reader wait (a kernel worker starved by a compile, a USB adapter
//! resetting) stalls only this thread, and the source it feeds goes stale while the loop keeps
//! its time.
//!
//! The thread also brings the port back: when a read or write fails (an adapter unplugged, a
//! connector shaken loose) it closes the port, reopens the path every 200 ms, sends the
//! device's start-up commands again, and goes on. Losses, reopens and bytes dropped because a
//! queue was full are counted in [`PortHealth`], which the loop turns into events.

use crate::host::rt::{ThreadPolicy, apply};
use braver_io::serial::{BytePort, PortError, SerialPort};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// How often the thread tries the path of a lost port.
const RETRY: Duration = Duration::from_millis(200);
/// How long one blocking read waits before the thread looks at its queue of bytes to send and
/// its stop flag.
const READ_WAIT: Duration = Duration::from_millis(10);
/// Received bytes the loop has not taken yet: 64 KiB is 5.7 s at 115 200 baud, so a stall of
/// the loop (which a hard real-time loop should never have) loses nothing.
const RX_QUEUE: usize = 64 * 1024;
/// Bytes queued for sending: a second of Maestro commands at 100 Hz.
const TX_QUEUE: usize = 8 * 1024;

/// What happened at a port, shared by its thread and whoever reports it.
#[derive(Debug, Default)]
pub struct PortHealth {
    /// Times the port failed and was closed.
    pub lost: AtomicU64,
    /// Times it was opened again.
    pub reopened: AtomicU64,
    /// Bytes received that did not fit in the loop's queue (dropped).
    pub rx_dropped: AtomicU64,
    /// Bytes to send that did not fit in the thread's queue (dropped).
    pub tx_dropped: AtomicU64,
    /// Writes that timed out on a full transmit buffer (the far end not reading) without the
    /// port failing.
    pub write_timeouts: AtomicU64,
    /// Bytes queued for sending so far.
    pub tx_queued: AtomicU64,
    /// Bytes the thread has handed to the port (or dropped with a lost port) so far.
    pub tx_done: AtomicU64,
    /// Whether the port is open now.
    pub open: AtomicBool,
    /// Whether the thread has ended (a panic in it, or the port dropped).
    pub ended: AtomicBool,
}

/// The device end of a port thread: a port that may block.
pub trait BlockingPort: Send {
    /// Waits up to `timeout` for bytes and copies what arrived into `buf` (0: none in time).
    fn read_wait(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, PortError>;
    /// Writes all of `data`, waiting for room; a time-out is `Ok(false)`.
    fn write_wait(&mut self, data: &[u8]) -> Result<bool, PortError>;
}

impl BlockingPort for SerialPort {
    fn read_wait(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, PortError> {
        SerialPort::read_wait(self, buf, timeout)
    }

    fn write_wait(&mut self, data: &[u8]) -> Result<bool, PortError> {
        match BytePort::write_all(self, data) {
            Ok(()) => Ok(true),
            Err(PortError::Io(e)) if e.kind() == std::io::ErrorKind::TimedOut => Ok(false),
            Err(e) => Err(e),
        }
    }
}

/// Opens a port again after a loss (the path, the baud rate), or says why not.
pub type Reopen = Box<dyn FnMut() -> Result<Box<dyn BlockingPort>, PortError> + Send>;

/// The loop's end of a port thread: a [`BytePort`] whose calls only touch the queues.
pub struct PortThread {
    rx: rtrb::Consumer<u8>,
    tx: rtrb::Producer<u8>,
    health: Arc<PortHealth>,
    alive: Arc<AtomicBool>,
}

impl std::fmt::Debug for PortThread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PortThread")
            .field("health", &self.health)
            .finish_non_exhaustive()
    }
}

impl PortThread {
    /// Starts thread `name` serving `port` at `policy`. After a loss `reopen` opens it again and
    /// the thread writes `startup` (the device's configuration) to the new port.
    pub fn spawn(
        name: &str,
        port: Box<dyn BlockingPort>,
        reopen: Reopen,
        startup: Vec<u8>,
        policy: ThreadPolicy,
    ) -> std::io::Result<PortThread> {
        let (rx_in, rx) = rtrb::RingBuffer::<u8>::new(RX_QUEUE);
        let (tx, tx_out) = rtrb::RingBuffer::<u8>::new(TX_QUEUE);
        let health = Arc::new(PortHealth::default());
        health.open.store(true, Ordering::Relaxed);
        let alive = Arc::new(AtomicBool::new(true));
        let mut worker = Worker {
            port: Some(port),
            reopen,
            startup,
            rx: rx_in,
            tx: tx_out,
            health: Arc::clone(&health),
            alive: Arc::clone(&alive),
        };
        let ended = Arc::clone(&health);
        std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                // Marks the end however the thread ends, a panic included.
                struct Ended(Arc<PortHealth>);
                impl Drop for Ended {
                    fn drop(&mut self) {
                        self.0.ended.store(true, Ordering::Release);
                    }
                }
                let _ended = Ended(ended);
                if let (Err(_), ThreadPolicy::Fifo(_)) = (apply(policy), policy) {
                    // Without the privilege for SCHED_FIFO the thread runs at normal priority;
                    // the loop does not depend on it being timely, only the data's age does.
                    let _ = apply(ThreadPolicy::Normal);
                }
                worker.run();
            })?;
        Ok(PortThread {
            rx,
            tx,
            health,
            alive,
        })
    }

    /// A serial port opened from `path` at `baud`, served by thread `name`.
    pub fn serial(
        name: &str,
        port: SerialPort,
        path: &str,
        baud: u32,
        startup: Vec<u8>,
        policy: ThreadPolicy,
    ) -> std::io::Result<PortThread> {
        let path = path.to_string();
        let reopen: Reopen = Box::new(move || {
            SerialPort::open(&path, baud).map(|p| Box::new(p) as Box<dyn BlockingPort>)
        });
        Self::spawn(name, Box::new(port), reopen, startup, policy)
    }

    /// The port's counters.
    pub fn health(&self) -> Arc<PortHealth> {
        Arc::clone(&self.health)
    }
}

impl PortHealth {
    /// Waits up to `timeout` until every byte queued so far has gone to the port (or was
    /// dropped with a lost one); returns whether it has. For the end of a program, whose last
    /// bytes (the safe outputs) must leave before it exits.
    pub fn drain(&self, timeout: Duration) -> bool {
        let end = std::time::Instant::now() + timeout;
        let queued = self.tx_queued.load(Ordering::Acquire);
        while self.tx_done.load(Ordering::Acquire) < queued {
            if std::time::Instant::now() >= end || self.ended.load(Ordering::Acquire) {
                return false;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        true
    }
}

impl Drop for PortThread {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Relaxed);
    }
}

impl BytePort for PortThread {
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError> {
        let n = self.rx.slots().min(buf.len());
        if n == 0 {
            return Ok(0);
        }
        let chunk = self
            .rx
            .read_chunk(n)
            .map_err(|_| PortError::Io(std::io::ErrorKind::WouldBlock.into()))?;
        let (a, b) = chunk.as_slices();
        buf[..a.len()].copy_from_slice(a);
        buf[a.len()..a.len() + b.len()].copy_from_slice(b);
        chunk.commit_all();
        Ok(n)
    }

    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.write_nowait(data)
    }

    /// Queues `data` whole for the thread to send, or drops it whole (counted) when the queue
    /// has no room: half a command on the wire would be worse than none. While the port is
    /// lost (closed, being reopened) a write is an error, so that the writer knows its bytes go
    /// nowhere.
    fn write_nowait(&mut self, data: &[u8]) -> Result<(), PortError> {
        if !self.health.open.load(Ordering::Relaxed) {
            return Err(PortError::Io(std::io::ErrorKind::NotConnected.into()));
        }
        if self.tx.slots() < data.len() {
            self.health
                .tx_dropped
                .fetch_add(data.len() as u64, Ordering::Relaxed);
            return Ok(());
        }
        if let Ok(mut chunk) = self.tx.write_chunk_uninit(data.len()) {
            let (a, b) = chunk.as_mut_slices();
            let (da, db) = data.split_at(a.len());
            for (slot, &byte) in a.iter_mut().zip(da) {
                slot.write(byte);
            }
            for (slot, &byte) in b.iter_mut().zip(db) {
                slot.write(byte);
            }
            // SAFETY: every one of the chunk's `data.len()` slots was written just above (the two
            // slices together are the chunk, and `data` is split at the first's length).
            unsafe { chunk.commit_all() };
            self.health
                .tx_queued
                .fetch_add(data.len() as u64, Ordering::Release);
        }
        Ok(())
    }
}

/// The thread's side.
struct Worker {
    port: Option<Box<dyn BlockingPort>>,
    reopen: Reopen,
    startup: Vec<u8>,
    rx: rtrb::Producer<u8>,
    tx: rtrb::Consumer<u8>,
    health: Arc<PortHealth>,
    alive: Arc<AtomicBool>,
}

impl Worker {
    fn run(&mut self) {
        let mut buf = [0u8; 4096];
        let mut out = [0u8; 4096];
        while self.alive.load(Ordering::Relaxed) {
            let Some(port) = self.port.as_mut() else {
                std::thread::sleep(RETRY);
                self.try_reopen();
                continue;
            };
            // Sends what the loop queued, in pieces as large as the buffer.
            let mut failed = false;
            loop {
                let n = self.tx.slots().min(out.len());
                if n == 0 {
                    break;
                }
                let Ok(chunk) = self.tx.read_chunk(n) else {
                    break;
                };
                let (a, b) = chunk.as_slices();
                out[..a.len()].copy_from_slice(a);
                out[a.len()..n].copy_from_slice(b);
                chunk.commit_all();
                let result = port.write_wait(&out[..n]);
                self.health.tx_done.fetch_add(n as u64, Ordering::Release);
                match result {
                    Ok(true) => {}
                    Ok(false) => {
                        self.health.write_timeouts.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(_) => {
                        failed = true;
                        break;
                    }
                }
            }
            if !failed {
                match port.read_wait(&mut buf, READ_WAIT) {
                    Ok(n) => self.deliver(&buf[..n]),
                    Err(_) => failed = true,
                }
            }
            if failed {
                self.port = None;
                self.health.open.store(false, Ordering::Relaxed);
                self.health.lost.fetch_add(1, Ordering::Relaxed);
                // What the loop queued for the dead port is stale by the time it returns.
                let stale = self.tx.slots();
                if let Ok(c) = self.tx.read_chunk(stale) {
                    c.commit_all();
                    self.health
                        .tx_done
                        .fetch_add(stale as u64, Ordering::Release);
                }
            }
        }
    }

    fn deliver(&mut self, bytes: &[u8]) {
        let room = self.rx.slots().min(bytes.len());
        if room < bytes.len() {
            self.health
                .rx_dropped
                .fetch_add((bytes.len() - room) as u64, Ordering::Relaxed);
        }
        if room == 0 {
            return;
        }
        if let Ok(mut chunk) = self.rx.write_chunk_uninit(room) {
            let (a, b) = chunk.as_mut_slices();
            let (da, db) = bytes[..room].split_at(a.len());
            for (slot, &byte) in a.iter_mut().zip(da) {
                slot.write(byte);
            }
            for (slot, &byte) in b.iter_mut().zip(db) {
                slot.write(byte);
            }
            // SAFETY: all `room` slots of the chunk were written above (its two slices are
            // filled from `bytes[..room]` split at the first slice's length).
            unsafe { chunk.commit_all() };
        }
    }

    fn try_reopen(&mut self) {
        let Ok(mut port) = (self.reopen)() else {
            return;
        };
        if !self.startup.is_empty() && !matches!(port.write_wait(&self.startup), Ok(true)) {
            return;
        }
        self.port = Some(port);
        self.health.open.store(true, Ordering::Relaxed);
        self.health.reopened.fetch_add(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    fn pty() -> (SerialPort, serialport::TTYPort, String) {
        let (master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal");
        let name = serialport::SerialPort::name(&slave).expect("its name");
        (SerialPort::from_port(Box::new(master)), slave, name)
    }

    fn read_until(port: &mut PortThread, n: usize) -> Vec<u8> {
        let mut buf = [0u8; 64];
        let mut got = Vec::new();
        for _ in 0..400 {
            let k = port.poll_read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..k]);
            if got.len() >= n {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        got
    }

    #[test]
    fn a_port_that_disappears_is_reopened_and_its_startup_resent() {
        let dir = std::env::temp_dir().join(format!("braver-port-thread-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let link = dir.join("dev");
        let _ = std::fs::remove_file(&link);
        let (mut m1, s1, name1) = pty();
        symlink(&name1, &link).unwrap();
        let path = link.to_str().unwrap().to_string();
        let mut port = PortThread::serial(
            "test-port",
            SerialPort::open(&path, 115_200).unwrap(),
            &path,
            115_200,
            b"HELLO".to_vec(),
            ThreadPolicy::Normal,
        )
        .unwrap();
        let health = port.health();
        m1.write_all(b"abc").unwrap();
        assert_eq!(read_until(&mut port, 3), b"abc");
        // Bytes the loop queues reach the device.
        port.write_nowait(b"cmd").unwrap();
        let mut buf = [0u8; 16];
        let mut sent = Vec::new();
        for _ in 0..400 {
            if let Ok(n) = m1.poll_read(&mut buf) {
                sent.extend_from_slice(&buf[..n]);
            }
            if sent.len() >= 3 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(sent, b"cmd");
        // The device disappears: the loop's reads go on returning nothing, the loss is counted.
        drop(m1);
        drop(s1);
        std::fs::remove_file(&link).unwrap();
        for _ in 0..400 {
            assert_eq!(port.poll_read(&mut buf).unwrap(), 0);
            if health.lost.load(Ordering::Relaxed) == 1 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(health.lost.load(Ordering::Relaxed), 1);
        assert!(!health.open.load(Ordering::Relaxed));
        // Writes to the lost port fail instead of vanishing.
        assert!(port.write_nowait(b"lost").is_err());
        // It comes back on the same path: reopened by the thread, start-up resent.
        let (mut m2, _s2, name2) = pty();
        symlink(&name2, &link).unwrap();
        let mut hello = Vec::new();
        for _ in 0..400 {
            if let Ok(n) = m2.poll_read(&mut buf) {
                hello.extend_from_slice(&buf[..n]);
            }
            if health.reopened.load(Ordering::Relaxed) == 1 && hello.len() >= 5 {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(health.reopened.load(Ordering::Relaxed), 1);
        assert_eq!(hello, b"HELLO");
        m2.write_all(b"xyz").unwrap();
        assert_eq!(read_until(&mut port, 3), b"xyz");
        std::fs::remove_dir_all(&dir).ok();
    }

    /// A device whose reads block until the test lets them go.
    struct Stuck(std::sync::mpsc::Receiver<Vec<u8>>, Arc<AtomicBool>);

    impl BlockingPort for Stuck {
        fn read_wait(&mut self, buf: &mut [u8], _timeout: Duration) -> Result<usize, PortError> {
            self.1.store(true, Ordering::Release);
            // Blocks, as a tty read waiting on a starved kernel worker does.
            let bytes = self.0.recv().unwrap_or_default();
            buf[..bytes.len()].copy_from_slice(&bytes);
            Ok(bytes.len())
        }
        fn write_wait(&mut self, _data: &[u8]) -> Result<bool, PortError> {
            Ok(true)
        }
    }

    #[test]
    fn a_blocked_device_never_blocks_the_loops_end() {
        let (release, rx) = std::sync::mpsc::channel();
        let blocked = Arc::new(AtomicBool::new(false));
        let reopen: Reopen = Box::new(|| Err(PortError::Io(std::io::ErrorKind::NotFound.into())));
        let mut port = PortThread::spawn(
            "test-stuck",
            Box::new(Stuck(rx, Arc::clone(&blocked))),
            reopen,
            Vec::new(),
            ThreadPolicy::Normal,
        )
        .unwrap();
        while !blocked.load(Ordering::Acquire) {
            std::thread::yield_now();
        }
        // The thread sits in its read: every poll and write of the loop returns at once.
        let mut buf = [0u8; 8];
        for _ in 0..10_000 {
            assert_eq!(port.poll_read(&mut buf).unwrap(), 0);
            port.write_nowait(b"x").unwrap();
        }
        // 10 000 one-byte writes against an 8 KiB queue: the excess is counted, not waited on.
        let h = port.health();
        assert_eq!(
            h.tx_dropped.load(Ordering::Relaxed),
            10_000 - TX_QUEUE as u64
        );
        release.send(b"late".to_vec()).unwrap();
        let got = read_until(&mut port, 4);
        assert_eq!(got, b"late");
        drop(release);
    }
}
