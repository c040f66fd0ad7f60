//! Missions: the MAVLink mission items Braver flies (MAV_CMD_NAV_WAYPOINT 16,
//! NAV_LOITER_UNLIM 17, NAV_LOITER_TIME 19, NAV_RETURN_TO_LAUNCH 20, as the MAVLink common
//! message set defines them), a fixed-capacity store of them, and the sequencer that walks
//! through them in flight.
//!
//! Positions are geodetic (latitude and longitude in degrees, altitude in metres above home:
//! MAVLink's MAV_FRAME_GLOBAL_RELATIVE_ALT); the sequencer turns them into metres north and east
//! of [`Home`]. The store is an array, never a heap vector, so taking a new mission between
//! cycles and flying it allocate nothing.

use crate::core::home::Home;

/// The most items a mission holds.
pub const MAX_MISSION_ITEMS: usize = 64;

/// What an item asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavCommand {
    /// Fly to the point (MAV_CMD_NAV_WAYPOINT, 16).
    Waypoint,
    /// Circle the point until told otherwise (MAV_CMD_NAV_LOITER_UNLIM, 17).
    LoiterUnlimited,
    /// Circle the point for a time, then go on (MAV_CMD_NAV_LOITER_TIME, 19).
    LoiterTime,
    /// Fly home and circle over it (MAV_CMD_NAV_RETURN_TO_LAUNCH, 20).
    ReturnToLaunch,
}

impl NavCommand {
    /// The MAV_CMD number.
    pub fn mav_cmd(self) -> u16 {
        match self {
            NavCommand::Waypoint => 16,
            NavCommand::LoiterUnlimited => 17,
            NavCommand::LoiterTime => 19,
            NavCommand::ReturnToLaunch => 20,
        }
    }

    /// The command of a MAV_CMD number, if Braver flies it.
    pub fn from_mav_cmd(cmd: u16) -> Option<NavCommand> {
        Some(match cmd {
            16 => NavCommand::Waypoint,
            17 => NavCommand::LoiterUnlimited,
            19 => NavCommand::LoiterTime,
            20 => NavCommand::ReturnToLaunch,
            _ => return None,
        })
    }
}

/// MAV_CMD_DO_CHANGE_SPEED: in a mission file or upload, it sets the airspeed of the items that
/// follow it (folded into them; it is not stored as an item of its own).
pub const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;

/// One mission item.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionItem {
    /// What to do.
    pub command: NavCommand,
    /// Latitude, degrees (unused by return to launch).
    pub lat_deg: f64,
    /// Longitude, degrees (unused by return to launch).
    pub lon_deg: f64,
    /// Altitude above home, m (NaN: keep the current altitude set-point).
    pub altitude_m: f64,
    /// Airspeed to fly, m/s (NaN: the mode's).
    pub airspeed_mps: f64,
    /// Acceptance radius of a waypoint, m (0: the guidance default).
    pub acceptance_radius_m: f64,
    /// Loiter radius, m, positive clockwise seen from above, negative counter-clockwise (0: the
    /// guidance default, clockwise).
    pub loiter_radius_m: f64,
    /// Loiter time, s (NAV_LOITER_TIME only).
    pub loiter_time_s: f64,
}

impl MissionItem {
    /// A waypoint at a latitude, longitude and altitude with the default acceptance radius.
    pub fn waypoint(lat_deg: f64, lon_deg: f64, altitude_m: f64) -> Self {
        Self {
            command: NavCommand::Waypoint,
            lat_deg,
            lon_deg,
            altitude_m,
            airspeed_mps: f64::NAN,
            acceptance_radius_m: 0.0,
            loiter_radius_m: 0.0,
            loiter_time_s: 0.0,
        }
    }

