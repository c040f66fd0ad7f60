//! The ground link's settings, as the fly configuration's `[mavlink]` table and the simulator's
//! flags give them (one definition and one check for both): where the link goes, the telemetry
//! rates, and what to do when the ground station's heartbeat stops.

use crate::ground::LinkLossAction;
use serde::{Deserialize, Serialize};

/// The `[mavlink]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MavlinkConfig {
    /// `udpout:HOST:PORT`, `udpin:HOST:PORT` or `serial:DEVICE:BAUD`.
    pub url: String,
    /// HEARTBEAT rate, Hz (at least 0.2).
    pub heartbeat_hz: f64,
    /// SYS_STATUS rate, Hz.
    pub sys_status_hz: f64,
    /// ATTITUDE rate, Hz.
    pub attitude_hz: f64,
    /// GLOBAL_POSITION_INT rate, Hz.
    pub position_hz: f64,
    /// GPS_RAW_INT rate, Hz.
    pub gps_hz: f64,
    /// VFR_HUD rate, Hz.
    pub vfr_hud_hz: f64,
    /// SERVO_OUTPUT_RAW rate, Hz.
    pub servo_hz: f64,
    /// MISSION_CURRENT rate, Hz.
    pub mission_hz: f64,
    /// NAV_CONTROLLER_OUTPUT rate, Hz.
    pub nav_hz: f64,
    /// Silence of the ground station's heartbeat that counts as a lost link, s.
    pub link_loss_s: f64,
    /// What to do then.
    pub link_loss_action: LinkLossAction,
}

impl Default for MavlinkConfig {
    fn default() -> Self {
        Self {
            url: "udpout:127.0.0.1:14550".into(),
            heartbeat_hz: 1.0,
            sys_status_hz: 1.0,
            attitude_hz: 10.0,
            position_hz: 4.0,
            gps_hz: 2.0,
            vfr_hud_hz: 4.0,
            servo_hz: 4.0,
            mission_hz: 2.0,
            nav_hz: 2.0,
            link_loss_s: 10.0,
            link_loss_action: LinkLossAction::Return,
        }
    }
}

impl MavlinkConfig {
    /// The rates in stream order: heartbeat, status, attitude, position, GPS, HUD, servos,
    /// mission, navigation.
    pub fn rates_hz(&self) -> [f64; 9] {
        [
            self.heartbeat_hz,
            self.sys_status_hz,
            self.attitude_hz,
            self.position_hz,
            self.gps_hz,
            self.vfr_hud_hz,
            self.servo_hz,
            self.mission_hz,
            self.nav_hz,
        ]
    }

    /// The first field out of bounds (its name within the table) and why.
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        let (scheme, rest) = self.url.split_once(':').unwrap_or(("", ""));
        if !matches!(scheme, "udpout" | "udpin" | "serial") || rest.is_empty() {
            return Some((
                "url",
                format!(
                    "must be udpout:HOST:PORT, udpin:HOST:PORT or serial:DEVICE:BAUD, got {:?}",
                    self.url.chars().take(100).collect::<String>()
                ),
            ));
        }
        let names = [
            "heartbeat_hz",
            "sys_status_hz",
            "attitude_hz",
            "position_hz",
            "gps_hz",
            "vfr_hud_hz",
            "servo_hz",
            "mission_hz",
            "nav_hz",
        ];
        for (name, hz) in names.iter().zip(self.rates_hz()) {
            let lo = if *name == "heartbeat_hz" { 0.2 } else { 0.0 };
            if !(hz.is_finite() && (lo..=50.0).contains(&hz)) {
                return Some((name, format!("must be within {lo}..=50 Hz, got {hz}")));
            }
        }
        if !(self.link_loss_s.is_finite() && (1.0..=600.0).contains(&self.link_loss_s)) {
            return Some((
                "link_loss_s",
                format!("must be within 1..=600 s, got {}", self.link_loss_s),
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_hostile_values_are_named() {
        assert_eq!(MavlinkConfig::default().first_violation(), None);
        type Set = fn(&mut MavlinkConfig);
        let cases: [(Set, &str); 6] = [
            (|c| c.url = "tcp:1:2".into(), "url"),
            (|c| c.url = String::new(), "url"),
            (|c| c.heartbeat_hz = 0.0, "heartbeat_hz"),
            (|c| c.attitude_hz = f64::NAN, "attitude_hz"),
            (|c| c.nav_hz = 1e308, "nav_hz"),
            (|c| c.link_loss_s = -1.0, "link_loss_s"),
        ];
        for (set, field) in cases {
            let mut c = MavlinkConfig::default();
            set(&mut c);
            assert_eq!(c.first_violation().map(|v| v.0), Some(field));
        }
    }
}
