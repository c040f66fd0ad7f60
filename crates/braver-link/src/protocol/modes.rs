//! Braver's modes as ground stations name and number them: ArduPlane's custom-mode numbers
//! (the `Mode` enumeration of ArduPilot's `ArduPlane/mode.h`: MANUAL 0, CIRCLE 1, STABILIZE 2,
//! TRAINING 3, ACRO 4, FBWA 5, FBWB 6, CRUISE 7, AUTOTUNE 8, AUTO 10, RTL 11, LOITER 12,
//! TAKEOFF 13, AVOID_ADSB 14, GUIDED 15, ...). With the heartbeat's MAV_AUTOPILOT_ARDUPILOTMEGA
//! and MAV_TYPE_FIXED_WING, MAVProxy, MAVSDK, QGroundControl and Mission Planner read and set
//! these numbers by ArduPlane's names (`mode LOITER`, `rtl`, `auto`).
//!
//! [`MODES`] is the one table between Braver's mode numbers
//! ([`braver_flight::Mode::number`]) and ArduPlane's; a mode the flight core gains is one more
//! line. An ArduPlane mode Braver does not fly has no line and is refused by name. The safety
//! pilot's RC modes ([`RC_MODES`]: MANUAL 0 and FBWA 5) are what the heartbeat says while the
//! transmitter's switch flies them; only the switch selects them.
//!
//! The same modes are offered by the MAVLink standard-modes protocol (AVAILABLE_MODES,
//! CURRENT_MODE, MAV_CMD_DO_SET_STANDARD_MODE): each line names its MAV_STANDARD_MODE where one
//! fits (LOITER is position hold, CRUISE cruise, RTL safe recovery, AUTO mission), the others
//! are offered by name as non-standard modes.

use braver_flight::core::rc::RcMode;
use mavlink::common::MavStandardMode;

/// One of Braver's modes on the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireMode {
    /// Braver's mode number ([`braver_flight::Mode::number`]).
    pub braver: u8,
    /// Loiter about a circle the ground asked
    /// ([`braver_flight::core::autopilot::Autopilot::guided`]).
    pub guided: bool,
    /// ArduPlane's custom mode (HEARTBEAT.custom_mode, DO_SET_MODE's param2).
    pub custom_mode: u32,
    /// ArduPlane's name of it.
    pub name: &'static str,
    /// Its MAV_STANDARD_MODE (NON_STANDARD where none fits).
    pub standard: MavStandardMode,
    /// Selected by the safety pilot's switch only, never from the ground.
    pub rc_only: bool,
}

/// Braver's modes with ArduPlane's numbers and names: level is ArduPlane's STABILIZE (wings
/// level at the trim pitch), cruise its CRUISE (altitude, heading and airspeed held), auto,
/// return and loiter its AUTO, RTL and LOITER, and loiter about a point the ground gave (a
/// DO_REPOSITION, "go here") its GUIDED, which ArduPlane flies the same way.
pub const MODES: [WireMode; 6] = [
    WireMode {
        braver: 0,
        guided: false,
        custom_mode: 2,
        name: "STABILIZE",
        standard: MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD,
        rc_only: false,
    },
    WireMode {
        braver: 1,
        guided: false,
        custom_mode: 7,
        name: "CRUISE",
        standard: MavStandardMode::MAV_STANDARD_MODE_CRUISE,
        rc_only: false,
    },
    WireMode {
        braver: 2,
        guided: false,
        custom_mode: 10,
        name: "AUTO",
        standard: MavStandardMode::MAV_STANDARD_MODE_MISSION,
        rc_only: false,
    },
    WireMode {
        braver: 3,
        guided: false,
        custom_mode: 12,
        name: "LOITER",
        standard: MavStandardMode::MAV_STANDARD_MODE_POSITION_HOLD,
        rc_only: false,
    },
    WireMode {
        braver: 4,
        guided: false,
        custom_mode: 11,
        name: "RTL",
        standard: MavStandardMode::MAV_STANDARD_MODE_SAFE_RECOVERY,
        rc_only: false,
    },
    WireMode {
        braver: 3,
        guided: true,
        custom_mode: 15,
        name: "GUIDED",
        standard: MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD,
        rc_only: false,
    },
];

/// The safety pilot's RC modes as ArduPlane numbers them: MANUAL (the sticks to the surfaces)
/// and FBWA (the sticks command bank and pitch), selected by the transmitter's switch.
pub const RC_MODES: [(RcMode, WireMode); 2] = [
    (
        RcMode::Manual,
        WireMode {
            braver: u8::MAX,
            guided: false,
            custom_mode: 0,
            name: "MANUAL",
            standard: MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD,
            rc_only: true,
        },
    ),
    (
        RcMode::Fbwa,
        WireMode {
            braver: u8::MAX,
            guided: false,
            custom_mode: 5,
            name: "FBWA",
            standard: MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD,
            rc_only: true,
        },
    ),
];

