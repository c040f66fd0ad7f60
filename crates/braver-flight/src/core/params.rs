//! The flight controller's tunable parameters, each declared once, as ArduPilot's `AP_Param`
//! group information declares its own: its name (its key in the fly configuration's `[gains]`
//! table where it is one), its MAVLink parameter id, whose place in [`PARAMS`] is its MAVLink
//! index, its unit, its range, its default, what it does, where its value lives and how to read
//! and write it there, and its slot in the flight log's gains record.
//!
//! The `[gains]` table (the host's `config::GainsConfig`), the ground link's parameter service
//! (braver-link's `params`), the flight log's gains record ([`crate::core::log::gains_values`]),
//! [`Gains::default`] and the checks of the L1 guidance ([`L1Params::check`]) and of the
//! attitude gains ([`Gains::set_attitude_axis`]) all go through this table, so that a gain added
//! here is everywhere at once.
//!
//! Three kinds of parameter ([`Place`]): the gains of the `[gains]` table; the L1 guidance's,
//! which no file gives (a ground station sets them); and the airspeed and altitude set-points
//! of the mode flown, which the ground station changes through the loop's own commands for
//! them.

use crate::core::controller::{
    ATTITUDE_KS2, AirspeedGains, AltitudeGains, AttitudeLaw, Gains, NATURAL_PITCH_KS1,
    NATURAL_ROLL_KS1,
};
use crate::core::guidance::L1Params;
use braver_control::attitude::AttitudeGains;
use nalgebra::Vector3;

/// The largest gain of law (15).
pub const ATTITUDE_GAIN_MAX: f64 = 1000.0;

/// The smallest gain of law (15): k_s1 = ωn² and k_s2 = 2ζωn, so 0.01 is a natural frequency of
/// 0.1 rad/s (a minute per cycle) or a damping term of 0.01 /s, already no control an airplane
/// feels; below it a gain such as 1e-300 is a typo that passed as "positive".
pub const ATTITUDE_GAIN_MIN: f64 = 0.01;

/// One parameter.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// Its name: its key in the `[gains]` table when it is one of [`Place::Gains`], and the name
    /// its checks give.
    pub name: &'static str,
    /// Its MAVLink parameter id (at most 16 characters, MAVLink's limit).
    pub id: &'static str,
    /// The unit it is given and shown in.
    pub unit: Unit,
    /// The values it takes, in [`Param::unit`].
    pub range: Range,
    /// Its default, in [`Param::unit`]; NaN for a set-point, which the mode flown gives.
    pub default: f64,
    /// What it does, in one line.
    pub doc: &'static str,
    /// Where its value lives.
    pub place: Place,
    /// Its place among the numbers of the flight log's gains record: fixed, so that the logs
    /// already written read the same. `None`: not in that record (the set-points, which the
    /// `/controller` channel logs every cycle).
    pub log_slot: Option<usize>,
}

/// The unit a parameter is given in, and how its value is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Given and stored in this unit (`""`: a plain number).
    Same(&'static str),
    /// Given in degrees, stored in radians.
    Degrees,
}

impl Unit {
    /// Its symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Same(symbol) => symbol,
            Unit::Degrees => "deg",
        }
    }

    /// The stored value of a value given in this unit.
    pub fn to_stored(self, v: f64) -> f64 {
        match self {
            Unit::Same(_) => v,
            Unit::Degrees => v.to_radians(),
        }
    }

    /// A stored value in this unit. Degrees come back as the user gave them: the round trip
    /// through radians leaves an error of an ulp or two (15° reads 14.999999999999998), so the
    /// value is rounded to 12 significant digits, far below any angle's meaning.
    pub fn from_stored(self, v: f64) -> f64 {
        match self {
            Unit::Same(_) => v,
            Unit::Degrees => round_significant(v.to_degrees(), 12),
        }
    }
}

/// `v` rounded to `digits` significant digits (0, NaN and infinities unchanged).
fn round_significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = libm::pow(
        10.0,
        f64::from(digits - 1) - libm::floor(libm::log10(v.abs())),
    );
    libm::round(v * scale) / scale
}

/// The values a parameter takes (never a NaN or an infinity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `min..=max`.
    Within(f64, f64),
    /// `ATTITUDE_GAIN_MIN..=ATTITUDE_GAIN_MAX`: one of the two gains of law (15) on an axis
    /// (zero or a negative gain makes the law unstable, a vanishing one does nothing). A refusal gives the axis's pair, as the command line's
    /// `--roll-gains` does ([`Gains::set_attitude_axis`]).
    AttitudeGain(Axis),
}

