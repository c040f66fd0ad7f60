//! Simulated sensors: the true state of the 6-DOF model turned into the exact bytes the
//! Braver's three devices send (Section V-B of the paper; wire formats in docs/sensors.md):
//!
//! - the u-blox GPS: UBX NAV-PVT at 5 Hz (position from a flat-earth offset about a home point,
//!   NED velocity), with white position and velocity noise;
//! - the CHR-6dm AHRS: SENSOR_DATA at 100 Hz with yaw, pitch, roll, the three gyros and the
//!   three accelerometers (specific force), with white angle and rate noise;
//! - the MS4525DO Pitot sensor: its 4-byte I²C read at 10 Hz (the paper's 10 Hz bandwidth),
//!   differential pressure ½ ρ V² plus noise.
//!
//! Two error models ([`SensorModel`]): `white`, the white noise above, and `realistic`, the
//! devices' own error sources ([`crate::world::sensor_models`]: Gauss–Markov GPS error and latency, a
//! leaning AHRS filter, Pitot offset and lag), the default, which also reads the battery through
//! an INA226 power monitor ([`crate::world::battery`]) and has a BMP280 barometer at 20 Hz
//! ([`crate::world::baro`]; the white model has neither).
//!
//! The bytes come from braver-io's encoders, so the simulated flight controller reads them
//! through the same parsers as in flight. Encoding writes into fixed buffers: no allocation.

use crate::world::baro::{BaroState, BaroTruth};
use crate::world::sensor_models::{RealisticModel, RealisticState};
use braver_dynamics::seeded::{SimRng, sim_rng};
pub use braver_flight::Home;
use braver_io::airspeed::Ms4525;
use braver_io::chr6dm::{Chr6dmConfig, Chr6dmMessage, SensorData, channel_bit};
use braver_io::ubx::{NavPvt, UbxMessage};
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;

/// Noise of the simulated sensors (standard deviations of white noise per sample).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// GPS horizontal and vertical position, m.
    pub gps_position_m: f64,
    /// GPS velocity, m/s.
    pub gps_velocity_mps: f64,
    /// AHRS Euler angles, rad.
    pub ahrs_angle_rad: f64,
    /// AHRS gyros, rad/s.
    pub ahrs_rate_radps: f64,
    /// AHRS accelerometers, m/s².
    pub ahrs_accel_mps2: f64,
    /// Pitot differential pressure, Pa.
    pub pitot_pa: f64,
}

impl SensorNoise {
    /// No noise at all: the true state, quantised only by the wire formats.
    pub const NONE: SensorNoise = SensorNoise {
        gps_position_m: 0.0,
        gps_velocity_mps: 0.0,
        ahrs_angle_rad: 0.0,
        ahrs_rate_radps: 0.0,
        ahrs_accel_mps2: 0.0,
        pitot_pa: 0.0,
    };
}

impl Default for SensorNoise {
    /// Typical figures: a u-blox 6 (about 1 m, 0.1 m/s), the CHR-6dm's EKF output (0.5°,
    /// 0.5°/s), an MS4525DO at low speed (0.5 Pa).
    fn default() -> Self {
        Self {
            gps_position_m: 1.0,
            gps_velocity_mps: 0.1,
            ahrs_angle_rad: 0.5f64.to_radians(),
            ahrs_rate_radps: 0.5f64.to_radians(),
            ahrs_accel_mps2: 0.05,
            pitot_pa: 0.5,
        }
    }
}

/// The error model of the simulated sensors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "preset", rename_all = "snake_case", deny_unknown_fields)]
// A configuration value, copied once per flight: its size is no cost.
#[allow(clippy::large_enum_variant)]
pub enum SensorModel {
    /// White noise on every quantity, nothing else.
    White(SensorNoise),
    /// The devices' error sources (the default).
    Realistic(RealisticModel),
}

impl Default for SensorModel {
    /// The realistic model: the flight side's estimator is configured for the real devices
    /// (the u-blox's latency, its Gauss–Markov error), so it is what the simulation should show.
    fn default() -> Self {
        SensorModel::Realistic(RealisticModel::default())
    }
}

impl From<SensorNoise> for SensorModel {
    fn from(n: SensorNoise) -> Self {
        SensorModel::White(n)
    }
}

impl SensorModel {
    /// The preset by name: `white` or `realistic`.
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "white" => Some(SensorModel::White(SensorNoise::default())),
            "realistic" => Some(Self::default()),
            _ => None,
        }
    }
}

