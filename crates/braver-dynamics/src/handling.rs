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
//! The short-period frequency requirement (§3.2.2.1.1, ω_sp against n/α in Figures 1–3) is
//! read off charts and is not checked here.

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

/// The Class I requirements of a flight phase, as quoted in the module docs.
pub fn requirements(phase: Phase) -> [Requirement; 8] {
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
    /// Every requirement.
    pub checks: Vec<Check>,
    /// The worst level (`None`: some requirement misses Level 3).
    pub level: Option<u8>,
    /// The requirement that sets that level ("mode: quantity (clause)"; "none: Level 1
    /// throughout" when every requirement meets Level 1).
    pub limiting: String,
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
pub fn values(modes: &FlightModes, phase: Phase) -> Vec<(Requirement, f64)> {
    let all: Vec<&Mode> = modes.longitudinal.iter().chain(&modes.lateral).collect();
    let named = |name: &str| -> Vec<&Mode> {
        all.iter()
            .copied()
            .filter(|m| m.name == name || m.name == format!("{name} (aperiodic)"))
            .collect()
    };
    requirements(phase)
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

/// The flying qualities of `modes` in `phase`.
pub fn assess(modes: &FlightModes, airspeed_mps: f64, phase: Phase) -> HandlingQualities {
    let checks: Vec<Check> = values(modes, phase)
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
    HandlingQualities {
        airspeed_mps,
        phase,
        checks,
        level,
        limiting,
    }
}

/// The flying qualities of `aircraft` in level flight at `airspeed_mps` in `phase`.
pub fn handling_qualities(
    aircraft: &Aircraft,
    airspeed_mps: f64,
    phase: Phase,
) -> Result<HandlingQualities, TrimError> {
    let t = trim(aircraft, &TrimRequest::level(airspeed_mps))?;
    Ok(assess(&flight_modes(aircraft, &t), airspeed_mps, phase))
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
            let hq = assess(&good, 10.0, phase);
            assert_eq!(hq.level, Some(1), "{phase:?}: {hq:?}");
            assert_eq!(hq.limiting, "none: Level 1 throughout");
        }
        // ζ_sp 1.5: Level 1 in B (≤ 2.00), Level 2 in C (> 1.30).
        let sp = modes(0.999, 0.1, (0.3, 2.0), 0.5, -0.05);
        assert_eq!(assess(&sp, 10.0, Phase::B).level, Some(1));
        let stiff = FlightModes {
            longitudinal: vec![
                mode("short period (aperiodic)", -5.0, 0.0),
                mode("short period (aperiodic)", -40.0, 0.0),
                osc("phugoid", 0.1, 0.5),
            ],
            ..sp
        };
        // (s + 5)(s + 40): ω = √200, ζ = 45 / (2√200) = 1.591.
        let c = assess(&stiff, 10.0, Phase::C);
        assert_eq!(c.level, Some(2));
        assert!((c.checks[0].value - 1.5910).abs() < 1e-4);
        assert!(
            c.limiting
                .starts_with("short period: damping ratio (3.2.2.1.2")
        );
        assert_eq!(assess(&stiff, 10.0, Phase::B).level, Some(1));
        // Dutch roll ω_n 0.8: Level 1 in B (≥ 0.4), Level 2 in C (< 1.0).
        let dr = modes(0.7, 0.1, (0.3, 0.8), 0.5, -0.05);
        assert_eq!(assess(&dr, 10.0, Phase::B).level, Some(1));
        let c = assess(&dr, 10.0, Phase::C);
        assert_eq!(c.level, Some(2));
        assert_eq!(
            c.limiting,
            "dutch roll: natural frequency, rad/s (3.3.1.1, Table VI)"
        );
        // τ_R 1.2 s: Level 1 in B (≤ 1.4), Level 2 in C (> 1.0).
        let roll = modes(0.7, 0.1, (0.3, 2.0), 1.2, -0.05);
        assert_eq!(assess(&roll, 10.0, Phase::B).level, Some(1));
        assert_eq!(assess(&roll, 10.0, Phase::C).level, Some(2));
        // An unstable spiral doubling in 10 s: Level 2 (8 ≤ T2 < 20); in 3 s: beyond Level 3.
        let spiral = modes(0.7, 0.1, (0.3, 2.0), 0.5, std::f64::consts::LN_2 / 10.0);
        let b = assess(&spiral, 10.0, Phase::B);
        assert_eq!(b.level, Some(2));
        assert!((b.checks[7].value - 10.0).abs() < 1e-9);
        let fast = modes(0.7, 0.1, (0.3, 2.0), 0.5, std::f64::consts::LN_2 / 3.0);
        assert_eq!(assess(&fast, 10.0, Phase::B).level, None);
        // A slightly unstable phugoid (ζ −0.01): Level 3 while it doubles in ≥ 55 s.
        let ph = modes(0.7, -0.01, (0.3, 2.0), 0.5, -0.05);
        let b = assess(&ph, 10.0, Phase::B);
        assert_eq!(b.level, Some(3));
        // ζω = 0.005 → T2 = ln 2 / 0.005 = 138.6 s.
        assert!((b.checks[2].value - 138.63).abs() < 0.01);
    }

    #[test]
    fn the_braver_is_assessed_over_its_speeds() {
        let a = Aircraft::default();
        for v in [7.0, 10.0, 14.0] {
            let hq = handling_qualities(&a, v, Phase::B).unwrap();
            assert_eq!(hq.checks.len(), 8);
            assert!(hq.checks.iter().all(|c| !c.value.is_nan()), "{v}: {hq:?}");
            // The short period is well damped at every speed: Level 1 in both phases.
            assert_eq!(hq.checks[0].level, Some(1), "{v}: {hq:?}");
        }
        // At 7 m/s the spiral diverges fast (doubling in about 2 s, Level 3 needs 4 s): the
        // spiral alone sets the level.
        let slow = handling_qualities(&a, 7.0, Phase::B).unwrap();
        assert_eq!(slow.level, None);
        assert!(slow.limiting.starts_with("spiral: time to double"));
        assert!(slow.checks[7].value > 1.0 && slow.checks[7].value < 4.0);
        assert!(handling_qualities(&a, 3.0, Phase::B).is_err());
    }
}
