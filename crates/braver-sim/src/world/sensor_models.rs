//! Sensor error models as imperfect as the Braver's real devices, behind the
//! simulated sensors of [`crate::world::sensors`]:
//!
//! - **GPS** (u-blox NEO-6 class): a first-order Gauss–Markov position error per axis, the
//!   error model of Beard & McLain, *Small Unmanned Aircraft* (2012), §7.5 (and of Rankin,
//!   "GPS and differential GPS: an error model for sensor simulation", PLANS 1994), plus white
//!   position and velocity noise; the receiver's latency (the solution describes the airplane
//!   `latency_s` before its bytes arrive); reported hAcc/vAcc/sAcc equal to the standard
//!   deviations of the error it makes (per axis); fix loss at random times and re-acquisition,
//!   and scripted faults (an outage, a position glitch) for tests.
//! - **AHRS** (CH Robotics CHR-6dm): gyro bias (the residual after its ZERO_RATE_GYROS
//!   calibration) and noise, accelerometer bias and noise, and the attitude its filter makes.
//!   The CHR-6dm corrects its gyro-propagated roll and pitch with the accelerometers, taking the
//!   specific force as gravity (CHR-6dm datasheet, "EKF ... accelerometer update"). In a
//!   sustained coordinated turn the specific force lies along the body's −z axis, so the
//!   accelerometer says "level" and the estimate is pulled toward wings-level at the filter's
//!   rate while the gyros turn its error about the vertical at the turn rate ω, so the lean
//!   settles at φ k / √(k² + ω²) for a gain k = 1/τ (3.9° in a 20° turn at 7 m/s, more in a
//!   wider, slower turn):
//!   the mechanism analysed by Premerlani & Bizard, "Direction Cosine Matrix IMU: Theory"
//!   (2009, centripetal acceleration) and by Euston, Coote, Mahony, Kim & Hamel, "A complementary
//!   filter for attitude estimation of a fixed-wing UAV" (IROS 2008). It is modelled by such a
//!   complementary filter: Euler rates from the measured gyros, corrected toward the
//!   accelerometer's roll and pitch with time constant `tilt_time_constant_s`, and toward the
//!   magnetometer's heading (true heading plus a fixed offset and a once-per-revolution
//!   hard-iron term) with `heading_time_constant_s`.
//! - **Pitot** (MS4525DO, ±1 psi): a scale error of the dynamic pressure (installation), an
//!   offset left after zeroing, noise, the tubing's first-order lag; the 14-bit quantisation is
//!   the encoder's own (one count is 1.05 Pa over the ±1 psi span).
//!
//! Everything is drawn from the suite's seeded generator; nothing allocates.

use braver_control::attitude::wrap_pi;
use braver_dynamics::seeded::SimRng;
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::StandardNormal;

/// GPS receiver errors (defaults: a u-blox NEO-6 in open sky).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsModel {
    /// Stationary σ of the Gauss–Markov horizontal error per axis, m. The NEO-6 datasheet gives
    /// 2.5 m CEP horizontally, i.e. about 2.1 m per axis in all: 1.8 m of it slow, the rest white.
    pub horizontal_sigma_m: f64,
    /// Stationary σ of the Gauss–Markov vertical error, m (vertical GPS errors are about 1.5–2
    /// times the horizontal ones: worse geometry).
    pub vertical_sigma_m: f64,
    /// Correlation time of the Gauss–Markov errors, s (multipath and atmospheric errors change
    /// over tens of seconds on a moving receiver).
    pub correlation_time_s: f64,
    /// White horizontal position noise per axis, m.
    pub white_horizontal_m: f64,
    /// White vertical position noise, m.
    pub white_vertical_m: f64,
    /// White velocity noise per axis, m/s (NEO-6: 0.1 m/s at 50 %, σ ≈ 0.15 m/s; horizontal and
    /// vertical alike here).
    pub velocity_sigma_mps: f64,
    /// Receiver latency: the age of the solution when its bytes arrive, s (100–200 ms for
    /// u-blox receivers at 5 Hz; the estimator's default assumes 0.15 s). Whole 10 ms.
    pub latency_s: f64,
    /// Mean time between random fix losses, s (0: never).
    pub mean_time_between_losses_s: f64,
    /// Mean duration of a random fix loss, s.
    pub mean_loss_duration_s: f64,
    /// A scripted outage (no fix): start, s (negative: none).
    pub outage_start_s: f64,
    /// Its duration, s.
    pub outage_duration_s: f64,
    /// A scripted position glitch (unreported by hAcc): start, s (negative: none).
    pub glitch_start_s: f64,
    /// Its duration, s.
    pub glitch_duration_s: f64,
    /// Its offset, NED, m.
    #[serde(deserialize_with = "braver_dynamics::toml_location::exact_array")]
    pub glitch_ned_m: [f64; 3],
}

