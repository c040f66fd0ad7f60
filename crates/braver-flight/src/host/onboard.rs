//! The onboard loop of `braver fly`: one [`Onboard::step`] per control period takes what every
//! port's I/O thread has queued, runs the one control cycle ([`FlightCore::cycle`]), turns the
//! commands into servo and ESC pulses and publishes them to the output thread, and enqueues the
//! log records. A step makes no system call but the clock's, and nothing in it allocates,
//! locks or formats (counting-allocator tests over 10 000 steps, on in-memory ports and on the
//! real port path over pseudo-terminals); [`run`] calls it at absolute deadlines, counts the
//! periods it had to skip, and keeps the timing histograms.
//!
//! On SIGINT/SIGTERM, or a panic of the control thread, the outputs go to the safe values
//! (motor at minimum, surfaces at trim), the log is flushed, and the run ends with its report.
//! A helper thread that ends (its panic, a device gone) is an event, and the flight goes on.

use crate::core::cycle::{CycleInput, FlightCore};
use crate::core::event::{Event, EventKind};
use crate::core::log::FlightLog;
use crate::core::measurement::Source;
use crate::host::config::{Channel, FlyConfig, Function};
pub use crate::host::devices::Devices;
use crate::host::rt::{Periodic, monotonic_ns};
use crate::host::timing::{LoopTimingReport, Summary};
use braver_dynamics::Controls;
use braver_io::baro::BaroRead;
use braver_io::pwm::PwmOutput;
use std::sync::atomic::{AtomicBool, Ordering};

/// Bytes taken from a serial port per cycle: 115 200 baud brings 115 bytes per 10 ms; 1 kB is
/// room for a whole second's burst at the GPS's 5 Hz.
const RX_BYTES: usize = 1024;
/// Pitot reads taken per cycle.
const PITOT_READS: usize = 8;
/// Barometer reads taken per cycle.
const BARO_READS: usize = 4;
/// Events kept for the exit report.
const EVENTS_KEPT: usize = 256;

/// The last counts of the helpers' health seen by the loop, to turn changes into events.
#[derive(Debug, Clone, Copy, Default)]
struct Seen {
    ports: [(u64, u64, bool); 5],
    output_failed: u64,
    output_ended: bool,
    watchdog: (u64, u64, u64, u64, bool),
    helper_panics: u64,
    log_failed: bool,
}

/// Panics of the onboard program's helper threads (the log writer, the ground link, the live
/// view, …), counted by the program's panic hook; each new one becomes a
/// [`EventKind::ThreadEnded`] event, and the flight goes on.
pub static HELPER_PANICS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Counts of what went wrong at the ports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct PortCounters {
    /// Failed GPS reads.
    pub gps_read_errors: u64,
    /// Failed AHRS reads.
    pub ahrs_read_errors: u64,
    /// Failed output writes.
    pub output_errors: u64,
    /// Pitot reads beyond a cycle's room (dropped).
    pub pitot_dropped: u64,
    /// Failed RC receiver reads.
    pub rc_read_errors: u64,
    /// Barometer reads beyond a cycle's room (dropped).
    pub baro_dropped: u64,
}

/// The onboard program: the flight core, its devices, the channel map and the log.
pub struct Onboard {
    core: FlightCore,
    devices: Devices,
    channels: [Channel; 4],
    pulses_us: [f64; 24],
    n_pulses: usize,
    gps_buf: [u8; RX_BYTES],
    ahrs_buf: [u8; RX_BYTES],
    pitot_buf: [[u8; 4]; PITOT_READS],
    baro_buf: [BaroRead; BARO_READS],
    rc_buf: [u8; RX_BYTES],
    log: Option<FlightLog>,
    arm_at_ns: Option<u64>,
    ports: PortCounters,
    events: [Option<Event>; EVENTS_KEPT],
    n_events: usize,
    cycles: u64,
    last_controls: Controls,
    seen: Seen,
    ground: Option<Box<dyn crate::host::ground::GroundHook>>,
    /// The configuration's set-point steps, and the next one due.
    setpoints: Vec<crate::core::schedule::SetPointStep>,
    next_setpoint: usize,
}

