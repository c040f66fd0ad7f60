//! The payloads UBX messages carry, each as its field table (see [`payload!`]).

use serde::{Deserialize, Serialize};

use super::wire::payload;
use crate::args::{self, InvalidArgument};

const DEG_1E7: f64 = 1e-7;
const DEG_1E5: f64 = 1e-5;
const MM: f64 = 1e-3;
const CM: f64 = 1e-2;

payload! {
    /// UBX-NAV-PVT: navigation position, velocity and time solution.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct NavPvt {
        /// Payload length of the M8/M9/M10 message.
        pub const LEN: usize = 92;
        /// GPS time of week of the navigation epoch, ms.
        0 itow_ms: u32,
        /// UTC year.
        4 year: u16,
        /// UTC month, 1..12.
        6 month: u8,
        /// UTC day of month, 1..31.
        7 day: u8,
        /// UTC hour, 0..23.
        8 hour: u8,
        /// UTC minute, 0..59.
        9 min: u8,
        /// UTC second, 0..60.
        10 sec: u8,
        /// Validity flags (bit 0 validDate, 1 validTime, 2 fullyResolved, 3 validMag).
        11 valid: u8,
        /// Time accuracy estimate, ns.
        12 t_acc_ns: u32,
        /// Fraction of second, ns (-1e9..1e9).
        16 nano_ns: i32,
        /// Fix type: 0 none, 1 dead reckoning, 2 2D, 3 3D, 4 GNSS+DR, 5 time only.
        20 fix_type: u8,
        /// Fix status flags (bit 0 gnssFixOK).
        21 flags: u8,
        /// Additional flags.
        22 flags2: u8,
        /// Number of satellites used.
        23 num_sv: u8,
        /// Longitude, degrees.
        24 lon_deg: f64 = i32 * DEG_1E7,
        /// Latitude, degrees.
        28 lat_deg: f64 = i32 * DEG_1E7,
        /// Height above the ellipsoid, m.
        32 height_m: f64 = i32 * MM,
        /// Height above mean sea level, m.
        36 h_msl_m: f64 = i32 * MM,
        /// Horizontal accuracy estimate, m.
        40 h_acc_m: f64 = u32 * MM,
        /// Vertical accuracy estimate, m.
        44 v_acc_m: f64 = u32 * MM,
        /// North velocity, m/s.
        48 vel_n_mps: f64 = i32 * MM,
        /// East velocity, m/s.
        52 vel_e_mps: f64 = i32 * MM,
        /// Down velocity, m/s.
        56 vel_d_mps: f64 = i32 * MM,
        /// Ground speed (2D), m/s.
        60 g_speed_mps: f64 = i32 * MM,
        /// Heading of motion (2D), degrees.
        64 head_mot_deg: f64 = i32 * DEG_1E5,
        /// Speed accuracy estimate, m/s.
        68 s_acc_mps: f64 = u32 * MM,
        /// Heading accuracy estimate, degrees.
        72 head_acc_deg: f64 = u32 * DEG_1E5,
        /// Position dilution of precision.
        76 p_dop: f64 = u16 * 0.01,
        /// Bytes 78..84 as on the wire (flags3 and reserved on M8+, reserved on u-blox 7).
        78 reserved: [u8; 6],
        /// Heading of vehicle, degrees (92-byte version only).
        84 head_veh_deg: Option<f64> = i32 * DEG_1E5,
        /// Magnetic declination, degrees (92-byte version only).
        88 mag_dec_deg: Option<f64> = i16 * 0.01,
        /// Magnetic declination accuracy, degrees (92-byte version only).
        90 mag_acc_deg: Option<f64> = u16 * 0.01,
    }
}

/// What a fix type must be, in words.
pub(super) const FIX_TYPES: &str =
    "a fix type within 0..=5 (none, dead reckoning, 2D, 3D, GNSS+DR, time only)";

impl NavPvt {
    /// Payload length of the u-blox 7 (protocol 14) message.
    pub const LEN_V7: usize = 84;

