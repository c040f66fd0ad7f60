//! Dispersions of the flight controller itself, so that a gain study is a campaign: a factor
//! on one of its gains (`gains.NAME`, a parameter of braver-flight's one parameter table
//! [`PARAMS`]: the `[gains]` table's keys and the L1 guidance's, not the set-points) or on one
//! of its estimator's settings (`estimator.NAME`, a number of the `[estimator]` table,
//! [`ESTIMATOR_PARAMETERS`]).
//!
//! A dispersed gain is kept within its parameter's range (the factor may ask more than the
//! law takes); a dispersed estimator setting outside the estimator's own check
//! ([`EstimatorConfig::first_violation`]) stops the campaign at that run, naming the setting.

use braver_flight::core::controller::Gains;
use braver_flight::core::estimator::EstimatorConfig;
use braver_flight::core::params::{PARAMS, Param, Place};

/// How many parameters [`PARAMS`] holds: the length of a run's gain factors (the set-points'
/// factors stay 1).
pub const GAIN_SLOTS: usize = PARAMS.len();

/// The estimator's settings that `estimator.NAME` disperses, by their names in the
/// `[estimator]` table (its numbers; its two switches are not dispersed).
pub const ESTIMATOR_PARAMETERS: [&str; 21] = [
    "gps_latency_s",
    "gps_markov_horizontal_m",
    "gps_markov_vertical_m",
    "gps_markov_time_s",
    "gps_min_white_m",
    "accel_noise_mps2_per_rt_hz",
    "wind_walk_mps_per_rt_s",
    "heading_walk_rad_per_rt_s",
    "air_velocity_sigma_mps",
    "gps_gate_chi2",
    "air_gate_chi2",
    "reset_after_s",
    "initial_wind_sigma_mps",
    "initial_pitot_scale_sigma",
    "initial_attitude_sigma_rad",
    "baro_noise_m",
    "baro_initial_bias_sigma_m",
    "baro_bias_walk_m_per_rt_s",
    "baro_gate_chi2",
    "tilt_walk_rad_per_rt_s",
    "sideslip_sigma_rad",
];

/// The estimator setting `ESTIMATOR_PARAMETERS[i]`.
fn estimator_parameter(e: &mut EstimatorConfig, i: usize) -> &mut f64 {
    match i {
        0 => &mut e.gps_latency_s,
        1 => &mut e.gps_markov_horizontal_m,
        2 => &mut e.gps_markov_vertical_m,
        3 => &mut e.gps_markov_time_s,
        4 => &mut e.gps_min_white_m,
        5 => &mut e.accel_noise_mps2_per_rt_hz,
        6 => &mut e.wind_walk_mps_per_rt_s,
        7 => &mut e.heading_walk_rad_per_rt_s,
        8 => &mut e.air_velocity_sigma_mps,
        9 => &mut e.gps_gate_chi2,
        10 => &mut e.air_gate_chi2,
        11 => &mut e.reset_after_s,
        12 => &mut e.initial_wind_sigma_mps,
        13 => &mut e.initial_pitot_scale_sigma,
        14 => &mut e.initial_attitude_sigma_rad,
        15 => &mut e.baro_noise_m,
        16 => &mut e.baro_initial_bias_sigma_m,
        17 => &mut e.baro_bias_walk_m_per_rt_s,
        18 => &mut e.baro_gate_chi2,
        19 => &mut e.tilt_walk_rad_per_rt_s,
        _ => &mut e.sideslip_sigma_rad,
    }
}

/// Whether `p` is a gain that can be dispersed (not a set-point of the mode flown).
fn is_gain(p: &Param) -> bool {
    !matches!(p.place, Place::Setpoint(_))
}

/// The index in [`PARAMS`] of the gain `name`.
pub fn gain_index(name: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.name == name && is_gain(p))
}

/// The index in [`ESTIMATOR_PARAMETERS`] of the setting `name`.
pub fn estimator_index(name: &str) -> Option<usize> {
    ESTIMATOR_PARAMETERS.iter().position(|p| *p == name)
}

/// The names of the gains that can be dispersed, in [`PARAMS`] order, with their index.
pub fn gain_names() -> impl Iterator<Item = (usize, &'static str)> {
    PARAMS
        .iter()
        .enumerate()
        .filter(|(_, p)| is_gain(p))
        .map(|(i, p)| (i, p.name))
}

