//! The navigator: sensor bytes in, the flight controller's [`Measurement`] out.
//!
//! It owns one streaming parser per port (braver-io) and keeps the latest of each quantity:
//! attitude, body rates and specific force from the CHR-6dm (whose on-board EKF already fuses
//! its gyros, accelerometers and magnetometer), position and velocity from the GPS, airspeed
//! from the Pitot sensor. Between GPS fixes (5 Hz) the altitude is propagated with the GPS climb
//! rate; the rotor speed follows the commanded throttle through the motor lag of the airframe
//! model. Everything is fixed-size: feeding bytes allocates nothing.

use crate::flight::Measurement;
use crate::sensors::Home;
use braver_io::Counters;
use braver_io::airspeed::{AirspeedError, Ms4525, true_airspeed_mps};
use braver_io::chr6dm::{Chr6dmMessage, Chr6dmParser};
use braver_io::gps::{GpsMessage, GpsParser};
use braver_io::ubx::{NavPvt, UbxMessage};
use nalgebra::Vector3;

/// Counts of what the navigator has taken in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NavCounters {
    /// NAV-PVT solutions used (3-D fix only).
    pub gps_fixes: u64,
    /// NAV-PVT solutions without a 3-D fix (ignored).
    pub gps_no_fix: u64,
    /// AHRS SENSOR_DATA packets used.
    pub ahrs_samples: u64,
    /// Pitot reads used.
    pub pitot_samples: u64,
    /// Pitot reads rejected (stale, fault, invalid counts).
    pub pitot_rejected: u64,
}

/// The navigator of one airplane.
#[derive(Debug, Clone)]
pub struct Navigator {
    home: Home,
    gps: GpsParser,
    ahrs: Chr6dmParser,
    pitot: Ms4525,
    counters: NavCounters,
    euler_rad: Vector3<f64>,
    omega_body_radps: Vector3<f64>,
    specific_force_mps2: Vector3<f64>,
    altitude_m: f64,
    climb_rate_mps: f64,
    airspeed_mps: f64,
    rotor_speed_radps: f64,
    pos_ned_m: Vector3<f64>,
    vel_ned_mps: Vector3<f64>,
    last_fix: Option<NavPvt>,
    max_rotor_speed_radps: f64,
    motor_time_constant_s: f64,
}

impl Navigator {
    /// A navigator about `home`, for a Pitot sensor `pitot` and a motor of the given maximum
    /// speed and time constant; `initial` seeds the estimate before the first samples.
    pub fn new(
        home: Home,
        pitot: Ms4525,
        initial: &Measurement,
        max_rotor_speed_radps: f64,
        motor_time_constant_s: f64,
    ) -> Self {
        Self {
            home,
            gps: GpsParser::default(),
            ahrs: Chr6dmParser::default(),
            pitot,
            counters: NavCounters::default(),
            euler_rad: initial.euler_rad,
            omega_body_radps: initial.omega_body_radps,
            specific_force_mps2: initial.specific_force_body_mps2,
            altitude_m: initial.altitude_m,
            climb_rate_mps: initial.climb_rate_mps,
            airspeed_mps: initial.airspeed_mps,
            rotor_speed_radps: initial.rotor_speed_radps,
            pos_ned_m: initial.pos_ned_m,
            vel_ned_mps: initial.vel_ned_mps,
            last_fix: None,
            max_rotor_speed_radps,
            motor_time_constant_s,
        }
    }

    /// Bytes from the GPS port.
    pub fn feed_gps(&mut self, bytes: &[u8]) {
        let mut input = bytes;
        while let Some(msg) = self.gps.next(&mut input) {
            if let GpsMessage::Ubx(UbxMessage::NavPvt(pvt)) = msg {
                if pvt.fix_type != 3 || pvt.flags & 1 == 0 {
                    self.counters.gps_no_fix += 1;
                    continue;
                }
                self.counters.gps_fixes += 1;
                self.altitude_m = pvt.h_msl_m - self.home.h_msl_m;
                self.climb_rate_mps = -pvt.vel_d_mps;
                let (north, east) = self.home.north_east_m(pvt.lat_deg, pvt.lon_deg);
                self.pos_ned_m = Vector3::new(north, east, -self.altitude_m);
                self.vel_ned_mps = Vector3::new(pvt.vel_n_mps, pvt.vel_e_mps, pvt.vel_d_mps);
                self.last_fix = Some(pvt);
            }
        }
    }