    /// The fields with a range the u-blox interface description defines: the UTC date (a day
    /// the month has) and time (a second of 60 is a leap second), the fraction of a second,
    /// the fix type, the latitude and the longitude.
    pub(super) fn check_ranges(&self) -> Result<(), InvalidArgument> {
        let days = f64::from(args::days_in_month(self.year, self.month.clamp(1, 12)));
        let fields = [
            (
                "month",
                f64::from(self.month),
                1.0,
                12.0,
                "a month within 1..=12",
            ),
            (
                "day",
                f64::from(self.day),
                1.0,
                days,
                "a day of its month (1..=28, 29, 30 or 31)",
            ),
            (
                "hour",
                f64::from(self.hour),
                0.0,
                23.0,
                "an hour within 0..=23",
            ),
            (
                "min",
                f64::from(self.min),
                0.0,
                59.0,
                "a minute within 0..=59",
            ),
            (
                "sec",
                f64::from(self.sec),
                0.0,
                60.0,
                "a second within 0..=60 (60: a leap second)",
            ),
            (
                "nano_ns",
                f64::from(self.nano_ns),
                -1e9,
                1e9,
                "within -1e9..=1e9 ns",
            ),
            ("fix_type", f64::from(self.fix_type), 0.0, 5.0, FIX_TYPES),
            (
                "lat_deg",
                self.lat_deg,
                -90.0,
                90.0,
                "a latitude within ±90°",
            ),
            (
                "lon_deg",
                self.lon_deg,
                -180.0,
                180.0,
                "a longitude within ±180°",
            ),
        ];
        for (name, v, lo, hi, expected) in fields {
            args::in_range(name, v, lo, hi, expected)?;
        }
        Ok(())
    }

    /// Payload length this message encodes to (92, or 84 without the heading fields).
    pub fn payload_len(&self) -> usize {
        self.encoded_len()
    }
}

const _: () = assert!(NavPvt::SHORT_LEN == NavPvt::LEN_V7);

payload! {
    /// UBX-NAV-POSLLH: geodetic position.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct NavPosllh {
        /// Payload length.
        pub const LEN: usize = 28;
        /// GPS time of week, ms.
        0 itow_ms: u32,
        /// Longitude, degrees.
        4 lon_deg: f64 = i32 * DEG_1E7,
        /// Latitude, degrees.
        8 lat_deg: f64 = i32 * DEG_1E7,
        /// Height above the ellipsoid, m.
        12 height_m: f64 = i32 * MM,
        /// Height above mean sea level, m.
        16 h_msl_m: f64 = i32 * MM,
        /// Horizontal accuracy estimate, m.
        20 h_acc_m: f64 = u32 * MM,
        /// Vertical accuracy estimate, m.
        24 v_acc_m: f64 = u32 * MM,
    }
}

payload! {
    /// UBX-NAV-VELNED: velocity in the NED frame (note: cm/s on the wire).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct NavVelned {
        /// Payload length.
        pub const LEN: usize = 36;
        /// GPS time of week, ms.
        0 itow_ms: u32,
        /// North velocity, m/s.
        4 vel_n_mps: f64 = i32 * CM,
        /// East velocity, m/s.
        8 vel_e_mps: f64 = i32 * CM,
        /// Down velocity, m/s.
        12 vel_d_mps: f64 = i32 * CM,
        /// Speed (3D), m/s.
        16 speed_mps: f64 = u32 * CM,
        /// Ground speed (2D), m/s.
        20 g_speed_mps: f64 = u32 * CM,
        /// Heading of motion (2D), degrees.
        24 heading_deg: f64 = i32 * DEG_1E5,
        /// Speed accuracy estimate, m/s.
        28 s_acc_mps: f64 = u32 * CM,
        /// Course/heading accuracy estimate, degrees.
        32 c_acc_deg: f64 = u32 * DEG_1E5,
    }
}

