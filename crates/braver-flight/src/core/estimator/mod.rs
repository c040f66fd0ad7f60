//! The navigation estimator: an error-state extended Kalman filter at the control rate that
//! fuses the GPS, the AHRS, the Pitot sensor and the barometer and estimates the wind.
//!
//! The nominal state is propagated with the AHRS attitude and accelerometers (strapdown in
//! NED: v̇ = R (f − b) + g, ṗ = v); the filter estimates the error of 17 states
//! ([`idx`]): position and velocity NED, the horizontal wind, a small rotation ε that corrects
//! the AHRS attitude (`R = (I + [ε]×) R_ahrs`: the CHR-6dm's lean in turns and its
//! magnetometer heading error, observable through the GPS velocity), the accelerometer's
//! body-z bias, the Pitot scale (true airspeed over the sensor's), and the GPS receiver's
//! slowly wandering position error as a first-order Gauss–Markov process per axis (Beard &
//! McLain, *Small Unmanned Aircraft*, 2012, §7.5: the model the simulated receiver follows; with
//! it the covariance stays honest about the part of the GPS error no other sensor can see), and
//! the barometer's altitude bias as a random walk.
//! The horizontal accelerometer biases are left out: in level flight they are indistinguishable
//! from a tilt error (g·δθ), which ε already carries.
//!
//! Measurements:
//! - **GPS** position and velocity, each with its reported accuracy (hAcc, vAcc per axis as
//!   σ; sAcc) as noise; the white part of the position noise is what the reported accuracy
//!   leaves above the Gauss–Markov σ. The receiver's latency is compensated: the innovation is
//!   taken against the nominal state of `gps_latency_s` ago (a 64-entry ring at the control
//!   rate) and the correction applied to the present one (and to the stored past).
//! - **Pitot**: the air velocity a = v − w (w horizontal) as its magnitude |a| = k V_pitot and
//!   a synthetic sideslip a_y / a_x = 0 in body axes (PX4 EKF2's airspeed and sideslip fusion
//!   for fixed wings). Its direction carries the heading: this makes the wind observable in
//!   turns and gives dead reckoning from airspeed, heading and wind when the GPS is lost. The
//!   angle of attack is left free, and the sideslip is a soft constraint (σ 0.1 rad), so a
//!   banked turn's α and β do not read as a heading error.
//!
//! The attitude correction walks slowly about down (the AHRS's magnetometer heading, which
//! alone holds the heading without GPS) and faster about north and east (its lean, which the
//! CHR-6dm takes within seconds of entering a turn).
//! - **Barometer**: the altitude above home its pressure gives, h_baro = −p_D + b_baro.
//!
//! **Why a bias state, not a complementary filter.** Both slow altitude errors are states of
//! the one filter: the GPS's vertical Gauss–Markov error (σ 3 m, correlation 30 s) and the
//! barometer's bias, which starts at what its zeroing at home left (`baro_initial_bias_sigma_m`)
//! and walks slowly (temperature drift, weather). The filter tells them apart by those priors
//! and dynamics, so the altitude follows the barometer and the GPS only pulls its bias over
//! minutes, with a covariance that says so (the GPS's error is not averaged into the altitude
//! as a fixed crossover would). It is the structure of PX4's EKF2 (baro as the height
//! reference, its bias estimated against the GPS) and of Beard & McLain §8. When the
//! barometer fails ([`crate::core::baro_check`]) the updates stop: the GPS alone holds the
//! altitude again, through its Gauss–Markov state.
//!
//! Every update is gated by its innovation's normalised square (χ² at 99.9 % by default); a gated GPS
//! position is counted and not used, and after `reset_after_s` of nothing but gated positions
//! the filter re-initialises its position on the GPS and says so ([`GpsOutcome::Reset`]).
//! Fixed-size nalgebra matrices on the stack: nothing allocates.

use nalgebra::{Rotation3, SMatrix, SVector, Vector2, Vector3};

mod config;
mod covariance;
#[cfg(test)]
mod tests;
mod updates;

pub use config::EstimatorConfig;