impl Default for GpsModel {
    fn default() -> Self {
        Self {
            horizontal_sigma_m: 1.8,
            vertical_sigma_m: 3.0,
            correlation_time_s: 30.0,
            white_horizontal_m: 0.5,
            white_vertical_m: 0.8,
            velocity_sigma_mps: 0.15,
            latency_s: 0.15,
            mean_time_between_losses_s: 0.0,
            mean_loss_duration_s: 3.0,
            outage_start_s: -1.0,
            outage_duration_s: 0.0,
            glitch_start_s: -1.0,
            glitch_duration_s: 0.0,
            glitch_ned_m: [0.0; 3],
        }
    }
}

/// AHRS errors (defaults: a CHR-6dm after its gyro zeroing).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AhrsModel {
    /// σ of each gyro's constant bias left after the zero-rate calibration, rad/s (0.1°/s).
    pub gyro_bias_sigma_radps: f64,
    /// Gyro white noise per sample, rad/s (MEMS rate gyros of ~0.035°/s/√Hz over the
    /// CHR-6dm's ~50 Hz bandwidth: 0.25°/s).
    pub gyro_noise_radps: f64,
    /// σ of each accelerometer's constant bias, m/s² (5 mg).
    pub accel_bias_sigma_mps2: f64,
    /// Accelerometer white noise per sample, m/s² (an ADXL335-class part: 150 µg/√Hz over
    /// ~100 Hz is 0.02 m/s²).
    pub accel_noise_mps2: f64,
    /// Time constant of the filter's accelerometer (gravity) correction of roll and pitch, s:
    /// the rate at which it leans in a sustained turn.
    pub tilt_time_constant_s: f64,
    /// Time constant of its magnetometer correction of the heading, s.
    pub heading_time_constant_s: f64,
    /// σ of the magnetometer's constant heading offset (declination and soft-iron residual), rad.
    pub heading_offset_sigma_rad: f64,
    /// Amplitude of the once-per-revolution (hard-iron) heading error, rad.
    pub heading_hard_iron_rad: f64,
    /// White noise of the reported angles, rad.
    pub angle_noise_rad: f64,
}

impl Default for AhrsModel {
    fn default() -> Self {
        Self {
            gyro_bias_sigma_radps: 0.1f64.to_radians(),
            gyro_noise_radps: 0.25f64.to_radians(),
            accel_bias_sigma_mps2: 0.05,
            accel_noise_mps2: 0.02,
            tilt_time_constant_s: 10.0,
            heading_time_constant_s: 5.0,
            heading_offset_sigma_rad: 2f64.to_radians(),
            heading_hard_iron_rad: 1f64.to_radians(),
            angle_noise_rad: 0.1f64.to_radians(),
        }
    }
}

/// Pitot errors (defaults: an MS4525DO-001PD on a wing-mounted tube).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PitotModel {
    /// Measured over true dynamic pressure (the tube's installation/position error).
    pub scale: f64,
    /// σ of the offset left after zeroing on the ground, Pa (about two counts).
    pub offset_sigma_pa: f64,
    /// White noise per read, Pa (about one count).
    pub noise_pa: f64,
    /// First-order lag of the tubing and the sensor, s.
    pub lag_s: f64,
    /// A scripted blockage of the tube (water, an insect: the sensor reads its offset only):
    /// start, s (negative: none).
    pub blockage_start_s: f64,
    /// Its duration, s.
    pub blockage_duration_s: f64,
}

