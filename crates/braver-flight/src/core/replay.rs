//! Replay: a logged flight's raw sensor bytes fed again through the navigator and a flight
//! controller (the same one, or one with changed gains), cycle by cycle, and the commands it
//! gives compared with the logged ones.
//!
//! The replay runs the onboard library's one control cycle ([`FlightCore`]) on the logged bytes
//! at their logged times, with the logged configured mode, arming and overrun flags, and the
//! mission, current item and gains changes the ground link made (`/ground`), each before the
//! cycle it came before in flight; the
//! navigator, the health monitor and the failsafes decide again. With the same controller it
//! reproduces every logged command exactly (a test, for simulated and `braver fly` logs), so a
//! difference is the effect of the change and nothing else. The log must hold `/raw/*`,
//! `/controller` and `/actuators` (every Braver flight log does).
//!
//! Each message is read as the record its topic carries (braver-io's [`ControllerOutput`],
//! [`ActuatorCommands`], [`LoopTiming`], [`GroundChange`], [`RawMessage`]), on the topics the
//! log's writer writes them to ([`topic`]), so the reader cannot drift from the writer.

use crate::core::controller::{Gains, Mode};
use crate::core::cycle::{CoreConfig, CycleInput, FlightCore, Start, static_pressure_pa};
use crate::core::estimator::EstimatorConfig;
use crate::core::health::FailsafeConfig;
use crate::core::home::Home;
use crate::core::log::GroundReplay;
use crate::core::measurement::Measurement;
use braver_dynamics::Aircraft;
use braver_dynamics::Controls;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_io::airspeed::Ms4525;
use braver_io::baro::BaroRead;
use braver_io::mcap_log::{
    ActuatorCommands, CHANNELS, ControllerOutput, GroundChange, LogContents, LoggedMessage,
    LoopTiming, RawMessage, topic,
};
use serde::de::DeserializeOwned;

/// Why a log cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A message is not what its topic promises.
    #[error("log message on {topic} at t = {t_ns} ns: {what}")]
    BadMessage {
        /// The topic.
        topic: String,
        /// Its log time, ns.
        t_ns: u64,
        /// What is wrong.
        what: String,
    },
    /// The log has no control cycles to replay.
    #[error(
        "the log holds no {} and {} messages to replay",
        topic::CONTROLLER,
        topic::ACTUATORS
    )]
    Empty,
    /// The airframe cannot be trimmed at the flight's airspeed.
    #[error("cannot trim for the replay: {0}")]
    Trim(#[from] braver_dynamics::TrimError),
}

/// One replayed control cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayedCycle {
    /// Log time, ns.
    pub t_ns: u64,
    /// The commands in the log.
    pub logged: Controls,
    /// The commands of the replayed controller.
    pub replayed: Controls,
    /// The replayed navigator's estimate, as the controller saw it.
    pub estimate: Measurement,
}

/// The outcome of a replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayReport {
    /// Every cycle.
    pub cycles: Vec<ReplayedCycle>,
    /// Largest |replayed − logged| of (aileron, elevator, rudder) in rad and of the throttle.
    pub max_abs_difference: [f64; 4],
    /// Time of the first cycle whose commands differ, ns.
    pub first_difference_t_ns: Option<u64>,
}

fn bad(topic: &str, t_ns: u64, what: &str) -> ReplayError {
    ReplayError::BadMessage {
        topic: topic.to_string(),
        t_ns,
        what: what.to_string(),
    }
}

/// The message as the record its topic carries.
fn record<R: DeserializeOwned>(on: &str, t: u64, data: &[u8]) -> Result<R, ReplayError> {
    serde_json::from_slice(data).map_err(|e| {
        let schema = CHANNELS
            .iter()
            .find(|c| c.topic == on)
            .map_or("", |c| c.schema_name);
        bad(on, t, &format!("not a {schema} message: {e}"))
    })
}

