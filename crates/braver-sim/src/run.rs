//! The closed-loop simulator run whole: the 6-DOF model of `braver-dynamics` flown by the
//! [`braver_flight::FlightController`], with wind and Dryden turbulence.
//!
//! Physics runs at a fixed step (1 kHz by default), the controller at its own rate (100 Hz),
//! which must divide the physics rate; time is an integer count of nanoseconds, never an
//! accumulated float. With sensors on (the default), the true state is turned into the bytes of
//! the GPS, the AHRS and the Pitot sensor by braver-io's encoders ([`crate::world::sensors`])
//! and read back through the flight parsers by the [`braver_flight::core::nav::Navigator`]; the
//! controller flies on that estimate. With sensors off it sees the true state. Either way the
//! controller runs inside the onboard library's one control cycle
//! ([`braver_flight::FlightCore`]), the same as in `braver fly` and replay. A state that
//! diverges stops the run with the last finite state; the samples recorded so far are kept in
//! the error.

use crate::config::{
    ControlTick, MAX_DURATION_S, MAX_STREAMED_DURATION_S, Sample, SimConfig, SimError, SimResult,
};
use crate::simulator::Simulator;
use braver_dynamics::Aircraft;
use braver_flight::core::nav::NavCounters;
use braver_io::Counters;

/// Runs a simulation of `aircraft`, keeping its samples (at most
/// [`MAX_DURATION_S`] of them; stream a longer flight with
/// [`run_streamed`]).
pub fn run(aircraft: &Aircraft, config: &SimConfig) -> Result<SimResult, SimError> {
    run_observed(aircraft, config, |_| {})
}

/// Runs a simulation, calling `observer` after every control cycle.
pub fn run_observed(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
) -> Result<SimResult, SimError> {
    run_interruptible(aircraft, config, observer, || false)
}

/// Runs a simulation, calling `observer` after every control cycle and `interrupted` every
/// simulated second; when it returns true the run stops with [`SimError::Interrupted`] (a
/// Ctrl-C from Python), keeping the samples so far.
pub fn run_interruptible(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
    interrupted: impl FnMut() -> bool,
) -> Result<SimResult, SimError> {
    run_kept(aircraft, config, observer, &mut Interruptible(interrupted))
}

/// Runs a simulation with `hooks` in its loop, keeping its samples: at most
/// [`MAX_DURATION_S`] of flight, since they are held in
/// memory.
pub fn run_kept(
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
    hooks: &mut impl RunHooks,
) -> Result<SimResult, SimError> {
    let limit_s = MAX_DURATION_S;
    if !(config.duration_s.is_finite() && config.duration_s > 0.0 && config.duration_s <= limit_s) {
        return Err(SimError::Config(format!(
            "duration_s must be within (0, {limit_s}] s when the samples are kept in memory \
             (stream a longer flight: `braver sim --log/--csv`, or braver.Simulator.run in \
             chunks), got {} s",
            config.duration_s
        )));
    }
    let per_control = u64::from(config.physics_rate_hz / config.control_rate_hz.max(1)).max(1);
    let steps = (config.duration_s * f64::from(config.physics_rate_hz)).round() as u64;
    let mut samples = Vec::with_capacity((steps / per_control + 1) as usize);
    match run_streamed(aircraft, config, observer, hooks, |s| samples.push(*s)) {
        Ok(mut result) => {
            result.samples = samples;
            Ok(result)
        }
        Err(e) => Err(e.with_samples(samples)),
    }
}

/// What the loop of a run calls beside the physics: a Ctrl-C check, a ground link, a
/// wall-clock pacer. Each has a do-nothing default.
pub trait RunHooks {
    /// Asked once a simulated second; true stops the run with [`SimError::Interrupted`].
    fn interrupted(&mut self) -> bool {
        false
    }
    /// Before the control cycle at `t_ns` (ground commands are applied here).
    fn before_cycle(&mut self, _sim: &mut Simulator, _t_ns: u64) {}
    /// After the control cycle's physics step.
    fn after_cycle(&mut self, _sim: &Simulator) {}
}

/// Hooks that only ask a closure whether to stop.
struct Interruptible<F>(F);

impl<F: FnMut() -> bool> RunHooks for Interruptible<F> {
    fn interrupted(&mut self) -> bool {
        (self.0)()
    }
}

/// No hooks.
impl RunHooks for () {}

/// Runs a simulation in fixed memory: each sample goes to `on_sample` as it is made and none is
/// kept (the result's `samples` and an error's are empty), so a flight of any length up to
/// [`MAX_STREAMED_DURATION_S`] can be written to
/// a log or a CSV file and measured ([`crate::metrics::MetricsAccumulator`]). The one loop of
/// every run: [`run_kept`] and the linked run ([`crate::link`]) are this with a sink and
/// hooks.
pub fn run_streamed(
    aircraft: &Aircraft,
    config: &SimConfig,
    mut observer: impl FnMut(&ControlTick<'_>),
    hooks: &mut impl RunHooks,
    mut on_sample: impl FnMut(&Sample),
) -> Result<SimResult, SimError> {
    let limit_s = MAX_STREAMED_DURATION_S;
    if !(config.duration_s.is_finite() && config.duration_s > 0.0 && config.duration_s <= limit_s) {
        return Err(SimError::Config(format!(
            "duration_s must be within (0, {limit_s}] s, got {} s",
            config.duration_s
        )));
    }
    let mut sim = Simulator::new(aircraft, config)?;
    let rate = u64::from(config.physics_rate_hz);
    let steps = (config.duration_s * rate as f64).round() as u64;
    let per_control = u64::from(config.physics_rate_hz / config.control_rate_hz);
    for k in 0..steps {
        if k % rate == 0 && k > 0 && hooks.interrupted() {
            return Err(SimError::Interrupted {
                t_s: sim.time_s(),
                samples: Vec::new(),
            });
        }
        let control = k % per_control == 0;
        if control {
            hooks.before_cycle(&mut sim, k * 1_000_000_000 / rate);
        }
        match sim.advance(None, &mut observer) {
            Ok(Some(s)) => on_sample(&s),
            Ok(None) => {}
            Err(source) => {
                return Err(SimError::Diverged {
                    source,
                    samples: Vec::new(),
                });
            }
        }
        if sim.state().altitude_m() < config.ground_altitude_m {
            return Err(SimError::Ground {
                t_s: sim.time_s(),
                samples: Vec::new(),
            });
        }
        if control {
            hooks.after_cycle(&sim);
        }
    }
    let (nav, parsers) = if config.sensors.is_some() {
        let (gps, ahrs) = sim.core().nav().parser_counters();
        (*sim.core().nav_counters(), (*gps, *ahrs))
    } else {
        (
            NavCounters::default(),
            (Counters::default(), Counters::default()),
        )
    };
    Ok(SimResult {
        trim: *sim.trim(),
        samples: Vec::new(),
        final_state: *sim.state(),
        nav,
        parsers,
        events: sim.events().to_vec(),
    })
}

impl SimError {
    /// The error with `samples` as the samples recorded before it.
    fn with_samples(self, kept: Vec<Sample>) -> Self {
        match self {
            SimError::Ground { t_s, .. } => SimError::Ground { t_s, samples: kept },
            SimError::Interrupted { t_s, .. } => SimError::Interrupted { t_s, samples: kept },
            SimError::Diverged { source, .. } => SimError::Diverged {
                source,
                samples: kept,
            },
            other => other,
        }
    }
}
