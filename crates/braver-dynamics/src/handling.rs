//! Flying qualities of the flight modes against MIL-F-8785C (*Military Specification: Flying
//! Qualities of Piloted Airplanes*, 5 November 1980) for a Class I airplane (small, light),
//! in flight phase Categories B (climb, cruise, loiter, descent: gradual manoeuvres) and C
//! (take-off, approach, landing: terminal phases needing accurate path control). Each
//! requirement gives the bounds of Levels 1, 2 and 3 (Level 1 clearly adequate; Level 2
//! adequate with some increase of pilot workload; Level 3 controllable); a mode reaches the
//! best level whose every bound it meets, and the requirement that keeps it from the next
//! better level is its limiting one.
//!
//! Quoted from the specification (Class I rows only):
//!
//! - §3.2.1.2 Phugoid stability: "the long-period airspeed oscillations ... shall meet the
//!   following requirements: Level 1 ζ_p at least 0.04; Level 2 ζ_p at least 0; Level 3 T_2 at
//!   least 55 seconds", T_2 the time to double amplitude.
//! - §3.2.2.1.2 Short-period damping, Table IV: Categories A and C, Level 1 0.35 ≤ ζ_sp ≤ 1.30,
//!   Level 2 0.25 ≤ ζ_sp ≤ 2.00, Level 3 ζ_sp ≥ 0.15; Category B, Level 1 0.30 ≤ ζ_sp ≤ 2.00,
//!   Level 2 0.20 ≤ ζ_sp ≤ 2.00, Level 3 ζ_sp ≥ 0.15.
//! - §3.3.1.1 Lateral-directional oscillations (Dutch roll), Table VI, minimum ζ_d, ζ_d ω_nd
//!   (rad/s) and ω_nd (rad/s): Level 1 Category B 0.08, 0.15, 0.4; Level 1 Category C
//!   (Class I) 0.08, 0.15, 1.0; Level 2 (all) 0.02, 0.05, 0.4; Level 3 (all) 0, —, 0.4.
//! - §3.3.1.2 Roll mode, Table VII, maximum roll-mode time constant τ_R (s): Category B
//!   1.4, 3.0, 10; Category C (Class I) 1.0, 1.4, 10 (Levels 1, 2, 3).
//! - §3.3.1.3 Spiral stability, Table VIII, minimum time to double amplitude (s), Class I:
//!   Categories B and C 20, 8, 4 (Levels 1, 2, 3). A stable spiral meets them all.
//!
//! - §3.2.2.1.1 Short-period frequency and acceleration sensitivity: "The short-period
//!   undamped natural frequency, ω_nsp, shall be within the limits shown on figures 1, 2 and
//!   3", which bound ω_nsp against n/α (the steady normal load factor per angle of attack, g/rad)
//!   by straight lines of constant ω_nsp²/(n/α), the control anticipation parameter CAP
//!   (1/(g s²)), and in Category C also by a least ω_nsp. Class I: Category B (Figure 2),
//!   Level 1 0.085 ≤ CAP ≤ 3.6, Level 2 0.038 ≤ CAP ≤ 10; Category C (Figure 3), Level 1
//!   0.16 ≤ CAP ≤ 3.6 and ω_nsp ≥ 0.87 rad/s (Classes I, II-C, IV), Level 2 0.096 ≤ CAP ≤ 10
//!   and ω_nsp ≥ 0.6 rad/s. The figures draw Levels 1 and 2; the Level 3 region is the rest
//!   above Level 2's lower line (no upper bound), which is how it is checked here.
//!
//! n/α is `q̄ S C_Lα / (m g)` at the trim (the lift slope of the whole airplane).
//!
//! The limits are for full-size piloted airplanes. A small airplane's modes are faster by its
//! size alone: under dynamic (Froude) similitude, with lengths in the ratio N = l / l_ref,
//! times scale by √N and load factors and angles are kept (Wolowicz, Bowman and Gilbert,
//! *Similitude Requirements and Scaling Relationships as Applied to Model Testing*, NASA
//! TP-1435, 1979, Table 1), so small-UAV studies (Foster and Bowman, *Dynamic Stability and
//! Handling Qualities of Small Unmanned-Aerial-Vehicles*, AIAA 2005-1023) compare a model's
//! roots multiplied by √N, the full-size airplane's it is a model of, with the same limits:
//! [`froude_scaled_handling_qualities`]. CAP = ω²/(n/α) scales by N, times to double and τ_R
//! by 1/√N, damping ratios not at all. [`handling_qualities`] applies the limits unscaled.