/// One logged cycle, gathered from its messages (which share its log time).
#[derive(Default)]
struct Gathered {
    t_ns: u64,
    controller: Option<(Mode, bool)>,
    actuators: Option<Controls>,
    overran: bool,
    missed_periods: u32,
    gps: Vec<u8>,
    ahrs: Vec<u8>,
    pitot: Vec<[u8; 4]>,
    baro: Vec<BaroRead>,
    rc: Vec<u8>,
    ground: GroundReplay,
}

/// A log's cycle, ready to replay.
struct Cycle {
    t_ns: u64,
    ground: GroundReplay,
    mode: Mode,
    armed: bool,
    overran: bool,
    missed_periods: u32,
    logged: Controls,
    gps: Vec<u8>,
    ahrs: Vec<u8>,
    pitot: Vec<[u8; 4]>,
    baro: Vec<BaroRead>,
    rc: Vec<u8>,
}

impl Gathered {
    /// The cycle, if the log holds its set-points and commands (records of the start-up and
    /// events have neither).
    fn cycle(self) -> Option<Cycle> {
        let (mode, armed) = self.controller?;
        Some(Cycle {
            t_ns: self.t_ns,
            ground: self.ground,
            mode,
            armed,
            overran: self.overran,
            missed_periods: self.missed_periods,
            logged: self.actuators?,
            gps: self.gps,
            ahrs: self.ahrs,
            pitot: self.pitot,
            baro: self.baro,
            rc: self.rc,
        })
    }

    fn take(&mut self, on: &str, t: u64, data: &[u8]) -> Result<(), ReplayError> {
        match on {
            topic::CONTROLLER => {
                let c: ControllerOutput = record(on, t, data)?;
                let mode = Mode::from_number(
                    c.mode,
                    c.altitude_cmd_m,
                    c.heading_cmd_rad,
                    c.airspeed_cmd_mps,
                )
                .ok_or_else(|| {
                    bad(
                        on,
                        t,
                        &format!("mode {} with missing or non-finite set-points", c.mode),
                    )
                })?;
                self.controller = Some((mode, c.armed));
            }
            topic::GROUND => {
                let change: GroundChange = record(on, t, data)?;
                self.ground.take(&change).map_err(|e| bad(on, t, &e))?;
            }
            topic::TIMING => {
                let timing = record::<LoopTiming>(on, t, data)?;
                self.overran = timing.overrun;
                self.missed_periods = timing.missed_periods;
            }
            topic::ACTUATORS => {
                let a: ActuatorCommands = record(on, t, data)?;
                let c = Controls {
                    aileron_rad: a.aileron_rad,
                    elevator_rad: a.elevator_rad,
                    rudder_rad: a.rudder_rad,
                    throttle: a.throttle,
                };
                let in_range = [c.aileron_rad, c.elevator_rad, c.rudder_rad]
                    .iter()
                    .all(|x| x.is_finite() && x.abs() < 1.6)
                    && (0.0..=1.0).contains(&c.throttle);
                if !in_range {
                    return Err(bad(
                        on,
                        t,
                        "commands out of range (surfaces beyond ±1.6 rad or throttle outside 0..1)",
                    ));
                }
                self.actuators = Some(c);
            }
            topic::RAW_GPS
            | topic::RAW_AHRS
            | topic::RAW_AIRSPEED
            | topic::RAW_RC
            | topic::RAW_BARO => {
                let RawMessage { data: bytes, .. } = record(on, t, data)?;
                // A cycle's bytes are at most a few kB; a record claiming more is not ours.
                if bytes.len() > 64 * 1024 {
                    return Err(bad(on, t, "raw record over 64 KiB"));
                }
                match on {
                    topic::RAW_GPS => self.gps.extend_from_slice(&bytes),
                    topic::RAW_AHRS => self.ahrs.extend_from_slice(&bytes),
                    topic::RAW_RC => self.rc.extend_from_slice(&bytes),
                    topic::RAW_BARO => match BaroRead::try_from(&bytes[..]) {
                        Ok(read) => self.baro.push(read),
                        Err(_) => {
                            return Err(bad(on, t, "a barometer read is 30 bytes"));
                        }
                    },
                    _ => match bytes[..] {
                        [a, b, c, d] => self.pitot.push([a, b, c, d]),
                        _ => return Err(bad(on, t, "a Pitot read is 4 bytes")),
                    },
                }
            }
            _ => {}
        }
        Ok(())
    }
}