impl Default for PitotModel {
    fn default() -> Self {
        Self {
            scale: 0.95,
            offset_sigma_pa: 2.0,
            noise_pa: 1.0,
            lag_s: 0.05,
            blockage_start_s: -1.0,
            blockage_duration_s: 0.0,
        }
    }
}

/// The realistic sensor model: every device's error sources.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RealisticModel {
    /// The GPS.
    pub gps: GpsModel,
    /// The AHRS.
    pub ahrs: AhrsModel,
    /// The Pitot sensor.
    pub pitot: PitotModel,
    /// The battery and its power monitor.
    pub battery: crate::world::battery::BatteryModel,
    /// The barometer ([`crate::world::baro`]).
    pub baro: crate::world::baro::BaroModel,
}

impl RealisticModel {
    /// The first field out of bounds, named as in a scenario file, and why.
    pub fn first_violation(&self) -> Option<(&'static str, f64)> {
        let g = &self.gps;
        let a = &self.ahrs;
        let p = &self.pitot;
        let checks: [(&'static str, f64, f64, f64); 22] = [
            ("gps.horizontal_sigma_m", g.horizontal_sigma_m, 0.0, 100.0),
            ("gps.vertical_sigma_m", g.vertical_sigma_m, 0.0, 100.0),
            ("gps.correlation_time_s", g.correlation_time_s, 0.1, 1e5),
            ("gps.white_horizontal_m", g.white_horizontal_m, 0.0, 100.0),
            ("gps.white_vertical_m", g.white_vertical_m, 0.0, 100.0),
            ("gps.velocity_sigma_mps", g.velocity_sigma_mps, 0.0, 10.0),
            ("gps.latency_s", g.latency_s, 0.0, MAX_LATENCY_S),
            (
                "gps.mean_time_between_losses_s",
                g.mean_time_between_losses_s,
                0.0,
                1e7,
            ),
            (
                "gps.mean_loss_duration_s",
                g.mean_loss_duration_s,
                0.0,
                3600.0,
            ),
            ("gps.outage_duration_s", g.outage_duration_s, 0.0, 3600.0),
            ("gps.glitch_duration_s", g.glitch_duration_s, 0.0, 3600.0),
            (
                "ahrs.gyro_bias_sigma_radps",
                a.gyro_bias_sigma_radps,
                0.0,
                1.0,
            ),
            ("ahrs.gyro_noise_radps", a.gyro_noise_radps, 0.0, 1.0),
            (
                "ahrs.accel_bias_sigma_mps2",
                a.accel_bias_sigma_mps2,
                0.0,
                5.0,
            ),
            ("ahrs.accel_noise_mps2", a.accel_noise_mps2, 0.0, 5.0),
            (
                "ahrs.tilt_time_constant_s",
                a.tilt_time_constant_s,
                0.01,
                1e4,
            ),
            (
                "ahrs.heading_time_constant_s",
                a.heading_time_constant_s,
                0.01,
                1e4,
            ),
            (
                "ahrs.heading_offset_sigma_rad",
                a.heading_offset_sigma_rad,
                0.0,
                1.0,
            ),
            ("pitot.scale", p.scale, 0.5, 2.0),
            ("pitot.offset_sigma_pa", p.offset_sigma_pa, 0.0, 100.0),
            ("pitot.lag_s", p.lag_s, 0.0, 10.0),
            ("pitot.blockage_duration_s", p.blockage_duration_s, 0.0, 1e5),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((name, v));
            }
        }
        let others = [
            ("gps.outage_start_s", g.outage_start_s),
            ("gps.glitch_start_s", g.glitch_start_s),
            ("gps.glitch_ned_m", g.glitch_ned_m[0]),
            ("gps.glitch_ned_m", g.glitch_ned_m[1]),
            ("gps.glitch_ned_m", g.glitch_ned_m[2]),
            ("ahrs.heading_hard_iron_rad", a.heading_hard_iron_rad),
            ("ahrs.angle_noise_rad", a.angle_noise_rad),
            ("pitot.noise_pa", p.noise_pa),
            ("pitot.blockage_start_s", p.blockage_start_s),
        ];
        others
            .into_iter()
            .find(|(_, v)| !v.is_finite() || v.abs() > 1e6)
            .or_else(|| self.battery.first_violation())
            .or_else(|| self.baro.first_violation())
    }
}