use crate::TrimError;
use crate::model::Aircraft;
use crate::modes::{FlightModes, Mode, flight_modes};
use crate::trim::{TrimRequest, trim};
use serde::Serialize;

/// A flight phase category of MIL-F-8785C §1.5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Phase {
    /// Category B: climb, cruise, loiter, descent.
    B,
    /// Category C: take-off, approach, landing.
    C,
}

impl Phase {
    /// Its letter.
    pub fn letter(self) -> &'static str {
        match self {
            Phase::B => "B",
            Phase::C => "C",
        }
    }
}

/// The bounds of one level: a quantity must be within `[min, max]` (either may be absent).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// Lower bound.
    pub min: Option<f64>,
    /// Upper bound.
    pub max: Option<f64>,
}

const fn at_least(v: f64) -> Bounds {
    Bounds {
        min: Some(v),
        max: None,
    }
}
const fn at_most(v: f64) -> Bounds {
    Bounds {
        min: None,
        max: Some(v),
    }
}
const fn between(lo: f64, hi: f64) -> Bounds {
    Bounds {
        min: Some(lo),
        max: Some(hi),
    }
}
const ANY: Bounds = Bounds {
    min: None,
    max: None,
};

impl Bounds {
    fn holds(&self, v: f64) -> bool {
        v.is_finite() && self.min.is_none_or(|m| v >= m) && self.max.is_none_or(|m| v <= m)
    }
}

/// One requirement of the specification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Requirement {
    /// The mode it applies to.
    pub mode: &'static str,
    /// The quantity and its unit.
    pub quantity: &'static str,
    /// The clause of MIL-F-8785C.
    pub clause: &'static str,
    /// The bounds of Levels 1, 2 and 3.
    pub levels: [Bounds; 3],
}

/// The CAP bounds (1/(g s²)) of Levels 1 and 2 and the least ω_nsp (rad/s) of Levels 1 and 2
/// in a phase, as quoted in the module docs (§3.2.2.1.1, Figures 2 and 3, Class I).
fn cap_bounds(phase: Phase) -> ([(f64, f64); 2], [f64; 2]) {
    match phase {
        Phase::B => ([(0.085, 3.6), (0.038, 10.0)], [0.0, 0.0]),
        Phase::C => ([(0.16, 3.6), (0.096, 10.0)], [0.87, 0.6]),
    }
}

/// The short-period frequency bounds (rad/s) of Levels 1–3 for `n_per_alpha_g_per_rad`:
/// the CAP lines of §3.2.2.1.1 turned into frequencies, `ω = √(CAP · n/α)`.
pub fn short_period_frequency_bounds(phase: Phase, n_per_alpha_g_per_rad: f64) -> [Bounds; 3] {
    let ([(lo1, hi1), (lo2, hi2)], [w1, w2]) = cap_bounds(phase);
    let na = n_per_alpha_g_per_rad.max(0.0);
    let w = |cap: f64| (cap * na).sqrt();
    [
        between(w(lo1).max(w1), w(hi1)),
        between(w(lo2).max(w2), w(hi2)),
        at_least(w(lo2).max(w2)),
    ]
}

/// n/α, the steady normal load factor per radian of angle of attack, g/rad: `q̄ S C_Lα / (m g)`.
pub fn n_per_alpha_g_per_rad(aircraft: &Aircraft, dynamic_pressure_pa: f64) -> f64 {
    dynamic_pressure_pa * aircraft.airframe().wing.area_m2 * aircraft.aero().c_lift_alpha
        / (aircraft.mass_kg() * crate::atmosphere::G0_MPS2)
}