/// What a replay needs besides the log: the flight's airframe, gains, trim airspeed, home and
/// failsafes (those of `braver sim` by default; a `braver fly` flight's from its configuration).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplaySetup {
    /// The controller's gains (change them to see their effect).
    pub gains: Gains,
    /// Airspeed the flight was trimmed at, m/s.
    pub airspeed_mps: f64,
    /// The flight's home point.
    pub home: Home,
    /// The flight's failsafe configuration.
    pub failsafe: FailsafeConfig,
    /// The Pitot sensor's transfer function.
    pub pitot: Ms4525,
    /// The flight's estimator configuration.
    pub estimator: EstimatorConfig,
    /// The flight's RC receiver, if it had one.
    pub rc: Option<crate::core::rc::RcConfig>,
}

impl ReplaySetup {
    /// The setup of a default `braver sim` flight, with `gains` and `airspeed_mps`.
    pub fn sim(gains: Gains, airspeed_mps: f64) -> Self {
        Self {
            gains,
            airspeed_mps,
            home: Home::default(),
            failsafe: FailsafeConfig::default(),
            pitot: Ms4525::default(),
            estimator: Default::default(),
            rc: None,
        }
    }
}

/// What a streamed replay found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplaySummary {
    /// Cycles replayed.
    pub cycles: u64,
    /// Largest |replayed − logged| of (aileron, elevator, rudder) in rad and of the throttle.
    pub max_abs_difference: [f64; 4],
    /// Time of the first cycle whose commands differ, ns.
    pub first_difference_t_ns: Option<u64>,
}

/// Replays `log` through a flight core set up as `setup`, for `aircraft`, keeping every cycle.
pub fn replay(
    aircraft: &Aircraft,
    log: &LogContents,
    setup: &ReplaySetup,
) -> Result<ReplayReport, ReplayError> {
    let mut cycles = Vec::new();
    let summary = replay_stream(aircraft, log.messages.iter().cloned(), setup, |c| {
        cycles.push(*c)
    })?;
    Ok(ReplayReport {
        cycles,
        max_abs_difference: summary.max_abs_difference,
        first_difference_t_ns: summary.first_difference_t_ns,
    })
}

/// Replays a log as its messages stream by (in log-time order, as Braver writes them; see
/// [`braver_io::mcap_log::LogReader`]), calling `on_cycle` after each cycle. Memory stays
/// bounded by one cycle's messages however long the flight.
pub fn replay_stream(
    aircraft: &Aircraft,
    messages: impl IntoIterator<Item = LoggedMessage>,
    setup: &ReplaySetup,
    mut on_cycle: impl FnMut(&ReplayedCycle),
) -> Result<ReplaySummary, ReplayError> {
    let t = trim(aircraft, &TrimRequest::level(setup.airspeed_mps))?;
    let mut player = Player {
        aircraft,
        trim: t,
        setup,
        core: None,
        queued: None,
        summary: ReplaySummary {
            cycles: 0,
            max_abs_difference: [0.0; 4],
            first_difference_t_ns: None,
        },
    };
    let mut current = Gathered::default();
    let mut any = false;
    for m in messages {
        let t = m.log_time_ns;
        if any && t < current.t_ns {
            return Err(bad(
                &m.topic,
                t,
                "out of time order (not a Braver flight log?)",
            ));
        }
        if !any || t > current.t_ns {
            let done = std::mem::replace(
                &mut current,
                Gathered {
                    t_ns: t,
                    ..Gathered::default()
                },
            );
            if let Some(c) = done.cycle() {
                player.play(c, &mut on_cycle);
            }
            any = true;
        }
        current.take(&m.topic, t, &m.data)?;
    }
    if let Some(c) = current.cycle() {
        player.play(c, &mut on_cycle);
    }
    player.flush(&mut on_cycle);
    if player.summary.cycles == 0 {
        return Err(ReplayError::Empty);
    }
    Ok(player.summary)
}