/// The truth a sensor sample is made from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Simulation time, ns.
    pub time_ns: u64,
    /// Position in NED, m.
    pub pos_ned_m: Vector3<f64>,
    /// Velocity in NED, m/s.
    pub vel_ned_mps: Vector3<f64>,
    /// Euler angles (ψ, θ, φ), rad.
    pub euler_rad: Vector3<f64>,
    /// Body rates, rad/s.
    pub omega_body_radps: Vector3<f64>,
    /// Specific force (non-gravitational acceleration) in body axes, m/s².
    pub specific_force_body_mps2: Vector3<f64>,
    /// Differential (dynamic) pressure at the Pitot tube, Pa.
    pub dynamic_pressure_pa: f64,
    /// Outside air temperature, K.
    pub temperature_k: f64,
    /// Static pressure at home, Pa (the barometer's hydrostatic column starts there).
    pub home_pressure_pa: f64,
    /// Current the ESC draws from the battery, A (the avionics' own is the battery model's).
    pub esc_current_a: f64,
}

/// Active channels of the simulated AHRS: angles, gyros, accelerometers.
pub const AHRS_MASK: u16 = channel_bit(0)
    | channel_bit(1)
    | channel_bit(2)
    | channel_bit(9)
    | channel_bit(10)
    | channel_bit(11)
    | channel_bit(12)
    | channel_bit(13)
    | channel_bit(14);

/// The barometer's own stream of draws, offset from the sensors' seed.
const BARO_SEED_OFFSET: u64 = 0xBA40_5EED;

/// Periods of the devices, ns.
const GPS_PERIOD_NS: u64 = 200_000_000;
const AHRS_PERIOD_NS: u64 = 10_000_000;
const PITOT_PERIOD_NS: u64 = 100_000_000;

/// Bytes produced by the sensors in one call, each in its own fixed buffer.
#[derive(Debug, Clone)]
pub struct SensorBytes {
    /// GPS serial port bytes.
    pub gps: [u8; 128],
    /// Valid length of `gps`.
    pub gps_len: usize,
    /// AHRS serial port bytes.
    pub ahrs: [u8; 64],
    /// Valid length of `ahrs`.
    pub ahrs_len: usize,
    /// The Pitot sensor's 4-byte I²C read, if one was due.
    pub pitot: Option<[u8; 4]>,
    /// The battery monitor's reading (an INA226's, [`crate::world::battery`]), if one was due
    /// (the realistic model only).
    pub battery: Option<braver_io::power::PowerReading>,
    /// The barometer's read (trimming and data registers), if one was due (the realistic
    /// model only).
    pub baro: Option<braver_io::baro::BaroRead>,
}

impl Default for SensorBytes {
    fn default() -> Self {
        Self {
            gps: [0; 128],
            gps_len: 0,
            ahrs: [0; 64],
            ahrs_len: 0,
            pitot: None,
            battery: None,
            baro: None,
        }
    }
}

impl SensorBytes {
    /// The flight core's input of one cycle at `t_ns` from these bytes: the two ports' bytes,
    /// the Pitot, barometer and battery reads that were due, nothing from an RC receiver, and
    /// no overrun (a simulated cycle is never late).
    pub fn cycle_input(&self, t_ns: u64) -> braver_flight::CycleInput<'_> {
        braver_flight::CycleInput {
            t_ns,
            gps: &self.gps[..self.gps_len],
            ahrs: &self.ahrs[..self.ahrs_len],
            pitot: self.pitot.as_slice(),
            baro: self.baro.as_slice(),
            rc: &[],
            overran: false,
            missed_periods: 0,
            battery: self.battery,
        }
    }
}

/// The three simulated devices.
#[derive(Debug, Clone)]
pub struct SensorSuite {
    home: Home,
    noise: SensorNoise,
    realistic: Option<RealisticState>,
    last_gps_ns: Option<u64>,
    ahrs_config: Chr6dmConfig,
    pitot: Ms4525,
    baro: Option<BaroState>,
    rng: SimRng,
    next_gps_ns: u64,
    next_ahrs_ns: u64,
    next_pitot_ns: u64,
}

