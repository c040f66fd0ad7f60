//! The parameters a ground station reads and sets: the controller's gains (by the same names
//! and bounds as the `[gains]` table of the fly configuration, [`GainsConfig`]), the L1
//! guidance's ([`braver_flight::guidance::L1Params`]), and the airspeed and altitude set-points of the mode flown.
//! A set value is checked here with the configuration's own check, then handed to the loop,
//! which applies it between cycles.

use braver_flight::Gains;
use braver_flight::config::GainsConfig;
use braver_flight::ground::GroundCommand;

/// Every parameter's id (at most 16 characters, MAVLink's limit), in index order.
pub const NAMES: [&str; 18] = [
    "ROLL_KS1",
    "ROLL_KS2",
    "PITCH_KS1",
    "PITCH_KS2",
    "ALT_KP",
    "ALT_KI",
    "ALT_KD",
    "PITCH_LIM_DEG",
    "HDG_GAIN",
    "BANK_LIM_DEG",
    "ASPD_KP",
    "ASPD_KI",
    "L1_PERIOD",
    "L1_DAMPING",
    "LOITER_RAD_M",
    "WP_RADIUS_M",
    "SP_AIRSPEED",
    "SP_ALTITUDE",
];

/// The values the link knows, as last set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// The gains.
    pub gains: Gains,
    /// The airspeed set-point, m/s.
    pub airspeed_mps: f64,
    /// The altitude set-point, m above home.
    pub altitude_m: f64,
}

impl Params {
    /// The value of parameter `index`.
    pub fn value(&self, index: usize) -> Option<f64> {
        let c = GainsConfig::from_gains(&self.gains);
        let g = &self.gains.guidance;
        Some(match index {
            0 => c.roll_ks1,
            1 => c.roll_ks2,
            2 => c.pitch_ks1,
            3 => c.pitch_ks2,
            4 => c.altitude_kp_rad_per_m,
            5 => c.altitude_ki_rad_per_m_s,
            6 => c.altitude_kd_rad_s_per_m,
            7 => c.pitch_limit_deg,
            8 => c.heading_gain_per_s,
            9 => c.bank_limit_deg,
            10 => c.airspeed_kp_n_s_per_m,
            11 => c.airspeed_ki_n_per_m,
            12 => g.period_s,
            13 => g.damping,
            14 => g.loiter_radius_m,
            15 => g.acceptance_radius_m,
            16 => self.airspeed_mps,
            17 => self.altitude_m,
            _ => return None,
        })
    }

    /// The index of a parameter id.
    pub fn index(name: &str) -> Option<usize> {
        NAMES.iter().position(|n| *n == name)
    }

    /// Sets parameter `index` to `v` after checking it; the command that applies it in the
    /// loop, or why not.
    pub fn set(&mut self, index: usize, v: f64) -> Result<GroundCommand, String> {
        let name = NAMES.get(index).ok_or("no such parameter")?;
        if index >= 16 {
            let (lo, hi) = if index == 16 {
                (1.0, 60.0)
            } else {
                (-500.0, 10_000.0)
            };
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!("{name}: must be within {lo}..={hi}, got {v}"));
            }
            return Ok(if index == 16 {
                self.airspeed_mps = v;
                GroundCommand::ChangeAirspeed(v)
            } else {
                self.altitude_m = v;
                GroundCommand::ChangeAltitude(v)
            });
        }
        let mut c = GainsConfig::from_gains(&self.gains);
        let mut guidance = self.gains.guidance;
        match index {
            0 => c.roll_ks1 = v,
            1 => c.roll_ks2 = v,
            2 => c.pitch_ks1 = v,
            3 => c.pitch_ks2 = v,
            4 => c.altitude_kp_rad_per_m = v,
            5 => c.altitude_ki_rad_per_m_s = v,
            6 => c.altitude_kd_rad_s_per_m = v,
            7 => c.pitch_limit_deg = v,
            8 => c.heading_gain_per_s = v,
            9 => c.bank_limit_deg = v,
            10 => c.airspeed_kp_n_s_per_m = v,
            11 => c.airspeed_ki_n_per_m = v,
            12 => guidance.period_s = v,
            13 => guidance.damping = v,
            14 => guidance.loiter_radius_m = v,
            _ => guidance.acceptance_radius_m = v,
        }
        let mut gains = c.gains().map_err(|(_, e)| format!("{name}: {e}"))?;
        guidance.check().map_err(|e| format!("{name}: {e}"))?;
        gains.guidance = guidance;
        self.gains = gains;
        Ok(GroundCommand::SetGains(gains))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Params {
        Params {
            gains: Gains::default(),
            airspeed_mps: 7.0,
            altitude_m: 50.0,
        }
    }

    #[test]
    fn every_parameter_reads_and_sets_within_its_bounds() {
        let mut p = params();
        assert!(NAMES.iter().all(|n| n.len() <= 16));
        for (i, name) in NAMES.iter().enumerate() {
            assert_eq!(Params::index(name), Some(i));
            let v = p.value(i).unwrap();
            assert!(v.is_finite(), "{name}");
            // Setting a parameter to its own value is accepted and changes nothing.
            p.set(i, v).unwrap();
            assert_eq!(p.value(i), Some(v), "{name}");
            for bad in [f64::NAN, f64::INFINITY, -1e9, 1e308] {
                assert!(p.set(i, bad).is_err(), "{name} = {bad}");
            }
        }
        assert_eq!(p, params());
        let cmd = p.set(0, 12.0).unwrap();
        assert_eq!(p.value(0), Some(12.0));
        match cmd {
            GroundCommand::SetGains(g) => assert_eq!(g.attitude.ks1[2], 12.0),
            c => panic!("{c:?}"),
        }
        assert_eq!(p.set(16, 8.5), Ok(GroundCommand::ChangeAirspeed(8.5)));
        assert!(p.set(18, 1.0).is_err());
        let e = p.set(9, 80.0).unwrap_err();
        assert_eq!(e, "BANK_LIM_DEG: must be within 1..=60, got 80");
    }
}