impl Range {
    /// Whether `v` is one of its values.
    pub fn contains(&self, v: f64) -> bool {
        match *self {
            Range::Within(min, max) => v.is_finite() && (min..=max).contains(&v),
            Range::AttitudeGain(_) => {
                v.is_finite() && (ATTITUDE_GAIN_MIN..=ATTITUDE_GAIN_MAX).contains(&v)
            }
        }
    }

    /// Its smallest and largest bounds.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Range::Within(min, max) => (min, max),
            Range::AttitudeGain(_) => (ATTITUDE_GAIN_MIN, ATTITUDE_GAIN_MAX),
        }
    }

    /// `v`, or why it is not one of its values.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(format!(
                "must be within {self}, got {}",
                braver_dynamics::toml_location::show_number(v)
            ))
        }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Range::Within(min, max) => write!(f, "{min}..={max}"),
            Range::AttitudeGain(_) => write!(f, "{ATTITUDE_GAIN_MIN}..={ATTITUDE_GAIN_MAX}"),
        }
    }
}

/// An axis that law (15) has gains for (the yaw axis has none unless set in code).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// θ.
    Pitch,
    /// φ.
    Roll,
}

impl Axis {
    /// Its index in the law's η = (ψ, θ, φ).
    pub const fn index(self) -> usize {
        match self {
            Axis::Pitch => 1,
            Axis::Roll => 2,
        }
    }

    /// `roll` or `pitch`.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Pitch => "pitch",
            Axis::Roll => "roll",
        }
    }

    /// The axis of a name, or an error giving the names.
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "roll" => Ok(Axis::Roll),
            "pitch" => Ok(Axis::Pitch),
            _ => Err(format!("unknown attitude axis {name:?} (roll or pitch)")),
        }
    }

    /// Why the pair (k_s1, k_s2) is refused.
    pub fn refusal(self, ks1: f64, ks2: f64) -> String {
        format!(
            "{} gains must be two numbers k_s1,k_s2 in {}, got ({}, {})",
            self.name(),
            Range::AttitudeGain(self),
            braver_dynamics::toml_location::show_number(ks1),
            braver_dynamics::toml_location::show_number(ks2)
        )
    }

    /// Its pair (k_s1, k_s2) in `gains`.
    pub fn pair(self, gains: &AttitudeGains) -> (f64, f64) {
        (gains.ks1[self.index()], gains.ks2[self.index()])
    }
}

/// Where a parameter's value lives, with how to read and write it there (in its stored unit).
#[derive(Debug, Clone, Copy)]
pub enum Place {
    /// A gain of [`Gains`], in the `[gains]` table.
    Gains {
        /// Its value.
        get: fn(&Gains) -> f64,
        /// Sets it.
        set: fn(&mut Gains, f64),
    },
    /// A parameter of the L1 guidance ([`Gains::guidance`]).
    Guidance {
        /// Its value.
        get: fn(&L1Params) -> f64,
        /// Sets it.
        set: fn(&mut L1Params, f64),
    },
    /// A set-point of the mode flown, not one of the gains.
    Setpoint(Setpoint),
}

/// The set-points a parameter changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setpoint {
    /// The airspeed to hold, m/s.
    Airspeed,
    /// The altitude to hold, m above home.
    Altitude,
}

const PITCH: usize = Axis::Pitch.index();
const ROLL: usize = Axis::Roll.index();

