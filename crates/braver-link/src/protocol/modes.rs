//! Braver's modes as ground stations name and number them: ArduPlane's custom-mode numbers
//! (the `Mode` enumeration of ArduPilot's `ArduPlane/mode.h`: MANUAL 0, CIRCLE 1, STABILIZE 2,
//! TRAINING 3, ACRO 4, FBWA 5, FBWB 6, CRUISE 7, AUTOTUNE 8, AUTO 10, RTL 11, LOITER 12,
//! TAKEOFF 13, AVOID_ADSB 14, GUIDED 15, ...). With the heartbeat's MAV_AUTOPILOT_ARDUPILOTMEGA
//! and MAV_TYPE_FIXED_WING, MAVProxy, MAVSDK, QGroundControl and Mission Planner read and set
//! these numbers by ArduPlane's names (`mode LOITER`, `rtl`, `auto`).
//!
//! [`MODES`] is the one table between Braver's mode numbers
//! ([`braver_flight::Mode::number`]) and ArduPlane's; a mode the flight core gains is one more
//! line. An ArduPlane mode Braver does not fly has no line and is refused by name.

/// One of Braver's modes on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    },
    WireMode {
        braver: 1,
        guided: false,
        custom_mode: 7,
        name: "CRUISE",
    },
    WireMode {
        braver: 2,
        guided: false,
        custom_mode: 10,
        name: "AUTO",
    },
    WireMode {
        braver: 3,
        guided: false,
        custom_mode: 12,
        name: "LOITER",
    },
    WireMode {
        braver: 4,
        guided: false,
        custom_mode: 11,
        name: "RTL",
    },
    WireMode {
        braver: 3,
        guided: true,
        custom_mode: 15,
        name: "GUIDED",
    },
];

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

/// Braver's mode of ArduPlane's custom mode `custom_mode`.
pub fn of_custom(custom_mode: u32) -> Option<&'static WireMode> {
    MODES.iter().find(|m| m.custom_mode == custom_mode)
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
    }
}