impl Onboard {
    /// Connects a ground link (its commands applied before each cycle, the flight handed to it
    /// after).
    pub fn set_ground(&mut self, ground: Box<dyn crate::host::ground::GroundHook>) {
        self.ground = Some(ground);
    }

    /// The program of `core` on `devices`, with the channel map and arming of `config`; arms
    /// `arm_after_s` after the first step once every sensor is healthy (never if `None`).
    pub fn new(
        core: FlightCore,
        devices: Devices,
        config: &FlyConfig,
        log: Option<FlightLog>,
        arm_after_s: Option<f64>,
    ) -> Self {
        let ch = |f| {
            *config
                .channel(f)
                .expect("a validated configuration has one channel per function")
        };
        let channels = [
            ch(Function::Aileron),
            ch(Function::Elevator),
            ch(Function::Rudder),
            ch(Function::Throttle),
        ];
        let n_pulses = channels
            .iter()
            .map(|c| usize::from(c.index) + 1)
            .max()
            .unwrap_or(4)
            .min(devices.output.channels())
            .min(24);
        let mut pulses_us = [1500.0; 24];
        // Channels no function uses sit at neutral.
        for c in &channels {
            if let Some(p) = pulses_us.get_mut(usize::from(c.index)) {
                *p = c.center_us;
            }
        }
        Self {
            last_controls: core.safe_controls(),
            core,
            devices,
            channels,
            pulses_us,
            n_pulses,
            gps_buf: [0; RX_BYTES],
            ahrs_buf: [0; RX_BYTES],
            pitot_buf: [[0; 4]; PITOT_READS],
            baro_buf: [[0; braver_io::baro::READ_LEN]; BARO_READS],
            rc_buf: [0; RX_BYTES],
            log,
            arm_at_ns: arm_after_s.map(|s| (s.max(0.0) * 1e9) as u64),
            ports: PortCounters::default(),
            events: [None; EVENTS_KEPT],
            n_events: 0,
            cycles: 0,
            seen: Seen {
                watchdog: (0, 0, 0, 0, true),
                ..Seen::default()
            },
            ground: None,
            // A validated configuration's steps are valid; none if it was not validated.
            setpoints: config.setpoints().unwrap_or_default(),
            next_setpoint: 0,
        }
    }