/// The Class I requirements of a flight phase, as quoted in the module docs; the short-period
/// frequency's bounds follow from the airplane's `n_per_alpha_g_per_rad`.
pub fn requirements(phase: Phase, n_per_alpha_g_per_rad: f64) -> [Requirement; 9] {
    let (sp1, sp2) = match phase {
        Phase::B => (between(0.30, 2.00), between(0.20, 2.00)),
        Phase::C => (between(0.35, 1.30), between(0.25, 2.00)),
    };
    let (dr_wn1, roll1, roll2) = match phase {
        Phase::B => (0.4, 1.4, 3.0),
        Phase::C => (1.0, 1.0, 1.4),
    };
    [
        Requirement {
            mode: "short period",
            quantity: "damping ratio",
            clause: "3.2.2.1.2, Table IV",
            levels: [sp1, sp2, at_least(0.15)],
        },
        Requirement {
            mode: "short period",
            quantity: "natural frequency, rad/s",
            clause: "3.2.2.1.1, CAP",
            levels: short_period_frequency_bounds(phase, n_per_alpha_g_per_rad),
        },
        Requirement {
            mode: "phugoid",
            quantity: "damping ratio",
            clause: "3.2.1.2",
            levels: [at_least(0.04), at_least(0.0), ANY],
        },
        Requirement {
            mode: "phugoid",
            quantity: "time to double, s",
            clause: "3.2.1.2",
            levels: [ANY, ANY, at_least(55.0)],
        },
        Requirement {
            mode: "dutch roll",
            quantity: "damping ratio",
            clause: "3.3.1.1, Table VI",
            levels: [at_least(0.08), at_least(0.02), at_least(0.0)],
        },
        Requirement {
            mode: "dutch roll",
            quantity: "damping ratio x natural frequency, rad/s",
            clause: "3.3.1.1, Table VI",
            levels: [at_least(0.15), at_least(0.05), ANY],
        },
        Requirement {
            mode: "dutch roll",
            quantity: "natural frequency, rad/s",
            clause: "3.3.1.1, Table VI",
            levels: [at_least(dr_wn1), at_least(0.4), at_least(0.4)],
        },
        Requirement {
            mode: "roll subsidence",
            quantity: "time constant, s",
            clause: "3.3.1.2, Table VII",
            levels: [at_most(roll1), at_most(roll2), at_most(10.0)],
        },
        Requirement {
            mode: "spiral",
            quantity: "time to double, s",
            clause: "3.3.1.3, Table VIII",
            levels: [at_least(20.0), at_least(8.0), at_least(4.0)],
        },
    ]
}

/// One requirement checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// The requirement.
    pub requirement: Requirement,
    /// The airplane's value (infinite for the time to double of a stable mode; NaN when the
    /// mode was not identified).
    pub value: f64,
    /// The best level met (1–3), `None` when not even Level 3.
    pub level: Option<u8>,
}

/// The flying qualities at one airspeed and phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HandlingQualities {
    /// True airspeed of the level trim, m/s.
    pub airspeed_mps: f64,
    /// The flight phase.
    pub phase: Phase,
    /// n/α at the trim, g/rad.
    pub n_per_alpha_g_per_rad: f64,
    /// The control anticipation parameter ω_nsp²/(n/α), 1/(g s²) (NaN without a short period).
    pub cap_per_g_s2: f64,
    /// Every requirement.
    pub checks: Vec<Check>,
    /// The worst level (`None`: some requirement misses Level 3).
    pub level: Option<u8>,
    /// The requirement that sets that level ("mode: quantity (clause)"; "none: Level 1
    /// throughout" when every requirement meets Level 1).
    pub limiting: String,
    /// The same modes judged as a Froude-scaled model of a full-size Class I airplane
    /// ([`froude_scaled_handling_qualities`]); filled by [`handling_qualities`], beside the
    /// unscaled `level`, which stays the verdict.
    pub froude_scaled: Option<ScaledVerdict>,
}

/// The levels of a Froude-scaled assessment, reported beside the unscaled one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaledVerdict {
    /// Span of the full-size airplane the model is scaled to, m.
    pub reference_span_m: f64,
    /// The scaled CAP, 1/(g s²).
    pub cap_per_g_s2: f64,
    /// The short period's frequency (CAP) level, scaled.
    pub short_period_frequency_level: Option<u8>,
    /// The worst level, scaled.
    pub level: Option<u8>,
    /// The requirement that sets it.
    pub limiting: String,
}