/// The longest receiver latency modelled, s (the history holds 64 samples at 100 Hz).
pub const MAX_LATENCY_S: f64 = 0.6;
const HISTORY: usize = 64;

/// A normal draw of σ `sigma`; always draws, so that zeroing one error source leaves every
/// other draw of a seed as it was.
fn gauss(rng: &mut SimRng, sigma: f64) -> f64 {
    sigma * rng.sample::<f64, _>(StandardNormal)
}

fn gauss3(rng: &mut SimRng, sigma: f64) -> Vector3<f64> {
    Vector3::new(gauss(rng, sigma), gauss(rng, sigma), gauss(rng, sigma))
}

/// What the GPS receiver reports at one epoch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsSolution {
    /// Whether it has a 3-D fix.
    pub fix: bool,
    /// Position NED about home, m (the airplane `latency_s` ago, plus the error).
    pub pos_ned_m: Vector3<f64>,
    /// Velocity NED, m/s.
    pub vel_ned_mps: Vector3<f64>,
    /// Reported horizontal accuracy (per axis), m.
    pub h_acc_m: f64,
    /// Reported vertical accuracy, m.
    pub v_acc_m: f64,
    /// Reported speed accuracy, m/s.
    pub s_acc_mps: f64,
}

/// What the AHRS reports at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AhrsSample {
    /// Euler angles (ψ, θ, φ) of its filter, rad.
    pub euler_rad: Vector3<f64>,
    /// Gyros, rad/s.
    pub omega_body_radps: Vector3<f64>,
    /// Accelerometers (specific force), m/s².
    pub specific_force_body_mps2: Vector3<f64>,
}

/// The state of the realistic model between samples.
#[derive(Debug, Clone)]
pub struct RealisticState {
    model: RealisticModel,
    gm_error_m: Vector3<f64>,
    history: [(u64, Vector3<f64>, Vector3<f64>); HISTORY],
    history_len: usize,
    history_next: usize,
    loss_until_ns: u64,
    gyro_bias_radps: Vector3<f64>,
    accel_bias_mps2: Vector3<f64>,
    heading_offset_rad: f64,
    hard_iron_phase_rad: f64,
    filter_euler_rad: Option<Vector3<f64>>,
    last_ahrs_ns: Option<u64>,
    pitot_offset_pa: f64,
    pitot_lagged_pa: Option<f64>,
    last_pitot_ns: Option<u64>,
    battery: crate::world::battery::BatteryState,
}

impl RealisticState {
    /// The model's state at the start, its constant errors drawn from `rng`.
    pub fn new(model: RealisticModel, rng: &mut SimRng) -> Self {
        let g = &model.gps;
        let gm_error_m = Vector3::new(
            gauss(rng, g.horizontal_sigma_m),
            gauss(rng, g.horizontal_sigma_m),
            gauss(rng, g.vertical_sigma_m),
        );
        let a = &model.ahrs;
        Self {
            model,
            gm_error_m,
            history: [(0, Vector3::zeros(), Vector3::zeros()); HISTORY],
            history_len: 0,
            history_next: 0,
            loss_until_ns: 0,
            gyro_bias_radps: gauss3(rng, a.gyro_bias_sigma_radps),
            accel_bias_mps2: gauss3(rng, a.accel_bias_sigma_mps2),
            heading_offset_rad: gauss(rng, a.heading_offset_sigma_rad),
            hard_iron_phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
            filter_euler_rad: None,
            last_ahrs_ns: None,
            pitot_offset_pa: gauss(rng, model.pitot.offset_sigma_pa),
            pitot_lagged_pa: None,
            last_pitot_ns: None,
            battery: crate::world::battery::BatteryState::new(model.battery),
        }
    }

    /// The battery drawn by the ESC's current up to `t_ns`; its monitor's reading when due.
    pub fn battery(
        &mut self,
        t_ns: u64,
        esc_current_a: f64,
    ) -> Option<braver_io::power::PowerReading> {
        self.battery.sample(t_ns, esc_current_a)
    }