    /// Checks the item's fields, naming the first one out of bounds.
    pub fn check(&self) -> Result<(), String> {
        let bad = |field: &str, v: f64, what: &str| {
            Err(format!(
                "{field}: {what}, got {}",
                braver_dynamics::toml_location::show_number(v)
            ))
        };
        if self.command != NavCommand::ReturnToLaunch {
            if !(self.lat_deg.is_finite() && self.lat_deg.abs() <= 89.0) {
                return bad("latitude", self.lat_deg, "must be within ±89°");
            }
            if !(self.lon_deg.is_finite() && self.lon_deg.abs() <= 180.0) {
                return bad("longitude", self.lon_deg, "must be within ±180°");
            }
        }
        if !(self.altitude_m.is_nan() || (-500.0..=10_000.0).contains(&self.altitude_m)) {
            return bad(
                "altitude",
                self.altitude_m,
                "must be within -500..=10000 m above home",
            );
        }
        if !(self.airspeed_mps.is_nan() || (1.0..=60.0).contains(&self.airspeed_mps)) {
            return bad("airspeed", self.airspeed_mps, "must be within 1..=60 m/s");
        }
        if !(0.0..=10_000.0).contains(&self.acceptance_radius_m) {
            return bad(
                "acceptance radius",
                self.acceptance_radius_m,
                "must be within 0..=10000 m",
            );
        }
        if !(self.loiter_radius_m.is_finite() && self.loiter_radius_m.abs() <= 10_000.0) {
            return bad(
                "loiter radius",
                self.loiter_radius_m,
                "must be within ±10000 m",
            );
        }
        if !(0.0..=86_400.0).contains(&self.loiter_time_s) {
            return bad(
                "loiter time",
                self.loiter_time_s,
                "must be within 0..=86400 s",
            );
        }
        Ok(())
    }
}

/// MAV_FRAME_GLOBAL: altitude above mean sea level.
pub const MAV_FRAME_GLOBAL: u8 = 0;
/// MAV_FRAME_MISSION: no position (commands such as DO_CHANGE_SPEED).
pub const MAV_FRAME_MISSION: u8 = 2;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above home.
pub const MAV_FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// MAV_FRAME_GLOBAL_INT: as MAV_FRAME_GLOBAL.
pub const MAV_FRAME_GLOBAL_INT: u8 = 5;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: as MAV_FRAME_GLOBAL_RELATIVE_ALT.
pub const MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: u8 = 6;

/// A mission item as MAVLink carries it (MISSION_ITEM_INT, a `.plan` SimpleItem, a line of a
/// `QGC WPL 110` file): command, frame, param1..4, latitude, longitude, altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireItem {
    /// MAV_CMD.
    pub command: u16,
    /// MAV_FRAME.
    pub frame: u8,
    /// param1..param4 (NaN where absent).
    pub params: [f64; 4],
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude in the frame's reference, m.
    pub altitude_m: f64,
}

impl WireItem {
    /// The wire form of a stored item (frame MAV_FRAME_GLOBAL_RELATIVE_ALT).
    pub fn from_item(item: &MissionItem) -> Self {
        let params = match item.command {
            NavCommand::Waypoint => [0.0, item.acceptance_radius_m, 0.0, f64::NAN],
            NavCommand::LoiterUnlimited => [0.0, 0.0, item.loiter_radius_m, f64::NAN],
            NavCommand::LoiterTime => [item.loiter_time_s, 0.0, item.loiter_radius_m, f64::NAN],
            NavCommand::ReturnToLaunch => [0.0; 4],
        };
        Self {
            command: item.command.mav_cmd(),
            frame: MAV_FRAME_GLOBAL_RELATIVE_ALT,
            params,
            lat_deg: item.lat_deg,
            lon_deg: item.lon_deg,
            altitude_m: item.altitude_m,
        }
    }
}

/// Builds a mission from wire items in order: nav items become [`MissionItem`]s (altitude made
/// relative to home), DO_CHANGE_SPEED sets the airspeed of the nav items after it; any other
/// command is refused, naming it.
#[derive(Debug, Clone, Copy, Default)]
pub struct MissionBuilder {
    mission: Mission,
    airspeed_mps: Option<f64>,
}

