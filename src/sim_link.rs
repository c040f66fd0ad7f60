//! A simulation with a ground link: the loop of [`crate::sim::run`] with, at every control
//! instant, the ground commands that arrived applied to the flight core first
//! ([`braver_flight::ground::apply`]), the heartbeat watchdog checked on simulated time, and a
//! snapshot and the new events handed to the link after the cycle, all through the link's
//! wait-free queues ([`braver_link::snapshot::LoopEnd`]). The link thread may be slow, blocked
//! or gone: the loop never waits on it. With `realtime` the loop is paced to the wall clock
//! (a person is watching); without, it runs as fast as it can, and the watchdog's time-out
//! counts simulated seconds.

use crate::sim::{ControlTick, SimConfig, SimError, SimResult};
use crate::simulator::Simulator;
use braver_dynamics::Aircraft;
use braver_flight::ground::GroundHook;
use braver_flight::nav::NavCounters;
use braver_io::Counters;
pub use braver_link::hook::LoopSide as GroundSide;
use std::time::{Duration, Instant};

/// What a linked run did besides the flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkedCounters {
    /// Control cycles run.
    pub cycles: u64,
    /// Ground commands applied (heartbeats included).
    pub commands: u64,
    /// Commands refused.
    pub refused: u64,
    /// Snapshots, events and outcomes the link did not take in time (dropped, not waited for).
    pub dropped: u64,
}

/// Runs `config` with `ground` (none: no link at all), pacing to the wall clock if `realtime`.
/// `interrupted` is asked every simulated second.
pub fn run_linked(
    aircraft: &Aircraft,
    config: &SimConfig,
    mut ground: Option<&mut GroundSide>,
    realtime: bool,
    mut observer: impl FnMut(&ControlTick<'_>),
    mut interrupted: impl FnMut() -> bool,
) -> Result<(SimResult, LinkedCounters), SimError> {
    if !(config.duration_s.is_finite() && config.duration_s > 0.0) {
        return Err(SimError::Config(format!(
            "duration must be positive, got {} s",
            config.duration_s
        )));
    }
    let mut sim = Simulator::new(aircraft, config)?;
    let rate = u64::from(config.physics_rate_hz);
    let steps = (config.duration_s * rate as f64).round() as u64;
    let per_control = u64::from(config.physics_rate_hz / config.control_rate_hz);
    let mut samples = Vec::with_capacity((steps / per_control + 1) as usize);
    let mut counters = LinkedCounters::default();
    let mut events_sent = 0;
    let wall = Instant::now();
    for k in 0..steps {
        if k % rate == 0 && k > 0 && interrupted() {
            return Err(SimError::Interrupted { samples });
        }
        let t_ns = k * 1_000_000_000 / rate;
        let control = k % per_control == 0;
        if control {
            if realtime {
                let due = Duration::from_nanos(t_ns);
                if let Some(wait) = due.checked_sub(wall.elapsed()) {
                    std::thread::sleep(wait);
                }
            }
            if let Some(g) = ground.as_deref_mut() {
                g.before_cycle(sim.core_mut(), t_ns);
            }
        }
        match sim.advance(None, &mut observer) {
            Ok(Some(s)) => samples.push(s),
            Ok(None) => {}
            Err(source) => return Err(SimError::Diverged { source, samples }),
        }
        // The same end as `sim::run_interruptible`'s: hitting the scenario's ground.
        if sim.state().altitude_m() < config.ground_altitude_m {
            return Err(SimError::Ground {
                t_s: sim.time_s(),
                samples,
            });
        }
        if control {
            counters.cycles += 1;
            if let Some(g) = ground.as_deref_mut() {
                g.after_cycle(sim.core());
                for e in &sim.events()[events_sent..] {
                    g.event(e);
                }
                events_sent = sim.events().len();
                counters.dropped = g.end.dropped();
                counters.commands = g.commands;
                counters.refused = g.refused;
            }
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
    Ok((
        SimResult {
            trim: *sim.trim(),
            samples,
            final_state: *sim.state(),
            nav,
            parsers,
            events: sim.events().to_vec(),
        },
        counters,
    ))
}