    /// The model.
    pub fn model(&self) -> &RealisticModel {
        &self.model
    }

    /// Records the truth at `t_ns` (every call of the suite, so the receiver can report it
    /// `latency_s` later).
    pub fn record(&mut self, t_ns: u64, pos_ned_m: Vector3<f64>, vel_ned_mps: Vector3<f64>) {
        self.history[self.history_next] = (t_ns, pos_ned_m, vel_ned_mps);
        self.history_next = (self.history_next + 1) % HISTORY;
        self.history_len = (self.history_len + 1).min(HISTORY);
    }

    fn delayed(&self, t_ns: u64) -> (Vector3<f64>, Vector3<f64>) {
        let latency_ns = (self.model.gps.latency_s * 1e9).round() as u64;
        let want = t_ns.saturating_sub(latency_ns);
        // Newest first: the first sample at or before the solution's time.
        let mut oldest = self.history[(self.history_next + HISTORY - 1) % HISTORY];
        for k in 1..=self.history_len {
            let h = self.history[(self.history_next + HISTORY - k) % HISTORY];
            oldest = h;
            if h.0 <= want {
                return (h.1, h.2);
            }
        }
        (oldest.1, oldest.2)
    }

    /// The GPS solution of the epoch at `t_ns`, `dt_s` after the previous one.
    pub fn gps(&mut self, t_ns: u64, dt_s: f64, rng: &mut SimRng) -> GpsSolution {
        let g = self.model.gps;
        let phi = libm::exp(-dt_s / g.correlation_time_s);
        let drive = (1.0 - phi * phi).sqrt();
        self.gm_error_m = Vector3::new(
            phi * self.gm_error_m.x + drive * gauss(rng, g.horizontal_sigma_m),
            phi * self.gm_error_m.y + drive * gauss(rng, g.horizontal_sigma_m),
            phi * self.gm_error_m.z + drive * gauss(rng, g.vertical_sigma_m),
        );
        let t_s = t_ns as f64 / 1e9;
        // Random losses: a Poisson process of starts, each lasting an exponential time.
        if g.mean_time_between_losses_s > 0.0
            && t_ns >= self.loss_until_ns
            && rng.random::<f64>() < dt_s / g.mean_time_between_losses_s
        {
            let u: f64 = rng.random_range(1e-9..1.0);
            let d = -g.mean_loss_duration_s * libm::log(u);
            self.loss_until_ns = t_ns + (d * 1e9) as u64;
        }
        let scripted = |start: f64, dur: f64| start >= 0.0 && t_s >= start && t_s < start + dur;
        let fix = t_ns >= self.loss_until_ns && !scripted(g.outage_start_s, g.outage_duration_s);
        let (pos, vel) = self.delayed(t_ns);
        let white = Vector3::new(
            gauss(rng, g.white_horizontal_m),
            gauss(rng, g.white_horizontal_m),
            gauss(rng, g.white_vertical_m),
        );
        let mut pos_err = self.gm_error_m + white;
        if scripted(g.glitch_start_s, g.glitch_duration_s) {
            pos_err += Vector3::from(g.glitch_ned_m);
        }
        GpsSolution {
            fix,
            pos_ned_m: pos + pos_err,
            vel_ned_mps: vel + gauss3(rng, g.velocity_sigma_mps),
            h_acc_m: libm::hypot(g.horizontal_sigma_m, g.white_horizontal_m),
            v_acc_m: libm::hypot(g.vertical_sigma_m, g.white_vertical_m),
            s_acc_mps: g.velocity_sigma_mps,
        }
    }

