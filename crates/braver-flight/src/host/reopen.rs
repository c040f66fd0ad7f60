//! A serial port that comes back: when a read or write fails (a USB adapter unplugged, a
//! connector shaken loose), the loop hands the dead port to a background thread and carries on
//! without it; the thread reopens the path every 200 ms, sends the device's start-up commands
//! again, and hands the new port back through a wait-free queue. The loop never opens, closes
//! or waits on anything itself; losses and reopens are counted for the log.

use braver_io::serial::{BytePort, PortError, SerialPort};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

/// How often the opener thread tries the path.
const RETRY: Duration = Duration::from_millis(200);

/// Losses and reopens of a port, shared with whoever logs them.
#[derive(Debug, Default)]
pub struct PortHealth {
    /// Times the port failed and was dropped.
    pub lost: AtomicU64,
    /// Times it was opened again.
    pub reopened: AtomicU64,
}

/// A serial port reopened in the background after a failure.
pub struct ReopeningPort {
    port: Option<SerialPort>,
    incoming: rtrb::Consumer<SerialPort>,
    outgoing: rtrb::Producer<SerialPort>,
    want: Arc<AtomicBool>,
    alive: Arc<AtomicBool>,
    health: Arc<PortHealth>,
}

impl std::fmt::Debug for ReopeningPort {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReopeningPort")
            .field("open", &self.port.is_some())
            .field("health", &self.health)
            .finish_non_exhaustive()
    }
}

impl ReopeningPort {
    /// Wraps `port`, opened from `path` at `baud`; after a reopen the thread writes `startup`
    /// (the device's configuration commands) to the new port.
    pub fn new(port: SerialPort, path: &str, baud: u32, startup: Vec<u8>) -> Self {
        let (mut to_loop, incoming) = rtrb::RingBuffer::<SerialPort>::new(1);
        let (outgoing, mut to_close) = rtrb::RingBuffer::<SerialPort>::new(4);
        let want = Arc::new(AtomicBool::new(false));
        let alive = Arc::new(AtomicBool::new(true));
        let (w, a, path) = (Arc::clone(&want), Arc::clone(&alive), path.to_string());
        std::thread::Builder::new()
            .name("braver-reopen".into())
            .spawn(move || {
                while a.load(Ordering::Relaxed) {
                    // Dead ports are closed here, not on the loop.
                    while let Ok(dead) = to_close.pop() {
                        drop(dead);
                    }
                    if w.load(Ordering::Acquire) && to_loop.slots() > 0 {
                        if let Ok(mut p) = SerialPort::open(&path, baud) {
                            if startup.is_empty() || p.write_all(&startup).is_ok() {
                                // One slot, checked free above: the push cannot fail.
                                let _ = to_loop.push(p);
                                w.store(false, Ordering::Release);
                            }
                        }
                    }
                    std::thread::sleep(RETRY);
                }
            })
            .ok();
        Self {
            port: Some(port),
            incoming,
            outgoing,
            want,
            alive,
            health: Arc::new(PortHealth::default()),
        }
    }

    /// The loss and reopen counters.
    pub fn health(&self) -> Arc<PortHealth> {
        Arc::clone(&self.health)
    }

    fn lose(&mut self) {
        if let Some(dead) = self.port.take() {
            // Four slots for one port that fails at most once per reopen: never full in
            // practice; if it were, the port would be closed here rather than leak.
            if let Err(rtrb::PushError::Full(dead)) = self.outgoing.push(dead) {
                drop(dead);
            }
        }
        self.want.store(true, Ordering::Release);
        self.health.lost.fetch_add(1, Ordering::Relaxed);
    }

    fn take_reopened(&mut self) {
        if self.port.is_none() {
            if let Ok(p) = self.incoming.pop() {
                self.port = Some(p);
                self.health.reopened.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

impl Drop for ReopeningPort {
    fn drop(&mut self) {
        self.alive.store(false, Ordering::Relaxed);
    }
}

impl BytePort for ReopeningPort {
    fn poll_read(&mut self, buf: &mut [u8]) -> Result<usize, PortError> {
        self.take_reopened();
        let Some(port) = self.port.as_mut() else {
            return Ok(0);
        };
        match port.poll_read(buf) {
            Ok(n) => Ok(n),
            Err(e) => {
                self.lose();
                Err(e)
            }
        }
    }

    fn write_all(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.take_reopened();
        let Some(port) = self.port.as_mut() else {
            return Ok(());
        };
        port.write_all(data).inspect_err(|_| self.lose())
    }

    fn write_nowait(&mut self, data: &[u8]) -> Result<(), PortError> {
        self.take_reopened();
        let Some(port) = self.port.as_mut() else {
            return Ok(());
        };
        port.write_nowait(data).inspect_err(|_| self.lose())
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

    #[test]
    fn a_port_that_disappears_is_reopened_and_its_startup_resent() {
        let dir = std::env::temp_dir().join(format!("braver-reopen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let link = dir.join("dev");
        let _ = std::fs::remove_file(&link);
        let (mut m1, s1, name1) = pty();
        symlink(&name1, &link).unwrap();
        let path = link.to_str().unwrap().to_string();
        let mut port = ReopeningPort::new(
            SerialPort::open(&path, 115_200).unwrap(),
            &path,
            115_200,
            b"HELLO".to_vec(),
        );
        let health = port.health();
        let mut buf = [0u8; 64];
        m1.write_all(b"abc").unwrap();
        let mut got = Vec::new();
        for _ in 0..200 {
            let n = port.poll_read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..n]);
            if got.len() == 3 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(got, b"abc");
        // The device disappears: the next reads fail once, then return nothing.
        drop(m1);
        drop(s1);
        std::fs::remove_file(&link).unwrap();
        let mut errors = 0;
        for _ in 0..20 {
            if port.poll_read(&mut buf).is_err() {
                errors += 1;
            }
        }
        assert_eq!(errors, 1);
        assert_eq!(health.lost.load(Ordering::Relaxed), 1);
        // It comes back on the same path: reopened in the background, start-up resent.
        let (mut m2, _s2, name2) = pty();
        symlink(&name2, &link).unwrap();
        let mut hello = Vec::new();
        for _ in 0..400 {
            let _ = port.poll_read(&mut buf);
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
        let mut got = Vec::new();
        for _ in 0..200 {
            let n = port.poll_read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..n]);
            if got.len() == 3 {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(got, b"xyz");
        std::fs::remove_dir_all(&dir).ok();
    }
}
