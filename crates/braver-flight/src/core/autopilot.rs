//! The guided modes: what auto, loiter and return fly each cycle. Auto walks the mission
//! ([`crate::core::mission::Sequencer`]) and flies each leg with L1 guidance
//! ([`crate::core::guidance`]) at the item's altitude and airspeed; loiter circles the point where
//! it was entered; return circles home (the L1 capture flies it there first). The guidance's
//! lateral acceleration becomes the bank the flight controller flies
//! ([`crate::core::controller::Targets::bank_rad`]).
//!
//! Loiter circles are never tighter than 1.5 turn radii of the airplane at the airspeed flown
//! and the bank limit ([`crate::core::guidance::turn_radius_m`]): the circle needs bank to spare to
//! correct its radial error.

use crate::core::controller::{Gains, Mode, Targets};
use crate::core::guidance::{self, GuidanceOutput};
use crate::core::home::{Home, HomeOffset};
use crate::core::measurement::Measurement;
use crate::core::mission::{Leg, Mission, MissionItem, Reached, Sequencer};

/// The share of the bank limit's turn radius below which no circle is flown.
pub const MIN_RADIUS_TURN_RADII: f64 = 1.5;

/// The circle loiter flies: where it was entered (the guidance's radius, clockwise) unless the
/// ground gave another ([`Autopilot::loiter_at`]: "go there and circle", MAVLink's
/// DO_REPOSITION and DO_ORBIT).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoiterCircle {
    /// Centre, m north and east of home.
    pub center_ne_m: [f64; 2],
    /// Radius, m (0: the guidance's loiter radius).
    pub radius_m: f64,
    /// Clockwise seen from above.
    pub clockwise: bool,
}

/// The state of the guided modes across cycles, and the mission they fly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Autopilot {
    mission: Mission,
    sequencer: Sequencer,
    mode_number: Option<u8>,
    loiter: LoiterCircle,
    asked: Option<LoiterCircle>,
    guided: bool,
    output: GuidanceOutput,
    altitude_m: f64,
    home: HomeOffset,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            mission: Mission::new(),
            sequencer: Sequencer::default(),
            mode_number: None,
            loiter: LoiterCircle {
                center_ne_m: [0.0; 2],
                radius_m: 0.0,
                clockwise: true,
            },
            asked: None,
            guided: false,
            output: GuidanceOutput::default(),
            altitude_m: f64::NAN,
            home: HomeOffset::default(),
        }
    }
}

impl Autopilot {
    /// The mission flown in auto.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// Takes a new mission (between cycles), restarting it from its first item.
    pub fn set_mission(&mut self, mission: &Mission) {
        self.mission = *mission;
        self.sequencer.restart();
    }

    /// Moves home (between cycles): return circles it, a mission's return to launch flies to
    /// it, and the items' altitudes, above home, follow its height.
    pub fn set_home(&mut self, home: HomeOffset) {
        self.home = home;
        self.sequencer.set_home_ne(home.ne_m);
    }

    /// Where home is about the navigation origin.
    pub fn home(&self) -> &HomeOffset {
        &self.home
    }

    /// The current item's index (the mission's length when done).
    pub fn current_item(&self) -> usize {
        self.sequencer.current()
    }

    /// Makes `index` the current item; false (and no change) beyond the mission.
    pub fn set_current_item(&mut self, index: usize) -> bool {
        if index >= self.mission.len() {
            return false;
        }
        self.sequencer.set_current(index);
        true
    }

    /// Loiter circles `c` from the next cycle flown in loiter (between cycles; the L1 capture
    /// flies the airplane to it first).
    pub fn loiter_at(&mut self, c: LoiterCircle) {
        self.asked = Some(c);
    }

    /// Whether loiter flies a circle the ground asked ([`Autopilot::loiter_at`]) rather than
    /// where it was entered: ArduPlane's GUIDED on the ground link.
    pub fn guided(&self) -> bool {
        self.guided
    }

    /// The circle loiter flies now.
    pub fn loiter_circle(&self) -> &LoiterCircle {
        &self.loiter
    }

    /// The last guidance step's figures (zero outside the guided modes).
    pub fn output(&self) -> &GuidanceOutput {
        &self.output
    }

