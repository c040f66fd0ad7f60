//! The flight as MAVLink telemetry: a [`Snapshot`] becomes HEARTBEAT (fixed wing, armed flag,
//! Braver's custom mode), SYS_STATUS (the health monitor's verdict on the GPS, the AHRS's gyro,
//! accelerometer and magnetometer, and the Pitot's differential pressure), ATTITUDE,
//! GLOBAL_POSITION_INT, GPS_RAW_INT, VFR_HUD, SERVO_OUTPUT_RAW (surfaces and motor as
//! 1000..2000 µs pulses), NAV_CONTROLLER_OUTPUT and EXTENDED_SYS_STATE, each at its own rate
//! (MISSION_CURRENT is the conversation's, [`crate::protocol`]).
//! Units as MAVLink's common message set defines them (degE7, mm, cm/s, cdeg).

use crate::snapshot::Snapshot;
use braver_flight::Home;
use braver_flight::core::rc::RcMode;
use braver_flight::host::link_config::MavlinkConfig;
use mavlink::common::*;

/// The telemetry messages, in the order of [`Rates::hz`].
pub const STREAMS: [&str; 9] = [
    "HEARTBEAT",
    "SYS_STATUS",
    "ATTITUDE",
    "GLOBAL_POSITION_INT",
    "GPS_RAW_INT",
    "VFR_HUD",
    "SERVO_OUTPUT_RAW",
    "MISSION_CURRENT",
    "NAV_CONTROLLER_OUTPUT",
];

/// Telemetry rates, Hz (0: off), in the order of [`STREAMS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Rate of each stream, Hz.
    pub hz: [f64; 9],
}

impl Default for Rates {
    /// The `[mavlink]` table's defaults: heartbeat and status at 1 Hz, attitude at 10 Hz,
    /// position, HUD and outputs at 4 Hz, the GPS, mission and navigation at 2 Hz.
    fn default() -> Self {
        Self::of(&MavlinkConfig::default())
    }
}

impl Rates {
    /// The rates of the `[mavlink]` table.
    pub fn of(c: &MavlinkConfig) -> Self {
        Self { hz: c.rates_hz() }
    }

    /// Checks the rates with the `[mavlink]` table's own check (0..=50 Hz, the heartbeat at
    /// least 0.2 Hz), naming the table's field.
    pub fn check(&self) -> Result<(), String> {
        let [h, s, a, p, g, v, o, m, n] = self.hz;
        let c = MavlinkConfig {
            heartbeat_hz: h,
            sys_status_hz: s,
            attitude_hz: a,
            position_hz: p,
            gps_hz: g,
            vfr_hud_hz: v,
            servo_hz: o,
            mission_hz: m,
            nav_hz: n,
            ..MavlinkConfig::default()
        };
        match c.first_violation() {
            Some((field, message)) => Err(format!("{field}: {message}")),
            None => Ok(()),
        }
    }
}

fn deg_e7(deg: f64) -> i32 {
    (deg * 1e7).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
}

