//! The mission as it travels on the wire (the MAVLink "Mission Protocol" microservice, with
//! ArduPilot's numbering, which ground stations use for an ArduPilot autopilot): item 0 is
//! home, the plan follows from item 1. The plan keeps every item it accepted, DO_CHANGE_SPEED
//! included, so a download gives back what was uploaded; the flight core flies its nav items
//! (the speed folded in, [`MissionBuilder`]).
//!
//! Only the flight plan is served (MAV_MISSION_TYPE_MISSION): Braver has no fence or rally
//! list on the wire, and those are refused with MAV_MISSION_UNSUPPORTED, the plan untouched.

use braver_flight::Home;
use braver_flight::core::mission::{
    MAV_CMD_DO_CHANGE_SPEED, MAV_FRAME_GLOBAL, MAV_FRAME_MISSION, MAX_MISSION_ITEMS, Mission,
    MissionBuilder, WireItem,
};

/// The most items an upload may count: home and, for each nav item, a DO_CHANGE_SPEED.
pub const MAX_WIRE_ITEMS: usize = 1 + 2 * MAX_MISSION_ITEMS;

/// The plan on the wire and its map to the flight core's mission.
#[derive(Debug, Clone)]
pub struct Plan {
    items: Vec<WireItem>,
    /// The wire sequence number of each of the mission's nav items.
    nav_seq: Vec<u16>,
    mission: Mission,
}

impl Plan {
    /// The plan of a mission the flight core already has (a mission file): its nav items, with
    /// a DO_CHANGE_SPEED before each whose airspeed differs from the item before it (−2, "back
    /// to the default", where the airspeed becomes the mode's again).
    pub fn of_mission(mission: &Mission) -> Plan {
        let mut items = Vec::new();
        let mut nav_seq = Vec::new();
        let mut airspeed = f64::NAN;
        for item in mission.items() {
            let same =
                item.airspeed_mps == airspeed || (item.airspeed_mps.is_nan() && airspeed.is_nan());
            if !same {
                let speed = if item.airspeed_mps.is_nan() {
                    -2.0
                } else {
                    item.airspeed_mps
                };
                items.push(change_speed(speed));
                airspeed = item.airspeed_mps;
            }
            items.push(WireItem::from_item(item));
            nav_seq.push(items.len() as u16);
        }
        Plan {
            items,
            nav_seq,
            mission: *mission,
        }
    }

    /// The mission the flight core flies.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// Items on the wire, home included.
    pub fn wire_count(&self) -> u16 {
        self.items.len() as u16 + 1
    }

    /// The wire item `seq` (0: home as a waypoint, its altitude above mean sea level).
    pub fn wire_item(&self, seq: u16, home: &Home) -> Option<WireItem> {
        if seq == 0 {
            return Some(WireItem {
                command: 16,
                frame: MAV_FRAME_GLOBAL,
                params: [0.0; 4],
                lat_deg: home.lat_deg,
                lon_deg: home.lon_deg,
                altitude_m: home.h_msl_m,
            });
        }
        self.items.get(usize::from(seq) - 1).copied()
    }

    /// The wire sequence number of the mission's nav item `index` (the one after the last for
    /// a mission done).
    pub fn seq_of(&self, index: usize) -> u16 {
        match self.nav_seq.get(index) {
            Some(&s) => s,
            None => self.wire_count(),
        }
    }

    /// The nav item a wire sequence number points at: the item itself, or the first nav item
    /// after a DO_CHANGE_SPEED; `None` for home or past the end.
    pub fn index_of(&self, seq: u16) -> Option<usize> {
        if seq == 0 {
            return None;
        }
        self.nav_seq.iter().position(|&s| s >= seq)
    }
}

/// DO_CHANGE_SPEED to `speed` m/s airspeed (−2: back to the default).
fn change_speed(speed: f64) -> WireItem {
    WireItem {
        command: MAV_CMD_DO_CHANGE_SPEED,
        frame: MAV_FRAME_MISSION,
        params: [0.0, speed, -1.0, 0.0],
        lat_deg: 0.0,
        lon_deg: 0.0,
        altitude_m: 0.0,
    }
}

/// An upload under way: the items taken so far.
#[derive(Debug, Clone)]
pub struct Upload {
    /// Items counted, home included.
    pub count: u16,
    /// The next item asked.
    pub next: u16,
    builder: MissionBuilder,
    items: Vec<WireItem>,
    nav_seq: Vec<u16>,
    min_altitude_m: f64,
    /// When the next item was last asked, s on the link's clock.
    pub asked_s: f64,
    /// How many times it was asked again.
    pub retries: u32,
}