impl MissionBuilder {
    /// Takes the next wire item; `home_msl_m` converts altitudes of the absolute frames.
    pub fn push(&mut self, w: &WireItem, home_msl_m: f64) -> Result<(), String> {
        if w.command == MAV_CMD_DO_CHANGE_SPEED {
            let speed = w.params[1];
            if w.params[0] != 0.0 && w.params[0] != 1.0 {
                return Err(format!(
                    "param1 (speed type): must be 0 (airspeed) or 1 (ground speed), got {}",
                    w.params[0]
                ));
            }
            if speed == -1.0 || speed == -2.0 {
                // "No change" / "return to default" in the MAVLink definition.
                if speed == -2.0 {
                    self.airspeed_mps = None;
                }
                return Ok(());
            }
            if !(speed.is_finite() && (1.0..=60.0).contains(&speed)) {
                return Err(format!(
                    "param2 (speed): must be within 1..=60 m/s, got {speed}"
                ));
            }
            self.airspeed_mps = Some(speed);
            return Ok(());
        }
        let command = NavCommand::from_mav_cmd(w.command).ok_or_else(|| {
            format!(
                "command: {} is not one Braver flies (16 NAV_WAYPOINT, 17 NAV_LOITER_UNLIM, \
                 19 NAV_LOITER_TIME, 20 NAV_RETURN_TO_LAUNCH, 178 DO_CHANGE_SPEED)",
                w.command
            )
        })?;
        let altitude_m = match (command, w.frame) {
            (NavCommand::ReturnToLaunch, _) => f64::NAN,
            (_, MAV_FRAME_GLOBAL_RELATIVE_ALT | MAV_FRAME_GLOBAL_RELATIVE_ALT_INT) => w.altitude_m,
            (_, MAV_FRAME_GLOBAL | MAV_FRAME_GLOBAL_INT) => w.altitude_m - home_msl_m,
            (_, f) => {
                return Err(format!(
                    "frame: {f} is not a global frame Braver flies (0, 3, 5 or 6)"
                ));
            }
        };
        let p = |i: usize| {
            if w.params[i].is_nan() {
                0.0
            } else {
                w.params[i]
            }
        };
        let item = MissionItem {
            command,
            lat_deg: w.lat_deg,
            lon_deg: w.lon_deg,
            altitude_m,
            airspeed_mps: self.airspeed_mps.unwrap_or(f64::NAN),
            acceptance_radius_m: if command == NavCommand::Waypoint {
                p(1)
            } else {
                0.0
            },
            loiter_radius_m: match command {
                NavCommand::LoiterUnlimited | NavCommand::LoiterTime => p(2),
                _ => 0.0,
            },
            loiter_time_s: if command == NavCommand::LoiterTime {
                p(0)
            } else {
                0.0
            },
        };
        match self.mission.push(item) {
            Ok(()) => Ok(()),
            Err(MissionError::Item { message, .. }) => Err(message),
            Err(e) => Err(e.to_string()),
        }
    }

    /// The mission built.
    pub fn finish(self) -> Mission {
        self.mission
    }
}

/// A mission: up to [`MAX_MISSION_ITEMS`] items in a fixed array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mission {
    items: [MissionItem; MAX_MISSION_ITEMS],
    len: usize,
}

impl Default for Mission {
    fn default() -> Self {
        Self {
            items: [MissionItem::waypoint(0.0, 0.0, 0.0); MAX_MISSION_ITEMS],
            len: 0,
        }
    }
}

/// Why an item could not be added.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// The store is full.
    #[error("more than {MAX_MISSION_ITEMS} mission items")]
    Full,
    /// A field is out of bounds.
    #[error("item {index}: {message}")]
    Item {
        /// The item's index.
        index: usize,
        /// Which field and why.
        message: String,
    },
}

impl Mission {
    /// The empty mission.
    pub fn new() -> Self {
        Self::default()
    }

    /// A mission of `items`, each checked.
    pub fn from_items(items: &[MissionItem]) -> Result<Self, MissionError> {
        let mut m = Self::new();
        for item in items {
            m.push(*item)?;
        }
        Ok(m)
    }

    /// Appends an item after checking it.
    pub fn push(&mut self, item: MissionItem) -> Result<(), MissionError> {
        if self.len == MAX_MISSION_ITEMS {
            return Err(MissionError::Full);
        }
        item.check().map_err(|message| MissionError::Item {
            index: self.len,
            message,
        })?;
        self.items[self.len] = item;
        self.len += 1;
        Ok(())
    }

    /// The items.
    pub fn items(&self) -> &[MissionItem] {
        &self.items[..self.len]
    }

    /// The number of items.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether it has no items.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Removes every item.
    pub fn clear(&mut self) {
        self.len = 0;
    }
}

/// What the sequencer asks the guidance to fly this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Leg {
    /// The track from one point to another (north, east of home, m).
    Track {
        /// Start of the track.
        from_ne_m: [f64; 2],
        /// The waypoint.
        to_ne_m: [f64; 2],
    },
    /// A circle.
    Circle {
        /// Centre.
        center_ne_m: [f64; 2],
        /// Radius, m (0: the default).
        radius_m: f64,
        /// Clockwise seen from above.
        clockwise: bool,
    },
}

/// The mission flown so far: the current item and when its loiter began.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sequencer {
    current: usize,
    from_ne_m: [f64; 2],
    loiter_since_ns: Option<u64>,
    started: bool,
    home_ne_m: [f64; 2],
}