/// Every mode on the wire, in AVAILABLE_MODES' order (its `mode_index` is the position + 1):
/// [`MODES`], then [`RC_MODES`].
pub fn available() -> impl Iterator<Item = &'static WireMode> {
    MODES.iter().chain(RC_MODES.iter().map(|(_, m)| m))
}

/// The mode the airplane flies: the safety pilot's when the switch flies it, else Braver's
/// mode `braver` (`guided`: about a circle the ground asked).
pub fn flown(braver: u8, guided: bool, rc: Option<RcMode>) -> Option<&'static WireMode> {
    match rc.and_then(|r| RC_MODES.iter().find(|(m, _)| *m == r)) {
        Some((_, m)) => Some(m),
        None => of_braver(braver, guided),
    }
}

/// ArduPlane's custom modes by number, for naming one Braver does not fly.
pub const ARDUPLANE_MODES: [(u32, &str); 26] = [
    (0, "MANUAL"),
    (1, "CIRCLE"),
    (2, "STABILIZE"),
    (3, "TRAINING"),
    (4, "ACRO"),
    (5, "FBWA"),
    (6, "FBWB"),
    (7, "CRUISE"),
    (8, "AUTOTUNE"),
    (10, "AUTO"),
    (11, "RTL"),
    (12, "LOITER"),
    (13, "TAKEOFF"),
    (14, "AVOID_ADSB"),
    (15, "GUIDED"),
    (16, "INITIALISING"),
    (17, "QSTABILIZE"),
    (18, "QHOVER"),
    (19, "QLOITER"),
    (20, "QLAND"),
    (21, "QRTL"),
    (22, "QAUTOTUNE"),
    (23, "QACRO"),
    (24, "THERMAL"),
    (25, "LOITER_ALT_QLAND"),
    (26, "AUTOLAND"),
];

/// The wire form of Braver's mode `braver` (`guided`: about a circle the ground asked).
pub fn of_braver(braver: u8, guided: bool) -> Option<&'static WireMode> {
    MODES
        .iter()
        .find(|m| m.braver == braver && m.guided == guided)
        .or_else(|| MODES.iter().find(|m| m.braver == braver))
}

/// The mode of ArduPlane's custom mode `custom_mode` (an RC mode included).
pub fn of_custom(custom_mode: u32) -> Option<&'static WireMode> {
    available().find(|m| m.custom_mode == custom_mode)
}

/// The mode the ground selects by MAV_STANDARD_MODE `standard` (not NON_STANDARD).
pub fn of_standard(standard: u32) -> Option<&'static WireMode> {
    MODES.iter().find(|m| {
        m.standard != MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD
            && m.standard as u32 == standard
    })
}

/// ArduPlane's name of `custom_mode`, if it has one.
pub fn arduplane_name(custom_mode: u32) -> Option<&'static str> {
    ARDUPLANE_MODES
        .iter()
        .find(|(n, _)| *n == custom_mode)
        .map(|(_, name)| *name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_braver_mode_has_arduplanes_number_and_name() {
        for m in &MODES {
            assert_eq!(arduplane_name(m.custom_mode), Some(m.name), "{m:?}");
            assert_eq!(of_custom(m.custom_mode), Some(m));
            assert_eq!(of_braver(m.braver, m.guided), Some(m));
        }
        // Every one of the flight core's modes is on the wire.
        for (n, _) in braver_flight::core::controller::MODE_NAMES
            .iter()
            .enumerate()
        {
            assert!(of_braver(n as u8, false).is_some(), "mode {n}");
        }
        assert_eq!(of_custom(4), None); // ACRO: not flown
        assert_eq!(arduplane_name(4), Some("ACRO"));
        // The safety pilot's modes by ArduPlane's numbers, ahead of the automatic one.
        for (rc, m) in &RC_MODES {
            assert_eq!(arduplane_name(m.custom_mode), Some(m.name));
            assert_eq!(flown(2, false, Some(*rc)), Some(m));
            assert!(of_custom(m.custom_mode).is_some_and(|m| m.rc_only));
        }
        assert_eq!(flown(2, false, Some(RcMode::Auto)).unwrap().name, "AUTO");
        assert_eq!(flown(2, false, None).unwrap().name, "AUTO");
        // Every standard mode named maps back to one line; the others are not selectable.
        assert_eq!(of_standard(6).unwrap().name, "AUTO");
        assert_eq!(of_standard(1).unwrap().name, "LOITER");
        assert_eq!(of_standard(5).unwrap().name, "RTL");
        assert_eq!(of_standard(3).unwrap().name, "CRUISE");
        assert_eq!(of_standard(0), None);
        assert_eq!(of_standard(7), None); // land: not flown
        assert_eq!(available().count(), 8);
    }
}