    /// The AHRS sample at `t_ns` from the true attitude, rates and specific force.
    pub fn ahrs(
        &mut self,
        t_ns: u64,
        euler_rad: Vector3<f64>,
        omega_body_radps: Vector3<f64>,
        specific_force_mps2: Vector3<f64>,
        rng: &mut SimRng,
    ) -> AhrsSample {
        let a = self.model.ahrs;
        let gyro = omega_body_radps + self.gyro_bias_radps + gauss3(rng, a.gyro_noise_radps);
        let accel = specific_force_mps2 + self.accel_bias_mps2 + gauss3(rng, a.accel_noise_mps2);
        let dt_s = self
            .last_ahrs_ns
            .map_or(0.0, |last| t_ns.saturating_sub(last) as f64 / 1e9);
        self.last_ahrs_ns = Some(t_ns);
        // The filter starts converged on the truth (it aligned before the flight).
        let mut e = self.filter_euler_rad.unwrap_or(euler_rad);
        if dt_s > 0.0 {
            let (theta, phi) = (e.y, e.z);
            let (p, q, r) = (gyro.x, gyro.y, gyro.z);
            let (sp, cp) = libm::sincos(phi);
            let ct = libm::cos(theta).max(0.05);
            let rates = Vector3::new(
                (q * sp + r * cp) / ct,
                q * cp - r * sp,
                p + (q * sp + r * cp) * libm::tan(theta),
            );
            // Gravity as the accelerometer sees it, and the magnetometer's heading.
            let roll_acc = libm::atan2(-accel.y, -accel.z);
            let pitch_acc = libm::atan2(accel.x, libm::hypot(accel.y, accel.z));
            let true_psi = euler_rad.x;
            let heading_mag = true_psi
                + self.heading_offset_rad
                + a.heading_hard_iron_rad * libm::sin(true_psi + self.hard_iron_phase_rad);
            let k_tilt = (dt_s / a.tilt_time_constant_s).min(1.0);
            let k_head = (dt_s / a.heading_time_constant_s).min(1.0);
            e += rates * dt_s;
            e.x += k_head * wrap_pi(heading_mag - e.x);
            e.y += k_tilt * (pitch_acc - e.y);
            e.z += k_tilt * wrap_pi(roll_acc - e.z);
            e.x = wrap_pi(e.x);
            e.z = wrap_pi(e.z);
            e.y = e.y.clamp(-1.5, 1.5);
        }
        self.filter_euler_rad = Some(e);
        AhrsSample {
            euler_rad: e + gauss3(rng, a.angle_noise_rad),
            omega_body_radps: gyro,
            specific_force_body_mps2: accel,
        }
    }