/// A change the sequencer made this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reached {
    /// The index of the item reached (and left).
    pub index: usize,
    /// Its distance when reached, m.
    pub distance_m: f64,
}

impl Sequencer {
    /// Starts the mission from its first item.
    pub fn restart(&mut self) {
        *self = Self {
            home_ne_m: self.home_ne_m,
            ..Self::default()
        };
    }

    /// Where a return to launch goes: home, m north and east of the origin.
    pub fn set_home_ne(&mut self, home_ne_m: [f64; 2]) {
        self.home_ne_m = home_ne_m;
    }

    /// The current item's index (equal to the mission's length when done).
    pub fn current(&self) -> usize {
        self.current
    }

    /// Sets the current item (MISSION_SET_CURRENT); the track to it starts where the airplane
    /// is at the next cycle.
    pub fn set_current(&mut self, index: usize) {
        self.current = index;
        self.started = false;
        self.loiter_since_ns = None;
    }

    /// The leg to fly at `pos_ne_m` and `t_ns`, the item whose altitude and airspeed apply, and
    /// the item reached this cycle if one was (the sequencer has then moved on). After the last
    /// item it circles the last point (or home when the mission is empty or ends with a return).
    pub fn step(
        &mut self,
        mission: &Mission,
        home: &Home,
        default_acceptance_m: f64,
        default_radius_m: f64,
        pos_ne_m: [f64; 2],
        t_ns: u64,
    ) -> (Leg, Option<MissionItem>, Option<Reached>) {
        if !self.started {
            self.started = true;
            self.from_ne_m = pos_ne_m;
        }
        let mut reached = None;
        // At most one item is left per cycle: the next is flown from the next cycle on.
        let Some(item) = mission.items().get(self.current).copied() else {
            let last = mission.items().last().copied();
            let center = match last {
                Some(i) if i.command != NavCommand::ReturnToLaunch => {
                    let (n, e) = home.north_east_m(i.lat_deg, i.lon_deg);
                    [n, e]
                }
                _ => self.home_ne_m,
            };
            return (
                Leg::Circle {
                    center_ne_m: center,
                    radius_m: last.map_or(0.0, |i| i.loiter_radius_m.abs()),
                    clockwise: last.is_none_or(|i| i.loiter_radius_m >= 0.0),
                },
                last,
                None,
            );
        };
        let point = match item.command {
            NavCommand::ReturnToLaunch => self.home_ne_m,
            _ => {
                let (n, e) = home.north_east_m(item.lat_deg, item.lon_deg);
                [n, e]
            }
        };
        let distance = libm::hypot(point[0] - pos_ne_m[0], point[1] - pos_ne_m[1]);
        let radius = if item.loiter_radius_m == 0.0 {
            default_radius_m
        } else {
            item.loiter_radius_m.abs()
        };
        let circle = Leg::Circle {
            center_ne_m: point,
            radius_m: radius,
            clockwise: item.loiter_radius_m >= 0.0,
        };
        let leg = match item.command {
            NavCommand::Waypoint => {
                let accept = if item.acceptance_radius_m > 0.0 {
                    item.acceptance_radius_m
                } else {
                    default_acceptance_m
                };
                // Reached within the acceptance radius, or once past the line through the
                // waypoint square to the track (a miss must not send it round again).
                let ab = [point[0] - self.from_ne_m[0], point[1] - self.from_ne_m[1]];
                let past =
                    ab[0] * (pos_ne_m[0] - point[0]) + ab[1] * (pos_ne_m[1] - point[1]) > 0.0;
                let leg = Leg::Track {
                    from_ne_m: self.from_ne_m,
                    to_ne_m: point,
                };
                if distance <= accept || past {
                    reached = Some(Reached {
                        index: self.current,
                        distance_m: distance,
                    });
                }
                leg
            }
            NavCommand::LoiterTime => {
                if self.loiter_since_ns.is_none() && distance <= radius + default_acceptance_m {
                    self.loiter_since_ns = Some(t_ns);
                }
                if let Some(since) = self.loiter_since_ns {
                    if t_ns.saturating_sub(since) as f64 >= item.loiter_time_s * 1e9 {
                        reached = Some(Reached {
                            index: self.current,
                            distance_m: distance,
                        });
                    }
                }
                circle
            }
            NavCommand::LoiterUnlimited | NavCommand::ReturnToLaunch => circle,
        };
        if reached.is_some() {
            self.current += 1;
            self.from_ne_m = point;
            self.loiter_since_ns = None;
        }
        (leg, Some(item), reached)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(home: &Home, side_m: f64) -> Mission {
        let corners = [(side_m, 0.0), (side_m, side_m), (0.0, side_m), (0.0, 0.0)];
        let items: Vec<_> = corners
            .iter()
            .map(|&(n, e)| {
                let (lat, lon) = home.lat_lon_deg(n, e);
                MissionItem::waypoint(lat, lon, 50.0)
            })
            .collect();
        Mission::from_items(&items).unwrap()
    }

    #[test]
    fn the_store_is_bounded_and_checks_its_items() {
        let mut m = Mission::new();
        for _ in 0..MAX_MISSION_ITEMS {
            m.push(MissionItem::waypoint(25.0, -100.0, 50.0)).unwrap();
        }
        assert_eq!(
            m.push(MissionItem::waypoint(25.0, -100.0, 50.0)),
            Err(MissionError::Full)
        );
        let mut m = Mission::new();
        let e = m
            .push(MissionItem::waypoint(f64::NAN, 0.0, 50.0))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "item 0: latitude: must be within ±89°, got NaN"
        );
        let e = m.push(MissionItem::waypoint(0.0, 0.0, 1e308)).unwrap_err();
        assert!(e.to_string().contains("altitude"), "{e}");
        assert!(m.is_empty());
        for cmd in [16, 17, 19, 20] {
            assert_eq!(NavCommand::from_mav_cmd(cmd).unwrap().mav_cmd(), cmd);
        }
        assert_eq!(NavCommand::from_mav_cmd(21), None);
    }

