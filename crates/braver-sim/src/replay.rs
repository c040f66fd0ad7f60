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

use braver_dynamics::Aircraft;
use braver_dynamics::Controls;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::core::cycle::static_pressure_pa;
use braver_flight::core::health::FailsafeConfig;
use braver_flight::core::log::GroundReplay;
use braver_flight::{CoreConfig, CycleInput, FlightCore, Gains, Home, Mode, Start};
use braver_io::airspeed::Ms4525;
use braver_io::mcap_log::{GroundChange, LogContents, LoggedMessage, base64_decode};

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
    #[error("the log holds no /controller and /actuators messages to replay")]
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
    pub estimate: braver_flight::Measurement,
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

fn number(v: &serde_json::Value, key: &str, topic: &str, t: u64) -> Result<f64, ReplayError> {
    match &v[key] {
        // NaN references are written as null.
        serde_json::Value::Null => Ok(f64::NAN),
        x => x
            .as_f64()
            .ok_or_else(|| bad(topic, t, &format!("field {key} is not a number"))),
    }
}

/// One logged cycle, gathered from its messages (which share its log time).
#[derive(Default)]
struct Gathered {
    t_ns: u64,
    controller: Option<(Mode, bool)>,
    actuators: Option<Controls>,
    overran: bool,
    gps: Vec<u8>,
    ahrs: Vec<u8>,
    pitot: Vec<[u8; 4]>,
    ground: GroundReplay,
}

/// A log's cycle, ready to replay.
struct Cycle {
    t_ns: u64,
    ground: GroundReplay,
    mode: Mode,
    armed: bool,
    overran: bool,
    logged: Controls,
    gps: Vec<u8>,
    ahrs: Vec<u8>,
    pitot: Vec<[u8; 4]>,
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
            logged: self.actuators?,
            gps: self.gps,
            ahrs: self.ahrs,
            pitot: self.pitot,
        })
    }

    fn take(&mut self, topic: &str, t: u64, data: &[u8]) -> Result<(), ReplayError> {
        let v: serde_json::Value =
            serde_json::from_slice(data).map_err(|e| bad(topic, t, &format!("not JSON: {e}")))?;
        match topic {
            "/controller" => {
                let number_of_mode = v["mode"]
                    .as_u64()
                    .and_then(|n| u8::try_from(n).ok())
                    .ok_or_else(|| bad(topic, t, "mode is not a mode number"))?;
                let mode = Mode::from_number(
                    number_of_mode,
                    number(&v, "altitude_cmd_m", topic, t)?,
                    number(&v, "heading_cmd_rad", topic, t)?,
                    number(&v, "airspeed_cmd_mps", topic, t)?,
                )
                .ok_or_else(|| {
                    bad(
                        topic,
                        t,
                        &format!("mode {number_of_mode} with missing or non-finite set-points"),
                    )
                })?;
                // Logs written before arming was logged were all of flights armed throughout.
                let armed = v["armed"].as_bool().unwrap_or(true);
                self.controller = Some((mode, armed));
            }
            "/ground" => {
                let change: GroundChange = serde_json::from_value(v)
                    .map_err(|e| bad(topic, t, &format!("not a ground change: {e}")))?;
                self.ground.take(&change).map_err(|e| bad(topic, t, &e))?;
            }
            "/timing" => self.overran = v["overrun"].as_bool().unwrap_or(false),
            "/actuators" => {
                let c = Controls {
                    aileron_rad: number(&v, "aileron_rad", topic, t)?,
                    elevator_rad: number(&v, "elevator_rad", topic, t)?,
                    rudder_rad: number(&v, "rudder_rad", topic, t)?,
                    throttle: number(&v, "throttle", topic, t)?,
                };
                let in_range = [c.aileron_rad, c.elevator_rad, c.rudder_rad]
                    .iter()
                    .all(|x| x.is_finite() && x.abs() < 1.6)
                    && (0.0..=1.0).contains(&c.throttle);
                if !in_range {
                    return Err(bad(
                        topic,
                        t,
                        "commands out of range (surfaces beyond ±1.6 rad or throttle outside 0..1)",
                    ));
                }
                self.actuators = Some(c);
            }
            "/raw/gps" | "/raw/ahrs" | "/raw/airspeed" => {
                let bytes = v["data"]
                    .as_str()
                    .and_then(base64_decode)
                    .ok_or_else(|| bad(topic, t, "data is not base64"))?;
                // A cycle's bytes are at most a few kB; a record claiming more is not ours.
                if bytes.len() > 64 * 1024 {
                    return Err(bad(topic, t, "raw record over 64 KiB"));
                }
                match topic {
                    "/raw/gps" => self.gps.extend_from_slice(&bytes),
                    "/raw/ahrs" => self.ahrs.extend_from_slice(&bytes),
                    _ => match bytes[..] {
                        [a, b, c, d] => self.pitot.push([a, b, c, d]),
                        _ => return Err(bad(topic, t, "a Pitot read is 4 bytes")),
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
    pub estimator: braver_flight::core::estimator::EstimatorConfig,
}

impl ReplaySetup {
    /// The setup of a `braver fly` flight from its configuration (the home point it flew
    /// about: the configured one, else `home`, the first fix it took).
    pub fn fly(
        config: &braver_flight::host::config::FlyConfig,
        home: Home,
    ) -> Result<Self, String> {
        Ok(Self {
            gains: config
                .gains
                .gains()
                .map_err(|(field, message)| format!("{field}: {message}"))?,
            airspeed_mps: config.control.trim_airspeed_mps,
            home: config.home.unwrap_or(home),
            failsafe: config.failsafe,
            pitot: Ms4525::default(),
            estimator: config.estimator,
        })
    }

    /// The setup of a default `braver sim` flight, with `gains` and `airspeed_mps`.
    pub fn sim(gains: Gains, airspeed_mps: f64) -> Self {
        Self {
            gains,
            airspeed_mps,
            home: Home::default(),
            failsafe: FailsafeConfig::default(),
            pitot: Ms4525::default(),
            estimator: Default::default(),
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
                failsafe: self.setup.failsafe,
                pitot: self.setup.pitot,
                estimator: self.setup.estimator,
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
            overran: cycle.overran,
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
