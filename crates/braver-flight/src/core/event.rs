//! The flight's events: every transition of the sensor health, the failsafes, the pre-arm
//! checks, the modes and the RC link, with its time and the figure of its cause, and the
//! fixed-capacity queue that carries them out of the cycle without allocating (to the log,
//! the ground link and the exit report).

use crate::core::measurement::Source;

/// What happened, for the log and the exit report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A source went silent or sent only garbage for longer than its time-out.
    SourceLost,
    /// A source gave good samples again for the release time.
    SourceHealthy,
    /// Armed.
    Armed,
    /// Disarmed.
    Disarmed,
    /// An arming request was refused (`source` names an unhealthy one, if that is why).
    ArmRefused,
    /// The terminate action engaged (latched until disarmed).
    Terminated,
    /// Too many cycles overran their period.
    OverrunStorm,
    /// The loop woke so late that whole periods passed with no cycle (value: how many).
    MissedPeriods,
    /// The output watchdog wrote the safe outputs because no command reached it in time
    /// (value: its trips so far).
    WatchdogTripped,
    /// The output device refused commands: the first of a run of failed writes (value: the
    /// failed writes so far, where counted).
    OutputFailed,
    /// The flight log's writer failed and ended (a full or removed card): the flight goes on
    /// unlogged.
    LogFailed,
    /// A helper thread of the onboard program ended (its panic, or its device gone for good);
    /// the flight goes on without what it served.
    ThreadEnded,
    /// The airplane left the geofence.
    FenceBreach,
    /// The airplane is back inside the geofence.
    FenceClear,
    /// A device's port failed and was dropped (reopened in the background).
    PortLost,
    /// A device's port was opened again.
    PortReopened,
    /// The flown mode changed (value: the new mode's number).
    ModeChanged,
    /// Auto reached a mission item (value: its index).
    WaypointReached,
    /// No heartbeat from the ground station for the link-loss time-out (value: the silence, s).
    LinkLost,
    /// The ground station's heartbeat came back.
    LinkRegained,
    /// The navigation estimator re-initialised its position on the GPS after a sustained
    /// disagreement (`value`: the jump, m).
    NavReset,
    /// The GPS-loss loiter began (the terminate follows after its time-out).
    GpsLossLoiter,
    /// The Pitot's zero offset was taken (value: the offset, Pa).
    PitotCalibrated,
    /// The Pitot's zero offset was implausible (value: the mean read, Pa); arming is refused.
    PitotCalibrationFailed,
    /// The airspeed disagrees with the GPS velocity less the wind (value: by how much, m/s).
    PitotImplausible,
    /// The airspeed agrees again.
    PitotPlausible,
    /// The barometer was zeroed at home (value: the pressure there, Pa).
    BaroZeroed,
    /// No barometer read for its time-out: the GPS holds the altitude (value: the age, s).
    BaroLost,
    /// The barometer repeats the same raw read: the GPS holds the altitude (value: Pa).
    BaroStuck,
    /// The barometer is out of its range or at odds with the estimate: the GPS holds the
    /// altitude (value: the disagreement, m, or the pressure out of range, Pa).
    BaroImplausible,
    /// The barometer is fused again.
    BaroHealthy,
    /// The battery has been below its warning voltage for the timer (value: V).
    BatteryLow,
    /// The battery has been below its return voltage for the timer: returning (value: V).
    BatteryReturn,
    /// The measurement the controller would fly had a non-finite value: the fixed outputs
    /// of the AHRS loss fly until it is finite again.
    NonFiniteMeasurement,
    /// No RC frame for the RC time-out, or only failsafe frames (value: the age of the last
    /// good frame, s).
    RcLost,
    /// Good RC frames again for the release time.
    RcRegained,
    /// The RC mode switch moved (value: 0 manual, 1 fbwa, 2 auto).
    RcModeChanged,
}

impl EventKind {
    /// Lower-case name, as logged.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::SourceLost => "source_lost",
            EventKind::SourceHealthy => "source_healthy",
            EventKind::Armed => "armed",
            EventKind::Disarmed => "disarmed",
            EventKind::ArmRefused => "arm_refused",
            EventKind::Terminated => "terminated",
            EventKind::OverrunStorm => "overrun_storm",
            EventKind::MissedPeriods => "missed_periods",
            EventKind::WatchdogTripped => "watchdog_tripped",
            EventKind::OutputFailed => "output_failed",
            EventKind::ThreadEnded => "thread_ended",
            EventKind::LogFailed => "log_failed",
            EventKind::FenceBreach => "fence_breach",
            EventKind::FenceClear => "fence_clear",
            EventKind::PortLost => "port_lost",
            EventKind::PortReopened => "port_reopened",
            EventKind::ModeChanged => "mode_changed",
            EventKind::WaypointReached => "waypoint_reached",
            EventKind::LinkLost => "link_lost",
            EventKind::LinkRegained => "link_regained",
            EventKind::NavReset => "nav_reset",
            EventKind::GpsLossLoiter => "gps_loss_loiter",
            EventKind::PitotCalibrated => "pitot_calibrated",
            EventKind::PitotCalibrationFailed => "pitot_calibration_failed",
            EventKind::PitotImplausible => "pitot_implausible",
            EventKind::PitotPlausible => "pitot_plausible",
            EventKind::BaroZeroed => "baro_zeroed",
            EventKind::BaroLost => "baro_lost",
            EventKind::BaroStuck => "baro_stuck",
            EventKind::BaroImplausible => "baro_implausible",
            EventKind::BaroHealthy => "baro_healthy",
            EventKind::BatteryLow => "battery_low",
            EventKind::BatteryReturn => "battery_return",
            EventKind::NonFiniteMeasurement => "non_finite_measurement",
            EventKind::RcLost => "rc_lost",
            EventKind::RcRegained => "rc_regained",
            EventKind::RcModeChanged => "rc_mode_changed",
        }
    }
}

