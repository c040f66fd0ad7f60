//! Set-point steps over time: a flight's altitude, heading and airspeed set-points changed at
//! given times, as a scripted pilot or ground station would change them. The simulator's
//! scenarios fly them, and so does `braver fly` from its configuration's `[[setpoint]]` tables
//! (bench and hardware-in-the-loop tests), so both hosts follow one schedule the same way. A
//! step takes effect at the first control instant at or after its time and holds until the
//! next changes it.

use crate::core::controller::Mode;
use serde::{Deserialize, Serialize};

/// The most steps a schedule may hold (a configuration's `[[setpoint]]` tables).
pub const MAX_STEPS: usize = 10_000;

/// A change of set-points at a time; fields left `None` keep their value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetPointStep {
    /// When, s.
    pub t_s: f64,
    /// Altitude to hold, m (cruise).
    pub altitude_m: Option<f64>,
    /// Heading to hold, rad.
    pub heading_rad: Option<f64>,
    /// Airspeed to hold, m/s (cruise).
    pub airspeed_mps: Option<f64>,
}

impl SetPointStep {
    /// `mode` with this step's set-points.
    pub fn apply(&self, mode: Mode) -> Mode {
        match mode {
            Mode::Level { heading_rad } => Mode::Level {
                heading_rad: self.heading_rad.unwrap_or(heading_rad),
            },
            Mode::Cruise {
                altitude_m,
                heading_rad,
                airspeed_mps,
            } => Mode::Cruise {
                altitude_m: self.altitude_m.unwrap_or(altitude_m),
                heading_rad: self.heading_rad.unwrap_or(heading_rad),
                airspeed_mps: self.airspeed_mps.unwrap_or(airspeed_mps),
            },
            Mode::Auto { airspeed_mps } => Mode::Auto {
                airspeed_mps: self.airspeed_mps.unwrap_or(airspeed_mps),
            },
            Mode::Loiter {
                altitude_m,
                airspeed_mps,
            } => Mode::Loiter {
                altitude_m: self.altitude_m.unwrap_or(altitude_m),
                airspeed_mps: self.airspeed_mps.unwrap_or(airspeed_mps),
            },
            Mode::Return {
                altitude_m,
                airspeed_mps,
            } => Mode::Return {
                altitude_m: self.altitude_m.unwrap_or(altitude_m),
                airspeed_mps: self.airspeed_mps.unwrap_or(airspeed_mps),
            },
        }
    }
}

/// The steps of `steps` due by `t_s` after index `next` (which advances past them), folded into
/// `mode`; `None` when none is due. `steps` must be in time order.
pub fn setpoints_due(
    steps: &[SetPointStep],
    next: &mut usize,
    t_s: f64,
    mode: Mode,
) -> Option<Mode> {
    let mut out = None;
    while let Some(step) = steps.get(*next) {
        if step.t_s > t_s {
            break;
        }
        out = Some(step.apply(out.unwrap_or(mode)));
        *next += 1;
    }
    out
}

/// A set-point step as a configuration writes it (`[[setpoint]]`): degrees, absent fields keep
/// their value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetPointToml {
    /// When, s after the loop starts.
    pub t_s: f64,
    /// Altitude above home, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
    /// Heading, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// Airspeed, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub airspeed_mps: Option<f64>,
}

/// `steps` checked (times in order within `0..=max_t_s`, set-points within the bounds every
/// configuration uses) and converted, or the first field out of range, named under `table`
/// (`pilot.setpoint`, `setpoint`) with its index.
pub fn check(
    table: &str,
    steps: &[SetPointToml],
    max_t_s: f64,
) -> Result<Vec<SetPointStep>, (String, String)> {
    if steps.len() > MAX_STEPS {
        return Err((
            table.to_string(),
            format!("at most {MAX_STEPS} steps, got {}", steps.len()),
        ));
    }
    let within = |field: &str, v: f64, lo: f64, hi: f64, unit: &str| {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err((
                format!("{table}.{field}"),
                format!(
                    "must be a number within {lo}..={hi} {unit}, got {}",
                    braver_dynamics::toml_location::show_number(v)
                ),
            ))
        }
    };
    let mut out = Vec::with_capacity(steps.len());
    let mut last_t = 0.0;
    for sp in steps {
        let t_s = within("t_s", sp.t_s, last_t, max_t_s, "s")?;
        last_t = t_s;
        let opt = |field, v: Option<f64>, lo, hi, unit| {
            v.map(|v| within(field, v, lo, hi, unit)).transpose()
        };
        out.push(SetPointStep {
            t_s,
            altitude_m: opt("altitude_m", sp.altitude_m, -100.0, 3000.0, "m")?,
            heading_rad: opt("heading_deg", sp.heading_deg, -360.0, 360.0, "degrees")?
                .map(f64::to_radians),
            airspeed_mps: opt("airspeed_mps", sp.airspeed_mps, 1.0, 60.0, "m/s")?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_fold_in_order_and_keep_what_they_leave_out() {
        let steps = check(
            "setpoint",
            &[
                SetPointToml {
                    t_s: 1.0,
                    altitude_m: Some(60.0),
                    heading_deg: None,
                    airspeed_mps: None,
                },
                SetPointToml {
                    t_s: 2.0,
                    altitude_m: None,
                    heading_deg: Some(90.0),
                    airspeed_mps: None,
                },
            ],
            100.0,
        )
        .unwrap();
        let cruise = Mode::Cruise {
            altitude_m: 50.0,
            heading_rad: 0.0,
            airspeed_mps: 7.0,
        };
        let mut next = 0;
        assert_eq!(setpoints_due(&steps, &mut next, 0.99, cruise), None);
        let m = setpoints_due(&steps, &mut next, 2.0, cruise).unwrap();
        assert_eq!(
            m,
            Mode::Cruise {
                altitude_m: 60.0,
                heading_rad: 90f64.to_radians(),
                airspeed_mps: 7.0,
            }
        );
        assert_eq!(next, 2);
        assert_eq!(setpoints_due(&steps, &mut next, 50.0, m), None);
    }

    #[test]
    fn a_step_out_of_order_or_range_is_named() {
        let at = |t_s, altitude_m| SetPointToml {
            t_s,
            altitude_m,
            heading_deg: None,
            airspeed_mps: None,
        };
        let e = check("setpoint", &[at(2.0, None), at(1.0, None)], 10.0).unwrap_err();
        assert_eq!(e.0, "setpoint.t_s");
        let e = check("setpoint", &[at(1.0, Some(f64::NAN))], 10.0).unwrap_err();
        assert_eq!(e.0, "setpoint.altitude_m");
        assert!(e.1.contains("got NaN"), "{}", e.1);
        let many = vec![at(0.0, None); MAX_STEPS + 1];
        assert_eq!(check("setpoint", &many, 10.0).unwrap_err().0, "setpoint");
    }
}