    /// The differential pressure the Pitot sensor reads at `t_ns` for the true one, Pa.
    pub fn pitot(&mut self, t_ns: u64, dynamic_pressure_pa: f64, rng: &mut SimRng) -> f64 {
        let p = self.model.pitot;
        let t_s = t_ns as f64 / 1e9;
        let blocked = p.blockage_start_s >= 0.0
            && t_s >= p.blockage_start_s
            && t_s < p.blockage_start_s + p.blockage_duration_s;
        let dynamic = if blocked { 0.0 } else { dynamic_pressure_pa };
        let measured = p.scale * dynamic + self.pitot_offset_pa;
        let dt_s = self
            .last_pitot_ns
            .map_or(0.0, |last| t_ns.saturating_sub(last) as f64 / 1e9);
        self.last_pitot_ns = Some(t_ns);
        let lagged = match self.pitot_lagged_pa {
            Some(y) if p.lag_s > 0.0 => y + (measured - y) * (1.0 - libm::exp(-dt_s / p.lag_s)),
            _ => measured,
        };
        self.pitot_lagged_pa = Some(lagged);
        lagged + gauss(rng, p.noise_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use braver_dynamics::seeded::sim_rng;

    #[test]
    fn the_gauss_markov_error_has_its_stationary_sigma_and_correlation() {
        let mut rng = sim_rng(4);
        let model = RealisticModel {
            gps: GpsModel {
                white_horizontal_m: 0.0,
                white_vertical_m: 0.0,
                latency_s: 0.0,
                ..GpsModel::default()
            },
            ..Default::default()
        };
        let mut s = RealisticState::new(model, &mut rng);
        s.record(0, Vector3::zeros(), Vector3::zeros());
        let n = 200_000;
        let (mut sum2, mut lag1) = (0.0, 0.0);
        let mut prev = 0.0;
        for k in 0..n {
            let e = s.gps(k * 200_000_000, 0.2, &mut rng).pos_ned_m.x;
            sum2 += e * e;
            if k > 0 {
                lag1 += e * prev;
            }
            prev = e;
        }
        let var = sum2 / n as f64;
        // 200 000 samples of a 150-sample correlation: about 1300 independent ones, so the
        // variance is within 4 % (1σ); 10 % is 2.5σ.
        assert!((var.sqrt() - 1.8).abs() < 0.18, "sigma {}", var.sqrt());
        let rho = lag1 / (n - 1) as f64 / var;
        assert!((rho - libm::exp(-0.2f64 / 30.0)).abs() < 0.005, "rho {rho}");
    }

    #[test]
    fn the_solution_is_the_airplane_latency_ago() {
        let mut rng = sim_rng(5);
        let model = RealisticModel {
            gps: GpsModel {
                horizontal_sigma_m: 0.0,
                vertical_sigma_m: 0.0,
                white_horizontal_m: 0.0,
                white_vertical_m: 0.0,
                velocity_sigma_mps: 0.0,
                ..GpsModel::default()
            },
            ..Default::default()
        };
        let mut s = RealisticState::new(model, &mut rng);
        for k in 0..100u64 {
            let t = k * 10_000_000;
            s.record(
                t,
                Vector3::new(7.0 * t as f64 / 1e9, 0.0, 0.0),
                Vector3::zeros(),
            );
        }
        let sol = s.gps(990_000_000, 0.2, &mut rng);
        // 0.99 s − 0.15 s = 0.84 s at 7 m/s.
        assert!((sol.pos_ned_m.x - 5.88).abs() < 1e-9, "{}", sol.pos_ned_m.x);
    }

    #[test]
    fn the_ahrs_leans_toward_level_in_a_sustained_coordinated_turn() {
        let mut rng = sim_rng(6);
        let model = RealisticModel {
            ahrs: AhrsModel {
                gyro_bias_sigma_radps: 0.0,
                gyro_noise_radps: 0.0,
                accel_bias_sigma_mps2: 0.0,
                accel_noise_mps2: 0.0,
                angle_noise_rad: 0.0,
                heading_offset_sigma_rad: 0.0,
                heading_hard_iron_rad: 0.0,
                ..AhrsModel::default()
            },
            ..Default::default()
        };
        let mut s = RealisticState::new(model, &mut rng);
        // A level coordinated turn at 20° of bank: the specific force is g/cos φ along −z, the
        // turn rate g tan φ / V about the vertical.
        let (phi, v, g) = (20f64.to_radians(), 7.0, 9.80665);
        let psi_dot = g * libm::tan(phi) / v;
        let omega = Vector3::new(0.0, psi_dot * libm::sin(phi), psi_dot * libm::cos(phi));
        let f = Vector3::new(0.0, 0.0, -g / libm::cos(phi));
        let mut last = Vector3::zeros();
        let mut psi = 0.0;
        for k in 0..=6000u64 {
            let t = k * 10_000_000;
            psi = wrap_pi(psi_dot * t as f64 / 1e9);
            last = s
                .ahrs(t, Vector3::new(psi, 0.0, phi), omega, f, &mut rng)
                .euler_rad;
        }
        // The gravity estimate is pulled toward the body's −z axis (φ away) at k = 1/τ while
        // the gyros turn its error about the vertical at the turn rate ω: in steady state the
        // error is φ k / √(k² + ω²), here 3.85° (mostly in pitch: it lags the pull by 79°).
        let k = 1.0 / 10.0;
        let expected = phi * k / libm::hypot(k, psi_dot);
        let err = libm::hypot(last.z - phi, last.y);
        assert!(
            (err - expected).abs() < 0.1 * expected,
            "lean {}° expected {}° (heading {psi})",
            err.to_degrees(),
            expected.to_degrees()
        );
    }

    #[test]
    fn every_default_is_within_bounds_and_a_nan_is_named() {
        assert_eq!(RealisticModel::default().first_violation(), None);
        let mut m = RealisticModel::default();
        m.pitot.lag_s = f64::NAN;
        assert_eq!(m.first_violation().map(|v| v.0), Some("pitot.lag_s"));
    }
}