/// Every parameter, in MAVLink index order.
pub static PARAMS: [Param; 18] = [
    Param {
        name: "roll_ks1",
        id: "ROLL_KS1",
        unit: Unit::Same("1/s²"),
        range: Range::AttitudeGain(Axis::Roll),
        default: NATURAL_ROLL_KS1,
        doc: "Roll k_s1 of law (15): the bank error's gain",
        place: Place::Gains {
            get: |g| g.attitude.ks1[ROLL],
            set: |g, v| g.attitude.ks1[ROLL] = v,
        },
        log_slot: Some(2),
    },
    Param {
        name: "roll_ks2",
        id: "ROLL_KS2",
        unit: Unit::Same("1/s"),
        range: Range::AttitudeGain(Axis::Roll),
        default: ATTITUDE_KS2,
        doc: "Roll k_s2 of law (15): the roll rate's gain",
        place: Place::Gains {
            get: |g| g.attitude.ks2[ROLL],
            set: |g, v| g.attitude.ks2[ROLL] = v,
        },
        log_slot: Some(5),
    },
    Param {
        name: "pitch_ks1",
        id: "PITCH_KS1",
        unit: Unit::Same("1/s²"),
        range: Range::AttitudeGain(Axis::Pitch),
        default: NATURAL_PITCH_KS1,
        doc: "Pitch k_s1 of law (15): the pitch error's gain",
        place: Place::Gains {
            get: |g| g.attitude.ks1[PITCH],
            set: |g, v| g.attitude.ks1[PITCH] = v,
        },
        log_slot: Some(1),
    },
    Param {
        name: "pitch_ks2",
        id: "PITCH_KS2",
        unit: Unit::Same("1/s"),
        range: Range::AttitudeGain(Axis::Pitch),
        default: ATTITUDE_KS2,
        doc: "Pitch k_s2 of law (15): the pitch rate's gain",
        place: Place::Gains {
            get: |g| g.attitude.ks2[PITCH],
            set: |g, v| g.attitude.ks2[PITCH] = v,
        },
        log_slot: Some(4),
    },
    Param {
        name: "altitude_kp_rad_per_m",
        id: "ALT_KP",
        unit: Unit::Same("rad/m"),
        range: Range::Within(0.0, 10.0),
        default: 0.1,
        doc: "Altitude hold: pitch set-point per metre of altitude error",
        place: Place::Gains {
            get: |g| g.altitude.kp_rad_per_m,
            set: |g, v| g.altitude.kp_rad_per_m = v,
        },
        log_slot: Some(6),
    },
    Param {
        name: "altitude_ki_rad_per_m_s",
        id: "ALT_KI",
        unit: Unit::Same("rad/(m s)"),
        range: Range::Within(0.0, 10.0),
        default: 0.02,
        doc: "Altitude hold: pitch set-point per metre-second of integrated altitude error",
        place: Place::Gains {
            get: |g| g.altitude.ki_rad_per_m_s,
            set: |g, v| g.altitude.ki_rad_per_m_s = v,
        },
        log_slot: Some(7),
    },
    Param {
        name: "altitude_kd_rad_s_per_m",
        id: "ALT_KD",
        unit: Unit::Same("rad s/m"),
        range: Range::Within(0.0, 10.0),
        default: 0.25,
        doc: "Altitude hold: pitch set-point per metre a second of climb rate (damping)",
        place: Place::Gains {
            get: |g| g.altitude.kd_rad_s_per_m,
            set: |g, v| g.altitude.kd_rad_s_per_m = v,
        },
        log_slot: Some(8),
    },
    Param {
        name: "pitch_limit_deg",
        id: "PITCH_LIM_DEG",
        unit: Unit::Degrees,
        range: Range::Within(1.0, 45.0),
        default: 15.0,
        doc: "Largest pitch change from trim the altitude hold may ask",
        place: Place::Gains {
            get: |g| g.pitch_limit_rad,
            set: |g, v| g.pitch_limit_rad = v,
        },
        log_slot: Some(9),
    },
    Param {
        name: "heading_gain_per_s",
        id: "HDG_GAIN",
        unit: Unit::Same("1/s"),
        range: Range::Within(0.0, 10.0),
        default: 0.4,
        doc: "Heading hold: turn rate of a coordinated turn per radian of heading error",
        place: Place::Gains {
            get: |g| g.heading_gain_per_s,
            set: |g, v| g.heading_gain_per_s = v,
        },
        log_slot: Some(10),
    },
    Param {
        name: "bank_limit_deg",
        id: "BANK_LIM_DEG",
        unit: Unit::Degrees,
        range: Range::Within(1.0, 60.0),
        default: 25.0,
        doc: "Largest bank the heading hold and the guidance may ask",
        place: Place::Gains {
            get: |g| g.bank_limit_rad,
            set: |g, v| g.bank_limit_rad = v,
        },
        log_slot: Some(11),
    },
    Param {
        name: "airspeed_kp_n_s_per_m",
        id: "ASPD_KP",
        unit: Unit::Same("N s/m"),
        range: Range::Within(0.0, 100.0),
        default: 2.0,
        doc: "Airspeed hold: thrust per metre a second of airspeed error",
        place: Place::Gains {
            get: |g| g.airspeed.kp_n_s_per_m,
            set: |g, v| g.airspeed.kp_n_s_per_m = v,
        },
        log_slot: Some(12),
    },
    Param {
        name: "airspeed_ki_n_per_m",
        id: "ASPD_KI",
        unit: Unit::Same("N/m"),
        range: Range::Within(0.0, 100.0),
        default: 1.0,
        doc: "Airspeed hold: thrust per metre of integrated airspeed error",
        place: Place::Gains {
            get: |g| g.airspeed.ki_n_per_m,
            set: |g, v| g.airspeed.ki_n_per_m = v,
        },
        log_slot: Some(13),
    },
    // T = 15 s, ζ = 0.75: L1 = 25 m at 7 m/s, about 2.4 turn radii of the Braver at its 25° bank
    // limit (10.7 m).
    Param {
        name: "l1_period_s",
        id: "L1_PERIOD",
        unit: Unit::Same("s"),
        range: Range::Within(1.0, 100.0),
        default: 15.0,
        doc: "L1 guidance: period of the cross-track response",
        place: Place::Guidance {
            get: |l| l.period_s,
            set: |l, v| l.period_s = v,
        },
        log_slot: Some(14),
    },
    Param {
        name: "l1_damping",
        id: "L1_DAMPING",
        unit: Unit::Same(""),
        range: Range::Within(0.3, 1.5),
        default: 0.75,
        doc: "L1 guidance: damping of the cross-track response",
        place: Place::Guidance {
            get: |l| l.damping,
            set: |l, v| l.damping = v,
        },
        log_slot: Some(15),
    },
    Param {
        name: "loiter_radius_m",
        id: "LOITER_RAD_M",
        unit: Unit::Same("m"),
        range: Range::Within(1.0, 10_000.0),
        default: 30.0,
        doc: "Loiter radius when a mission item or the mode gives none (at least the turn radius)",
        place: Place::Guidance {
            get: |l| l.loiter_radius_m,
            set: |l, v| l.loiter_radius_m = v,
        },
        log_slot: Some(16),
    },
    Param {
        name: "acceptance_radius_m",
        id: "WP_RADIUS_M",
        unit: Unit::Same("m"),
        range: Range::Within(0.5, 10_000.0),
        default: 15.0,
        doc: "Acceptance radius of a waypoint that gives none",
        place: Place::Guidance {
            get: |l| l.acceptance_radius_m,
            set: |l, v| l.acceptance_radius_m = v,
        },
        log_slot: Some(17),
    },
    Param {
        name: "airspeed_mps",
        id: "SP_AIRSPEED",
        unit: Unit::Same("m/s"),
        range: Range::Within(1.0, 60.0),
        default: f64::NAN,
        doc: "Airspeed set-point of the mode flown",
        place: Place::Setpoint(Setpoint::Airspeed),
        log_slot: None,
    },
    Param {
        name: "altitude_m",
        id: "SP_ALTITUDE",
        unit: Unit::Same("m"),
        range: Range::Within(-500.0, 10_000.0),
        default: f64::NAN,
        doc: "Altitude set-point of the mode flown, above home",
        place: Place::Setpoint(Setpoint::Altitude),
        log_slot: None,
    },
];