/// Number of error states.
pub const N: usize = 17;
/// Indices of the error states.
pub mod idx {
    /// Position NED, m (3).
    pub const POS: usize = 0;
    /// Velocity NED, m/s (3).
    pub const VEL: usize = 3;
    /// Horizontal wind north, east, m/s (2).
    pub const WIND: usize = 6;
    /// Attitude correction of the AHRS, a small rotation in NED, rad (3).
    pub const ATT: usize = 8;
    /// Accelerometer bias along body z, m/s² (1).
    pub const ACCEL_BIAS_Z: usize = 11;
    /// Pitot scale: true airspeed over the sensor's (1).
    pub const PITOT_SCALE: usize = 12;
    /// GPS position error (Gauss–Markov), NED, m (3).
    pub const GPS_BIAS: usize = 13;
    /// Barometer altitude bias, m (1).
    pub const BARO_BIAS: usize = 16;
}

type Mat = SMatrix<f64, N, N>;
type VecN = SVector<f64, N>;
const GRAVITY_MPS2: f64 = 9.80665;
const HISTORY: usize = 64;
/// Random walk of the accelerometer's z bias, m/s² per √s.
const ACCEL_BIAS_WALK: f64 = 1e-4;
/// Random walk of the Pitot scale, per √s.
const PITOT_SCALE_WALK: f64 = 1e-4;

/// Counts of what the estimator did with its measurements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EstimatorCounters {
    /// GPS fixes fused.
    pub gps_fused: u64,
    /// GPS positions rejected by the innovation gate.
    pub gps_rejected: u64,
    /// GPS velocities rejected by the gate.
    pub gps_vel_rejected: u64,
    /// Re-initialisations on the GPS after a sustained disagreement.
    pub resets: u64,
    /// Pitot air velocities fused.
    pub pitot_fused: u64,
    /// Pitot air velocities rejected by the gate.
    pub pitot_rejected: u64,
    /// Barometer altitudes fused.
    pub baro_fused: u64,
    /// Barometer altitudes rejected by the gate.
    pub baro_rejected: u64,
}

/// What became of one GPS fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GpsOutcome {
    /// The first fix: the state starts on it.
    Initialised,
    /// Fused (the velocity possibly gated apart).
    Fused,
    /// The position's innovation failed the gate: not used.
    Rejected {
        /// Its normalised innovation squared.
        nis: f64,
    },
    /// The GPS disagreed for `reset_after_s`: the position was re-initialised on it.
    Reset {
        /// The distance the position jumped, m.
        jump_m: f64,
    },
}

/// A GPS fix as the estimator takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsFix {
    /// Position NED about home, m.
    pub pos_ned_m: Vector3<f64>,
    /// Velocity NED, m/s.
    pub vel_ned_mps: Vector3<f64>,
    /// Reported horizontal accuracy (per axis σ), m.
    pub h_acc_m: f64,
    /// Reported vertical accuracy, m.
    pub v_acc_m: f64,
    /// Reported speed accuracy, m/s.
    pub s_acc_mps: f64,
}

/// The latest innovations, for the log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Innovations {
    /// GPS position innovation NED, m.
    pub gps_pos_m: [f64; 3],
    /// GPS velocity innovation NED, m/s.
    pub gps_vel_mps: [f64; 3],
    /// Its normalised square (position).
    pub gps_pos_nis: f64,
    /// Pitot airspeed innovation, m/s.
    pub airspeed_mps: f64,
    /// Synthetic sideslip innovation, rad.
    pub sideslip_rad: f64,
    /// Their normalised square.
    pub air_nis: f64,
    /// Barometer altitude innovation, m.
    pub baro_m: f64,
    /// Its normalised square.
    pub baro_nis: f64,
}