fn sat_i16(v: f64) -> i16 {
    v.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

fn sat_u16(v: f64) -> u16 {
    if v.is_finite() {
        v.round().clamp(0.0, f64::from(u16::MAX)) as u16
    } else {
        u16::MAX
    }
}

fn cdeg_0_36000(rad: f64) -> u16 {
    let d = rad.to_degrees().rem_euclid(360.0);
    ((d * 100.0).round() as u16).min(35_999)
}

/// HEARTBEAT: a fixed wing flown by an ArduPilot-compatible autopilot (so that ground stations
/// read the custom mode by ArduPlane's table, [`crate::protocol::modes`]), custom mode enabled,
/// the armed flag, ArduPlane's number of the mode flown: the safety pilot's MANUAL or FBWA
/// while the transmitter's switch flies them. The base-mode flags are ArduPlane's: manual input
/// alone in MANUAL, stabilised in every other mode, and manual input too in FBWA.
pub fn heartbeat(s: &Snapshot) -> MavMessage {
    let wire = crate::protocol::modes::flown(s.mode, s.guided, s.rc_mode);
    let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    match s.rc_mode {
        Some(RcMode::Manual) => base |= MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED,
        Some(RcMode::Fbwa) => {
            base |= MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED
                | MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
        }
        _ => base |= MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED,
    }
    if s.armed {
        base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    let name = wire.map_or("", |m| m.name);
    if matches!(name, "AUTO" | "RTL" | "LOITER" | "GUIDED") {
        base |= MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED;
    }
    if name == "AUTO" {
        base |= MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED;
    }
    let system_status = if s.terminated {
        MavState::MAV_STATE_FLIGHT_TERMINATION
    } else if s.healthy.iter().any(|h| !h) && s.armed {
        MavState::MAV_STATE_CRITICAL
    } else if s.armed {
        MavState::MAV_STATE_ACTIVE
    } else {
        MavState::MAV_STATE_STANDBY
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        // A mode without a line in the table (none today, tested) shows as no ArduPlane mode.
        custom_mode: wire.map_or(u32::MAX, |m| m.custom_mode),
        mavtype: MavType::MAV_TYPE_FIXED_WING,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: base,
        system_status,
        mavlink_version: 3,
    })
}

/// A HEARTBEAT's custom mode (`None` for another message): for a reader without the mavlink
/// crate, such as the workspace's tests.
pub fn heartbeat_custom_mode(m: &MavMessage) -> Option<u32> {
    match m {
        MavMessage::HEARTBEAT(h) => Some(h.custom_mode),
        _ => None,
    }
}

/// The SYS_STATUS sensor bits of each source: GPS; AHRS (gyro, accelerometer, magnetometer);
/// Pitot (differential pressure).
pub fn sensor_bits() -> [MavSysStatusSensor; 3] {
    [
        MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS,
        MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_GYRO
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_MAG,
        MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE,
    ]
}

/// SYS_STATUS: every sensor present and enabled, healthy as the health monitor says.
pub fn sys_status(s: &Snapshot) -> MavMessage {
    let bits = sensor_bits();
    let present = bits[0] | bits[1] | bits[2];
    let mut health = MavSysStatusSensor::empty();
    for (b, ok) in bits.iter().zip(s.healthy) {
        if ok {
            health |= *b;
        }
    }
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: present,
        onboard_control_sensors_enabled: present,
        onboard_control_sensors_health: health,
        load: 0,
        voltage_battery: u16::MAX,
        current_battery: -1,
        battery_remaining: -1,
        ..Default::default()
    })
}

fn time_boot_ms(s: &Snapshot) -> u32 {
    (s.t_ns / 1_000_000) as u32
}

/// ATTITUDE: roll, pitch, yaw and the body rates.
pub fn attitude(s: &Snapshot) -> MavMessage {
    let [psi, theta, phi] = s.euler_rad;
    let [p, q, r] = s.omega_body_radps;
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: time_boot_ms(s),
        roll: phi as f32,
        pitch: theta as f32,
        yaw: psi as f32,
        rollspeed: p as f32,
        pitchspeed: q as f32,
        yawspeed: r as f32,
    })
}

/// GLOBAL_POSITION_INT: the estimate about the navigation `origin`, its relative altitude
/// above the snapshot's home.
pub fn global_position(s: &Snapshot, origin: &Home) -> MavMessage {
    let [n, e, _] = s.pos_ned_m;
    let (lat, lon) = origin.lat_lon_deg(n, e);
    let h_msl_m = origin.h_msl_m + s.altitude_m;
    let [vn, ve, vd] = s.vel_ned_mps;
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: time_boot_ms(s),
        lat: deg_e7(lat),
        lon: deg_e7(lon),
        alt: (h_msl_m * 1000.0).round() as i32,
        relative_alt: ((h_msl_m - s.home.h_msl_m) * 1000.0).round() as i32,
        vx: sat_i16(vn * 100.0),
        vy: sat_i16(ve * 100.0),
        vz: sat_i16(vd * 100.0),
        hdg: cdeg_0_36000(s.euler_rad[0]),
    })
}

/// GPS_RAW_INT: the last u-blox solution (fix type, satellites, accuracies), or no GPS.
pub fn gps_raw(s: &Snapshot) -> MavMessage {
    let [vn, ve, _] = s.vel_ned_mps;
    let g = s.gps.unwrap_or_default();
    let fix_type = match (s.gps.is_some(), g.fix_type) {
        (false, _) => GpsFixType::GPS_FIX_TYPE_NO_GPS,
        (true, 2) => GpsFixType::GPS_FIX_TYPE_2D_FIX,
        (true, 3 | 4) => GpsFixType::GPS_FIX_TYPE_3D_FIX,
        (true, _) => GpsFixType::GPS_FIX_TYPE_NO_FIX,
    };
    MavMessage::GPS_RAW_INT(GPS_RAW_INT_DATA {
        time_usec: s.t_ns / 1000,
        lat: deg_e7(g.lat_deg),
        lon: deg_e7(g.lon_deg),
        alt: (g.h_msl_m * 1000.0).round() as i32,
        eph: if s.gps.is_some() {
            sat_u16(g.h_acc_m * 100.0)
        } else {
            u16::MAX
        },
        epv: if s.gps.is_some() {
            sat_u16(g.v_acc_m * 100.0)
        } else {
            u16::MAX
        },
        vel: sat_u16(libm::hypot(vn, ve) * 100.0),
        cog: cdeg_0_36000(libm::atan2(ve, vn)),
        fix_type,
        satellites_visible: if s.gps.is_some() { g.num_sv } else { u8::MAX },
        h_acc: if s.gps.is_some() {
            (g.h_acc_m * 1000.0).round().clamp(0.0, f64::from(u32::MAX)) as u32
        } else {
            0
        },
        v_acc: if s.gps.is_some() {
            (g.v_acc_m * 1000.0).round().clamp(0.0, f64::from(u32::MAX)) as u32
        } else {
            0
        },
        ..Default::default()
    })
}