    /// One control cycle at loop time `t_ns`, woken `lateness_ns` after its deadline
    /// (`overran`: the previous one overran; `missed_periods`: whole periods skipped before it).
    pub fn step(
        &mut self,
        t_ns: u64,
        lateness_ns: u64,
        overran: bool,
        missed_periods: u32,
    ) -> Controls {
        let started = monotonic_ns();
        let n_gps = match self.devices.gps.poll_read(&mut self.gps_buf) {
            Ok(n) => n,
            Err(_) => {
                self.ports.gps_read_errors += 1;
                0
            }
        };
        let n_ahrs = match self.devices.ahrs.poll_read(&mut self.ahrs_buf) {
            Ok(n) => n,
            Err(_) => {
                self.ports.ahrs_read_errors += 1;
                0
            }
        };
        let mut n_pitot = 0;
        while let Some(s) = self.devices.pitot.poll() {
            if n_pitot < PITOT_READS {
                self.pitot_buf[n_pitot] = s.bytes;
                n_pitot += 1;
            } else {
                self.ports.pitot_dropped += 1;
            }
        }
        let mut n_baro = 0;
        if let Some(baro) = self.devices.baro.as_mut() {
            while let Some(s) = baro.poll() {
                if n_baro < BARO_READS {
                    self.baro_buf[n_baro] = s.read;
                    n_baro += 1;
                } else {
                    self.ports.baro_dropped += 1;
                }
            }
        }
        let n_rc = match self
            .devices
            .rc
            .as_mut()
            .map(|p| p.poll_read(&mut self.rc_buf))
        {
            Some(Ok(n)) => n,
            Some(Err(_)) => {
                self.ports.rc_read_errors += 1;
                0
            }
            None => 0,
        };
        let input = CycleInput {
            t_ns,
            gps: &self.gps_buf[..n_gps],
            ahrs: &self.ahrs_buf[..n_ahrs],
            pitot: &self.pitot_buf[..n_pitot],
            baro: &self.baro_buf[..n_baro],
            rc: &self.rc_buf[..n_rc],
            overran,
            missed_periods,
            battery: None,
        };
        if let Some(mode) = crate::core::schedule::setpoints_due(
            &self.setpoints,
            &mut self.next_setpoint,
            t_ns as f64 * 1e-9,
            self.core.config().mode,
        ) {
            self.core.set_mode(mode);
        }
        if let Some(g) = self.ground.as_mut() {
            g.before_cycle(&mut self.core, t_ns);
        }
        let controls = self.core.cycle(&input);
        if let Some(g) = self.ground.as_mut() {
            g.after_cycle(&self.core);
        }
        let written = write_pulses(
            &self.channels,
            &mut self.pulses_us[..self.n_pulses],
            self.devices.output.as_mut(),
            &mut self.ports,
            &controls,
        );
        self.core.set_output_ok(written);
        let compute_ns = monotonic_ns().saturating_sub(started);
        if let Some(log) = self.log.as_mut() {
            log.record(&self.core.record(input, compute_ns, lateness_ns));
        }
        // Arming is decided between cycles, on this cycle's health (replay does the same).
        // The bench timer waits for the pre-arm checks instead of asking (and being refused)
        // every cycle.
        if let Some(at) = self.arm_at_ns {
            let ready = self.core.arm_check(t_ns).is_ok();
            if t_ns >= at && ready && self.core.request_arm(t_ns).is_ok() {
                self.arm_at_ns = None;
            }
        }
        while let Some(e) = self.core.pop_event() {
            self.keep(e);
        }
        self.helper_events(t_ns);
        self.cycles += 1;
        self.last_controls = controls;
        controls
    }

    /// Events for what the helpers' counters say changed since the last cycle: a port lost or
    /// reopened, an I/O thread ended, the outputs failing, the watchdog tripping.
    fn helper_events(&mut self, t_ns: u64) {
        let event = |kind, source, value| Event {
            t_ns,
            kind,
            source,
            value,
        };
        // (The outputs' and the RC receiver's ports are no navigation source.)
        let sources = [
            Some(Source::Gps),
            Some(Source::Ahrs),
            Some(Source::Pitot),
            None,
            None,
        ];
        for (k, source) in sources.into_iter().enumerate() {
            let Some(h) = self.devices.port_health[k].as_ref() else {
                continue;
            };
            let now = (
                h.lost.load(Ordering::Relaxed),
                h.reopened.load(Ordering::Relaxed),
                h.ended.load(Ordering::Relaxed),
            );
            let before = std::mem::replace(&mut self.seen.ports[k], now);
            if now.0 > before.0 {
                self.keep(event(EventKind::PortLost, source, now.0 as f64));
            }
            if now.1 > before.1 {
                self.keep(event(EventKind::PortReopened, source, now.1 as f64));
            }
            if now.2 && !before.2 {
                self.keep(event(EventKind::ThreadEnded, source, f64::NAN));
            }
        }
        if let Some(h) = self.devices.output_health.as_ref() {
            let failed = h.failed.load(Ordering::Relaxed);
            let ended = h.ended.load(Ordering::Relaxed);
            let (f0, e0) = (self.seen.output_failed, self.seen.output_ended);
            self.seen.output_failed = failed;
            self.seen.output_ended = ended;
            // One event when the outputs start failing, not one per cycle while they do.
            if failed > f0 && (f0 == 0 || h.failing.load(Ordering::Relaxed) && failed - f0 > 1) {
                self.keep(event(EventKind::OutputFailed, None, failed as f64));
            }
            if ended && !e0 {
                self.keep(event(EventKind::ThreadEnded, None, f64::NAN));
            }
        }
        let log_failed = self.log.as_ref().is_some_and(FlightLog::writer_failed);
        if log_failed && !self.seen.log_failed {
            self.seen.log_failed = true;
            self.keep(event(EventKind::LogFailed, None, f64::NAN));
        }
        let panics = HELPER_PANICS.load(Ordering::Relaxed);
        if panics > self.seen.helper_panics {
            self.seen.helper_panics = panics;
            self.keep(event(EventKind::ThreadEnded, None, panics as f64));
        }
        if let Some(w) = self.devices.watchdog.as_ref() {
            let now = (
                w.trips.load(Ordering::Relaxed),
                w.failed.load(Ordering::Relaxed),
                w.lost.load(Ordering::Relaxed),
                w.reopened.load(Ordering::Relaxed),
                w.running.load(Ordering::Relaxed),
            );
            let before = std::mem::replace(&mut self.seen.watchdog, now);
            if now.0 > before.0 {
                self.keep(event(EventKind::WatchdogTripped, None, now.0 as f64));
            }
            if now.1 > before.1 && before.1 == 0 {
                self.keep(event(EventKind::OutputFailed, None, now.1 as f64));
            }
            if now.2 > before.2 {
                self.keep(event(EventKind::PortLost, None, now.2 as f64));
            }
            if now.3 > before.3 {
                self.keep(event(EventKind::PortReopened, None, now.3 as f64));
            }
            if before.4 && !now.4 {
                self.keep(event(EventKind::ThreadEnded, None, f64::NAN));
            }
        }
    }

