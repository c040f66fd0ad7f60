//! A port whose reader is stuck in the kernel stalls only its own I/O thread: the loop keeps
//! its time, and only that source goes stale. The GPS is served by a port thread whose device
//! read blocks for 1.5 s (as a tty read waiting on a starved kernel worker does); the AHRS and
//! the Pitot bring their bytes every cycle.

use braver_flight::core::health::EventKind;
use braver_flight::core::measurement::Source;
use braver_flight::host::onboard::{Devices, run};
use braver_flight::host::port_thread::{BlockingPort, PortThread, Reopen};
use braver_flight::host::rt::ThreadPolicy;
use braver_io::serial::PortError;
use braver_sim::world::scripted::{
    CountingOutput, Script, ScriptedPitot, ScriptedPort, level_flight_scripts, onboard_on,
};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// The GPS's bytes at the pace of the loop's clock, except between `from` and `to` after the
/// start, when a read blocks until `to` (the bytes of that time are lost, as a receiver's are
/// when nobody reads its UART).
struct Stalling {
    script: Arc<Script>,
    start: Instant,
    next: usize,
    from: Duration,
    to: Duration,
}

impl BlockingPort for Stalling {
    fn read_wait(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, PortError> {
        let now = self.start.elapsed();
        if now >= self.from && now < self.to {
            std::thread::sleep(self.to - now);
            self.next = (self.to.as_millis() / 10) as usize;
            return Ok(0);
        }
        std::thread::sleep(timeout.min(Duration::from_millis(10)));
        let due = (self.start.elapsed().as_millis() / 10) as usize;
        let mut n = 0;
        while self.next <= due && self.next < self.script.len() {
            let bytes = self.script.cycle(self.next);
            if n + bytes.len() > buf.len() {
                break;
            }
            buf[n..n + bytes.len()].copy_from_slice(bytes);
            n += bytes.len();
            self.next += 1;
        }
        Ok(n)
    }

    fn write_wait(&mut self, _data: &[u8]) -> Result<bool, PortError> {
        Ok(true)
    }
}

#[test]
fn a_stalled_gps_reader_leaves_the_loop_on_time_and_only_the_gps_stale() {
    const SECONDS: u64 = 5;
    let cycles = (SECONDS * 100) as usize + 100;
    let (gps, ahrs, pitot) = level_flight_scripts(cycles);
    let reopen: Reopen = Box::new(|| Err(PortError::Io(std::io::ErrorKind::NotFound.into())));
    let stalling = Stalling {
        script: gps,
        start: Instant::now(),
        next: 0,
        from: Duration::from_millis(1500),
        to: Duration::from_millis(3000),
    };
    let gps_port = PortThread::spawn(
        "t-gps",
        Box::new(stalling),
        reopen,
        Vec::new(),
        ThreadPolicy::Normal,
    )
    .unwrap();
    let devices = Devices {
        gps: Box::new(gps_port),
        ahrs: Box::new(ScriptedPort::new(ahrs)),
        pitot: Box::new(ScriptedPitot::new(pitot)),
        output: Box::new(CountingOutput {
            writes: Default::default(),
        }),
        port_health: [None, None, None, None, None],
        output_health: None,
        watchdog: None,
        rc: None,
        baro: None,
    };
    let mut onboard = onboard_on(devices, None, None);
    let stop = AtomicBool::new(false);
    let report = run(
        &mut onboard,
        10_000_000,
        &stop,
        Some(SECONDS * 1_000_000_000),
    );
    let events: Vec<_> = onboard
        .events()
        .filter(|e| e.kind != EventKind::MissedPeriods)
        .map(|e| (e.kind, e.source, e.t_ns as f64 / 1e9))
        .collect();
    // Healthy at the 1 s release time; then only the GPS is lost, 1 s (its time-out) after its
    // last fix before the stall (1.4 s, the 5 Hz fix before 1.5 s): at 2.41 s of loop time,
    // while its reader is still blocked, which only a loop that kept running can see. It is
    // healthy again 1 s after its fixes return at 3.0 s.
    let mut kinds: Vec<_> = events.iter().map(|e| (e.0, e.1)).collect();
    // The three become healthy in the same cycle or a cycle apart: in any order.
    let first = 3.min(kinds.len());
    kinds[..first].sort_by_key(|k| k.1.map(Source::index));
    assert_eq!(
        kinds,
        [
            (EventKind::SourceHealthy, Some(Source::Gps)),
            (EventKind::SourceHealthy, Some(Source::Ahrs)),
            (EventKind::SourceHealthy, Some(Source::Pitot)),
            (EventKind::SourceLost, Some(Source::Gps)),
            (EventKind::SourceHealthy, Some(Source::Gps)),
        ],
        "{events:?}"
    );
    let lost_s = events[3].2;
    // (The fixes are stamped with the cycle they reach, up to two cycles after they were due.)
    assert!((lost_s - 2.42).abs() <= 0.03, "GPS lost at {lost_s} s");
    let back_s = events[4].2;
    assert!(
        (back_s - 4.02).abs() <= 0.03,
        "GPS healthy again at {back_s} s"
    );
    // Every period of the 5 s is accounted for: a cycle ran or the skip was counted.
    assert_eq!(report.cycles + report.missed_periods, SECONDS * 100);
}