/// Plays cycles through a core made when the second cycle gives the period.
struct Player<'a> {
    aircraft: &'a Aircraft,
    trim: braver_dynamics::trim::Trim,
    setup: &'a ReplaySetup,
    core: Option<FlightCore>,
    queued: Option<Cycle>,
    summary: ReplaySummary,
}

impl Player<'_> {
    fn play(&mut self, c: Cycle, on_cycle: &mut impl FnMut(&ReplayedCycle)) {
        if self.core.is_none() {
            match self.queued.take() {
                None => {
                    self.queued = Some(c);
                    return;
                }
                Some(first) => {
                    self.start(&first, c.t_ns.saturating_sub(first.t_ns));
                    self.run(first, on_cycle);
                }
            }
        }
        self.run(c, on_cycle);
    }

    fn flush(&mut self, on_cycle: &mut impl FnMut(&ReplayedCycle)) {
        if let Some(first) = self.queued.take() {
            self.start(&first, 10_000_000);
            self.run(first, on_cycle);
        }
    }

    fn start(&mut self, first: &Cycle, period_ns: u64) {
        let a = self.aircraft;
        self.core = Some(FlightCore::new(
            a.clone(),
            self.trim,
            CoreConfig {
                mode: first.mode,
                gains: self.setup.gains,
                home: self.setup.home,
                // The log keeps no battery readings: without the monitor the replay arms where
                // the flight did, and a low-battery return is replayed as the logged mode.
                failsafe: crate::core::health::FailsafeConfig {
                    battery: None,
                    ..self.setup.failsafe
                },
                pitot: self.setup.pitot,
                estimator: self.setup.estimator,
                rc: self.setup.rc,
                static_pressure_pa: static_pressure_pa(a.atmosphere().density_kgpm3(0.0)),
                period_ns: if period_ns == 0 {
                    10_000_000
                } else {
                    period_ns
                },
                // A log that starts armed is of a flight that started in the air (a
                // simulation).
                start: if first.armed {
                    Start::InFlight
                } else {
                    Start::Disarmed
                },
            },
        ));
    }

    fn run(&mut self, cycle: Cycle, on_cycle: &mut impl FnMut(&ReplayedCycle)) {
        let Some(core) = self.core.as_mut() else {
            return;
        };
        let t_ns = cycle.t_ns;
        // The ground's changes were made before the cycle, as the mode was.
        cycle.ground.apply(core);
        core.set_mode(cycle.mode);
        // Arming is an input (a command, or the bench timer), decided between cycles on the
        // health of the cycle before: replay it where the log has it.
        if cycle.armed && !core.armed() {
            // Refused only if the replayed health differs, and then the commands show it.
            let _ = core.request_arm(t_ns);
        } else if !cycle.armed && core.armed() {
            core.disarm(t_ns);
        }
        let replayed = core.cycle(&CycleInput {
            t_ns,
            gps: &cycle.gps,
            ahrs: &cycle.ahrs,
            pitot: &cycle.pitot,
            baro: &cycle.baro,
            rc: &cycle.rc,
            overran: cycle.overran,
            missed_periods: cycle.missed_periods,
            battery: None,
        });
        while core.pop_event().is_some() {}
        let d = [
            replayed.aileron_rad - cycle.logged.aileron_rad,
            replayed.elevator_rad - cycle.logged.elevator_rad,
            replayed.rudder_rad - cycle.logged.rudder_rad,
            replayed.throttle - cycle.logged.throttle,
        ];
        let s = &mut self.summary;
        for (m, x) in s.max_abs_difference.iter_mut().zip(d) {
            *m = m.max(x.abs());
        }
        if s.first_difference_t_ns.is_none() && d.iter().any(|x| *x != 0.0) {
            s.first_difference_t_ns = Some(t_ns);
        }
        s.cycles += 1;
        on_cycle(&ReplayedCycle {
            t_ns,
            logged: cycle.logged,
            replayed,
            estimate: *core.measurement(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_io::mcap_log::{LogRecord, RawBytes, SensorId};

    fn logged(t_ns: u64, r: LogRecord) -> LoggedMessage {
        LoggedMessage {
            topic: r.topic().to_string(),
            schema: CHANNELS[r.channel()].schema_name.to_string(),
            log_time_ns: t_ns,
            data: serde_json::to_vec(&r.to_json()).unwrap(),
        }
    }

    fn controller(t_ns: u64) -> LogRecord {
        LogRecord::Controller(ControllerOutput {
            t_ns,
            mode: Mode::Level { heading_rad: 0.0 }.number(),
            roll_cmd_rad: 0.0,
            pitch_cmd_rad: 0.0,
            heading_cmd_rad: 0.0,
            airspeed_cmd_mps: f64::NAN,
            altitude_cmd_m: f64::NAN,
            armed: false,
            failsafe: 0,
        })
    }

    fn actuators(t_ns: u64, throttle: f64) -> LogRecord {
        LogRecord::Actuators(ActuatorCommands {
            t_ns,
            aileron_rad: 0.0,
            elevator_rad: 0.0,
            rudder_rad: 0.0,
            throttle,
        })
    }

    fn run(messages: Vec<LoggedMessage>) -> Result<ReplaySummary, ReplayError> {
        let setup = ReplaySetup::sim(Gains::default(), 7.0);
        replay_stream(&Aircraft::default(), messages, &setup, |_| {})
    }

    #[test]
    fn the_records_the_writer_writes_are_replayed() {
        let s = run(vec![
            logged(0, controller(0)),
            logged(0, actuators(0, 0.0)),
            logged(10_000_000, controller(10_000_000)),
            logged(10_000_000, actuators(10_000_000, 0.0)),
        ])
        .unwrap();
        assert_eq!(s.cycles, 2);
    }

    #[test]
    fn a_bad_record_is_named_by_topic_and_time() {
        let mut wrong = logged(20, controller(20));
        wrong.data = br#"{"t_ns": 20, "mode": "level"}"#.to_vec();
        let e = run(vec![wrong]).unwrap_err().to_string();
        assert!(
            e.starts_with("log message on /controller at t = 20 ns: not a braver.ControllerOutput"),
            "{e}"
        );

        let e = run(vec![logged(30, actuators(30, 1.5))])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/actuators at t = 30 ns: commands out of range"),
            "{e}"
        );

        let pitot = LogRecord::Raw(RawBytes::new(40, SensorId::Airspeed, &[1, 2, 3]));
        let e = run(vec![logged(40, pitot)]).unwrap_err().to_string();
        assert!(
            e.contains("/raw/airspeed at t = 40 ns: a Pitot read is 4 bytes"),
            "{e}"
        );

        let mut garbled = logged(50, LogRecord::Raw(RawBytes::new(50, SensorId::Gps, &[1])));
        garbled.data = br##"{"sensor": "gps", "data": "#%"}"##.to_vec();
        let e = run(vec![garbled]).unwrap_err().to_string();
        assert!(
            e.contains("/raw/gps at t = 50 ns:") && e.contains("not base64"),
            "{e}"
        );

        assert!(matches!(run(vec![]), Err(ReplayError::Empty)));
    }
}
