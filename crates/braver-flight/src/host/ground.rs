//! Commands from a ground station as the flight core takes them, between cycles, and the
//! watchdog of the ground station's heartbeat. Nothing here knows the wire protocol: the
//! ground link (crate braver-link, MAVLink) turns messages into [`GroundCommand`]s and hands
//! them over a wait-free queue; the host applies them with [`apply`] before a cycle and calls
//! [`LinkWatchdog::check`] with the loop's clock, so that a link loss is decided, acted on and
//! logged on the control thread, deterministically, whatever the link thread is doing.

use crate::core::autopilot::LoiterCircle;
use crate::core::controller::{Gains, Mode};
use crate::core::cycle::{ArmRefusal, FlightCore};
use crate::core::event::{Event, EventKind};
use crate::core::home::{Home, HomeRefusal};
use crate::core::mission::Mission;

/// What a ground station asks.
///
/// The mission travels inline (4 kB): boxed, it would be allocated on the link thread and freed
/// on the control thread, inside the cycle's no-allocation rule.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundCommand {
    /// Arm (refused with the reason when a sensor is unhealthy).
    Arm,
    /// Disarm: refused while [`in_flight`] unless `forced` (the operator's explicit choice to
    /// stop the motor in the air).
    Disarm {
        /// Disarm even in flight.
        forced: bool,
    },
    /// Fly the mode of this number ([`Mode::number`]), its set-points taken from the present
    /// flight (altitude, heading and airspeed as they are).
    SetMode(u8),
    /// Fly at this airspeed, m/s (in the modes that hold one).
    ChangeAirspeed(f64),
    /// Hold this altitude above home, m (cruise, loiter, return).
    ChangeAltitude(f64),
    /// Take this mission (from its first item).
    SetMission(Mission),
    /// Make this item current.
    SetCurrentItem(u16),
    /// Fly to a point and circle it, in loiter (MAVLink's DO_REPOSITION and DO_ORBIT).
    LoiterAt {
        /// The circle.
        circle: LoiterCircle,
        /// Altitude above home, m (NaN: the one held now).
        altitude_m: f64,
    },
    /// Fly with these gains.
    SetGains(Gains),
    /// Move home here ([`FlightCore::set_home`]).
    SetHome(Home),
    /// The ground station's heartbeat arrived.
    Heartbeat,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CommandRefusal {
    /// Arming refused.
    #[error("arming refused: {0}")]
    Arm(#[from] ArmRefusal),
    /// Disarming asked in flight, not forced.
    #[error("disarm refused: in flight (force to stop motor)")]
    DisarmInFlight,
    /// No such mode.
    #[error("no mode number {0} (0 level, 1 cruise, 2 auto, 3 loiter, 4 return)")]
    UnknownMode(u8),
    /// The mode holds no airspeed, or the airspeed is out of bounds.
    #[error("airspeed {0} m/s cannot be flown now (1..=60 m/s, in cruise, auto, loiter or return)")]
    Airspeed(f64),
    /// The mode holds no altitude of its own, or the altitude is out of bounds.
    #[error("altitude {0} m cannot be held now (-500..=10000 m, in cruise, loiter or return)")]
    Altitude(f64),
    /// A loiter circle too far from home (100 km) or of a radius beyond 0..=10 km.
    #[error("loiter circle out of bounds (within 100 km of home, radius 0..=10000 m)")]
    LoiterCircle,
    /// The item is beyond the mission.
    #[error("no mission item {0}")]
    NoItem(u16),
    /// The gains are out of bounds.
    #[error("gains out of bounds")]
    Gains,
    /// The home is no position, or too far from the flight's origin.
    #[error("set home refused: {0}")]
    Home(#[from] HomeRefusal),
}

/// Below this airspeed and ground speed, m/s, and [`IN_FLIGHT_ALTITUDE_M`] above home, an
/// armed airplane is on the ground: about half the Braver's stall speed, so that a breeze on
/// the ground is not taken for flight, and an altitude beyond the GPS's vertical error.
pub const IN_FLIGHT_SPEED_MPS: f64 = 3.0;
/// The altitude above home, m, from which an armed airplane is in flight.
pub const IN_FLIGHT_ALTITUDE_M: f64 = 5.0;

/// Whether the airplane is flying: armed, and moving through the air or over the ground
/// faster than [`IN_FLIGHT_SPEED_MPS`], or higher than [`IN_FLIGHT_ALTITUDE_M`] above home.
/// A sensor that gives NaN does not count as flying; the others still decide.
pub fn in_flight(core: &FlightCore) -> bool {
    let m = core.measurement();
    let ground_speed_mps = libm::hypot(m.vel_ned_mps.x, m.vel_ned_mps.y);
    core.armed()
        && (m.airspeed_mps >= IN_FLIGHT_SPEED_MPS
            || ground_speed_mps >= IN_FLIGHT_SPEED_MPS
            || m.altitude_m >= IN_FLIGHT_ALTITUDE_M)
}

/// The mode of `number` with its set-points taken from the flight as it is now: the present
/// altitude and heading, the airspeed the present mode holds (else the trim airspeed).
pub fn mode_now(core: &FlightCore, number: u8) -> Option<Mode> {
    let m = core.measurement();
    let airspeed = core
        .config()
        .mode
        .targets()
        .airspeed_mps
        .unwrap_or(core.trim().airspeed_mps);
    let altitude = core
        .config()
        .mode
        .targets()
        .altitude_m
        .unwrap_or(m.altitude_m);
    Mode::from_number(number, altitude, m.euler_rad[0], airspeed)
}

/// Applies one command to the core at loop time `t_ns` (between cycles).
pub fn apply(
    core: &mut FlightCore,
    command: &GroundCommand,
    watchdog: &mut LinkWatchdog,
    t_ns: u64,
) -> Result<(), CommandRefusal> {
    match *command {
        GroundCommand::Arm => core.request_arm(t_ns)?,
        GroundCommand::Disarm { forced } => {
            if !forced && in_flight(core) {
                return Err(CommandRefusal::DisarmInFlight);
            }
            core.disarm(t_ns)
        }
        GroundCommand::SetMode(n) => {
            let mode = mode_now(core, n).ok_or(CommandRefusal::UnknownMode(n))?;
            core.set_mode(mode);
        }
        GroundCommand::ChangeAirspeed(v) => {
            if !(v.is_finite() && (1.0..=60.0).contains(&v)) {
                return Err(CommandRefusal::Airspeed(v));
            }
            let mode = match core.config().mode {
                Mode::Level { .. } => return Err(CommandRefusal::Airspeed(v)),
                Mode::Cruise {
                    altitude_m,
                    heading_rad,
                    ..
                } => Mode::Cruise {
                    altitude_m,
                    heading_rad,
                    airspeed_mps: v,
                },
                Mode::Auto { .. } => Mode::Auto { airspeed_mps: v },
                Mode::Loiter { altitude_m, .. } => Mode::Loiter {
                    altitude_m,
                    airspeed_mps: v,
                },
                Mode::Return { altitude_m, .. } => Mode::Return {
                    altitude_m,
                    airspeed_mps: v,
                },
            };
            core.set_mode(mode);
        }
        GroundCommand::ChangeAltitude(h) => {
            if !(h.is_finite() && (-500.0..=10_000.0).contains(&h)) {
                return Err(CommandRefusal::Altitude(h));
            }
            let mode = match core.config().mode {
                Mode::Cruise {
                    heading_rad,
                    airspeed_mps,
                    ..
                } => Mode::Cruise {
                    altitude_m: h,
                    heading_rad,
                    airspeed_mps,
                },
                Mode::Loiter { airspeed_mps, .. } => Mode::Loiter {
                    altitude_m: h,
                    airspeed_mps,
                },
                Mode::Return { airspeed_mps, .. } => Mode::Return {
                    altitude_m: h,
                    airspeed_mps,
                },
                Mode::Level { .. } | Mode::Auto { .. } => return Err(CommandRefusal::Altitude(h)),
            };
            core.set_mode(mode);
        }
        GroundCommand::SetMission(ref mission) => core.set_mission(mission),
        GroundCommand::LoiterAt { circle, altitude_m } => {
            let c = circle;
            let far = c
                .center_ne_m
                .iter()
                .any(|x| !(x.is_finite() && x.abs() <= 100_000.0));
            if far || !(c.radius_m.is_finite() && (0.0..=10_000.0).contains(&c.radius_m)) {
                return Err(CommandRefusal::LoiterCircle);
            }
            let mut mode = mode_now(core, 3).ok_or(CommandRefusal::UnknownMode(3))?;
            if let Mode::Loiter {
                altitude_m: ref mut h,
                ..
            } = mode
            {
                if altitude_m.is_finite() {
                    if !(-500.0..=10_000.0).contains(&altitude_m) {
                        return Err(CommandRefusal::Altitude(altitude_m));
                    }
                    *h = altitude_m;
                }
            }
            core.set_mode(mode);
            core.loiter_at(c);
        }
        GroundCommand::SetCurrentItem(i) => {
            if !core.set_current_item(usize::from(i)) {
                return Err(CommandRefusal::NoItem(i));
            }
        }
        GroundCommand::SetGains(g) => {
            if g.guidance.check().is_err() {
                return Err(CommandRefusal::Gains);
            }
            core.set_gains(g);
        }
        GroundCommand::SetHome(h) => core.set_home(h)?,
        GroundCommand::Heartbeat => watchdog.heartbeat(t_ns),
    }
    Ok(())
}

/// A ground link as the onboard loop sees it ([`crate::host::onboard::Onboard::set_ground`]):
/// called on the control thread, so an implementation must neither wait, lock nor allocate (the
/// link crate's is a pair of wait-free queues).
pub trait GroundHook: Send {
    /// Before the cycle at `t_ns`: apply the commands that arrived, check the watchdog.
    fn before_cycle(&mut self, core: &mut FlightCore, t_ns: u64);
    /// After the cycle: hand over what the ground should see.
    fn after_cycle(&mut self, core: &FlightCore);
    /// An event of the flight (mode changes, failsafes, ...), for the ground.
    fn event(&mut self, e: &Event);
}

/// What to do when the ground station falls silent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkLossAction {
    /// Fly home and circle over it.
    Return,
    /// Circle where the loss happened.
    Loiter,
    /// Carry on (log it only).
    Continue,
}

/// The ground station's heartbeat watchdog: armed by the first heartbeat (no ground station,
/// no loss), lost when none came for `timeout_s`, regained with the next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkWatchdog {
    /// Silence that counts as a loss, s.
    pub timeout_s: f64,
    /// What to do then.
    pub action: LinkLossAction,
    last_ns: Option<u64>,
    lost: bool,
}

