//! Trim and mode sweeps: every combination of airspeeds, flight-path angles and banks in one
//! call, a row per point, with the reason where no trim exists (the [`TrimError`](crate::TrimError)'s message).

use crate::model::Aircraft;
use crate::modes::{FlightModes, flight_modes};
use crate::turn::{SteadyRequest, SteadyTrim, trim_steady};
use serde::Serialize;

/// The most points one sweep computes (each is a Newton search, and with modes a
/// linearisation): a bound on the work a call can ask for.
pub const MAX_POINTS: usize = 100_000;

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// True airspeed, m/s.
    pub airspeed_mps: f64,
    /// Flight-path angle, rad.
    pub flight_path_rad: f64,
    /// Bank, rad.
    pub bank_rad: f64,
    /// The trim, where one exists.
    pub trim: Option<SteadyTrim>,
    /// Its flight modes, where a trim exists and they were asked for.
    pub modes: Option<FlightModes>,
    /// Why there is no trim, where there is none.
    pub reason: Option<String>,
}

/// What is wrong with a sweep's request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// An axis holds no value.
    #[error("{axis} must hold at least one value")]
    Empty {
        /// The axis's name.
        axis: &'static str,
    },
    /// An axis holds a value that is not finite.
    #[error("{axis} must hold finite values, got {value}")]
    NotFinite {
        /// The axis's name.
        axis: &'static str,
        /// The value.
        value: f64,
    },
    /// The grid is too large.
    #[error("the sweep has {points} points, at most {MAX_POINTS} are computed in one call")]
    TooLarge {
        /// Its number of points.
        points: usize,
    },
}

/// Trims at every (airspeed, flight path, bank) of the three axes (airspeed outermost, bank
/// innermost) at the NED origin's altitude, and with `with_modes` names the flight modes of
/// each trim.
pub fn sweep(
    aircraft: &Aircraft,
    airspeeds_mps: &[f64],
    flight_paths_rad: &[f64],
    banks_rad: &[f64],
    with_modes: bool,
) -> Result<Vec<SweepPoint>, SweepError> {
    for (axis, values) in [
        ("airspeeds_mps", airspeeds_mps),
        ("flight_paths_rad", flight_paths_rad),
        ("banks_rad", banks_rad),
    ] {
        if values.is_empty() {
            return Err(SweepError::Empty { axis });
        }
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(SweepError::NotFinite { axis, value });
        }
    }
    let points = airspeeds_mps
        .len()
        .saturating_mul(flight_paths_rad.len())
        .saturating_mul(banks_rad.len());
    if points > MAX_POINTS {
        return Err(SweepError::TooLarge { points });
    }
    let mut out = Vec::with_capacity(points);
    for &airspeed_mps in airspeeds_mps {
        for &flight_path_rad in flight_paths_rad {
            for &bank_rad in banks_rad {
                let request = SteadyRequest {
                    airspeed_mps,
                    flight_path_rad,
                    bank_rad,
                    altitude_m: 0.0,
                };
                let (trim, modes, reason) = match trim_steady(aircraft, &request) {
                    Ok(t) if with_modes => match flight_modes(aircraft, &t.trim) {
                        Ok(modes) => (Some(t), Some(modes), None),
                        // A trim whose eigenvalues do not converge has no modes to name.
                        Err(e) => (Some(t), None, Some(e.to_string())),
                    },
                    Ok(t) => (Some(t), None, None),
                    Err(e) => (None, None, Some(e.to_string())),
                };
                out.push(SweepPoint {
                    airspeed_mps,
                    flight_path_rad,
                    bank_rad,
                    trim,
                    modes,
                    reason,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::{TrimRequest, trim};

    #[test]
    fn a_sweep_is_a_row_per_point_with_the_reason_where_no_trim_exists() {
        let ac = Aircraft::default();
        let rows = sweep(&ac, &[4.0, 7.0, 10.0], &[0.0, 0.05], &[0.0, 0.3], true).unwrap();
        assert_eq!(rows.len(), 12);
        // Airspeed outermost, bank innermost.
        assert_eq!(
            (
                rows[1].airspeed_mps,
                rows[1].flight_path_rad,
                rows[1].bank_rad
            ),
            (4.0, 0.0, 0.3)
        );
        // 4 m/s is below the stall speed at every path and bank: the trim's own message.
        for r in &rows[..4] {
            assert!(r.trim.is_none() && r.modes.is_none());
            assert!(
                r.reason
                    .as_deref()
                    .unwrap()
                    .contains("below the stall speed"),
                "{r:?}"
            );
        }
        // The level point is the straight trim, with its modes.
        let level = &rows[4];
        assert_eq!(
            level.trim.unwrap().trim,
            trim(&ac, &TrimRequest::level(7.0)).unwrap()
        );
        assert!(level.modes.as_ref().unwrap().get("short period").is_some());
        assert!(
            rows[4..]
                .iter()
                .all(|r| r.trim.is_some() && r.reason.is_none())
        );
    }

    #[test]
    fn a_bad_axis_is_refused_naming_it() {
        let ac = Aircraft::default();
        let e = sweep(&ac, &[], &[0.0], &[0.0], false).unwrap_err();
        assert_eq!(e.to_string(), "airspeeds_mps must hold at least one value");
        let e = sweep(&ac, &[7.0], &[0.0], &[f64::NAN], false).unwrap_err();
        assert_eq!(e.to_string(), "banks_rad must hold finite values, got NaN");
        let many = vec![7.0; 1000];
        let e = sweep(&ac, &many, &many, &[0.0], false).unwrap_err();
        assert!(
            e.to_string().starts_with("the sweep has 1000000 points"),
            "{e}"
        );
    }
}