    /// Bytes from the AHRS port.
    pub fn feed_ahrs(&mut self, bytes: &[u8]) {
        let mut input = bytes;
        while let Some(msg) = self.ahrs.next(&mut input) {
            if let Chr6dmMessage::SensorData(d) = msg {
                let (Some(yaw), Some(pitch), Some(roll)) =
                    (d.yaw_rad(), d.pitch_rad(), d.roll_rad())
                else {
                    continue;
                };
                self.counters.ahrs_samples += 1;
                self.euler_rad = Vector3::new(yaw, pitch, roll);
                if let (Some(p), Some(q), Some(r)) = (d.value(9), d.value(10), d.value(11)) {
                    self.omega_body_radps = Vector3::new(p, q, r);
                }
                if let (Some(x), Some(y), Some(z)) = (d.value(12), d.value(13), d.value(14)) {
                    self.specific_force_mps2 = Vector3::new(x, y, z);
                }
            }
        }
    }

    /// One read of the Pitot sensor, with the static pressure (Pa) for the true airspeed.
    pub fn feed_pitot(
        &mut self,
        read: &[u8],
        static_pressure_pa: f64,
    ) -> Result<(), AirspeedError> {
        match self.pitot.decode(read) {
            Ok(r) => {
                self.counters.pitot_samples += 1;
                let temp_k = r.temp_k.unwrap_or(288.15);
                self.airspeed_mps = true_airspeed_mps(r.dp_pa.max(0.0), static_pressure_pa, temp_k);
                Ok(())
            }
            Err(e) => {
                self.counters.pitot_rejected += 1;
                Err(e)
            }
        }
    }

    /// Advances the propagated quantities by `dt_s` with the throttle that was commanded.
    pub fn propagate(&mut self, dt_s: f64, throttle: f64) {
        self.altitude_m += self.climb_rate_mps * dt_s;
        self.pos_ned_m += self.vel_ned_mps * dt_s;
        let target = throttle.clamp(0.0, 1.0) * self.max_rotor_speed_radps;
        let k = (dt_s / self.motor_time_constant_s).min(1.0);
        self.rotor_speed_radps += (target - self.rotor_speed_radps) * k;
    }

    /// The estimate for the flight controller.
    pub fn measurement(&self) -> Measurement {
        Measurement {
            euler_rad: self.euler_rad,
            omega_body_radps: self.omega_body_radps,
            altitude_m: self.altitude_m,
            climb_rate_mps: self.climb_rate_mps,
            airspeed_mps: self.airspeed_mps,
            rotor_speed_radps: self.rotor_speed_radps,
            specific_force_body_mps2: self.specific_force_mps2,
            pos_ned_m: self.pos_ned_m,
            vel_ned_mps: self.vel_ned_mps,
        }
    }

    /// The last GPS solution used, as decoded.
    pub fn last_fix(&self) -> Option<&NavPvt> {
        self.last_fix.as_ref()
    }

    /// The latest specific force from the AHRS, body axes, m/s².
    pub fn specific_force_body_mps2(&self) -> Vector3<f64> {
        self.specific_force_mps2
    }

    /// What the navigator has used and rejected.
    pub fn counters(&self) -> &NavCounters {
        &self.counters
    }