impl ScaledVerdict {
    fn of(hq: &HandlingQualities, reference_span_m: f64) -> Self {
        Self {
            reference_span_m,
            cap_per_g_s2: hq.cap_per_g_s2,
            short_period_frequency_level: hq
                .checks
                .iter()
                .find(|c| c.requirement.clause.starts_with("3.2.2.1.1"))
                .and_then(|c| c.level),
            level: hq.level,
            limiting: hq.limiting.clone(),
        }
    }
}

/// ζ and ω_n of a mode's pair of roots: a complex pair's own, or for two real roots λ1, λ2
/// those of (s − λ1)(s − λ2) = s² + 2ζω s + ω².
fn pair(modes: &[&Mode]) -> Option<(f64, f64)> {
    match modes {
        [m] => Some((m.damping_ratio, m.natural_frequency_radps)),
        [a, b] => {
            let (s, p) = (a.real_per_s + b.real_per_s, a.real_per_s * b.real_per_s);
            let wn = p.abs().sqrt();
            (wn > 0.0).then(|| (-s / (2.0 * wn), wn))
        }
        _ => None,
    }
}

fn time_to_double(modes: &[&Mode]) -> f64 {
    let growth = modes
        .iter()
        .map(|m| m.real_per_s)
        .fold(f64::NEG_INFINITY, f64::max);
    if growth > 0.0 {
        std::f64::consts::LN_2 / growth
    } else {
        f64::INFINITY
    }
}

/// The value of each requirement for these modes.
pub fn values(
    modes: &FlightModes,
    phase: Phase,
    n_per_alpha_g_per_rad: f64,
) -> Vec<(Requirement, f64)> {
    let all: Vec<&Mode> = modes.longitudinal.iter().chain(&modes.lateral).collect();
    let named = |name: &str| -> Vec<&Mode> {
        all.iter()
            .copied()
            .filter(|m| m.name == name || m.name == format!("{name} (aperiodic)"))
            .collect()
    };
    requirements(phase, n_per_alpha_g_per_rad)
        .into_iter()
        .map(|r| {
            let ms = named(r.mode);
            let v = match (r.mode, r.quantity) {
                (_, "damping ratio") => pair(&ms).map_or(f64::NAN, |p| p.0),
                (_, "natural frequency, rad/s") => pair(&ms).map_or(f64::NAN, |p| p.1),
                (_, "damping ratio x natural frequency, rad/s") => {
                    pair(&ms).map_or(f64::NAN, |p| p.0 * p.1)
                }
                (_, "time to double, s") if ms.is_empty() => f64::NAN,
                (_, "time to double, s") => time_to_double(&ms),
                ("roll subsidence", _) => ms.first().map_or(f64::NAN, |m| {
                    if m.stable {
                        m.time_constant_s
                    } else {
                        f64::INFINITY
                    }
                }),
                _ => f64::NAN,
            };
            (r, v)
        })
        .collect()
}

/// The flying qualities of `modes` in `phase`, for an airplane of `n_per_alpha_g_per_rad`.
pub fn assess(
    modes: &FlightModes,
    airspeed_mps: f64,
    phase: Phase,
    n_per_alpha_g_per_rad: f64,
) -> HandlingQualities {
    let checks: Vec<Check> = values(modes, phase, n_per_alpha_g_per_rad)
        .into_iter()
        .map(|(requirement, value)| {
            // A stable time to double is infinite and meets any minimum.
            let meets = |b: &Bounds| {
                b.holds(value)
                    || (value == f64::INFINITY && b.max.is_none())
                    || (b.min.is_none() && b.max.is_none())
            };
            let level = (1..=3u8).find(|&l| meets(&requirement.levels[usize::from(l - 1)]));
            Check {
                requirement,
                value,
                level,
            }
        })
        .collect();
    let key = |c: &Check| c.level.unwrap_or(4);
    let worst = checks.iter().max_by_key(|c| key(c));
    let level = worst.and_then(|c| c.level);
    let limiting = match worst {
        Some(c) if c.level != Some(1) => format!(
            "{}: {} ({})",
            c.requirement.mode, c.requirement.quantity, c.requirement.clause
        ),
        _ => "none: Level 1 throughout".to_string(),
    };
    let w_sp = checks
        .iter()
        .find(|c| c.requirement.clause.starts_with("3.2.2.1.1"))
        .map_or(f64::NAN, |c| c.value);
    HandlingQualities {
        airspeed_mps,
        phase,
        n_per_alpha_g_per_rad,
        cap_per_g_s2: w_sp * w_sp / n_per_alpha_g_per_rad,
        checks,
        level,
        limiting,
        froude_scaled: None,
    }
}

