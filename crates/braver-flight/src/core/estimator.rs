//! The navigation estimator: an error-state extended Kalman filter at the control rate that
//! fuses the GPS, the AHRS and the Pitot sensor and estimates the wind.
//!
//! The nominal state is propagated with the AHRS attitude and accelerometers (strapdown in
//! NED: v̇ = R (f − b) + g, ṗ = v); the filter estimates the error of 16 states
//! ([`idx`]): position and velocity NED, the horizontal wind, a small rotation ε that corrects
//! the AHRS attitude (`R = (I + [ε]×) R_ahrs`: the CHR-6dm's lean in turns and its
//! magnetometer heading error, observable through the GPS velocity), the accelerometer's
//! body-z bias, the Pitot scale (true airspeed over the sensor's), and the GPS receiver's
//! slowly wandering position error as a first-order Gauss–Markov process per axis (Beard &
//! McLain, *Small Unmanned Aircraft*, 2012, §7.5: the model the simulated receiver follows; with
//! it the covariance stays honest about the part of the GPS error no other sensor can see).
//! The horizontal accelerometer biases are left out: in level flight they are indistinguishable
//! from a tilt error (g·δθ), which ε already carries.
//!
//! Measurements:
//! - **GPS** position and velocity, each with its reported accuracy (hAcc, vAcc per axis as
//!   σ; sAcc) as noise; the white part of the position noise is what the reported accuracy
//!   leaves above the Gauss–Markov σ. The receiver's latency is compensated: the innovation is
//!   taken against the nominal state of `gps_latency_s` ago (a 64-entry ring at the control
//!   rate) and the correction applied to the present one (and to the stored past).
//! - **Pitot**: the horizontal air-relative velocity v − w = k V_pitot · (the body x axis in
//!   NED, horizontal part), which carries the heading: this makes the wind observable in turns
//!   and gives dead reckoning from airspeed, heading and wind when the GPS is lost.
//!
//! Every update is gated by its innovation's normalised square (χ² at 99.9 % by default); a gated GPS
//! position is counted and not used, and after `reset_after_s` of nothing but gated positions
//! the filter re-initialises its position on the GPS and says so ([`GpsOutcome::Reset`]).
//! Fixed-size nalgebra matrices on the stack: nothing allocates.

use nalgebra::{Rotation3, SMatrix, SVector, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Number of error states.
pub const N: usize = 16;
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
}

type Mat = SMatrix<f64, N, N>;
type Vec16 = SVector<f64, N>;
const GRAVITY_MPS2: f64 = 9.80665;
const HISTORY: usize = 64;
/// Random walk of the accelerometer's z bias, m/s² per √s.
const ACCEL_BIAS_WALK: f64 = 1e-4;
/// Random walk of the Pitot scale, per √s.
const PITOT_SCALE_WALK: f64 = 1e-4;