    fn keep(&mut self, e: Event) {
        if let Some(log) = self.log.as_mut() {
            log.event(&e);
        }
        if let Some(g) = self.ground.as_mut() {
            g.event(&e);
        }
        if self.n_events < EVENTS_KEPT {
            self.events[self.n_events] = Some(e);
            self.n_events += 1;
        }
    }

    /// Writes the safe outputs (motor at minimum, surfaces at trim).
    pub fn write_safe(&mut self) {
        let safe = self.core.safe_controls();
        let _ = write_pulses(
            &self.channels,
            &mut self.pulses_us[..self.n_pulses],
            self.devices.output.as_mut(),
            &mut self.ports,
            &safe,
        );
        self.last_controls = safe;
    }

    /// Waits up to `timeout` until the last command (the safe outputs, at the end) has left the
    /// output thread and the output port's thread; returns whether it has.
    pub fn drain_outputs(&self, timeout: std::time::Duration) -> bool {
        let thread = self
            .devices
            .output_health
            .as_ref()
            .is_none_or(|h| h.drain(timeout));
        let port = self.devices.port_health[3]
            .as_ref()
            .is_none_or(|h| h.drain(timeout));
        thread && port
    }

    /// Tells the flight core whether the real-time set-up succeeded (arming is refused
    /// without it unless the configuration allows it).
    pub fn set_realtime(&mut self, ok: bool) {
        self.core.set_realtime(ok);
    }

    /// The pulses last written, µs (index = output channel).
    pub fn pulses_us(&self) -> &[f64] {
        &self.pulses_us[..self.n_pulses]
    }

    /// The flight core.
    pub fn core(&self) -> &FlightCore {
        &self.core
    }

    /// Port error counters.
    pub fn port_counters(&self) -> &PortCounters {
        &self.ports
    }

    /// Every event so far (the first 256).
    pub fn events(&self) -> impl Iterator<Item = &Event> {
        self.events[..self.n_events].iter().flatten()
    }

    /// Cycles run.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// Closes the log (written to the end), returning its message count.
    pub fn finish_log(
        &mut self,
    ) -> Option<Result<braver_io::mcap_log::LogStats, braver_io::mcap_log::LogError>> {
        self.log.take().map(FlightLog::finish)
    }
}