/// The flying qualities of `aircraft` in level flight at `airspeed_mps` in `phase`, against
/// the unscaled limits (the verdict, `level`), with the Froude-scaled levels for a model of a
/// [`CLASS_I_REFERENCE_SPAN_M`] airplane beside them (`froude_scaled`).
pub fn handling_qualities(
    aircraft: &Aircraft,
    airspeed_mps: f64,
    phase: Phase,
) -> Result<HandlingQualities, TrimError> {
    let t = trim(aircraft, &TrimRequest::level(airspeed_mps))?;
    let n_alpha = n_per_alpha_g_per_rad(aircraft, t.dynamic_pressure_pa);
    let modes = flight_modes(aircraft, &t)?;
    let mut hq = assess(&modes, airspeed_mps, phase, n_alpha);
    let ratio = aircraft.airframe().wing.span_m / CLASS_I_REFERENCE_SPAN_M;
    let scaled = assess(
        &froude_scaled_modes(&modes, ratio),
        airspeed_mps,
        phase,
        n_alpha,
    );
    hq.froude_scaled = Some(ScaledVerdict::of(&scaled, CLASS_I_REFERENCE_SPAN_M));
    Ok(hq)
}

/// The span of the full-size Class I airplane [`froude_scaled_handling_qualities`] compares
/// with by default, m: a light single-engine airplane's (10 to 11 m).
pub const CLASS_I_REFERENCE_SPAN_M: f64 = 10.0;

/// The modes of the airplane of which these are a dynamically (Froude) scaled model, for a
/// length ratio `model/full-size`: every root multiplied by √ratio (module notes).
pub fn froude_scaled_modes(modes: &FlightModes, length_ratio: f64) -> FlightModes {
    let k = length_ratio.sqrt();
    let scale = |m: &Mode| Mode {
        name: m.name.clone(),
        real_per_s: m.real_per_s * k,
        imag_radps: m.imag_radps * k,
        natural_frequency_radps: m.natural_frequency_radps * k,
        damping_ratio: m.damping_ratio,
        time_constant_s: m.time_constant_s / k,
        period_s: m.period_s.map(|p| p / k),
        stable: m.stable,
    };
    FlightModes {
        longitudinal: modes.longitudinal.iter().map(scale).collect(),
        lateral: modes.lateral.iter().map(scale).collect(),
        coupling: modes.coupling,
    }
}