impl LinkWatchdog {
    /// A watchdog with the time-out and action.
    pub fn new(timeout_s: f64, action: LinkLossAction) -> Self {
        Self {
            timeout_s,
            action,
            last_ns: None,
            lost: false,
        }
    }

    /// A heartbeat at `t_ns`.
    pub fn heartbeat(&mut self, t_ns: u64) {
        self.last_ns = Some(t_ns);
    }

    /// Whether the link is lost now.
    pub fn lost(&self) -> bool {
        self.lost
    }

    /// Once per cycle at `t_ns`: on a loss, logs it and flies the action; on the heartbeat's
    /// return, logs that (the mode stays what the action made it until the ground changes it).
    pub fn check(&mut self, core: &mut FlightCore, t_ns: u64) {
        let Some(last) = self.last_ns else { return };
        let silence_s = t_ns.saturating_sub(last) as f64 / 1e9;
        let lost = silence_s >= self.timeout_s;
        if lost == self.lost {
            return;
        }
        self.lost = lost;
        core.note_event(Event {
            t_ns,
            kind: if lost {
                EventKind::LinkLost
            } else {
                EventKind::LinkRegained
            },
            source: None,
            value: if lost { silence_s } else { f64::NAN },
        });
        if lost {
            let number = match self.action {
                LinkLossAction::Return => Some(4),
                LinkLossAction::Loiter => Some(3),
                LinkLossAction::Continue => None,
            };
            if let Some(mode) = number.and_then(|n| mode_now(core, n)) {
                core.set_mode(mode);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::cycle::{CoreConfig, Start};
    use crate::core::measurement::{Measurement, Source, SourceTimes};
    use braver_dynamics::Aircraft;
    use braver_dynamics::trim::{TrimRequest, trim};
    use nalgebra::Vector3;

    fn core() -> FlightCore {
        let aircraft = Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
        FlightCore::new(
            aircraft,
            t,
            CoreConfig {
                mode: Mode::Cruise {
                    altitude_m: 50.0,
                    heading_rad: 0.0,
                    airspeed_mps: 7.0,
                },
                gains: Gains::default(),
                home: Default::default(),
                failsafe: Default::default(),
                pitot: Default::default(),
                static_pressure_pa: 98_800.0,
                period_ns: 10_000_000,
                start: Start::Disarmed,
                estimator: Default::default(),
                rc: None,
            },
        )
    }

    #[test]
    fn arming_is_refused_naming_the_unhealthy_sensor_and_commands_are_bounded() {
        let mut c = core();
        let mut w = LinkWatchdog::new(5.0, LinkLossAction::Return);
        // On the ground, no sample yet: the GPS is the first unhealthy source.
        let e = apply(&mut c, &GroundCommand::Arm, &mut w, 0).unwrap_err();
        assert_eq!(e, CommandRefusal::Arm(ArmRefusal::Unhealthy(Source::Gps)));
        assert_eq!(e.to_string(), "arming refused: gps is not healthy");
        assert!(!c.armed());
        assert_eq!(
            apply(&mut c, &GroundCommand::SetMode(7), &mut w, 0),
            Err(CommandRefusal::UnknownMode(7))
        );
        for v in [f64::NAN, 0.0, 1e308] {
            assert!(matches!(
                apply(&mut c, &GroundCommand::ChangeAirspeed(v), &mut w, 0),
                Err(CommandRefusal::Airspeed(_))
            ));
        }
        assert_eq!(
            apply(&mut c, &GroundCommand::SetCurrentItem(0), &mut w, 0),
            Err(CommandRefusal::NoItem(0))
        );
        apply(&mut c, &GroundCommand::ChangeAltitude(80.0), &mut w, 0).unwrap();
        apply(&mut c, &GroundCommand::SetMode(3), &mut w, 0).unwrap();
        assert_eq!(
            c.config().mode,
            Mode::Loiter {
                altitude_m: 80.0,
                airspeed_mps: 7.0
            }
        );
    }

    /// A measurement at `t_ns`, flying north at `airspeed_mps` and `altitude_m` over home.
    fn flying(t_ns: u64, airspeed_mps: f64, altitude_m: f64) -> Measurement {
        Measurement {
            t_ns,
            sources: SourceTimes {
                last_good_ns: [Some(t_ns); 3],
            },
            euler_rad: Vector3::zeros(),
            omega_body_radps: Vector3::zeros(),
            altitude_m,
            climb_rate_mps: 0.0,
            airspeed_mps,
            rotor_speed_radps: 0.0,
            specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.81),
            pos_ned_m: Vector3::new(0.0, 0.0, -altitude_m),
            vel_ned_mps: Vector3::new(airspeed_mps, 0.0, 0.0),
        }
    }

    /// A core started in flight, after one cycle on `m`.
    fn started(m: &Measurement) -> FlightCore {
        let on_ground = core();
        let mut config = *on_ground.config();
        config.start = Start::InFlight;
        let aircraft = on_ground.controller().aircraft().clone();
        let mut c = FlightCore::new(aircraft, *on_ground.trim(), config);
        c.cycle_measured(m, false);
        c
    }

    #[test]
    fn disarming_in_flight_is_refused_unless_forced() {
        let mut w = LinkWatchdog::new(5.0, LinkLossAction::Return);
        let mut c = started(&flying(10_000_000, 7.0, 50.0));
        assert!(c.armed() && in_flight(&c));
        let e = apply(&mut c, &GroundCommand::Disarm { forced: false }, &mut w, 0).unwrap_err();
        assert_eq!(e, CommandRefusal::DisarmInFlight);
        assert!(e.to_string().starts_with("disarm refused: in flight"));
        assert!(c.armed());
        apply(&mut c, &GroundCommand::Disarm { forced: true }, &mut w, 0).unwrap();
        assert!(!c.armed());
        // On the ground (still, at home's altitude) a plain disarm is taken.
        let mut c = started(&flying(10_000_000, 0.0, 0.0));
        assert!(c.armed() && !in_flight(&c));
        apply(&mut c, &GroundCommand::Disarm { forced: false }, &mut w, 0).unwrap();
        assert!(!c.armed());
    }

    #[test]
    fn loiter_at_flies_the_circle_asked_at_its_altitude() {
        let mut w = LinkWatchdog::new(5.0, LinkLossAction::Return);
        let mut c = started(&flying(10_000_000, 7.0, 50.0));
        let circle = LoiterCircle {
            center_ne_m: [300.0, -200.0],
            radius_m: 60.0,
            clockwise: false,
        };
        let cmd = GroundCommand::LoiterAt {
            circle,
            altitude_m: 70.0,
        };
        apply(&mut c, &cmd, &mut w, 0).unwrap();
        assert_eq!(
            c.config().mode,
            Mode::Loiter {
                altitude_m: 70.0,
                airspeed_mps: 7.0
            }
        );
        c.cycle_measured(&flying(20_000_000, 7.0, 50.0), false);
        assert_eq!(c.autopilot().loiter_circle(), &circle);
        assert!(c.autopilot().guided());
        // The guidance steers for the circle 360 m away, not where loiter was entered.
        assert!(c.autopilot().output().distance_m > 300.0);
        let far = GroundCommand::LoiterAt {
            circle: LoiterCircle {
                center_ne_m: [f64::NAN, 0.0],
                ..circle
            },
            altitude_m: f64::NAN,
        };
        assert_eq!(
            apply(&mut c, &far, &mut w, 0),
            Err(CommandRefusal::LoiterCircle)
        );
    }

    #[test]
    fn the_watchdog_waits_for_a_first_heartbeat_then_acts_at_its_time_out() {
        let mut c = core();
        let mut w = LinkWatchdog::new(3.0, LinkLossAction::Return);
        let s = 1_000_000_000u64;
        // No ground station ever: no loss however long.
        w.check(&mut c, 100 * s);
        assert!(!w.lost());
        apply(&mut c, &GroundCommand::Heartbeat, &mut w, 100 * s).unwrap();
        w.check(&mut c, 103 * s - 1);
        assert!(!w.lost());
        w.check(&mut c, 103 * s);
        assert!(w.lost());
        assert_eq!(c.config().mode.number(), 4);
        let kinds: Vec<_> = std::iter::from_fn(|| c.pop_event())
            .map(|e| e.kind)
            .collect();
        assert_eq!(kinds, [EventKind::LinkLost, EventKind::ModeChanged]);
        apply(&mut c, &GroundCommand::Heartbeat, &mut w, 104 * s).unwrap();
        w.check(&mut c, 104 * s);
        assert!(!w.lost());
        assert_eq!(c.pop_event().map(|e| e.kind), Some(EventKind::LinkRegained));
    }
}