    /// The framing counters of the GPS and AHRS parsers.
    pub fn parser_counters(&self) -> (&Counters, &Counters) {
        (self.gps.counters(), self.ahrs.counters())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{SensorBytes, SensorNoise, SensorSuite, Truth};

    fn initial() -> Measurement {
        Measurement {
            euler_rad: Vector3::zeros(),
            omega_body_radps: Vector3::zeros(),
            altitude_m: 0.0,
            climb_rate_mps: 0.0,
            airspeed_mps: 7.0,
            rotor_speed_radps: 400.0,
            specific_force_body_mps2: Vector3::new(0.0, 0.0, -9.8),
            pos_ned_m: Vector3::zeros(),
            vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        }
    }

    fn truth() -> Truth {
        Truth {
            time_ns: 0,
            pos_ned_m: Vector3::new(120.0, -40.0, -35.0),
            vel_ned_mps: Vector3::new(6.0, 2.0, -0.5),
            euler_rad: Vector3::new(0.3, 0.05, -0.2),
            omega_body_radps: Vector3::new(0.1, -0.02, 0.05),
            specific_force_body_mps2: Vector3::new(0.4, 0.1, -9.7),
            dynamic_pressure_pa: 28.3,
            temperature_k: 298.15,
        }
    }

    #[test]
    fn noiseless_sensors_decode_to_the_truth() {
        let home = Home::default();
        let quiet = SensorNoise {
            gps_position_m: 0.0,
            gps_velocity_mps: 0.0,
            ahrs_angle_rad: 0.0,
            ahrs_rate_radps: 0.0,
            ahrs_accel_mps2: 0.0,
            pitot_pa: 0.0,
        };
        let mut suite = SensorSuite::new(home, quiet, 1);
        let mut nav = Navigator::new(home, *suite.pitot(), &initial(), 942.0, 0.08);
        let mut bytes = SensorBytes::default();
        suite.sample(&truth(), &mut bytes);
        nav.feed_gps(&bytes.gps[..bytes.gps_len]);
        nav.feed_ahrs(&bytes.ahrs[..bytes.ahrs_len]);
        let rho = 1.1549;
        nav.feed_pitot(&bytes.pitot.unwrap(), rho * 287.052_87 * 298.15)
            .unwrap();
        let m = nav.measurement();
        let t = truth();
        // Within the wire formats' resolution: 1 mm, 1 mm/s, 0.011°, 0.018°/s, 0.1 mg, 1 count.
        assert!((m.altitude_m - 35.0).abs() < 2e-3);
        assert!((m.climb_rate_mps - 0.5).abs() < 2e-3);
        assert!((m.euler_rad - t.euler_rad).amax() < 1e-4);
        assert!((m.omega_body_radps - t.omega_body_radps).amax() < 2e-4);
        assert!((m.specific_force_body_mps2 - t.specific_force_body_mps2).amax() < 2e-3);
        assert!((m.airspeed_mps - (2.0 * 28.3 / rho).sqrt()).abs() < 0.1);
        assert_eq!(nav.counters().gps_fixes, 1);
    }

    #[test]
    fn garbage_and_corrupt_frames_are_counted_and_skipped() {
        let home = Home::default();
        let mut suite = SensorSuite::new(home, SensorNoise::default(), 2);
        let mut nav = Navigator::new(home, *suite.pitot(), &initial(), 942.0, 0.08);
        let mut bytes = SensorBytes::default();
        suite.sample(&truth(), &mut bytes);
        let good = &bytes.ahrs[..bytes.ahrs_len];
        let mut corrupt = good.to_vec();
        corrupt[10] ^= 0x40; // breaks the checksum
        let mut stream = vec![0x13, b's', 0x00, 0xFF];
        stream.extend_from_slice(&corrupt);
        stream.extend_from_slice(good);
        nav.feed_ahrs(&stream);
        assert_eq!(nav.counters().ahrs_samples, 1);
        let (_, ahrs) = nav.parser_counters();
        assert_eq!(ahrs.checksum_errors, 1);
        assert!(ahrs.discarded_bytes >= 4);
        // A Pitot read with the fault status is rejected and counted, the airspeed kept.
        let before = nav.measurement().airspeed_mps;
        assert!(nav.feed_pitot(&[0xC0, 0, 0, 0], 97_000.0).is_err());
        assert_eq!(nav.counters().pitot_rejected, 1);
        assert_eq!(nav.measurement().airspeed_mps, before);
    }
}
