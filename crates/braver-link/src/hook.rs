//! The link's side in the control loop ([`braver_flight::host::ground::GroundHook`]): before a
//! cycle the ground commands that arrived are applied to the core and the heartbeat watchdog is
//! checked on the loop's clock; after it a snapshot goes to the link thread. The simulator and
//! `braver fly` both use this one type.

use crate::snapshot::{LoopEnd, Snapshot};
use braver_flight::FlightCore;
use braver_flight::core::health::Event;
use braver_flight::host::ground::{GroundHook, LinkWatchdog, apply};

/// The loop's side of a ground link.
#[derive(Debug)]
pub struct LoopSide {
    /// The queues to and from the link thread.
    pub end: LoopEnd,
    /// The heartbeat watchdog and its action.
    pub watchdog: LinkWatchdog,
    /// Ground commands applied (heartbeats included).
    pub commands: u64,
    /// Commands refused.
    pub refused: u64,
}

impl LoopSide {
    /// The loop's side of the queues `end`, with `watchdog`.
    pub fn new(end: LoopEnd, watchdog: LinkWatchdog) -> Self {
        Self {
            end,
            watchdog,
            commands: 0,
            refused: 0,
        }
    }
}

impl GroundHook for LoopSide {
    fn before_cycle(&mut self, core: &mut FlightCore, t_ns: u64) {
        while let Some((token, command)) = self.end.command() {
            self.commands += 1;
            let outcome = apply(core, &command, &mut self.watchdog, t_ns).err();
            self.refused += u64::from(outcome.is_some());
            if token != 0 {
                self.end.outcome(token, outcome);
            }
        }
        self.watchdog.check(core, t_ns);
    }

    fn after_cycle(&mut self, core: &FlightCore) {
        self.end.publish(&Snapshot::of(core));
    }

    fn event(&mut self, e: &Event) {
        self.end.event(e);
    }
}