/// Tuning and device assumptions of the estimator, and what the controller flies of it
/// (defaults: the Braver's u-blox, CHR-6dm and MS4525DO, as modelled in the simulator's
/// realistic sensors). The one definition of the `[estimator]` table of `braver fly`'s
/// configuration and of a scenario; [`EstimatorConfig::first_violation`] is its one check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Receiver latency to compensate, s (u-blox at 5 Hz: 100–200 ms), within 0..=0.6 (the
    /// history ring holds 0.64 s at 100 Hz).
    pub gps_latency_s: f64,
    /// Stationary σ of the receiver's slow horizontal error per axis, m.
    pub gps_markov_horizontal_m: f64,
    /// Stationary σ of its slow vertical error, m.
    pub gps_markov_vertical_m: f64,
    /// Its correlation time, s.
    pub gps_markov_time_s: f64,
    /// Smallest white position σ used, m (whatever the receiver reports).
    pub gps_min_white_m: f64,
    /// Accelerometer and attitude noise driving the velocity, m/s² per √Hz.
    pub accel_noise_mps2_per_rt_hz: f64,
    /// Random walk of the wind, m/s per √s.
    pub wind_walk_mps_per_rt_s: f64,
    /// Random walk of the AHRS attitude error, rad per √s.
    pub attitude_walk_rad_per_rt_s: f64,
    /// σ of the air-velocity measurement besides the airspeed's (sideslip, gusts), m/s.
    pub air_velocity_sigma_mps: f64,
    /// Gate of the GPS position and velocity updates: the largest normalised innovation
    /// squared accepted (χ² of 3 degrees of freedom; 16.27 is 99.9 %).
    pub gps_gate_chi2: f64,
    /// Gate of the Pitot air-velocity update (χ² of 2 degrees of freedom; 13.82 is 99.9 %).
    pub air_gate_chi2: f64,
    /// After this long of gated GPS positions, re-initialise on the GPS, s.
    pub reset_after_s: f64,
    /// Initial σ of each wind component, m/s.
    pub initial_wind_sigma_mps: f64,
    /// Initial σ of the Pitot scale.
    pub initial_pitot_scale_sigma: f64,
    /// Initial σ of each axis of the AHRS attitude correction, rad.
    pub initial_attitude_sigma_rad: f64,
    /// The controller flies the Pitot airspeed times the estimated scale instead of the raw
    /// one (off: the scale is observable only in turns, see docs/onboard.md, "The navigation estimator").
    pub fly_estimated_airspeed: bool,
    /// The controller flies the AHRS attitude corrected by the estimated error instead of the
    /// raw one (on: it takes out the CHR-6dm's lean after a turn, see `nav.rs`).
    pub fly_estimated_attitude: bool,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            gps_latency_s: 0.15,
            gps_markov_horizontal_m: 1.8,
            gps_markov_vertical_m: 3.0,
            gps_markov_time_s: 30.0,
            gps_min_white_m: 0.3,
            accel_noise_mps2_per_rt_hz: 0.15,
            wind_walk_mps_per_rt_s: 0.05,
            attitude_walk_rad_per_rt_s: 0.3f64.to_radians(),
            air_velocity_sigma_mps: 1.0,
            gps_gate_chi2: 16.27,
            air_gate_chi2: 13.82,
            reset_after_s: 5.0,
            initial_wind_sigma_mps: 4.0,
            initial_pitot_scale_sigma: 0.1,
            initial_attitude_sigma_rad: 3f64.to_radians(),
            fly_estimated_airspeed: false,
            fly_estimated_attitude: true,
        }
    }
}