/// The flying qualities of `aircraft` at `airspeed_mps` judged as a Froude-scaled model of a
/// full-size airplane of span `reference_span_m` (time scaled by √(b / b_ref), module notes);
/// `airspeed_mps` stays the model's. An error for a non-positive or non-finite span, naming it.
pub fn froude_scaled_handling_qualities(
    aircraft: &Aircraft,
    airspeed_mps: f64,
    phase: Phase,
    reference_span_m: f64,
) -> Result<HandlingQualities, TrimError> {
    if !(reference_span_m.is_finite() && reference_span_m > 0.0) {
        return Err(TrimError::InvalidRequest(format!(
            "reference_span_m must be a positive length, got {reference_span_m}"
        )));
    }
    let t = trim(aircraft, &TrimRequest::level(airspeed_mps))?;
    let n_alpha = n_per_alpha_g_per_rad(aircraft, t.dynamic_pressure_pa);
    let ratio = aircraft.airframe().wing.span_m / reference_span_m;
    Ok(assess(
        &froude_scaled_modes(&flight_modes(aircraft, &t)?, ratio),
        airspeed_mps,
        phase,
        n_alpha,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(name: &str, re: f64, im: f64) -> Mode {
        let wn = (re * re + im * im).sqrt();
        Mode {
            name: name.into(),
            real_per_s: re,
            imag_radps: im,
            natural_frequency_radps: wn,
            damping_ratio: -re / wn,
            time_constant_s: 1.0 / re.abs(),
            period_s: (im > 0.0).then(|| 2.0 * std::f64::consts::PI / im),
            stable: re < 0.0,
        }
    }

    /// n/α that puts the test modes' 10 rad/s short period at CAP 2: Level 1 in B and C.
    const NA: f64 = 50.0;

    /// Modes of a given ζ and ω_n.
    fn osc(name: &str, zeta: f64, wn: f64) -> Mode {
        mode(name, -zeta * wn, wn * (1.0 - zeta * zeta).sqrt())
    }

    fn modes(sp: f64, ph: f64, dr: (f64, f64), roll_tau: f64, spiral: f64) -> FlightModes {
        FlightModes {
            longitudinal: vec![osc("short period", sp, 10.0), osc("phugoid", ph, 0.5)],
            lateral: vec![
                mode("roll subsidence", -1.0 / roll_tau, 0.0),
                mode("spiral", spiral, 0.0),
                osc("dutch roll", dr.0, dr.1),
            ],
            coupling: 0.0,
        }
    }

    #[test]
    fn levels_follow_the_quoted_tables() {
        // Everything Level 1 in both phases.
        let good = modes(0.7, 0.1, (0.3, 2.0), 0.5, -0.05);
        for phase in [Phase::B, Phase::C] {
            let hq = assess(&good, 10.0, phase, NA);
            assert_eq!(hq.level, Some(1), "{phase:?}: {hq:?}");
            assert_eq!(hq.limiting, "none: Level 1 throughout");
        }
        // ζ_sp 1.5: Level 1 in B (≤ 2.00), Level 2 in C (> 1.30).
        let sp = modes(0.999, 0.1, (0.3, 2.0), 0.5, -0.05);
        assert_eq!(assess(&sp, 10.0, Phase::B, NA).level, Some(1));
        let stiff = FlightModes {
            longitudinal: vec![
                mode("short period (aperiodic)", -5.0, 0.0),
                mode("short period (aperiodic)", -40.0, 0.0),
                osc("phugoid", 0.1, 0.5),
            ],
            ..sp
        };
        // (s + 5)(s + 40): ω = √200, ζ = 45 / (2√200) = 1.591.
        // n/α 100 puts its √200 rad/s at CAP 2 (Level 1 frequency in both phases).
        let c = assess(&stiff, 10.0, Phase::C, 100.0);
        assert_eq!(c.level, Some(2));
        assert!((c.checks[0].value - 1.5910).abs() < 1e-4);
        assert!(
            c.limiting
                .starts_with("short period: damping ratio (3.2.2.1.2")
        );
        assert_eq!(assess(&stiff, 10.0, Phase::B, 100.0).level, Some(1));
        // Dutch roll ω_n 0.8: Level 1 in B (≥ 0.4), Level 2 in C (< 1.0).
        let dr = modes(0.7, 0.1, (0.3, 0.8), 0.5, -0.05);
        assert_eq!(assess(&dr, 10.0, Phase::B, NA).level, Some(1));
        let c = assess(&dr, 10.0, Phase::C, NA);
        assert_eq!(c.level, Some(2));
        assert_eq!(
            c.limiting,
            "dutch roll: natural frequency, rad/s (3.3.1.1, Table VI)"
        );
        // τ_R 1.2 s: Level 1 in B (≤ 1.4), Level 2 in C (> 1.0).
        let roll = modes(0.7, 0.1, (0.3, 2.0), 1.2, -0.05);
        assert_eq!(assess(&roll, 10.0, Phase::B, NA).level, Some(1));
        assert_eq!(assess(&roll, 10.0, Phase::C, NA).level, Some(2));
        // An unstable spiral doubling in 10 s: Level 2 (8 ≤ T2 < 20); in 3 s: beyond Level 3.
        let spiral = modes(0.7, 0.1, (0.3, 2.0), 0.5, std::f64::consts::LN_2 / 10.0);
        let b = assess(&spiral, 10.0, Phase::B, NA);
        assert_eq!(b.level, Some(2));
        assert!((b.checks[8].value - 10.0).abs() < 1e-9);
        let fast = modes(0.7, 0.1, (0.3, 2.0), 0.5, std::f64::consts::LN_2 / 3.0);
        assert_eq!(assess(&fast, 10.0, Phase::B, NA).level, None);
        // A slightly unstable phugoid (ζ −0.01): Level 3 while it doubles in ≥ 55 s.
        let ph = modes(0.7, -0.01, (0.3, 2.0), 0.5, -0.05);
        let b = assess(&ph, 10.0, Phase::B, NA);
        assert_eq!(b.level, Some(3));
        // ζω = 0.005 → T2 = ln 2 / 0.005 = 138.6 s.
        assert!((b.checks[3].value - 138.63).abs() < 0.01);
    }

    #[test]
    fn the_short_period_frequency_follows_the_cap_lines() {
        let at = |wn: f64, na: f64, phase: Phase| {
            let mut m = modes(0.7, 0.1, (0.3, 2.0), 0.5, -0.05);
            m.longitudinal[0] = osc("short period", 0.7, wn);
            let hq = assess(&m, 10.0, phase, na);
            assert_eq!(hq.checks[1].requirement.clause, "3.2.2.1.1, CAP");
            assert!((hq.cap_per_g_s2 - wn * wn / na).abs() < 1e-9);
            (hq.checks[1].level, hq.level, hq.limiting)
        };
        // CAP 2: Level 1 in both phases.
        assert_eq!(at(10.0, 50.0, Phase::B).0, Some(1));
        // CAP 5 (above 3.6, below 10): Level 2, and the limiting requirement.
        let (l, overall, limiting) = at(10.0, 20.0, Phase::C);
        assert_eq!((l, overall), (Some(2), Some(2)));
        assert_eq!(
            limiting,
            "short period: natural frequency, rad/s (3.2.2.1.1, CAP)"
        );
        // CAP 20: beyond Level 2's upper line, Level 3.
        assert_eq!(at(10.0, 5.0, Phase::B).0, Some(3));
        // CAP 0.05: below Level 1's 0.085 in B (Level 2), below Level 2's 0.096 in C and so
        // beyond Level 3 there.
        assert_eq!(at(0.5, 5.0, Phase::B).0, Some(2));
        assert_eq!(at(0.5, 5.0, Phase::C).0, None);
        // ω 0.8 rad/s at CAP 0.64: Level 1 in B, but below Category C's 0.87 rad/s: Level 2.
        assert_eq!(at(0.8, 1.0, Phase::B).0, Some(1));
        assert_eq!(at(0.8, 1.0, Phase::C).0, Some(2));
        // The bounds themselves, at n/α = 10 g/rad in C: Level 1 √1.6 ..= 6 rad/s.
        let b = short_period_frequency_bounds(Phase::C, 10.0);
        assert!((b[0].min.unwrap() - 1.6f64.sqrt()).abs() < 1e-12);
        assert!((b[0].max.unwrap() - 6.0).abs() < 1e-12);
        assert!((b[1].max.unwrap() - 10.0).abs() < 1e-12 && b[2].max.is_none());
    }

    #[test]
    fn the_braver_is_assessed_over_its_speeds() {
        let a = Aircraft::default();
        for v in [7.0, 10.0, 14.0] {
            let hq = handling_qualities(&a, v, Phase::B).unwrap();
            assert_eq!(hq.checks.len(), 9);
            assert!(hq.checks.iter().all(|c| !c.value.is_nan()), "{v}: {hq:?}");
            // The short period is well damped at every speed: Level 1 in both phases.
            assert_eq!(hq.checks[0].level, Some(1), "{v}: {hq:?}");
        }
        // At 7 m/s the spiral diverges fast (doubling in about 2 s, Level 3 needs 4 s): the
        // spiral alone sets the level.
        let slow = handling_qualities(&a, 7.0, Phase::B).unwrap();
        assert_eq!(slow.level, None);
        assert!(slow.limiting.starts_with("spiral: time to double"));
        assert!(slow.checks[8].value > 1.0 && slow.checks[8].value < 4.0);
        // The short period is quick for its n/α: ω_sp 15.19 rad/s at 10 m/s against n/α 11.49
        // g/rad is a CAP of 20.1 (19.6 with the plain Munk moment of the fuselage), beyond Level 2's 10 (a small airplane's stiff pitch), so it
        // limits the Braver to Level 3 where the spiral does not.
        let hq = handling_qualities(&a, 10.0, Phase::B).unwrap();
        assert!((hq.checks[1].value - 15.188).abs() < 1e-3, "{hq:?}");
        assert!((hq.n_per_alpha_g_per_rad - 11.488).abs() < 1e-3);
        assert!((hq.cap_per_g_s2 - 20.079).abs() < 1e-3);
        assert_eq!((hq.checks[1].level, hq.level), (Some(3), Some(3)));
        assert_eq!(
            hq.limiting,
            "short period: natural frequency, rad/s (3.2.2.1.1, CAP)"
        );
        assert!(handling_qualities(&a, 3.0, Phase::B).is_err());
    }

    #[test]
    fn froude_scaling_judges_the_braver_as_a_model_of_a_light_airplane() {
        // Full-size limits: CAP about 20.1 at 10 m/s, Level 3 (the short period limits). As a
        // 1.32 m model of a 10 m airplane (N = 0.132, times × 1/√N = 2.75): CAP × N ≈ 2.65,
        // within Level 1's 0.085–3.6 in Category B; the spiral's time to double × 2.75.
        let ac = Aircraft::default();
        let full = handling_qualities(&ac, 10.0, Phase::B).unwrap();
        let scaled =
            froude_scaled_handling_qualities(&ac, 10.0, Phase::B, CLASS_I_REFERENCE_SPAN_M)
                .unwrap();
        let n = ac.airframe().wing.span_m / CLASS_I_REFERENCE_SPAN_M;
        assert!((scaled.cap_per_g_s2 - full.cap_per_g_s2 * n).abs() < 1e-9 * full.cap_per_g_s2);
        assert!(
            full.cap_per_g_s2 > 10.0 && scaled.cap_per_g_s2 < 3.6,
            "{}",
            scaled.cap_per_g_s2
        );
        let sp = |hq: &HandlingQualities| hq.checks[1].level;
        assert_eq!(
            full.checks[1].requirement.clause,
            scaled.checks[1].requirement.clause
        );
        assert!(full.checks[1].requirement.clause.starts_with("3.2.2.1.1"));
        assert_eq!((sp(&full), sp(&scaled)), (Some(3), Some(1)));
        // The unscaled report carries the scaled levels beside its own verdict.
        let beside = full.froude_scaled.as_ref().expect("the scaled levels");
        assert_eq!(beside.reference_span_m, CLASS_I_REFERENCE_SPAN_M);
        assert_eq!(beside.cap_per_g_s2, scaled.cap_per_g_s2);
        assert_eq!(beside.short_period_frequency_level, Some(1));
        assert_eq!(
            (beside.level, &beside.limiting),
            (scaled.level, &scaled.limiting)
        );
        assert_eq!(full.level, Some(3));
        // Damping ratios are kept; a time to double grows by 1/√N.
        let (zf, zs) = (full.checks[0].value, scaled.checks[0].value);
        assert!((zf - zs).abs() < 1e-12);
        let t2 = |hq: &HandlingQualities| hq.checks[8].value;
        if t2(&full).is_finite() {
            assert!((t2(&scaled) - t2(&full) / n.sqrt()).abs() < 1e-9 * t2(&full));
        }
        assert!(
            froude_scaled_handling_qualities(&ac, 10.0, Phase::B, -1.0)
                .unwrap_err()
                .to_string()
                .contains("reference_span_m")
        );
    }
}