impl SensorSuite {
    /// Sensors about `home` with the error `model` (a [`SensorNoise`] is the white model),
    /// seeded.
    pub fn new(home: Home, model: impl Into<SensorModel>, seed: u64) -> Self {
        let mut rng = sim_rng(seed);
        let (noise, realistic, baro) = match model.into() {
            SensorModel::White(n) => (n, None, None),
            SensorModel::Realistic(m) => (
                SensorNoise::default(),
                Some(RealisticState::new(m, &mut rng)),
                Some(BaroState::new(m.baro, seed ^ BARO_SEED_OFFSET)),
            ),
        };
        Self {
            home,
            noise,
            realistic,
            last_gps_ns: None,
            ahrs_config: Chr6dmConfig::default(),
            pitot: Ms4525::default(),
            baro,
            rng,
            next_gps_ns: 0,
            next_ahrs_ns: 0,
            next_pitot_ns: 0,
        }
    }

    /// The home point.
    pub fn home(&self) -> &Home {
        &self.home
    }

    /// The Pitot sensor model (its transfer function is what a parser must invert).
    pub fn pitot(&self) -> &Ms4525 {
        &self.pitot
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            sigma * self.rng.sample::<f64, _>(StandardNormal)
        } else {
            0.0
        }
    }

    /// Writes the bytes of every device whose sample is due at `truth.time_ns` into `out`
    /// (lengths are reset first).
    pub fn sample(&mut self, truth: &Truth, out: &mut SensorBytes) {
        out.gps_len = 0;
        out.ahrs_len = 0;
        out.pitot = None;
        out.battery = None;
        out.baro = None;
        if self.realistic.is_some() {
            self.sample_realistic(truth, out);
            return;
        }
        let t = truth.time_ns;
        if t >= self.next_gps_ns {
            self.next_gps_ns += GPS_PERIOD_NS;
            let msg = UbxMessage::NavPvt(self.nav_pvt(truth));
            // A NAV-PVT frame is 100 bytes: it always fits.
            out.gps_len = msg.encode(&mut out.gps).unwrap_or(0);
        }
        if t >= self.next_ahrs_ns {
            self.next_ahrs_ns += AHRS_PERIOD_NS;
            let mut si = [0.0; 15];
            for k in 0..3 {
                si[k] = truth.euler_rad[k] + self.gauss(self.noise.ahrs_angle_rad);
                si[9 + k] = truth.omega_body_radps[k] + self.gauss(self.noise.ahrs_rate_radps);
                si[12 + k] =
                    truth.specific_force_body_mps2[k] + self.gauss(self.noise.ahrs_accel_mps2);
            }
            // The device reports yaw in (−180°, 180°].
            si[0] = braver_control::attitude::wrap_pi(si[0]);
            let msg =
                Chr6dmMessage::SensorData(SensorData::from_si(AHRS_MASK, &si, &self.ahrs_config));
            out.ahrs_len = msg.encode(&mut out.ahrs).unwrap_or(0);
        }
        if t >= self.next_pitot_ns {
            self.next_pitot_ns += PITOT_PERIOD_NS;
            let dp = truth.dynamic_pressure_pa + self.gauss(self.noise.pitot_pa);
            // Out of the sensor's span, the device would report a rail code: give none.
            out.pitot = self.pitot.encode(dp, truth.temperature_k).ok();
        }
    }

    fn sample_realistic(&mut self, truth: &Truth, out: &mut SensorBytes) {
        let Some(model) = self.realistic.as_mut() else {
            return;
        };
        let t = truth.time_ns;
        model.record(t, truth.pos_ned_m, truth.vel_ned_mps);
        if t >= self.next_gps_ns {
            self.next_gps_ns += GPS_PERIOD_NS;
            let dt_s = self
                .last_gps_ns
                .map_or(GPS_PERIOD_NS, |last| t.saturating_sub(last)) as f64
                / 1e9;
            self.last_gps_ns = Some(t);
            let sol = model.gps(t, dt_s, &mut self.rng);
            let mut pvt = nav_pvt(
                &self.home,
                t,
                sol.pos_ned_m,
                sol.vel_ned_mps,
                [sol.h_acc_m, sol.v_acc_m, sol.s_acc_mps],
            );
            if !sol.fix {
                // What a u-blox sends without a fix: no fix type, the gnssFixOK flag clear,
                // accuracies that say so.
                pvt.fix_type = 0;
                pvt.flags = 0;
                pvt.num_sv = 2;
                pvt.h_acc_m = 4_000.0;
                pvt.v_acc_m = 4_000.0;
                pvt.s_acc_mps = 20.0;
            }
            out.gps_len = UbxMessage::NavPvt(pvt).encode(&mut out.gps).unwrap_or(0);
        }
        if t >= self.next_ahrs_ns {
            self.next_ahrs_ns += AHRS_PERIOD_NS;
            let s = model.ahrs(
                t,
                truth.euler_rad,
                truth.omega_body_radps,
                truth.specific_force_body_mps2,
                &mut self.rng,
            );
            let mut si = [0.0; 15];
            for k in 0..3 {
                si[k] = s.euler_rad[k];
                si[9 + k] = s.omega_body_radps[k];
                si[12 + k] = s.specific_force_body_mps2[k];
            }
            si[0] = braver_control::attitude::wrap_pi(si[0]);
            let msg =
                Chr6dmMessage::SensorData(SensorData::from_si(AHRS_MASK, &si, &self.ahrs_config));
            out.ahrs_len = msg.encode(&mut out.ahrs).unwrap_or(0);
        }
        out.battery = model.battery(t, truth.esc_current_a);
        if let Some(baro) = self.baro.as_mut() {
            out.baro = baro.sample(&BaroTruth {
                t_ns: t,
                altitude_m: -truth.pos_ned_m.z,
                home_pressure_pa: truth.home_pressure_pa,
                air_temperature_k: truth.temperature_k,
                dynamic_pressure_pa: truth.dynamic_pressure_pa,
            });
        }
        // The lag runs at every call, the reads at 10 Hz.
        let dp = model.pitot(t, truth.dynamic_pressure_pa, &mut self.rng);
        if t >= self.next_pitot_ns {
            self.next_pitot_ns += PITOT_PERIOD_NS;
            out.pitot = self.pitot.encode(dp, truth.temperature_k).ok();
        }
    }

    fn nav_pvt(&mut self, truth: &Truth) -> NavPvt {
        let n = self.noise;
        let north = truth.pos_ned_m.x + self.gauss(n.gps_position_m);
        let east = truth.pos_ned_m.y + self.gauss(n.gps_position_m);
        let down = truth.pos_ned_m.z + self.gauss(n.gps_position_m);
        let vel = truth.vel_ned_mps
            + Vector3::new(
                self.gauss(n.gps_velocity_mps),
                self.gauss(n.gps_velocity_mps),
                self.gauss(n.gps_velocity_mps),
            );
        nav_pvt(
            &self.home,
            truth.time_ns,
            Vector3::new(north, east, down),
            vel,
            [n.gps_position_m, 1.5 * n.gps_position_m, n.gps_velocity_mps],
        )
    }
}