    /// The targets of a guided `mode` this cycle: `base` (the mode's own) with the guidance's
    /// bank, and in auto the item's altitude and airspeed; a waypoint reached this cycle is
    /// returned. Other modes leave `base` as it is.
    pub fn targets(
        &mut self,
        mode: &Mode,
        base: Targets,
        gains: &Gains,
        home: &Home,
        m: &Measurement,
    ) -> (Targets, Option<Reached>) {
        let pos = [m.pos_ned_m.x, m.pos_ned_m.y];
        let entered = self.mode_number != Some(mode.number());
        if !matches!(mode, Mode::Loiter { .. }) {
            // A circle asked for a loiter that another mode replaced is not flown later.
            self.asked = None;
            self.guided = false;
        }
        self.mode_number = Some(mode.number());
        let p = &gains.guidance;
        let mut targets = base;
        let airspeed = base.airspeed_mps.unwrap_or(m.airspeed_mps);
        let (leg, reached) = match *mode {
            Mode::Level { .. } | Mode::Cruise { .. } => {
                self.output = GuidanceOutput::default();
                return (base, None);
            }
            Mode::Loiter { .. } => {
                if entered {
                    self.loiter = LoiterCircle {
                        center_ne_m: pos,
                        radius_m: 0.0,
                        clockwise: true,
                    };
                    self.guided = false;
                }
                if let Some(c) = self.asked.take() {
                    self.loiter = c;
                    self.guided = true;
                }
                let leg = Leg::Circle {
                    center_ne_m: self.loiter.center_ne_m,
                    radius_m: if self.loiter.radius_m > 0.0 {
                        self.loiter.radius_m
                    } else {
                        p.loiter_radius_m
                    },
                    clockwise: self.loiter.clockwise,
                };
                (leg, None)
            }
            Mode::Return { .. } => {
                let leg = Leg::Circle {
                    center_ne_m: self.home.ne_m,
                    radius_m: p.loiter_radius_m,
                    clockwise: true,
                };
                (leg, None)
            }
            Mode::Auto { .. } => {
                if entered {
                    // The track to the current item starts where auto was engaged.
                    self.sequencer.set_current(self.sequencer.current());
                    self.altitude_m = m.altitude_m;
                }
                let (leg, item, reached) = self.sequencer.step(
                    &self.mission,
                    home,
                    p.acceptance_radius_m,
                    p.loiter_radius_m,
                    pos,
                    m.t_ns,
                );
                self.apply_item(item.as_ref(), &mut targets);
                (leg, reached)
            }
        };
        let flown_airspeed = targets.airspeed_mps.unwrap_or(airspeed);
        let vel = guidance::steering_velocity(
            [m.vel_ned_mps.x, m.vel_ned_mps.y],
            m.euler_rad[0],
            flown_airspeed,
        );
        self.output = match leg {
            Leg::Track { from_ne_m, to_ne_m } => guidance::track(p, from_ne_m, to_ne_m, pos, vel),
            Leg::Circle {
                center_ne_m,
                radius_m,
                clockwise,
            } => {
                let r_min = MIN_RADIUS_TURN_RADII
                    * guidance::turn_radius_m(flown_airspeed, gains.bank_limit_rad);
                let radius = if radius_m > 0.0 {
                    radius_m
                } else {
                    p.loiter_radius_m
                };
                guidance::circle(p, center_ne_m, radius.max(r_min), clockwise, pos, vel)
            }
        };
        targets.bank_rad = Some(self.output.bank_rad());
        targets.heading_rad = self.output.nav_bearing_rad;
        targets.steer_heading = true;
        (targets, reached)
    }

    /// Auto's altitude and airspeed from the current item (an item without an altitude keeps
    /// the last one; without an airspeed, the mode's).
    fn apply_item(&mut self, item: Option<&MissionItem>, targets: &mut Targets) {
        if let Some(item) = item {
            if item.altitude_m.is_finite() {
                // Above home; the controller holds altitudes above the origin.
                self.altitude_m = item.altitude_m + self.home.up_m;
            }
            if item.airspeed_mps.is_finite() {
                targets.airspeed_mps = Some(item.airspeed_mps);
            }
        }
        targets.altitude_m = self.altitude_m.is_finite().then_some(self.altitude_m);
    }
}