payload! {
    /// UBX-NAV-SOL: ECEF navigation solution (u-blox 6 and later).
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct NavSol {
        /// Payload length.
        pub const LEN: usize = 52;
        /// GPS time of week, ms.
        0 itow_ms: u32,
        /// Fractional time of week, ns.
        4 ftow_ns: i32,
        /// GPS week number.
        8 week: i16,
        /// Fix type: 0 none, 1 DR, 2 2D, 3 3D, 4 GPS+DR, 5 time only.
        10 gps_fix: u8,
        /// Fix status flags (bit 0 gpsFixOK).
        11 flags: u8,
        /// ECEF X, m.
        12 ecef_x_m: f64 = i32 * CM,
        /// ECEF Y, m.
        16 ecef_y_m: f64 = i32 * CM,
        /// ECEF Z, m.
        20 ecef_z_m: f64 = i32 * CM,
        /// 3D position accuracy estimate, m.
        24 p_acc_m: f64 = u32 * CM,
        /// ECEF X velocity, m/s.
        28 ecef_vx_mps: f64 = i32 * CM,
        /// ECEF Y velocity, m/s.
        32 ecef_vy_mps: f64 = i32 * CM,
        /// ECEF Z velocity, m/s.
        36 ecef_vz_mps: f64 = i32 * CM,
        /// Speed accuracy estimate, m/s.
        40 s_acc_mps: f64 = u32 * CM,
        /// Position dilution of precision.
        44 p_dop: f64 = u16 * 0.01,
        /// Reserved byte 46 as on the wire.
        46 reserved1: u8,
        /// Number of satellites used.
        47 num_sv: u8,
        /// Reserved bytes 48..52 as on the wire.
        48 reserved2: [u8; 4],
    }
}

payload! {
    /// UBX-NAV-STATUS: receiver navigation status.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub struct NavStatus {
        /// Payload length.
        pub const LEN: usize = 16;
        /// GPS time of week, ms.
        0 itow_ms: u32,
        /// Fix type: 0 none, 1 DR, 2 2D, 3 3D, 4 GPS+DR, 5 time only.
        4 gps_fix: u8,
        /// Navigation status flags (bit 0 gpsFixOk).
        5 flags: u8,
        /// Fix status information.
        6 fix_stat: u8,
        /// Further information about navigation output.
        7 flags2: u8,
        /// Time to first fix, ms.
        8 ttff_ms: u32,
        /// Milliseconds since start-up or reset.
        12 msss_ms: u32,
    }
}

payload! {
    /// UBX-CFG-RATE: measurement and navigation rate.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub struct CfgRate {
        pub(super) const LEN: usize = 6;
        /// Measurement period, ms (e.g. 200 for 5 Hz).
        0 meas_rate_ms: u16,
        /// Navigation solutions per measurement (1).
        2 nav_rate: u16,
        /// Time reference: 0 UTC, 1 GPS.
        4 time_ref: u16,
    }
}

payload! {
    /// UBX-CFG-MSG (short form): output rate of one message on the current port.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub struct CfgMsg {
        pub(super) const LEN: usize = 3;
        /// Class of the configured message.
        0 msg_class: u8,
        /// Id of the configured message.
        1 msg_id: u8,
        /// Output rate, in navigation solutions per message (0 disables, 1 every solution).
        2 rate: u8,
    }
}

payload! {
    /// UBX-CFG-MSG (long form, 8 bytes): output rate of one message on each of the six I/O ports.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
    pub struct CfgMsgPorts {
        pub(super) const LEN: usize = 8;
        /// Class of the configured message.
        0 msg_class: u8,
        /// Id of the configured message.
        1 msg_id: u8,
        /// Output rate per port: I2C (DDC), UART1, UART2, USB, SPI, reserved.
        2 rates: [u8; 6],
    }
}

// ACK-ACK and ACK-NAK are struct variants of `UbxMessage` rather than structs of their own;
// this is their shared payload.
payload! {
    pub(super) struct Ack {
        pub(super) const LEN: usize = 2;
        0 class: u8,
        1 id: u8,
    }
}
