//! The estimator's tuning: the `[estimator]` table of `braver fly`'s configuration and of a
//! scenario, with its one range check.

use serde::{Deserialize, Serialize};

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
    /// Random walk of the AHRS heading error (the rotation about down of its correction), rad
    /// per √s: its magnetometer's heading, which drifts slowly and is all that holds the
    /// heading when the GPS is lost.
    pub heading_walk_rad_per_rt_s: f64,
    /// Random walk of the AHRS tilt error (the rotations about north and east), rad per √s: the
    /// CHR-6dm's complementary filter leans by degrees within seconds of entering a turn (it
    /// takes the centripetal acceleration for gravity), so the filter must be free to follow.
    pub tilt_walk_rad_per_rt_s: f64,
    /// σ of the airspeed measurement besides its scale (gusts, the sensor's noise and lag),
    /// m/s.
    pub air_velocity_sigma_mps: f64,
    /// σ of the sideslip the air-velocity update assumes zero, rad: the sideslip the airframe
    /// flies in turns with its rudder at trim, and in turbulence.
    pub sideslip_sigma_rad: f64,
    /// Gate of the GPS position and velocity updates: the largest normalised innovation
    /// squared accepted (χ² of 3 degrees of freedom; 16.27 is 99.9 %).
    pub gps_gate_chi2: f64,
    /// Gate of the Pitot air-velocity update (χ² of 2 degrees of freedom; 13.82 is 99.9 %).
    pub air_gate_chi2: f64,
    /// σ of the barometer's altitude besides its bias, m: the BMP280's noise (0.04 m after its
    /// filter) and the static pressure's gust-driven error at the Braver's speeds (0.04 m),
    /// widened because both are correlated over several reads.
    pub baro_noise_m: f64,
    /// σ of the barometer's bias at the first fix, m: what its zeroing at home left (home's
    /// pressure moving with the weather, 0.26 m for 3 Pa), the static-port error of the dynamic
    /// pressure in flight (0.12 m) and the die's drift over a flight (0.1 m); 0.25 m keeps the
    /// position's NEES over seeded flights within its χ² bounds.
    pub baro_initial_bias_sigma_m: f64,
    /// Random walk of the barometer's bias, m per √s (the offset's drift with the die
    /// temperature, 1.5 Pa/K for the BMP280, and the weather).
    pub baro_bias_walk_m_per_rt_s: f64,
    /// Gate of the barometer update (χ² of 1 degree of freedom; 10.83 is 99.9 %).
    pub baro_gate_chi2: f64,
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
            heading_walk_rad_per_rt_s: 0.3f64.to_radians(),
            tilt_walk_rad_per_rt_s: 1f64.to_radians(),
            air_velocity_sigma_mps: 1.0,
            sideslip_sigma_rad: 0.1,
            gps_gate_chi2: 16.27,
            air_gate_chi2: 13.82,
            baro_noise_m: 0.1,
            baro_initial_bias_sigma_m: 0.25,
            baro_bias_walk_m_per_rt_s: 0.02,
            baro_gate_chi2: 10.83,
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
                "estimator.heading_walk_rad_per_rt_s",
                self.heading_walk_rad_per_rt_s,
                0.0,
                1.0,
            ),
            (
                "estimator.tilt_walk_rad_per_rt_s",
                self.tilt_walk_rad_per_rt_s,
                0.0,
                1.0,
            ),
            (
                "estimator.air_velocity_sigma_mps",
                self.air_velocity_sigma_mps,
                0.01,
                20.0,
            ),
            (
                "estimator.sideslip_sigma_rad",
                self.sideslip_sigma_rad,
                1e-3,
                1.0,
            ),
            ("estimator.gps_gate_chi2", self.gps_gate_chi2, 1.0, 1e6),
            ("estimator.air_gate_chi2", self.air_gate_chi2, 1.0, 1e6),
            ("estimator.baro_noise_m", self.baro_noise_m, 0.01, 100.0),
            (
                "estimator.baro_initial_bias_sigma_m",
                self.baro_initial_bias_sigma_m,
                0.01,
                1000.0,
            ),
            (
                "estimator.baro_bias_walk_m_per_rt_s",
                self.baro_bias_walk_m_per_rt_s,
                0.0,
                10.0,
            ),
            ("estimator.baro_gate_chi2", self.baro_gate_chi2, 1.0, 1e6),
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
                return Some((
                    name,
                    format!(
                        "must be within {lo}..={hi}, got {}",
                        braver_dynamics::toml_location::show_number(v)
                    ),
                ));
            }
        }
        None
    }
}