/// The gains' factors of `scales` by name (the set-points' left out).
pub(super) fn gain_factors(
    scales: &mut [f64; GAIN_SLOTS],
) -> impl Iterator<Item = (&'static str, &mut f64)> {
    PARAMS
        .iter()
        .zip(scales.iter_mut())
        .filter(|(p, _)| is_gain(p))
        .map(|(p, k)| (p.name, k))
}

/// `gains` with each gain times its factor in `scales` (by [`PARAMS`] index), kept within its
/// parameter's range; a factor of 1 leaves the gain exactly as it was.
pub(super) fn scale_gains(gains: &mut Gains, scales: &[f64; GAIN_SLOTS]) {
    for (p, &k) in PARAMS.iter().zip(scales) {
        if k == 1.0 {
            continue;
        }
        let (lo, hi) = p.range.bounds();
        let (lo, hi) = (p.unit.to_stored(lo), p.unit.to_stored(hi));
        match p.place {
            Place::Gains { get, set } => set(gains, (get(gains) * k).clamp(lo, hi)),
            Place::Guidance { get, set } => {
                let v = (get(&gains.guidance) * k).clamp(lo, hi);
                set(&mut gains.guidance, v)
            }
            Place::Setpoint(_) => {}
        }
    }
}

/// `estimator` with each setting times its factor in `scales` (by [`ESTIMATOR_PARAMETERS`]
/// index).
pub(super) fn scale_estimator(
    estimator: &mut EstimatorConfig,
    scales: &[f64; ESTIMATOR_PARAMETERS.len()],
) {
    for (i, &k) in scales.iter().enumerate() {
        *estimator_parameter(estimator, i) *= k;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_estimator_parameter_is_a_number_of_the_estimator_table() {
        // The names are the `[estimator]` table's keys, and each reaches its own field.
        let table = serde_json::to_value(EstimatorConfig::default()).unwrap();
        let numbers: Vec<&str> = table
            .as_object()
            .unwrap()
            .iter()
            .filter(|(_, v)| v.is_f64())
            .map(|(k, _)| k.as_str())
            .collect();
        let mut names = ESTIMATOR_PARAMETERS.to_vec();
        names.sort_unstable();
        let mut numbers = numbers.clone();
        numbers.sort_unstable();
        assert_eq!(names, numbers);
        for (i, name) in ESTIMATOR_PARAMETERS.iter().enumerate() {
            let mut e = EstimatorConfig::default();
            let mut scales = [1.0; ESTIMATOR_PARAMETERS.len()];
            scales[i] = 2.0;
            scale_estimator(&mut e, &scales);
            let after = serde_json::to_value(e).unwrap();
            assert_eq!(after[name].as_f64(), table[name].as_f64().map(|v| 2.0 * v));
            let changed = after
                .as_object()
                .unwrap()
                .iter()
                .filter(|(k, v)| table[k.as_str()] != **v)
                .count();
            assert_eq!(changed, 1, "{name}");
        }
    }

    #[test]
    fn a_gain_factor_scales_its_gain_within_its_range() {
        let nominal = Gains::default();
        let roll = gain_index("roll_ks1").unwrap();
        let mut scales = [1.0; GAIN_SLOTS];
        scales[roll] = 0.5;
        let mut g = nominal;
        scale_gains(&mut g, &scales);
        assert_eq!(g.attitude.ks1[2], 0.5 * nominal.attitude.ks1[2]);
        assert_eq!(g.attitude.ks1[1], nominal.attitude.ks1[1]);
        // A factor past the range stops at its end (the bank limit at 60°).
        let bank = gain_index("bank_limit_deg").unwrap();
        let mut scales = [1.0; GAIN_SLOTS];
        scales[bank] = 10.0;
        let mut g = nominal;
        scale_gains(&mut g, &scales);
        let (_, hi) = PARAMS[bank].range.bounds();
        assert_eq!(g.bank_limit_rad, hi.to_radians());
        // Set-points are not gains.
        assert_eq!(gain_index("airspeed_mps"), None);
        assert_eq!(gain_index("altitude_m"), None);
        assert_eq!(gain_names().count(), GAIN_SLOTS - 2);
    }
}