/// How many parameters the `[gains]` table has.
pub const GAINS_TABLE_LEN: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < PARAMS.len() {
        if matches!(PARAMS[i].place, Place::Gains { .. }) {
            n += 1;
        }
        i += 1;
    }
    n
};

impl Param {
    /// Whether it is one of the `[gains]` table's.
    pub fn in_gains_table(&self) -> bool {
        matches!(self.place, Place::Gains { .. })
    }

    /// Its stored value in `gains` (radians for one given in degrees); `None` for a set-point.
    pub fn stored(&self, gains: &Gains) -> Option<f64> {
        match self.place {
            Place::Gains { get, .. } => Some(get(gains)),
            Place::Guidance { get, .. } => Some(get(&gains.guidance)),
            Place::Setpoint(_) => None,
        }
    }

    /// Sets its stored value in `gains` (nothing for a set-point).
    pub fn set_stored(&self, gains: &mut Gains, v: f64) {
        match self.place {
            Place::Gains { set, .. } => set(gains, v),
            Place::Guidance { set, .. } => set(&mut gains.guidance, v),
            Place::Setpoint(_) => {}
        }
    }

    /// Its value in `gains`, in its unit; `None` for a set-point.
    pub fn get(&self, gains: &Gains) -> Option<f64> {
        self.stored(gains).map(|v| self.unit.from_stored(v))
    }