/// VFR_HUD: airspeed, ground speed, altitude above mean sea level (as the message defines it),
/// climb, heading, throttle (%).
pub fn vfr_hud(s: &Snapshot, origin: &Home) -> MavMessage {
    let [vn, ve, _] = s.vel_ned_mps;
    MavMessage::VFR_HUD(VFR_HUD_DATA {
        airspeed: s.airspeed_mps as f32,
        groundspeed: libm::hypot(vn, ve) as f32,
        alt: (origin.h_msl_m + s.altitude_m) as f32,
        climb: s.climb_rate_mps as f32,
        heading: (cdeg_0_36000(s.euler_rad[0]) / 100) as i16,
        throttle: sat_u16(s.controls[3] * 100.0),
    })
}

/// The pulse of a surface at `angle_rad` within `travel_rad`: 1500 ± 500 µs.
pub fn surface_pulse_us(angle_rad: f64, travel_rad: f64) -> u16 {
    let x = if travel_rad > 0.0 {
        (angle_rad / travel_rad).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    sat_u16(1500.0 + 500.0 * x)
}

/// SERVO_OUTPUT_RAW: aileron, elevator, rudder on 1-3, motor on 4 (1000 + 1000 × throttle).
pub fn servo_output(s: &Snapshot) -> MavMessage {
    let [a, e, r, t] = s.controls;
    let [ta, te, tr] = s.travel_rad;
    MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
        time_usec: (s.t_ns / 1000) as u32,
        servo1_raw: surface_pulse_us(a, ta),
        servo2_raw: surface_pulse_us(e, te),
        servo3_raw: surface_pulse_us(r, tr),
        servo4_raw: sat_u16(1000.0 + 1000.0 * t.clamp(0.0, 1.0)),
        port: 0,
        ..Default::default()
    })
}

/// EXTENDED_SYS_STATE: a fixed wing (no VTOL state), on the ground or in the air
/// ([`braver_flight::host::ground::in_flight`]).
pub fn extended_sys_state(s: &Snapshot) -> MavMessage {
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state: if s.in_flight {
            MavLandedState::MAV_LANDED_STATE_IN_AIR
        } else {
            MavLandedState::MAV_LANDED_STATE_ON_GROUND
        },
    })
}

/// NAV_CONTROLLER_OUTPUT: the attitude set-points, the hold errors, and the guidance's
/// bearings, cross-track error and distance.
pub fn nav_controller(s: &Snapshot) -> MavMessage {
    let g = &s.guidance;
    let err = |reference: f64, v: f64| {
        if reference.is_finite() {
            (reference - v) as f32
        } else {
            0.0
        }
    };
    MavMessage::NAV_CONTROLLER_OUTPUT(NAV_CONTROLLER_OUTPUT_DATA {
        nav_roll: s.setpoint_euler_rad[2].to_degrees() as f32,
        nav_pitch: s.setpoint_euler_rad[1].to_degrees() as f32,
        alt_error: err(s.altitude_ref_m, s.altitude_m),
        aspd_error: err(s.airspeed_ref_mps, s.airspeed_mps),
        xtrack_error: g.crosstrack_m as f32,
        nav_bearing: sat_i16(g.nav_bearing_rad.to_degrees()),
        target_bearing: sat_i16(g.target_bearing_rad.to_degrees()),
        wp_dist: sat_u16(g.distance_m),
    })
}

/// The message of stream `index` ([`STREAMS`]); MISSION_CURRENT (7) needs the plan's
/// numbering and is the conversation's ([`crate::protocol::Ground`]).
pub fn stream(index: usize, s: &Snapshot, home: &Home) -> Option<MavMessage> {
    Some(match index {
        0 => heartbeat(s),
        1 => sys_status(s),
        2 => attitude(s),
        3 => global_position(s, home),
        4 => gps_raw(s),
        5 => vfr_hud(s, home),
        6 => servo_output(s),
        8 => nav_controller(s),
        _ => return None,
    })
}

