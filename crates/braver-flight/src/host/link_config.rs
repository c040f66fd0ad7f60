//! The ground link's settings, as the fly configuration's `[mavlink]` table and the simulator's
//! flags give them (one definition and one check for both): where the link goes, the telemetry
//! rates, and what to do when the ground station's heartbeat stops; and the live view's
//! (`[foxglove]`, `braver sim --foxglove`): where the Foxglove WebSocket server listens.

use crate::host::ground::LinkLossAction;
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
    /// A waypoint uploaded lower than this above home is refused, naming the item, m.
    pub min_waypoint_alt_m: f64,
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
            min_waypoint_alt_m: 10.0,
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
                return Some((
                    name,
                    format!(
                        "must be within {lo}..=50 Hz, got {}",
                        braver_dynamics::toml_location::show_number(hz)
                    ),
                ));
            }
        }
        if !(self.link_loss_s.is_finite() && (1.0..=600.0).contains(&self.link_loss_s)) {
            return Some((
                "link_loss_s",
                format!(
                    "must be within 1..=600 s, got {}",
                    braver_dynamics::toml_location::show_number(self.link_loss_s)
                ),
            ));
        }
        if !(self.min_waypoint_alt_m.is_finite()
            && (-500.0..=10_000.0).contains(&self.min_waypoint_alt_m))
        {
            return Some((
                "min_waypoint_alt_m",
                format!(
                    "must be within -500..=10000 m, got {}",
                    braver_dynamics::toml_location::show_number(self.min_waypoint_alt_m)
                ),
            ));
        }
        None
    }
}

/// The `[foxglove]` table: the live view's WebSocket server.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FoxgloveConfig {
    /// `HOST:PORT` to listen on, or a bare `PORT` on 127.0.0.1 (port 0: any free one). On the
    /// airplane `0.0.0.0:8765` lets a ground computer on its network connect.
    pub address: String,
}

/// Foxglove's own default: the app's "Open connection" dialog offers it.
pub const DEFAULT_FOXGLOVE_ADDRESS: &str = "127.0.0.1:8765";

impl Default for FoxgloveConfig {
    fn default() -> Self {
        Self {
            address: DEFAULT_FOXGLOVE_ADDRESS.into(),
        }
    }
}

impl FoxgloveConfig {
    /// The host and port, or why the address is not one.
    pub fn host_port(&self) -> Result<(String, u16), String> {
        let a = self.address.trim();
        let (host, port) = match a.rsplit_once(':') {
            Some((h, p)) => (h, p),
            None => ("127.0.0.1", a),
        };
        let port: u16 = port.parse().map_err(|_| {
            format!(
                "must be HOST:PORT or PORT with a port within 0..=65535, got {:?}",
                a.chars().take(100).collect::<String>()
            )
        })?;
        if host.is_empty() || host.len() > 253 || host.chars().any(char::is_whitespace) {
            return Err(format!(
                "not a host: {:?}",
                host.chars().take(100).collect::<String>()
            ));
        }
        Ok((host.into(), port))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_pass_and_hostile_values_are_named() {
        assert_eq!(MavlinkConfig::default().first_violation(), None);
        type Set = fn(&mut MavlinkConfig);
        let cases: [(Set, &str); 8] = [
            (|c| c.url = "tcp:1:2".into(), "url"),
            (|c| c.url = String::new(), "url"),
            (|c| c.heartbeat_hz = 0.0, "heartbeat_hz"),
            (|c| c.attitude_hz = f64::NAN, "attitude_hz"),
            (|c| c.nav_hz = 1e308, "nav_hz"),
            (|c| c.link_loss_s = -1.0, "link_loss_s"),
            (|c| c.min_waypoint_alt_m = f64::NAN, "min_waypoint_alt_m"),
            (|c| c.min_waypoint_alt_m = 1e5, "min_waypoint_alt_m"),
        ];
        for (set, field) in cases {
            let mut c = MavlinkConfig::default();
            set(&mut c);
            assert_eq!(c.first_violation().map(|v| v.0), Some(field));
        }
    }

    #[test]
    fn the_examples_foxglove_table_reads_and_a_bad_address_is_named() {
        let example = include_str!("../../../../configs/flight-example.toml");
        let on = example
            .replace("# [foxglove]", "[foxglove]")
            .replace("# address = \"0.0.0.0:8765\"", "address = \"0.0.0.0:8765\"");
        let path = std::path::Path::new("f.toml");
        let c = crate::host::config::FlyConfig::from_toml_str(&on, path).unwrap();
        assert_eq!(
            c.foxglove.unwrap().host_port(),
            Ok(("0.0.0.0".into(), 8765))
        );
        let bad = on.replace("address = \"0.0.0.0:8765\"", "address = \"0.0.0.0:http\"");
        let line = bad
            .lines()
            .position(|l| l.starts_with("address = \"0.0.0.0:http"))
            .unwrap()
            + 1;
        let e = crate::host::config::FlyConfig::from_toml_str(&bad, path)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!(
                "f.toml:{line}:11: foxglove.address: must be HOST:PORT"
            )),
            "{e}"
        );
    }

    #[test]
    fn foxglove_addresses_parse_or_are_refused() {
        let at = |a: &str| FoxgloveConfig { address: a.into() }.host_port();
        assert_eq!(at("127.0.0.1:8765"), Ok(("127.0.0.1".into(), 8765)));
        assert_eq!(at("0"), Ok(("127.0.0.1".into(), 0)));
        assert_eq!(at("0.0.0.0:9000"), Ok(("0.0.0.0".into(), 9000)));
        assert!(at("127.0.0.1:65536").unwrap_err().contains("0..=65535"));
        assert!(at(":80").unwrap_err().contains("not a host"));
        assert!(at("here").is_err());
    }
}