    #[test]
    fn waypoints_are_reached_in_order_then_it_circles_the_last() {
        let home = Home::default();
        let m = square(&home, 150.0);
        let mut s = Sequencer::default();
        // Start at home; jump along the square's corners, 10 m short of each (within 15 m).
        let (leg, item, reached) = s.step(&m, &home, 15.0, 30.0, [0.0, 0.0], 0);
        assert!(reached.is_none() && item.is_some());
        match leg {
            Leg::Track { from_ne_m, to_ne_m } => {
                assert_eq!(from_ne_m, [0.0, 0.0]);
                assert!((to_ne_m[0] - 150.0).abs() < 1e-6 && to_ne_m[1].abs() < 1e-6);
            }
            _ => panic!("{leg:?}"),
        }
        for (k, pos) in [[140.0, 0.0], [150.0, 140.0], [10.0, 150.0], [0.0, 10.0]]
            .into_iter()
            .enumerate()
        {
            let (_, _, reached) = s.step(&m, &home, 15.0, 30.0, pos, 0);
            let r = reached.unwrap();
            assert_eq!(r.index, k);
            assert!((r.distance_m - 10.0).abs() < 1e-6);
        }
        assert_eq!(s.current(), 4);
        let (leg, _, reached) = s.step(&m, &home, 15.0, 30.0, [0.0, 0.0], 0);
        assert!(reached.is_none());
        assert!(matches!(
            leg,
            Leg::Circle {
                clockwise: true,
                ..
            }
        ));
    }

    #[test]
    fn a_timed_loiter_counts_from_arrival() {
        let home = Home::default();
        let (lat, lon) = home.lat_lon_deg(100.0, 0.0);
        let item = MissionItem {
            command: NavCommand::LoiterTime,
            loiter_time_s: 20.0,
            loiter_radius_m: -40.0,
            ..MissionItem::waypoint(lat, lon, 60.0)
        };
        let m = Mission::from_items(&[item]).unwrap();
        let mut s = Sequencer::default();
        let s_ns = 1_000_000_000u64;
        // Far away: no clock yet.
        let (leg, _, r) = s.step(&m, &home, 15.0, 30.0, [-100.0, 0.0], 0);
        assert!(r.is_none());
        assert!(matches!(
            leg,
            Leg::Circle {
                clockwise: false,
                radius_m: 40.0,
                ..
            }
        ));
        // On the circle at 10 s; still circling at 29.99 s; done at 30 s.
        assert!(
            s.step(&m, &home, 15.0, 30.0, [60.0, 0.0], 10 * s_ns)
                .2
                .is_none()
        );
        assert!(
            s.step(&m, &home, 15.0, 30.0, [60.0, 0.0], 30 * s_ns - 1)
                .2
                .is_none()
        );
        assert_eq!(
            s.step(&m, &home, 15.0, 30.0, [60.0, 0.0], 30 * s_ns)
                .2
                .map(|r| r.index),
            Some(0)
        );
    }
}