/// Characters in one STATUSTEXT.
pub const STATUSTEXT_LEN: usize = 50;
/// The longest text sent, in chunks of [`STATUSTEXT_LEN`]: ArduPilot's limit (three chunks),
/// beyond which a text is cut.
pub const STATUSTEXT_MAX: usize = 150;

/// The id of the next chunked text (never 0, which means "one chunk"). One counter for the
/// process: ids only need to differ between texts close in time from one sender.
static NEXT_TEXT_ID: std::sync::atomic::AtomicU16 = std::sync::atomic::AtomicU16::new(1);

/// STATUSTEXT of `text` into `out`: one message when it fits in 50 characters (id 0), else
/// up to three chunks of 50 (cut at a character boundary, [`STATUSTEXT_MAX`] in all) with one
/// non-zero `id` and `chunk_seq` 0, 1, ... (MAVLink 2's extension fields), the last shorter
/// than 50 or followed by an empty chunk, so that a reader knows where the text ends, as
/// pymavlink, MAVProxy and QGroundControl reassemble it.
pub fn statustext(severity: MavSeverity, text: &str, out: &mut Vec<MavMessage>) {
    let mut end = text.len().min(STATUSTEXT_MAX);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let text = &text.as_bytes()[..end];
    let chunk = |bytes: &[u8], id: u16, chunk_seq: u8| {
        let mut data = [0u8; STATUSTEXT_LEN];
        data[..bytes.len()].copy_from_slice(bytes);
        MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: mavlink::types::CharArray::new(data),
            id,
            chunk_seq,
        })
    };
    if text.len() <= STATUSTEXT_LEN {
        out.push(chunk(text, 0, 0));
        return;
    }
    let id = loop {
        let id = NEXT_TEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if id != 0 {
            break id;
        }
    };
    let mut k = 0u8;
    for part in text.chunks(STATUSTEXT_LEN) {
        out.push(chunk(part, id, k));
        k += 1;
    }
    if text.len() % STATUSTEXT_LEN == 0 {
        // A full last chunk has no NUL: an empty one says the text ends.
        out.push(chunk(&[], id, k));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_the_common_sets() {
        let s = Snapshot {
            armed: true,
            mode: 2,
            healthy: [true, true, false],
            euler_rad: [-0.5, 0.1, 0.2],
            pos_ned_m: [100.0, 0.0, -50.0],
            vel_ned_mps: [7.0, 0.0, -0.5],
            altitude_m: 50.0,
            controls: [0.1, -0.2, 0.0, 0.5],
            travel_rad: [0.4, 0.4, 0.4],
            ..Snapshot::default()
        };
        let MavMessage::HEARTBEAT(h) = heartbeat(&s) else {
            panic!()
        };
        assert_eq!(h.custom_mode, 10); // ArduPlane's AUTO
        assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA);
        assert!(
            h.base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED)
        );
        let MavMessage::VFR_HUD(hud) = vfr_hud(&s, &Home::default()) else {
            panic!()
        };
        assert_eq!(hud.alt, 590.0); // 50 m above a home 540 m above sea level
        assert!(
            h.base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
        );
        assert_eq!(h.system_status, MavState::MAV_STATE_CRITICAL);
        let MavMessage::SYS_STATUS(st) = sys_status(&s) else {
            panic!()
        };
        assert!(
            !st.onboard_control_sensors_health
                .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE)
        );
        assert!(
            st.onboard_control_sensors_health
                .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS)
        );
        let MavMessage::GLOBAL_POSITION_INT(p) = global_position(&s, &Home::default()) else {
            panic!()
        };
        assert_eq!(p.relative_alt, 50_000);
        assert_eq!(p.alt, 590_000);
        assert_eq!(p.vx, 700);
        assert_eq!(p.vz, -50);
        // −0.5 rad is 331.35° on the 0..360 compass.
        assert_eq!(p.hdg, 33135);
        assert_eq!(surface_pulse_us(0.1, 0.4), 1625);
        assert_eq!(surface_pulse_us(-9.0, 0.4), 1000);
        let MavMessage::SERVO_OUTPUT_RAW(o) = servo_output(&s) else {
            panic!()
        };
        assert_eq!(
            (o.servo1_raw, o.servo2_raw, o.servo4_raw),
            (1625, 1250, 1500)
        );
        assert!(Rates::default().check().is_ok());
        let mut r = Rates::default();
        r.hz[2] = f64::NAN;
        assert!(
            r.check()
                .unwrap_err()
                .starts_with("attitude_hz: must be within")
        );
        r.hz[2] = 1.0;
        r.hz[0] = 0.0;
        assert!(
            r.check()
                .unwrap_err()
                .starts_with("heartbeat_hz: must be within 0.2")
        );
    }
}