    /// Sets it in `gains` to `v`, given in its unit, unchecked (nothing for a set-point).
    pub fn set(&self, gains: &mut Gains, v: f64) {
        self.set_stored(gains, self.unit.to_stored(v));
    }

    /// Whether `v`, given in its unit, is within its range, and why not. The refusal of an
    /// attitude gain gives the pair it makes with its axis's other gain in `gains`.
    pub fn check(&self, v: f64, gains: &Gains) -> Result<f64, String> {
        match self.range {
            Range::AttitudeGain(axis) if !self.range.contains(v) => {
                let mut with = *gains;
                self.set(&mut with, v);
                let (ks1, ks2) = axis.pair(&with.attitude);
                Err(axis.refusal(ks1, ks2))
            }
            range => range.check(v),
        }
    }
}

/// The parameter of a name.
pub fn by_name(name: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.name == name)
}

/// The MAVLink index of a parameter id.
pub fn index_of_id(id: &str) -> Option<usize> {
    PARAMS.iter().position(|p| p.id == id)
}

/// The `[gains]` table's parameters, in table order.
pub fn gains_table() -> impl Iterator<Item = &'static Param> {
    PARAMS.iter().filter(|p| p.in_gains_table())
}

// The defaults and checks of the structs the table fills live beside the table, so that the
// structs' own modules need nothing of it.

impl Default for Gains {
    /// The natural-damping law, every parameter at its default in [`PARAMS`] (the attitude
    /// gains' are that law's own).
    fn default() -> Self {
        // NaN until the table below sets it: a field that no parameter covers would stay NaN,
        // which the defaults' test would show.
        let unset = f64::NAN;
        let mut g = Self {
            law: AttitudeLaw::default(),
            // No yaw loop (heading is steered through bank; the airframe's own yaw stability
            // remains).
            attitude: AttitudeGains {
                ks1: Vector3::zeros(),
                ks2: Vector3::zeros(),
            },
            altitude: AltitudeGains {
                kp_rad_per_m: unset,
                ki_rad_per_m_s: unset,
                kd_rad_s_per_m: unset,
            },
            pitch_limit_rad: unset,
            heading_gain_per_s: unset,
            bank_limit_rad: unset,
            airspeed: AirspeedGains {
                kp_n_s_per_m: unset,
                ki_n_per_m: unset,
            },
            guidance: L1Params {
                period_s: unset,
                damping: unset,
                loiter_radius_m: unset,
                acceptance_radius_m: unset,
            },
        };
        for p in &PARAMS {
            p.set(&mut g, p.default);
        }
        g
    }
}

impl Gains {
    /// Sets the attitude law's (k_s1, k_s2) of one axis, `"roll"` or `"pitch"`: the one check of
    /// these gains ([`Range::AttitudeGain`]), shared by the command line, configuration files,
    /// the ground link and Python.
    pub fn set_attitude_axis(&mut self, axis: &str, ks1: f64, ks2: f64) -> Result<(), String> {
        let axis = Axis::from_name(axis)?;
        let range = Range::AttitudeGain(axis);
        if !(range.contains(ks1) && range.contains(ks2)) {
            return Err(axis.refusal(ks1, ks2));
        }
        self.attitude.ks1[axis.index()] = ks1;
        self.attitude.ks2[axis.index()] = ks2;
        Ok(())
    }
}

impl Default for L1Params {
    /// The defaults of the guidance's parameters ([`PARAMS`]).
    fn default() -> Self {
        Gains::default().guidance
    }
}