/// The commands as pulses on their channels, written without waiting; a failed write is
/// counted (returns whether the write succeeded).
fn write_pulses(
    channels: &[Channel; 4],
    pulses_us: &mut [f64],
    output: &mut (dyn PwmOutput + Send),
    ports: &mut PortCounters,
    c: &Controls,
) -> bool {
    let commands = [c.aileron_rad, c.elevator_rad, c.rudder_rad, c.throttle];
    for (ch, cmd) in channels.iter().zip(commands) {
        if let Some(p) = pulses_us.get_mut(usize::from(ch.index)) {
            *p = ch.pulse_us(cmd);
        }
    }
    let ok = output.write_pulses(pulses_us).is_ok();
    if !ok {
        ports.output_errors += 1;
    }
    ok
}

/// How a run ended, and its timing.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunReport {
    /// Cycles run.
    pub cycles: u64,
    /// Cycles per second of loop time.
    pub rate_hz: f64,
    /// Cycles whose work ended past the next deadline.
    pub overruns: u64,
    /// Periods skipped because the loop woke too late for them (no cycle ran for them), between
    /// the first cycle and the last: with `cycles`, every period of the run.
    pub missed_periods: u64,
    /// Wake-up lateness.
    pub lateness: Summary,
    /// Compute time of a cycle.
    pub compute: Summary,
    /// The loop's time zero (the events' and the log's `t_ns = 0`) on CLOCK_MONOTONIC, ns: a
    /// process on the same machine (the hardware-in-the-loop world) puts the events on its own
    /// clock with it.
    pub start_monotonic_ns: u64,
}

/// Runs `onboard` every `period_ns` at absolute deadlines until `stop` is set (a signal) or
/// `duration_ns` has passed, then writes the safe outputs.
pub fn run(
    onboard: &mut Onboard,
    period_ns: u64,
    stop: &AtomicBool,
    duration_ns: Option<u64>,
) -> RunReport {
    let mut timing = LoopTimingReport::default();
    let start = monotonic_ns();
    let mut clock = Periodic::new(start, period_ns);
    let mut overran = false;
    let mut last_t = 0;
    let mut missed_periods = 0u64;
    let mut missed_periods_pending = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let wake = clock.wait();
        let (deadline, late) = (wake.deadline_ns, wake.late_ns);
        let t_ns = deadline - start;
        if duration_ns.is_some_and(|d| t_ns > d) {
            break;
        }
        timing.lateness.record(late);
        // The periods skipped after this one are reported with the next cycle, which is the
        // first to follow them (so that cycles + missed periods span the first cycle to the
        // last).
        let missed_before = std::mem::replace(&mut missed_periods_pending, wake.missed);
        missed_periods += missed_before;
        let began = monotonic_ns();
        onboard.step(
            t_ns,
            late,
            overran,
            u32::try_from(missed_before).unwrap_or(u32::MAX),
        );
        let done = monotonic_ns();
        timing.compute.record(done - began);
        overran = done > clock.next_deadline_ns();
        timing.overruns += u64::from(overran);
        last_t = t_ns;
    }
    onboard.write_safe();
    let cycles = onboard.cycles();
    RunReport {
        cycles,
        rate_hz: if last_t > 0 {
            (cycles.saturating_sub(1)) as f64 / (last_t as f64 / 1e9)
        } else {
            0.0
        },
        overruns: timing.overruns,
        missed_periods,
        lateness: timing.lateness.summary(),
        compute: timing.compute.summary(),
        start_monotonic_ns: start,
    }
}

/// The control loop panicked; the safe outputs were written after it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the control loop panicked ({0}); outputs set safe")]
pub struct LoopPanicked(pub String);

/// [`run`], and whatever ends it (a signal, the duration, or a panic anywhere in the loop's
/// code), the safe outputs are the last thing written before this returns.
pub fn run_safely(
    onboard: &mut Onboard,
    period_ns: u64,
    stop: &AtomicBool,
    duration_ns: Option<u64>,
) -> Result<RunReport, LoopPanicked> {
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(onboard, period_ns, stop, duration_ns)
    }));
    onboard.write_safe();
    result.map_err(|p| {
        LoopPanicked(
            p.downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into()),
        )
    })
}