impl Upload {
    /// An upload of `count` items (home included) begun at `now_s`; nav items below
    /// `min_altitude_m` above home are refused.
    pub fn new(count: u16, now_s: f64, min_altitude_m: f64) -> Upload {
        Upload {
            count,
            next: 0,
            builder: MissionBuilder::default(),
            items: Vec::new(),
            nav_seq: Vec::new(),
            min_altitude_m,
            asked_s: now_s,
            retries: 0,
        }
    }

    /// Takes item `next` (home's is not flown: Braver flies about its own home); the reason
    /// of a refusal, naming the field.
    pub fn take(&mut self, w: &WireItem, home: &Home) -> Result<(), String> {
        if self.next > 0 {
            let before = self.builder.finish().len();
            self.builder.push(w, home.h_msl_m)?;
            let mission = self.builder.finish();
            if mission.len() > before {
                let item = mission.items()[before];
                if item.altitude_m < self.min_altitude_m {
                    return Err(format!(
                        "altitude: {} m < minimum {} m above home",
                        item.altitude_m, self.min_altitude_m
                    ));
                }
                self.nav_seq.push(self.next);
            }
            self.items.push(*w);
        }
        self.next += 1;
        Ok(())
    }

    /// Whether every item has arrived.
    pub fn done(&self) -> bool {
        self.next >= self.count
    }

    /// The plan uploaded.
    pub fn finish(self) -> Plan {
        Plan {
            items: self.items,
            nav_seq: self.nav_seq,
            mission: self.builder.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_flight::core::mission::MissionItem;

    #[test]
    fn a_plan_keeps_its_speed_changes_and_maps_its_numbers() {
        let home = Home::default();
        let mut up = Upload::new(5, 0.0, 10.0);
        let wp = |lat: f64| WireItem {
            command: 16,
            frame: 3,
            params: [0.0, 0.0, 0.0, f64::NAN],
            lat_deg: lat,
            lon_deg: home.lon_deg,
            altitude_m: 50.0,
        };
        for w in [wp(0.0), wp(25.73), change_speed(9.0), wp(25.74), wp(25.75)] {
            up.take(&w, &home).unwrap();
        }
        assert!(up.done());
        let plan = up.finish();
        assert_eq!(plan.wire_count(), 5);
        assert_eq!(plan.mission().len(), 3);
        assert_eq!(plan.mission().items()[1].airspeed_mps, 9.0);
        assert_eq!(
            plan.wire_item(2, &home).unwrap().command,
            MAV_CMD_DO_CHANGE_SPEED
        );
        assert_eq!(plan.wire_item(0, &home).unwrap().altitude_m, home.h_msl_m);
        assert_eq!([plan.seq_of(0), plan.seq_of(1), plan.seq_of(3)], [1, 3, 5]);
        assert_eq!(
            [
                plan.index_of(0),
                plan.index_of(2),
                plan.index_of(4),
                plan.index_of(5)
            ],
            [None, Some(1), Some(2), None]
        );
        // The flight core's mission back on the wire: the same items.
        let again = Plan::of_mission(plan.mission());
        assert_eq!(again.wire_count(), 5);
        assert_eq!(again.wire_item(2, &home).unwrap().params[1], 9.0);
        // (NaN airspeeds: compared as printed.)
        let items = |p: &Plan| format!("{:?}", p.mission().items());
        assert_eq!(items(&again), items(&plan));
        // Back to the mode's airspeed after a change: −2.
        let mut items = [MissionItem::waypoint(25.73, -100.313, 50.0); 2];
        items[0].airspeed_mps = 9.0;
        let back = Plan::of_mission(&Mission::from_items(&items).unwrap());
        assert_eq!(back.wire_item(3, &home).unwrap().params[1], -2.0);
    }

    #[test]
    fn a_waypoint_below_the_minimum_altitude_is_refused() {
        let home = Home::default();
        let mut up = Upload::new(2, 0.0, 20.0);
        let low = WireItem {
            command: 16,
            frame: 3,
            params: [0.0; 4],
            lat_deg: 25.73,
            lon_deg: -100.313,
            altitude_m: 0.0,
        };
        up.take(&low, &home).unwrap(); // home: not flown
        let e = up.take(&low, &home).unwrap_err();
        assert_eq!(e, "altitude: 0 m < minimum 20 m above home");
    }
}