/// A 3-D-fix NAV-PVT of a position and velocity about `home` with the accuracies
/// (hAcc, vAcc, sAcc).
fn nav_pvt(home: &Home, t_ns: u64, pos: Vector3<f64>, vel: Vector3<f64>, acc: [f64; 3]) -> NavPvt {
    {
        let (north, east, down) = (pos.x, pos.y, pos.z);
        let (lat, lon) = home.lat_lon_deg(north, east);
        let ground_speed = libm::hypot(vel.x, vel.y);
        let h_msl = home.h_msl_m - down;
        let itow_ms = (t_ns / 1_000_000 % 604_800_000) as u32;
        NavPvt {
            itow_ms,
            year: 2014,
            month: 9,
            day: 29,
            hour: 12,
            min: 0,
            sec: 0,
            valid: 0x07,
            t_acc_ns: 50,
            nano_ns: 0,
            fix_type: 3,
            flags: 0x01,
            flags2: 0,
            num_sv: 9,
            lon_deg: lon,
            lat_deg: lat,
            // The geoid undulation at Monterrey is about −20 m.
            height_m: h_msl - 20.0,
            h_msl_m: h_msl,
            h_acc_m: acc[0],
            v_acc_m: acc[1],
            vel_n_mps: vel.x,
            vel_e_mps: vel.y,
            vel_d_mps: vel.z,
            g_speed_mps: ground_speed,
            head_mot_deg: libm::atan2(vel.y, vel.x).to_degrees().rem_euclid(360.0),
            s_acc_mps: acc[2],
            head_acc_deg: 1.0,
            p_dop: 1.2,
            reserved: [0; 6],
            head_veh_deg: Some(0.0),
            mag_dec_deg: Some(4.0),
            mag_acc_deg: Some(0.5),
        }
    }
}
