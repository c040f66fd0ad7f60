//! The safety pilot's part of the control cycle ([`crate::core::rc`]): reading the RC link
//! and its events, the stabilised mode's targets, the RC-loss action, and the bumpless fade
//! between what drives the surfaces.

use super::FlightCore;
use crate::core::controller::{Mode, Targets};
use crate::core::event::{Event, EventKind};
use crate::core::measurement::Measurement;
use crate::core::rc::{Drive, RcLink, RcLossAction, RcMode};
use braver_dynamics::Controls;

impl FlightCore {
    /// Fades a change of the surfaces' source in (bumpless, [`crate::core::rc`]); only with an
    /// RC receiver, so that a flight without one is what it always was.
    pub(super) fn fade(&mut self, controls: Controls, drive: Drive) -> Controls {
        let Some(link) = &self.rc else {
            return controls;
        };
        if drive != self.drive {
            let from = self.drive;
            self.drive = drive;
            if drive.is_controller() && from != Drive::Fixed {
                let cycles = (link.config().transition_s * 1e9 / self.config.period_ns as f64)
                    .round() as u32;
                self.transition.start(&self.controls, &controls, cycles);
            } else {
                self.transition.cancel();
            }
        }
        self.transition.apply(controls)
    }

    /// Reads the RC receiver's bytes; the mode its switch selects while the link is healthy.
    pub(super) fn update_rc(&mut self, t_ns: u64, bytes: &[u8]) -> Option<RcMode> {
        let link = self.rc.as_mut()?;
        let change = link.update(t_ns, bytes);
        let mode = link.mode();
        let last_age_s = link.last_good_age_s(t_ns);
        for (happened, kind, value) in [
            (change.lost, EventKind::RcLost, last_age_s),
            (change.regained, EventKind::RcRegained, f64::NAN),
            (
                change.mode.is_some(),
                EventKind::RcModeChanged,
                change.mode.map_or(f64::NAN, |m| f64::from(m.number())),
            ),
        ] {
            if happened {
                self.events.push(Event {
                    t_ns,
                    kind,
                    source: None,
                    value,
                });
            }
        }
        mode
    }

    /// The stabilised mode's targets: bank and pitch from the sticks, the throttle stick.
    pub(super) fn fbwa_targets(&self) -> Targets {
        let s = self.rc.as_ref().map(|l| *l.sticks()).unwrap_or_default();
        let g = &self.config.gains;
        Targets {
            altitude_m: None,
            heading_rad: f64::NAN,
            steer_heading: false,
            airspeed_mps: None,
            bank_rad: Some(s.roll * g.bank_limit_rad),
            pitch_rad: Some(self.trim.theta_rad + s.pitch * g.pitch_limit_rad),
            throttle: Some(s.throttle),
        }
    }

    /// The stabilised mode's rudder: the yaw stick about the trim rudder.
    pub(super) fn fbwa_rudder(&self) -> f64 {
        let s = self.rc.as_ref().map(|l| *l.sticks()).unwrap_or_default();
        let travel = self.travel_rad.z;
        (self.trim.controls.rudder_rad + s.yaw * travel).clamp(-travel, travel)
    }

    /// What flies while the RC link is lost (`rc.loss_action`).
    pub(super) fn rc_loss_targets(&mut self, m: &Measurement) -> Targets {
        let action = self.rc.as_ref().map(|l| l.config().loss_action);
        match action {
            Some(RcLossAction::Return) => {
                // The configured altitude and airspeed where the mode has them.
                let (alt, v) = self.config.mode.held_altitude_airspeed();
                let (altitude_m, airspeed_mps) = (
                    alt.unwrap_or(m.altitude_m),
                    v.unwrap_or(self.trim.airspeed_mps),
                );
                let mode = Mode::Return {
                    altitude_m,
                    airspeed_mps,
                };
                let (targets, _) = self.autopilot.targets(
                    &mode,
                    mode.targets(),
                    &self.config.gains,
                    &self.config.home,
                    m,
                );
                targets
            }
            Some(RcLossAction::Glide) => Targets {
                throttle: Some(0.0),
                ..Mode::Level {
                    heading_rad: m.euler_rad[0],
                }
                .targets()
            },
            Some(RcLossAction::Continue) | None => self.targets(m),
        }
    }

    /// The RC link, if there is a receiver.
    pub fn rc(&self) -> Option<&RcLink> {
        self.rc.as_ref()
    }

    /// What drove the surfaces in the last cycle.
    pub fn drive(&self) -> Drive {
        self.drive
    }

    /// The RC bits of the failsafe flags ([`crate::core::health::flags`]).
    pub(super) fn rc_flags(&self) -> u8 {
        use crate::core::health::flags;
        let lost = self.rc.as_ref().is_some_and(|l| !l.healthy());
        let pilot = matches!(self.drive, Drive::Manual | Drive::Fbwa);
        (if lost { flags::RC_LOST } else { 0 }) | (if pilot { flags::RC_OVERRIDE } else { 0 })
    }
}
