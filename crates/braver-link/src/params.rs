//! The parameters a ground station reads and sets: every entry of braver-flight's parameter
//! table ([`PARAMS`]: the controller's gains by the bounds of the fly configuration's `[gains]`
//! table, the L1 guidance's, and the airspeed and altitude set-points of the mode flown), each
//! by its MAVLink id at its index in the table. A set value is checked here with the table's
//! own check, then handed to the loop, which applies it between cycles.

use braver_flight::Gains;
use braver_flight::core::params::{self, PARAMS, Place, Setpoint};
use braver_flight::host::ground::GroundCommand;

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
    /// How many parameters there are.
    pub const COUNT: usize = PARAMS.len();

    /// The value of parameter `index`, in its unit.
    pub fn value(&self, index: usize) -> Option<f64> {
        let p = PARAMS.get(index)?;
        match p.place {
            Place::Setpoint(Setpoint::Airspeed) => Some(self.airspeed_mps),
            Place::Setpoint(Setpoint::Altitude) => Some(self.altitude_m),
            Place::Gains { .. } | Place::Guidance { .. } => p.get(&self.gains),
        }
    }

    /// The index of a parameter id.
    pub fn index(name: &str) -> Option<usize> {
        params::index_of_id(name)
    }

    /// Sets parameter `index` to `v`, in its unit, after checking it; the command that applies
    /// it in the loop, or why not.
    pub fn set(&mut self, index: usize, v: f64) -> Result<GroundCommand, String> {
        let p = PARAMS.get(index).ok_or("no such parameter")?;
        let mut gains = self.gains;
        p.set(&mut gains, v);
        p.check(v, &gains).map_err(|e| format!("{}: {e}", p.id))?;
        Ok(match p.place {
            Place::Setpoint(Setpoint::Airspeed) => {
                self.airspeed_mps = v;
                GroundCommand::ChangeAirspeed(v)
            }
            Place::Setpoint(Setpoint::Altitude) => {
                self.altitude_m = v;
                GroundCommand::ChangeAltitude(v)
            }
            Place::Gains { .. } | Place::Guidance { .. } => {
                self.gains = gains;
                GroundCommand::SetGains(gains)
            }
        })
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
        assert!(PARAMS.iter().all(|p| p.id.len() <= 16));
        for (i, name) in PARAMS.iter().map(|p| p.id).enumerate() {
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
