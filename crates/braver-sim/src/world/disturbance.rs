//! Wind added to the mean wind and the Dryden turbulence of a simulation: the paper's
//! perturbation as a sine wave (Section IV, Fig. 5: turbulence "as a 0.1 Hz wave" at the plant
//! input) and discrete gusts of the 1 − cos shape of MIL-F-8785C §3.7.3 (written here in time:
//! the gust rises from zero to its amplitude over half its duration and falls back).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A sinusoidal wind, NED.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineWind {
    /// Amplitude per axis, north, east, down, m/s.
    #[serde(deserialize_with = "braver_dynamics::toml_location::exact_array")]
    pub amplitude_ned_mps: [f64; 3],
    /// Frequency, Hz.
    pub frequency_hz: f64,
}

/// A discrete 1 − cos gust, NED.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gust {
    /// When it begins, s.
    pub start_s: f64,
    /// How long it lasts, s.
    pub duration_s: f64,
    /// Its peak per axis, north, east, down, m/s (a negative down component is an updraft).
    #[serde(deserialize_with = "braver_dynamics::toml_location::exact_array")]
    pub amplitude_ned_mps: [f64; 3],
}

/// Every added wind of a simulation. The default adds none.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Disturbance {
    /// The sine perturbation.
    pub sine: Option<SineWind>,
    /// Discrete gusts.
    pub gusts: Vec<Gust>,
}

impl Disturbance {
    /// The added wind at time `t_s`, NED, m/s.
    pub fn wind_ned_mps(&self, t_s: f64) -> Vector3<f64> {
        let mut w = Vector3::zeros();
        if let Some(s) = &self.sine {
            w += Vector3::from(s.amplitude_ned_mps)
                * libm::sin(2.0 * std::f64::consts::PI * s.frequency_hz * t_s);
        }
        for g in &self.gusts {
            let x = (t_s - g.start_s) / g.duration_s;
            if (0.0..=1.0).contains(&x) {
                w += Vector3::from(g.amplitude_ned_mps)
                    * (0.5 * (1.0 - libm::cos(2.0 * std::f64::consts::PI * x)));
            }
        }
        w
    }

    /// Whether it adds nothing.
    pub fn is_none(&self) -> bool {
        self.sine.is_none() && self.gusts.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gust_peaks_at_half_its_duration_and_vanishes_outside() {
        let d = Disturbance {
            sine: None,
            gusts: vec![Gust {
                start_s: 2.0,
                duration_s: 1.0,
                amplitude_ned_mps: [0.0, 0.0, -3.0],
            }],
        };
        assert_eq!(d.wind_ned_mps(1.99), Vector3::zeros());
        assert!((d.wind_ned_mps(2.5).z + 3.0).abs() < 1e-12);
        assert!((d.wind_ned_mps(2.25).z + 1.5).abs() < 1e-12);
        assert!(d.wind_ned_mps(3.0).z.abs() < 1e-12);
        assert_eq!(d.wind_ned_mps(3.01), Vector3::zeros());
    }

    #[test]
    fn the_sine_has_its_period() {
        let d = Disturbance {
            sine: Some(SineWind {
                amplitude_ned_mps: [2.0, 0.0, 0.0],
                frequency_hz: 0.1,
            }),
            gusts: vec![],
        };
        assert!((d.wind_ned_mps(2.5).x - 2.0).abs() < 1e-12);
        assert!(d.wind_ned_mps(10.0).x.abs() < 1e-12);
        assert!((d.wind_ned_mps(7.5).x + 2.0).abs() < 1e-12);
    }
}
