//! A simulation with a ground link: the loop of [`crate::run::run`] with, at every control
//! instant, the ground commands that arrived applied to the flight core first
//! ([`braver_flight::host::ground::apply`]), the heartbeat watchdog checked on simulated time, and
//! a snapshot and the new events handed to the link after the cycle, all through the link's
//! wait-free queues ([`braver_link::snapshot::LoopEnd`]). The link thread may be slow, blocked
//! or gone: the loop never waits on it. With `realtime` the loop is paced to the wall clock
//! (a person is watching); without, it runs as fast as it can, and the watchdog's time-out
//! counts simulated seconds.

use crate::config::{ControlTick, SimConfig, SimError, SimResult};
use crate::run::{RunHooks, run_kept};
use crate::simulator::Simulator;
use braver_dynamics::Aircraft;
use braver_flight::host::ground::GroundHook;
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
/// `interrupted` is asked every simulated second. The samples are kept (see
/// [`crate::run::run_kept`]); [`LinkHooks`] with [`crate::run::run_streamed`] streams them.
pub fn run_linked(
    aircraft: &Aircraft,
    config: &SimConfig,
    ground: Option<&mut GroundSide>,
    realtime: bool,
    observer: impl FnMut(&ControlTick<'_>),
    interrupted: impl FnMut() -> bool,
) -> Result<(SimResult, LinkedCounters), SimError> {
    let mut hooks = LinkHooks::new(ground, realtime, interrupted);
    let result = run_kept(aircraft, config, observer, &mut hooks)?;
    Ok((result, hooks.counters))
}

/// The loop's side of a linked run: ground commands before each control cycle, the snapshot
/// and the new events after it, the wall-clock pacing.
pub struct LinkHooks<'g, F> {
    ground: Option<&'g mut GroundSide>,
    realtime: bool,
    wall: Instant,
    events_sent: usize,
    interrupted: F,
    /// What the run did besides the flight.
    pub counters: LinkedCounters,
}

impl<'g, F: FnMut() -> bool> LinkHooks<'g, F> {
    /// Hooks for `ground` (none: no link), paced to the wall clock from now if `realtime`.
    pub fn new(ground: Option<&'g mut GroundSide>, realtime: bool, interrupted: F) -> Self {
        Self {
            ground,
            realtime,
            wall: Instant::now(),
            events_sent: 0,
            interrupted,
            counters: LinkedCounters::default(),
        }
    }
}

impl<F: FnMut() -> bool> RunHooks for LinkHooks<'_, F> {
    fn interrupted(&mut self) -> bool {
        (self.interrupted)()
    }

    fn before_cycle(&mut self, sim: &mut Simulator, t_ns: u64) {
        if self.realtime {
            let due = Duration::from_nanos(t_ns);
            if let Some(wait) = due.checked_sub(self.wall.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        if let Some(g) = self.ground.as_deref_mut() {
            g.before_cycle(sim.core_mut(), t_ns);
        }
    }

    fn after_cycle(&mut self, sim: &Simulator) {
        self.counters.cycles += 1;
        if let Some(g) = self.ground.as_deref_mut() {
            g.after_cycle(sim.core());
            for e in &sim.events()[self.events_sent..] {
                g.event(e);
            }
            self.events_sent = sim.events().len();
            self.counters.dropped = g.end.dropped();
            self.counters.commands = g.commands;
            self.counters.refused = g.refused;
        }
    }
}