/// The empty loop for `--timing-test`: only the clock, for `seconds`, at `period_ns`.
pub fn timing_test(period_ns: u64, seconds: f64) -> LoopTimingReport {
    let mut timing = LoopTimingReport::default();
    let start = monotonic_ns();
    let end = start + (seconds.max(0.0) * 1e9) as u64;
    let mut clock = Periodic::new(start, period_ns);
    loop {
        let wake = clock.wait();
        let (deadline, late) = (wake.deadline_ns, wake.late_ns);
        timing.missed_periods += wake.missed;
        if deadline > end {
            break;
        }
        timing.lateness.record(late);
        let done = monotonic_ns();
        timing.compute.record(done.saturating_sub(deadline + late));
        if done > clock.next_deadline_ns() {
            timing.overruns += 1;
        }
    }
    timing
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::cycle::{CoreConfig, Start};
    use crate::core::home::Home;
    use crate::host::config::FlyConfig;
    use braver_dynamics::Aircraft;
    use braver_dynamics::trim::{TrimRequest, trim};
    use braver_io::pitot::PitotSample;
    use braver_io::pitot::PitotSource;
    use braver_io::serial::ReplayPort;
    use std::sync::Arc;
    use std::sync::Mutex;

    /// Records every write (a test double: the loop under test is not the no-alloc one).
    struct Recorder(Arc<Mutex<Vec<Vec<f64>>>>);

    impl PwmOutput for Recorder {
        fn channels(&self) -> usize {
            8
        }
        fn write_pulses(&mut self, pulses_us: &[f64]) -> Result<(), braver_io::DeviceError> {
            self.0.lock().unwrap().push(pulses_us.to_vec());
            Ok(())
        }
    }

    /// A Pitot driver with a bug: it panics on its `n`th poll.
    struct Faulty(u32);

    impl PitotSource for Faulty {
        fn poll(&mut self) -> Option<PitotSample> {
            self.0 -= 1;
            assert!(self.0 > 0, "driver bug");
            None
        }
    }

    #[test]
    fn a_panic_in_the_loop_leaves_the_safe_outputs_as_the_last_write() {
        let config = FlyConfig::default();
        let aircraft = Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
        let core = FlightCore::new(
            aircraft,
            t,
            CoreConfig {
                mode: config.mode(),
                gains: config.gains.gains().unwrap(),
                home: Home::default(),
                failsafe: config.failsafe,
                pitot: Default::default(),
                static_pressure_pa: 98_800.0,
                period_ns: 1_000_000,
                start: Start::InFlight,
                estimator: Default::default(),
                rc: None,
            },
        );
        let writes = Arc::new(Mutex::new(Vec::new()));
        let mut onboard = Onboard::new(
            core,
            Devices {
                gps: Box::new(ReplayPort::default()),
                ahrs: Box::new(ReplayPort::default()),
                pitot: Box::new(Faulty(20)),
                output: Box::new(Recorder(writes.clone())),
                port_health: [None, None, None, None, None],
                output_health: None,
                watchdog: None,
                rc: None,
                baro: None,
            },
            &config,
            None,
            None,
        );
        let stop = AtomicBool::new(false);
        let e = run_safely(&mut onboard, 1_000_000, &stop, Some(10_000_000_000)).unwrap_err();
        assert_eq!(e.0, "driver bug");
        let w = writes.lock().unwrap();
        // Nineteen cycles ran (the twentieth poll panicked), then the safe outputs.
        assert_eq!(w.len(), 20);
        let safe = onboard.core().safe_controls();
        let expected: Vec<f64> = [
            (Function::Aileron, safe.aileron_rad),
            (Function::Elevator, safe.elevator_rad),
            (Function::Rudder, safe.rudder_rad),
            (Function::Throttle, safe.throttle),
        ]
        .iter()
        .map(|(f, x)| config.channel(*f).unwrap().pulse_us(*x))
        .collect();
        assert_eq!(&w.last().unwrap()[..4], &expected[..]);
        assert_eq!(expected[3], 1000.0, "motor at minimum");
    }
}