/// One transition, with its time and cause.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Event {
    /// Loop time, ns.
    pub t_ns: u64,
    /// What happened.
    pub kind: EventKind,
    /// The source concerned, if any.
    pub source: Option<Source>,
    /// The cause's figure: the age of the last good sample (s) for a loss, the distance or
    /// altitude (m) for a breach, the overruns of the last 64 cycles for a storm; NaN if none.
    pub value: f64,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.t_ns as f64 / 1e9;
        let src = self.source.map_or("", Source::name);
        match self.kind {
            EventKind::SourceLost if self.value.is_finite() => write!(
                f,
                "t = {t:.3} s: {src} lost (last good sample {:.3} s old)",
                self.value
            ),
            EventKind::SourceLost => write!(f, "t = {t:.3} s: {src} lost (no good sample yet)"),
            EventKind::SourceHealthy => write!(f, "t = {t:.3} s: {src} healthy"),
            EventKind::ArmRefused => write!(
                f,
                "t = {t:.3} s: arming refused: {}",
                crate::core::arming::refusal_text(self.source, self.value)
            ),
            EventKind::Armed if self.value.is_finite() => {
                write!(f, "t = {t:.3} s: armed (battery {:.2} V)", self.value)
            }
            EventKind::Armed => write!(f, "t = {t:.3} s: armed (no battery monitor)"),
            EventKind::OverrunStorm => write!(
                f,
                "t = {t:.3} s: overrun storm ({} of the last 64 cycles)",
                self.value
            ),
            EventKind::FenceBreach => {
                write!(f, "t = {t:.3} s: geofence breached ({:.1} m)", self.value)
            }
            EventKind::ModeChanged => write!(
                f,
                "t = {t:.3} s: mode {}",
                crate::core::mode::MODE_NAMES
                    .get(self.value as usize)
                    .copied()
                    .unwrap_or("?")
            ),
            EventKind::WaypointReached => {
                write!(f, "t = {t:.3} s: mission item {} reached", self.value)
            }
            EventKind::LinkLost => write!(
                f,
                "t = {t:.3} s: ground link lost (no heartbeat for {:.1} s)",
                self.value
            ),
            EventKind::RcLost if self.value.is_finite() => write!(
                f,
                "t = {t:.3} s: RC link lost (last good frame {:.3} s old)",
                self.value
            ),
            EventKind::RcModeChanged => write!(
                f,
                "t = {t:.3} s: RC mode {}",
                ["manual", "fbwa", "auto"]
                    .get(self.value as usize)
                    .copied()
                    .unwrap_or("?")
            ),
            k => write!(f, "t = {t:.3} s: {}", k.name()),
        }
    }
}

/// A fixed-capacity queue of events: pushing never allocates; when full the oldest is dropped
/// and counted.
#[derive(Debug, Clone)]
pub struct EventQueue {
    buf: [Option<Event>; EventQueue::CAPACITY],
    head: usize,
    len: usize,
    dropped: u64,
}

impl Default for EventQueue {
    fn default() -> Self {
        Self {
            buf: [None; EventQueue::CAPACITY],
            head: 0,
            len: 0,
            dropped: 0,
        }
    }
}

impl EventQueue {
    /// Events held before the oldest is dropped.
    pub const CAPACITY: usize = 32;

    /// Adds an event.
    pub fn push(&mut self, e: Event) {
        if self.len == Self::CAPACITY {
            self.head = (self.head + 1) % Self::CAPACITY;
            self.len -= 1;
            self.dropped += 1;
        }
        self.buf[(self.head + self.len) % Self::CAPACITY] = Some(e);
        self.len += 1;
    }

    /// Takes the oldest event.
    pub fn pop(&mut self) -> Option<Event> {
        if self.len == 0 {
            return None;
        }
        let e = self.buf[self.head].take();
        self.head = (self.head + 1) % Self::CAPACITY;
        self.len -= 1;
        e
    }

    /// Events dropped because nobody drained the queue.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_event_queue_keeps_the_newest_and_counts_drops() {
        let mut q = EventQueue::default();
        for k in 0..40u64 {
            q.push(Event {
                t_ns: k,
                kind: EventKind::Armed,
                source: None,
                value: f64::NAN,
            });
        }
        assert_eq!(q.dropped(), 8);
        assert_eq!(q.pop().map(|e| e.t_ns), Some(8));
    }
}