impl L1Params {
    /// Checks the parameters against their ranges ([`PARAMS`]), naming the
    /// first one out of bounds.
    pub fn check(&self) -> Result<(), String> {
        for p in &PARAMS {
            if let Place::Guidance { get, .. } = p.place {
                p.range
                    .check(get(self))
                    .map_err(|e| format!("{} {e}", p.name))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::controller::{AirspeedGains, AltitudeGains, AttitudeLaw};
    use braver_io::mcap_log::GROUND_VALUES;
    use nalgebra::Vector3;

    #[test]
    fn a_value_in_degrees_reads_back_as_given() {
        let unit = Unit::Degrees;
        for v in [15.0, 0.1, 30.0, 12.5, -7.25, 45.0, 1.0 / 3.0] {
            let back = unit.from_stored(unit.to_stored(v));
            assert!(
                (back - v).abs() <= 1e-11 * v.abs(),
                "{v} read back as {back}"
            );
        }
        // The round trip alone gives 14.999999999999998 for 15.
        assert_eq!(unit.from_stored(15f64.to_radians()), 15.0);
        assert_eq!(unit.from_stored(0.0), 0.0);
    }

    #[test]
    fn the_defaults_are_the_controllers_of_old_bit_for_bit() {
        // The defaults as `Gains::default` wrote them before the table.
        let old = Gains {
            law: AttitudeLaw::NaturalDamping,
            attitude: AttitudeGains {
                ks1: Vector3::new(0.0, 20.0, 100.0),
                ks2: Vector3::new(0.0, 4.8, 4.8),
            },
            altitude: AltitudeGains {
                kp_rad_per_m: 0.1,
                ki_rad_per_m_s: 0.02,
                kd_rad_s_per_m: 0.25,
            },
            pitch_limit_rad: 15f64.to_radians(),
            heading_gain_per_s: 0.4,
            bank_limit_rad: 25f64.to_radians(),
            airspeed: AirspeedGains {
                kp_n_s_per_m: 2.0,
                ki_n_per_m: 1.0,
            },
            guidance: L1Params {
                period_s: 15.0,
                damping: 0.75,
                loiter_radius_m: 30.0,
                acceptance_radius_m: 15.0,
            },
        };
        let new = Gains::default();
        assert_eq!(new, old);
        for p in &PARAMS {
            if let (Some(a), Some(b)) = (p.stored(&new), p.stored(&old)) {
                assert_eq!(a.to_bits(), b.to_bits(), "{}", p.name);
            }
        }
        assert_eq!(new.attitude, AttitudeLaw::default().default_gains());
        assert_eq!(L1Params::default(), old.guidance);
    }

    #[test]
    fn every_entry_is_well_formed_and_named_once() {
        let mut slots = vec![false; GROUND_VALUES];
        for &yaw in &crate::core::log::YAW_SLOTS {
            slots[yaw] = true;
        }
        for (i, p) in PARAMS.iter().enumerate() {
            assert!(p.id.len() <= 16 && p.id.is_ascii(), "{}", p.id);
            assert!(!p.name.is_empty() && !p.doc.is_empty(), "{}", p.id);
            assert_eq!(index_of_id(p.id), Some(i), "{}", p.id);
            assert!(std::ptr::eq(by_name(p.name).unwrap(), p), "{}", p.name);
            let (lo, hi) = p.range.bounds();
            assert!(lo < hi, "{}", p.name);
            match p.place {
                Place::Setpoint(_) => assert!(p.default.is_nan() && p.log_slot.is_none()),
                _ => {
                    assert!(p.check(p.default, &Gains::default()).is_ok(), "{}", p.name);
                    let slot = p.log_slot.expect("every gain is logged");
                    assert!(!slots[slot], "{}: log slot {slot} taken", p.name);
                    slots[slot] = true;
                }
            }
        }
        assert!(slots.iter().all(|s| *s), "unused log slots: {slots:?}");
        assert_eq!(GAINS_TABLE_LEN, gains_table().count());
    }

    #[test]
    fn an_attitude_gain_is_refused_with_its_pair() {
        let g = Gains::default();
        let roll_ks2 = by_name("roll_ks2").unwrap();
        assert_eq!(
            roll_ks2.check(-1.0, &g),
            Err("roll gains must be two numbers k_s1,k_s2 in 0.01..=1000, got (100, -1)".into())
        );
        assert_eq!(roll_ks2.check(1000.0, &g), Ok(1000.0));
        assert!(roll_ks2.check(0.0, &g).is_err());
        assert!(roll_ks2.check(1e-300, &g).is_err());
        assert_eq!(roll_ks2.check(0.01, &g), Ok(0.01));
        let bank = by_name("bank_limit_deg").unwrap();
        assert_eq!(
            bank.check(80.0, &g),
            Err("must be within 1..=60, got 80".into())
        );
        assert_eq!(bank.unit.symbol(), "deg");
    }
}