impl EstimatorConfig {
    /// The first field out of range (named as in the `[estimator]` table), with why.
    pub fn first_violation(&self) -> Option<(&'static str, String)> {
        for (name, v, lo, hi) in [
            ("estimator.gps_latency_s", self.gps_latency_s, 0.0, 0.6),
            (
                "estimator.gps_markov_horizontal_m",
                self.gps_markov_horizontal_m,
                0.0,
                100.0,
            ),
            (
                "estimator.gps_markov_vertical_m",
                self.gps_markov_vertical_m,
                0.0,
                100.0,
            ),
            (
                "estimator.gps_markov_time_s",
                self.gps_markov_time_s,
                0.1,
                3600.0,
            ),
            (
                "estimator.gps_min_white_m",
                self.gps_min_white_m,
                0.01,
                100.0,
            ),
            (
                "estimator.accel_noise_mps2_per_rt_hz",
                self.accel_noise_mps2_per_rt_hz,
                1e-4,
                10.0,
            ),
            (
                "estimator.wind_walk_mps_per_rt_s",
                self.wind_walk_mps_per_rt_s,
                0.0,
                10.0,
            ),
            (
                "estimator.attitude_walk_rad_per_rt_s",
                self.attitude_walk_rad_per_rt_s,
                0.0,
                1.0,
            ),
            (
                "estimator.air_velocity_sigma_mps",
                self.air_velocity_sigma_mps,
                0.01,
                20.0,
            ),
            ("estimator.gps_gate_chi2", self.gps_gate_chi2, 1.0, 1e6),
            ("estimator.air_gate_chi2", self.air_gate_chi2, 1.0, 1e6),
            ("estimator.reset_after_s", self.reset_after_s, 0.2, 600.0),
            (
                "estimator.initial_wind_sigma_mps",
                self.initial_wind_sigma_mps,
                0.01,
                50.0,
            ),
            (
                "estimator.initial_pitot_scale_sigma",
                self.initial_pitot_scale_sigma,
                1e-4,
                1.0,
            ),
            (
                "estimator.initial_attitude_sigma_rad",
                self.initial_attitude_sigma_rad,
                1e-4,
                0.5,
            ),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Some((name, format!("must be within {lo}..={hi}, got {v}")));
            }
        }
        None
    }
}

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
    /// Air-velocity innovation north, east, m/s.
    pub air_vel_mps: [f64; 2],
    /// Its normalised square.
    pub air_nis: f64,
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
            let c = self.config;
            for k in 0..2 {
                self.p[(idx::WIND + k, idx::WIND + k)] = c.initial_wind_sigma_mps.powi(2);
            }
            for k in 0..3 {
                self.p[(idx::ATT + k, idx::ATT + k)] = c.initial_attitude_sigma_rad.powi(2);
            }
            self.p[(idx::ACCEL_BIAS_Z, idx::ACCEL_BIAS_Z)] = 0.1f64.powi(2);
            self.p[(idx::PITOT_SCALE, idx::PITOT_SCALE)] = c.initial_pitot_scale_sigma.powi(2);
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

    /// P ← Φ P Φᵀ + Q for Φ = I + G, where G (F dt and the Gauss–Markov decay) touches only
    /// the position, velocity and GPS-error rows: position ← dt · velocity, velocity ←
    /// `dv_datt` · attitude + `dv_dbias` · accel bias, GPS error ← (decay − 1) · itself.
    ///
    /// In place and by those rows and columns only (the dense 16×16 products did 8192
    /// multiplications for ~600 that matter): first B = P Φᵀ column by column (the columns of
    /// the column-major storage are contiguous), then Φ B row by row, each in the order that
    /// reads only rows or columns not yet changed (position before velocity, whose sources,
    /// the attitude and the bias, never change). Only the 9 changed rows are then symmetrised
    /// and Q is diagonal. A test checks the result against the dense Φ P Φᵀ + Q.
    fn propagate_covariance(
        &mut self,
        dt_s: f64,
        decay: f64,
        dv_datt: &SMatrix<f64, 3, 3>,
        dv_dbias: &Vector3<f64>,
    ) {
        let c = self.config;
        let m = self.markov_sigma();
        let p = self.p.as_mut_slice();
        let col = |c: usize| c * N;
        // B = P Φᵀ: column j of B is Σ_k Φ[j, k] · column k of P.
        for k in 0..3 {
            let (pos, vel) = (idx::POS + k, idx::VEL + k);
            for r in 0..N {
                p[col(pos) + r] += dt_s * p[col(vel) + r];
            }
        }
        for k in 0..3 {
            let vel = idx::VEL + k;
            let (a0, a1, a2, b) = (
                dv_datt[(k, 0)],
                dv_datt[(k, 1)],
                dv_datt[(k, 2)],
                dv_dbias[k],
            );
            for r in 0..N {
                p[col(vel) + r] += a0 * p[col(idx::ATT) + r]
                    + a1 * p[col(idx::ATT + 1) + r]
                    + a2 * p[col(idx::ATT + 2) + r]
                    + b * p[col(idx::ACCEL_BIAS_Z) + r];
            }
        }
        for k in 0..3 {
            let gb = idx::GPS_BIAS + k;
            for r in 0..N {
                p[col(gb) + r] *= decay;
            }
        }
        // Φ B: row i of the result is Σ_k Φ[i, k] · row k of B.
        for k in 0..3 {
            let (pos, vel) = (idx::POS + k, idx::VEL + k);
            for c in 0..N {
                p[col(c) + pos] += dt_s * p[col(c) + vel];
            }
        }
        for k in 0..3 {
            let vel = idx::VEL + k;
            let (a0, a1, a2, b) = (
                dv_datt[(k, 0)],
                dv_datt[(k, 1)],
                dv_datt[(k, 2)],
                dv_dbias[k],
            );
            for c in 0..N {
                let base = col(c);
                p[base + vel] += a0 * p[base + idx::ATT]
                    + a1 * p[base + idx::ATT + 1]
                    + a2 * p[base + idx::ATT + 2]
                    + b * p[base + idx::ACCEL_BIAS_Z];
            }
        }
        for k in 0..3 {
            let gb = idx::GPS_BIAS + k;
            for c in 0..N {
                p[col(c) + gb] *= decay;
            }
        }
        // The rows and columns that changed, made exactly symmetric; the others are untouched.
        for i in (idx::POS..idx::WIND).chain(idx::GPS_BIAS..N) {
            for j in 0..N {
                let m = 0.5 * (p[col(j) + i] + p[col(i) + j]);
                p[col(j) + i] = m;
                p[col(i) + j] = m;
            }
        }
        let q_markov = |k: usize| m[k] * m[k] * (1.0 - decay * decay);
        for k in 0..3 {
            p[col(idx::VEL + k) + idx::VEL + k] += c.accel_noise_mps2_per_rt_hz.powi(2) * dt_s;
            p[col(idx::ATT + k) + idx::ATT + k] += c.attitude_walk_rad_per_rt_s.powi(2) * dt_s;
            p[col(idx::GPS_BIAS + k) + idx::GPS_BIAS + k] += q_markov(k);
        }
        for k in 0..2 {
            p[col(idx::WIND + k) + idx::WIND + k] += c.wind_walk_mps_per_rt_s.powi(2) * dt_s;
        }
        p[col(idx::ACCEL_BIAS_Z) + idx::ACCEL_BIAS_Z] += ACCEL_BIAS_WALK.powi(2) * dt_s;
        p[col(idx::PITOT_SCALE) + idx::PITOT_SCALE] += PITOT_SCALE_WALK.powi(2) * dt_s;
        // Without fixes the Gauss–Markov terms decay geometrically; flushed before they turn
        // subnormal, whose arithmetic is tens of times slower (a real-time hazard after hours
        // of dead reckoning, and what a long benchmark of predictions alone would time). Only
        // the GPS-error rows and columns decay.
        for k in idx::GPS_BIAS..N {
            for j in 0..N {
                if p[col(j) + k].abs() < 1e-150 {
                    p[col(j) + k] = 0.0;
                    p[col(k) + j] = 0.0;
                }
            }
        }
    }

    /// The nominal position and velocity `latency` before `t_ns` (the present ones if the ring
    /// does not reach so far back).
    fn delayed(&self, t_ns: u64) -> (Vector3<f64>, Vector3<f64>) {
        let want = t_ns.saturating_sub((self.config.gps_latency_s * 1e9).round() as u64);
        let mut best = (self.pos_ned_m, self.vel_ned_mps);
        for k in 1..=self.history_len {
            let h = self.history[(self.history_next + HISTORY - k) % HISTORY];
            best = (h.1, h.2);
            if h.0 <= want {
                break;
            }
        }
        best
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

    fn inject(&mut self, dx: &Vec16) {
        let dp = Vector3::new(dx[idx::POS], dx[idx::POS + 1], dx[idx::POS + 2]);
        let dv = Vector3::new(dx[idx::VEL], dx[idx::VEL + 1], dx[idx::VEL + 2]);
        self.pos_ned_m += dp;
        self.vel_ned_mps += dv;
        self.wind_ne_mps += Vector2::new(dx[idx::WIND], dx[idx::WIND + 1]);
        self.att_err_rad += Vector3::new(dx[idx::ATT], dx[idx::ATT + 1], dx[idx::ATT + 2]);
        self.accel_bias_z_mps2 += dx[idx::ACCEL_BIAS_Z];
        self.pitot_scale += dx[idx::PITOT_SCALE];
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

    /// Fuses a GPS fix that arrived at `t_ns`.
    pub fn update_gps(&mut self, t_ns: u64, fix: &GpsFix) -> GpsOutcome {
        let finite = fix
            .pos_ned_m
            .iter()
            .chain(fix.vel_ned_mps.iter())
            .all(|x| x.is_finite())
            && [fix.h_acc_m, fix.v_acc_m, fix.s_acc_mps]
                .iter()
                .all(|x| x.is_finite() && *x >= 0.0);
        if !finite {
            self.counters.gps_rejected += 1;
            return GpsOutcome::Rejected { nis: f64::NAN };
        }
        if !self.initialised {
            self.start_on(fix, false);
            self.counters.gps_fused += 1;
            return GpsOutcome::Initialised;
        }
        let (p_then, v_then) = self.delayed(t_ns);
        let white = self.white_sigma(fix);
        let nu_p = fix.pos_ned_m - (p_then + self.gps_bias_m);
        let mut h = SMatrix::<f64, 3, N>::zeros();
        for k in 0..3 {
            h[(k, idx::POS + k)] = 1.0;
            h[(k, idx::GPS_BIAS + k)] = 1.0;
        }
        let r = white.component_mul(&white);
        let (nis, used) = self.update(&nu_p, &h, &r, self.config.gps_gate_chi2);
        self.innovations.gps_pos_m = nu_p.into();
        self.innovations.gps_pos_nis = nis;
        if used {
            self.rejected_since_ns = None;
        } else {
            self.counters.gps_rejected += 1;
            let since = *self.rejected_since_ns.get_or_insert(t_ns);
            if t_ns.saturating_sub(since) as f64 / 1e9 >= self.config.reset_after_s {
                let before = self.pos_ned_m;
                self.start_on(fix, true);
                self.rejected_since_ns = None;
                self.counters.resets += 1;
                return GpsOutcome::Reset {
                    jump_m: (self.pos_ned_m - before).norm(),
                };
            }
        }
        // The velocity is a measurement of its own (Doppler): a position glitch does not
        // take it with it.
        let nu_v = fix.vel_ned_mps - v_then;
        let mut hv = SMatrix::<f64, 3, N>::zeros();
        for k in 0..3 {
            hv[(k, idx::VEL + k)] = 1.0;
        }
        let s2 = fix.s_acc_mps.max(0.05).powi(2);
        let (_, vel_used) = self.update(
            &nu_v,
            &hv,
            &SVector::<f64, 3>::repeat(s2),
            self.config.gps_gate_chi2,
        );
        self.innovations.gps_vel_mps = nu_v.into();
        if !vel_used {
            self.counters.gps_vel_rejected += 1;
        }
        if !used {
            return GpsOutcome::Rejected { nis };
        }
        self.counters.gps_fused += 1;
        GpsOutcome::Fused
    }

    /// Fuses the Pitot's airspeed (the sensor's true airspeed, m/s) as an air velocity along
    /// the corrected heading. Returns whether it was used.
    pub fn update_airspeed(&mut self, airspeed_mps: f64) -> bool {
        if !self.initialised || !airspeed_mps.is_finite() || airspeed_mps < 1.0 {
            return false;
        }
        let d_hat = self.attitude() * Vector3::x();
        let k = self.pitot_scale;
        let v_air = k * airspeed_mps;
        // 0 = v − w − k V d(ε): its innovation and Jacobian in the horizontal plane.
        let nu = Vector2::new(
            v_air * d_hat.x - self.vel_ned_mps.x + self.wind_ne_mps.x,
            v_air * d_hat.y - self.vel_ned_mps.y + self.wind_ne_mps.y,
        );
        let mut h = SMatrix::<f64, 2, N>::zeros();
        let dd = skew(&d_hat) * v_air;
        for i in 0..2 {
            h[(i, idx::VEL + i)] = 1.0;
            h[(i, idx::WIND + i)] = -1.0;
            h[(i, idx::PITOT_SCALE)] = -airspeed_mps * d_hat[i];
            for j in 0..3 {
                h[(i, idx::ATT + j)] = dd[(i, j)];
            }
        }
        let sigma2 = self.config.air_velocity_sigma_mps.powi(2);
        let (nis, used) = self.update(&nu, &h, &Vector2::repeat(sigma2), self.config.air_gate_chi2);
        self.innovations.air_vel_mps = nu.into();
        self.innovations.air_nis = nis;
        if used {
            self.counters.pitot_fused += 1;
        } else {
            self.counters.pitot_rejected += 1;
        }
        used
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
    pub fn variances(&self) -> Vec16 {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn fix(pos: Vector3<f64>, vel: Vector3<f64>) -> GpsFix {
        GpsFix {
            pos_ned_m: pos,
            vel_ned_mps: vel,
            h_acc_m: 2.0,
            v_acc_m: 3.2,
            s_acc_mps: 0.15,
        }
    }

    /// Straight and level at 7 m/s north with exact sensors: the specific force is −g.
    fn fly(e: &mut Estimator, from_s: f64, to_s: f64, offset: Vector3<f64>) {
        let f = Vector3::new(0.0, 0.0, -GRAVITY_MPS2);
        let v = Vector3::new(7.0, 0.0, 0.0);
        let mut t = (from_s * 100.0).round() as u64;
        while (t as f64) < to_s * 100.0 {
            t += 1;
            let t_ns = t * 10_000_000;
            e.predict(t_ns, 0.01, &Vector3::zeros(), &f);
            if t % 20 == 0 {
                let then = (t_ns as f64 / 1e9 - 0.15) * 7.0;
                e.update_gps(t_ns, &fix(Vector3::new(then, 0.0, -50.0) + offset, v));
            }
            if t % 10 == 0 {
                e.update_airspeed(7.0);
            }
        }
    }

    #[test]
    fn a_latent_fix_is_compensated() {
        let mut e = Estimator::new(EstimatorConfig::default());
        fly(&mut e, 0.0, 20.0, Vector3::zeros());
        // The fixes describe the airplane 0.15 s before they arrive (1.05 m at 7 m/s).
        assert!((e.pos_ned_m().x - 140.0).abs() < 0.05, "{}", e.pos_ned_m());
        assert!(e.vel_ned_mps().x - 7.0 < 0.01);
        assert_eq!(e.counters().gps_rejected, 0);
    }

    #[test]
    fn a_50_m_jump_is_rejected_and_a_sustained_one_re_initialises() {
        let mut e = Estimator::new(EstimatorConfig::default());
        fly(&mut e, 0.0, 20.0, Vector3::zeros());
        fly(&mut e, 20.0, 22.0, Vector3::new(50.0, 0.0, 0.0));
        // 2 s of jumped fixes: 10 rejected, the estimate stays.
        assert_eq!(e.counters().gps_rejected, 10);
        assert!((e.pos_ned_m().x - 154.0).abs() < 0.1, "{}", e.pos_ned_m());
        fly(&mut e, 22.0, 30.0, Vector3::new(50.0, 0.0, 0.0));
        // After 5 s of rejected fixes (26 of them, at 20.2 … 25.2 s) it starts on the GPS.
        assert_eq!(e.counters().resets, 1);
        assert!((e.pos_ned_m().x - 260.0).abs() < 0.2, "{}", e.pos_ned_m());
    }

    #[test]
    fn the_sparse_covariance_prediction_equals_the_dense_one() {
        let mut e = Estimator::new(EstimatorConfig::default());
        fly(&mut e, 0.0, 10.0, Vector3::zeros());
        // A full, well-conditioned covariance (every correlation present), symmetric.
        let mut x = 0.37f64;
        let l = Mat::from_fn(|_, _| {
            x = (x * 3.7 + 0.13).fract();
            x - 0.5
        });
        e.p = l * l.transpose() + Mat::identity() * 0.1;
        let p0 = e.p;
        let euler = Vector3::new(0.4, 0.1, -0.5);
        let f = Vector3::new(0.8, -1.5, -9.3);
        let dt = 0.01;
        e.predict(10_010_000_000, dt, &euler, &f);
        // The dense reference, built from the model as written in the module notes.
        let r = Rotation3::new(e.att_err_rad) * rotation(&euler);
        let f_ned = r * (f - Vector3::new(0.0, 0.0, e.accel_bias_z_mps2));
        let c = e.config;
        let decay = libm::exp(-dt / c.gps_markov_time_s);
        let mut phi = Mat::identity();
        let mut q = Mat::zeros();
        let dv_datt = -skew(&f_ned) * dt;
        let z = r * Vector3::z();
        let m = [
            c.gps_markov_horizontal_m,
            c.gps_markov_horizontal_m,
            c.gps_markov_vertical_m,
        ];
        for k in 0..3 {
            phi[(idx::POS + k, idx::VEL + k)] = dt;
            phi[(idx::VEL + k, idx::ACCEL_BIAS_Z)] = -z[k] * dt;
            phi[(idx::GPS_BIAS + k, idx::GPS_BIAS + k)] = decay;
            for j in 0..3 {
                phi[(idx::VEL + k, idx::ATT + j)] = dv_datt[(k, j)];
            }
            q[(idx::VEL + k, idx::VEL + k)] = c.accel_noise_mps2_per_rt_hz.powi(2) * dt;
            q[(idx::ATT + k, idx::ATT + k)] = c.attitude_walk_rad_per_rt_s.powi(2) * dt;
            q[(idx::GPS_BIAS + k, idx::GPS_BIAS + k)] = m[k] * m[k] * (1.0 - decay * decay);
        }
        for k in 0..2 {
            q[(idx::WIND + k, idx::WIND + k)] = c.wind_walk_mps_per_rt_s.powi(2) * dt;
        }
        q[(idx::ACCEL_BIAS_Z, idx::ACCEL_BIAS_Z)] = ACCEL_BIAS_WALK.powi(2) * dt;
        q[(idx::PITOT_SCALE, idx::PITOT_SCALE)] = PITOT_SCALE_WALK.powi(2) * dt;
        let dense = phi * p0 * phi.transpose() + q;
        let rel = (e.p - dense).abs().max() / dense.abs().max();
        assert!(rel < 1e-12, "relative difference {rel:e}");
        assert_eq!(e.p, e.p.transpose());
    }
}