/// The error-state EKF.
#[derive(Debug, Clone)]
pub struct Estimator {
    config: EstimatorConfig,
    initialised: bool,
    pos_ned_m: Vector3<f64>,
    vel_ned_mps: Vector3<f64>,
    wind_ne_mps: Vector2<f64>,
    att_err_rad: Vector3<f64>,
    accel_bias_z_mps2: f64,
    pitot_scale: f64,
    gps_bias_m: Vector3<f64>,
    baro_bias_m: f64,
    p: Mat,
    ahrs_rot: Rotation3<f64>,
    history: [(u64, Vector3<f64>, Vector3<f64>); HISTORY],
    history_len: usize,
    history_next: usize,
    rejected_since_ns: Option<u64>,
    innovations: Innovations,
    counters: EstimatorCounters,
}

fn skew(v: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Body → NED rotation of Euler angles (ψ, θ, φ).
fn rotation(euler_rad: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(euler_rad.z, euler_rad.y, euler_rad.x)
}

impl Estimator {
    /// An estimator not yet initialised (it starts on the first GPS fix).
    pub fn new(config: EstimatorConfig) -> Self {
        Self {
            config,
            initialised: false,
            pos_ned_m: Vector3::zeros(),
            vel_ned_mps: Vector3::zeros(),
            wind_ne_mps: Vector2::zeros(),
            att_err_rad: Vector3::zeros(),
            accel_bias_z_mps2: 0.0,
            pitot_scale: 1.0,
            gps_bias_m: Vector3::zeros(),
            baro_bias_m: 0.0,
            p: Mat::zeros(),
            ahrs_rot: Rotation3::identity(),
            history: [(0, Vector3::zeros(), Vector3::zeros()); HISTORY],
            history_len: 0,
            history_next: 0,
            rejected_since_ns: None,
            innovations: Innovations::default(),
            counters: EstimatorCounters::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// Whether a first fix has started the state.
    pub fn initialised(&self) -> bool {
        self.initialised
    }

    fn markov_sigma(&self) -> Vector3<f64> {
        let c = &self.config;
        Vector3::new(
            c.gps_markov_horizontal_m,
            c.gps_markov_horizontal_m,
            c.gps_markov_vertical_m,
        )
    }

    fn start_on(&mut self, fix: &GpsFix, reset_only_position: bool) {
        let latency = self.config.gps_latency_s;
        self.pos_ned_m = fix.pos_ned_m + fix.vel_ned_mps * latency;
        self.vel_ned_mps = fix.vel_ned_mps;
        self.gps_bias_m = Vector3::zeros();
        let white = self.white_sigma(fix);
        let markov = self.markov_sigma();
        // Clear every correlation of the restarted states.
        let restart = |p: &mut Mat, i: usize| {
            for j in 0..N {
                p[(i, j)] = 0.0;
                p[(j, i)] = 0.0;
            }
        };
        for k in 0..3 {
            for i in [idx::POS + k, idx::VEL + k, idx::GPS_BIAS + k] {
                restart(&mut self.p, i);
            }
            let sb = markov[k] * markov[k];
            // p̂ = z: its error is the receiver's slow error plus the white one; the slow error
            // estimate (0) errs by minus the same slow error.
            self.p[(idx::POS + k, idx::POS + k)] = sb + white[k] * white[k];
            self.p[(idx::GPS_BIAS + k, idx::GPS_BIAS + k)] = sb;
            self.p[(idx::POS + k, idx::GPS_BIAS + k)] = -sb;
            self.p[(idx::GPS_BIAS + k, idx::POS + k)] = -sb;
            self.p[(idx::VEL + k, idx::VEL + k)] = fix.s_acc_mps.max(0.1).powi(2) + 0.1;
        }
        if !reset_only_position {
            self.wind_ne_mps = Vector2::zeros();
            self.att_err_rad = Vector3::zeros();
            self.accel_bias_z_mps2 = 0.0;
            self.pitot_scale = 1.0;
            self.baro_bias_m = 0.0;
            let c = self.config;
            for k in 0..2 {
                self.p[(idx::WIND + k, idx::WIND + k)] = c.initial_wind_sigma_mps.powi(2);
            }
            for k in 0..3 {
                self.p[(idx::ATT + k, idx::ATT + k)] = c.initial_attitude_sigma_rad.powi(2);
            }
            self.p[(idx::ACCEL_BIAS_Z, idx::ACCEL_BIAS_Z)] = 0.1f64.powi(2);
            self.p[(idx::PITOT_SCALE, idx::PITOT_SCALE)] = c.initial_pitot_scale_sigma.powi(2);
            self.p[(idx::BARO_BIAS, idx::BARO_BIAS)] = c.baro_initial_bias_sigma_m.powi(2);
        }
        self.history_len = 0;
        self.initialised = true;
    }

    fn white_sigma(&self, fix: &GpsFix) -> Vector3<f64> {
        let m = self.markov_sigma();
        let min = self.config.gps_min_white_m;
        let white = |acc: f64, markov: f64| (acc * acc - markov * markov).max(min * min).sqrt();
        Vector3::new(
            white(fix.h_acc_m, m.x),
            white(fix.h_acc_m, m.y),
            white(fix.v_acc_m, m.z),
        )
    }

    /// The corrected body → NED rotation.
    fn attitude(&self) -> Rotation3<f64> {
        Rotation3::new(self.att_err_rad) * self.ahrs_rot
    }

    /// Propagates by `dt_s` to `t_ns` with the AHRS attitude (ψ, θ, φ) and specific force.
    pub fn predict(
        &mut self,
        t_ns: u64,
        dt_s: f64,
        ahrs_euler_rad: &Vector3<f64>,
        specific_force_body_mps2: &Vector3<f64>,
    ) {
        self.ahrs_rot = rotation(ahrs_euler_rad);
        if !(self.initialised && dt_s > 0.0 && dt_s < 1.0) {
            return;
        }
        let r = self.attitude();
        let f_body = specific_force_body_mps2 - Vector3::new(0.0, 0.0, self.accel_bias_z_mps2);
        let f_ned = r * f_body;
        let a = f_ned + Vector3::new(0.0, 0.0, GRAVITY_MPS2);
        self.pos_ned_m += self.vel_ned_mps * dt_s + 0.5 * a * dt_s * dt_s;
        self.vel_ned_mps += a * dt_s;
        let tau = self.config.gps_markov_time_s;
        let decay = libm::exp(-dt_s / tau);
        self.gps_bias_m *= decay;

        let dv_datt = -skew(&f_ned) * dt_s;
        let dv_dbias = -(r * Vector3::z()) * dt_s;
        self.propagate_covariance(dt_s, decay, &dv_datt, &dv_dbias);
        for v in self.gps_bias_m.iter_mut() {
            if v.abs() < 1e-150 {
                *v = 0.0;
            }
        }

        self.history[self.history_next] = (t_ns, self.pos_ned_m, self.vel_ned_mps);
        self.history_next = (self.history_next + 1) % HISTORY;
        self.history_len = (self.history_len + 1).min(HISTORY);
    }

    /// A measurement update of dimension `M`: innovation `nu`, Jacobian `h`, noise variances
    /// `r`. Returns the normalised innovation squared and whether it passed `gate`.
    fn update<const M: usize>(
        &mut self,
        nu: &SVector<f64, M>,
        h: &SMatrix<f64, M, N>,
        r: &SVector<f64, M>,
        gate: f64,
    ) -> (f64, bool) {
        let ph = self.p * h.transpose();
        let s = h * ph + SMatrix::<f64, M, M>::from_diagonal(r);
        let Some(s_inv) = s.try_inverse() else {
            return (f64::INFINITY, false);
        };
        let nis = (nu.transpose() * s_inv * nu)[(0, 0)];
        if !(nis.is_finite() && nis <= gate) {
            return (nis, false);
        }
        let k = ph * s_inv;
        let dx = k * nu;
        // P − K S Kᵀ = P − K (P Hᵀ)ᵀ, symmetrised.
        self.p -= k * ph.transpose();
        self.p = 0.5 * (self.p + self.p.transpose());
        self.inject(&dx);
        (nis, true)
    }

    fn inject(&mut self, dx: &VecN) {
        let dp = Vector3::new(dx[idx::POS], dx[idx::POS + 1], dx[idx::POS + 2]);
        let dv = Vector3::new(dx[idx::VEL], dx[idx::VEL + 1], dx[idx::VEL + 2]);
        self.pos_ned_m += dp;
        self.vel_ned_mps += dv;
        self.wind_ne_mps += Vector2::new(dx[idx::WIND], dx[idx::WIND + 1]);
        self.att_err_rad += Vector3::new(dx[idx::ATT], dx[idx::ATT + 1], dx[idx::ATT + 2]);
        self.accel_bias_z_mps2 += dx[idx::ACCEL_BIAS_Z];
        self.pitot_scale += dx[idx::PITOT_SCALE];
        self.baro_bias_m += dx[idx::BARO_BIAS];
        self.gps_bias_m += Vector3::new(
            dx[idx::GPS_BIAS],
            dx[idx::GPS_BIAS + 1],
            dx[idx::GPS_BIAS + 2],
        );
        // The stored past moves with the present, so a later delayed innovation is not
        // counted twice.
        for k in 0..self.history_len {
            let h = &mut self.history[(self.history_next + HISTORY - 1 - k) % HISTORY];
            h.1 += dp;
            h.2 += dv;
        }
    }

    /// Position NED, m.
    pub fn pos_ned_m(&self) -> Vector3<f64> {
        self.pos_ned_m
    }

    /// Velocity NED, m/s.
    pub fn vel_ned_mps(&self) -> Vector3<f64> {
        self.vel_ned_mps
    }

    /// Horizontal wind north, east, m/s.
    pub fn wind_ne_mps(&self) -> Vector2<f64> {
        self.wind_ne_mps
    }

    /// The AHRS attitude of the last prediction corrected by the estimated error, Euler
    /// (ψ, θ, φ), rad.
    pub fn euler_rad(&self) -> Vector3<f64> {
        let (roll, pitch, yaw) = self.attitude().euler_angles();
        Vector3::new(yaw, pitch, roll)
    }

    /// An AHRS attitude (ψ, θ, φ) corrected by the estimated error, rad (for the newest AHRS
    /// sample, which the next prediction will use).
    pub fn corrected_euler_rad(&self, ahrs_euler_rad: &Vector3<f64>) -> Vector3<f64> {
        let r = Rotation3::new(self.att_err_rad) * rotation(ahrs_euler_rad);
        let (roll, pitch, yaw) = r.euler_angles();
        Vector3::new(yaw, pitch, roll)
    }

    /// The estimated attitude correction (a small rotation in NED), rad.
    pub fn attitude_error_rad(&self) -> Vector3<f64> {
        self.att_err_rad
    }

    /// The Pitot scale (true airspeed over the sensor's).
    pub fn pitot_scale(&self) -> f64 {
        self.pitot_scale
    }

    /// The accelerometer's body-z bias, m/s².
    pub fn accel_bias_z_mps2(&self) -> f64 {
        self.accel_bias_z_mps2
    }

    /// The barometer's altitude bias (its altitude minus the true one), m.
    pub fn baro_bias_m(&self) -> f64 {
        self.baro_bias_m
    }

    /// The receiver's slow position error, NED, m.
    pub fn gps_bias_m(&self) -> Vector3<f64> {
        self.gps_bias_m
    }

    /// The airspeed the ground speed and the wind give (for a failed Pitot), m/s.
    pub fn airspeed_from_wind_mps(&self) -> f64 {
        let v = self.vel_ned_mps;
        libm::hypot(
            libm::hypot(v.x - self.wind_ne_mps.x, v.y - self.wind_ne_mps.y),
            v.z,
        )
    }

    /// The covariance diagonal (variances in the order of [`idx`]).
    pub fn variances(&self) -> VecN {
        self.p.diagonal()
    }

    /// The full covariance.
    pub fn covariance(&self) -> &SMatrix<f64, N, N> {
        &self.p
    }

    /// The latest innovations.
    pub fn innovations(&self) -> &Innovations {
        &self.innovations
    }

    /// What was fused, gated and reset.
    pub fn counters(&self) -> &EstimatorCounters {
        &self.counters
    }
}
