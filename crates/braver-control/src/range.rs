//! The paper's range (thrust) loop, eqs. (17)–(18): plant `G(s) = 1/(m s²)` from
//! `m ẍ = r₁₁ T_c + f₁(t)`, and the compensator
//! `C(s) = K (s² + 1.695 s + 0.7087)/(s⁴ + 120 s³ + 4496 s² + 49920 s)`, `K = 103510`,
//! designed in the frequency domain (Section IV-C), discretised at the loop rate and run as
//! second-order sections with the thrust saturated to `[0, T_max]` and anti-windup.

use crate::discretize::{DiscreteTf, Method, discretize};
use crate::error::{ControlError, Result};
use crate::sos::{AntiWindup, SosFilter};
use crate::tf::TransferFunction;
use braver_dynamics::airframe::MASS_RANGE_KG;
use braver_dynamics::toml_location::show_number;

/// The compensator gain `K` of Section IV-C.
pub const PAPER_K: f64 = 103_510.0;

/// The values the paper claims for its loop (Section IV-C and Fig. 4), for comparison.
pub mod claimed {
    /// Gain crossover ("BW"), rad/s.
    pub const CROSSOVER_RADPS: f64 = 4.21;
    /// Phase margin, degrees.
    pub const PHASE_MARGIN_DEG: f64 = 46.0;
    /// Gain margin, dB (the upper one).
    pub const GAIN_MARGIN_DB: f64 = 16.8;
    /// The two −180° phase crossovers of Fig. 4, rad/s.
    pub const PHASE_CROSSOVERS_RADPS: [f64; 2] = [0.919, 18.7];
    /// Loop magnitude read at those crossovers in Fig. 4, dB (18.5 dB at 0.913 rad/s,
    /// −17.2 dB at 18.9 rad/s).
    pub const MAGNITUDE_AT_PHASE_CROSSOVERS_DB: [f64; 2] = [18.5, -17.2];
    /// Phase at 4.21 rad/s, degrees.
    pub const PHASE_AT_CROSSOVER_DEG: f64 = -134.0;
    /// "Time response around 2.5 s".
    pub const RESPONSE_TIME_S: f64 = 2.5;
}

/// `C(s)` with `K = 103510`.
pub fn paper_compensator() -> TransferFunction {
    let k = PAPER_K;
    // Fixed, valid coefficients (finite, leading denominator 1, proper).
    TransferFunction::from_valid_parts(
        vec![k, k * 1.695, k * 0.7087],
        vec![1.0, 120.0, 4496.0, 49920.0, 0.0],
    )
}

/// `G(s) = 1/(m s²)`.
///
/// Errors: a mass outside [`MASS_RANGE_KG`] (a mass of 1e-200 kg makes the loop's gain 1e205,
/// whose responses no sampled computation holds).
pub fn paper_plant(mass_kg: f64) -> Result<TransferFunction> {
    let (lo, hi) = MASS_RANGE_KG;
    if !(lo..=hi).contains(&mass_kg) {
        return Err(ControlError::OutOfRange {
            what: "mass",
            why: format!(
                "must be within [{lo}, {hi}] kg (a small airplane), got {}",
                show_number(mass_kg)
            ),
        });
    }
    TransferFunction::new(&[1.0], &[mass_kg, 0.0, 0.0])
}

/// The open loop `L(s) = C(s) G(s)`.
pub fn paper_loop(mass_kg: f64) -> Result<TransferFunction> {
    Ok(paper_compensator().series(&paper_plant(mass_kg)?))
}

/// The discrete open loop at `rate_hz`: the compensator discretised with `method`, the plant by
/// zero-order hold (exact for the held thrust), and `delay_samples` samples of computation
/// delay.
pub fn paper_discrete_loop(
    mass_kg: f64,
    rate_hz: f64,
    method: Method,
    delay_samples: usize,
) -> Result<DiscreteTf> {
    let c = discretize(&paper_compensator(), rate_hz, method)?;
    let g = discretize(&paper_plant(mass_kg)?, rate_hz, Method::Zoh)?;
    c.series(&g).delayed(delay_samples)
}

/// The runtime range controller: `T_c = C(z)(x_d − x)`, thrust in `[0, T_max]`.
///
/// ```
/// use braver_control::range::RangeController;
/// let mut c = RangeController::new(100.0, 8.0).unwrap();
/// let t = c.step(10.0, 9.0);
/// assert!(t > 0.0 && t <= 8.0);
/// assert_eq!(c.step(f64::NAN, 9.0), t); // non-finite measurement: last thrust held
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeController {
    filter: SosFilter<3>,
    thrust_max_n: f64,
}

impl RangeController {
    /// The paper's compensator discretised by Tustin at `rate_hz`, thrust limited to
    /// `[0, thrust_max_n]`, back-calculation anti-windup.
    pub fn new(rate_hz: f64, thrust_max_n: f64) -> Result<Self> {
        Self::with_method(
            rate_hz,
            thrust_max_n,
            Method::TUSTIN,
            AntiWindup::BackCalculation,
        )
    }

    /// Chooses the discretisation method and the anti-windup scheme.
    pub fn with_method(
        rate_hz: f64,
        thrust_max_n: f64,
        method: Method,
        anti_windup: AntiWindup,
    ) -> Result<Self> {
        if !(thrust_max_n.is_finite() && thrust_max_n > 0.0) {
            return Err(ControlError::NonPositive {
                what: "maximum thrust (N)",
                value: thrust_max_n,
            });
        }
        let secs = discretize(&paper_compensator(), rate_hz, method)?.sections();
        let filter = SosFilter::<3>::new(&secs)?
            .with_limits(0.0, thrust_max_n)?
            .with_anti_windup(anti_windup);
        Ok(Self {
            filter,
            thrust_max_n,
        })
    }

    /// One control period: the thrust command (N) for a range set-point and measurement (m).
    /// A non-finite input holds the last thrust (see [`SosFilter::step`]).
    #[inline]
    pub fn step(&mut self, range_ref_m: f64, range_m: f64) -> f64 {
        self.filter.step(range_ref_m - range_m)
    }

    /// Bumpless start at zero error with the given thrust (e.g. the trim thrust).
    pub fn bumpless_start(&mut self, thrust_n: f64) {
        self.filter.bumpless_start(0.0, thrust_n);
    }

    /// Zero state.
    pub fn reset(&mut self) {
        self.filter.reset();
    }

    /// The thrust limit, N.
    pub fn thrust_max_n(&self) -> f64 {
        self.thrust_max_n
    }

    /// Whether the last command was saturated.
    pub fn is_saturated(&self) -> bool {
        self.filter.is_saturated()
    }

    /// Rejected non-finite inputs so far.
    pub fn nonfinite_count(&self) -> u64 {
        self.filter.nonfinite_count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::discrete_margins;
    use crate::margins::margins;

    #[test]
    fn compensator_roots_are_the_papers() {
        let z = paper_compensator().zpk().unwrap();
        let mut zeros: Vec<f64> = z.zeros.iter().map(|c| c.re).collect();
        zeros.sort_by(f64::total_cmp);
        // s² + 1.695 s + 0.7087 = (s + 0.75)(s + 0.945) to the paper's rounding.
        assert!((zeros[0] + 0.945).abs() < 1e-3 && (zeros[1] + 0.75).abs() < 1e-3);
        let mut poles: Vec<f64> = z.poles.iter().map(|c| c.re).collect();
        poles.sort_by(f64::total_cmp);
        for (p, e) in poles.iter().zip([-52.0, -48.0, -20.0, 0.0]) {
            assert!((p - e).abs() < 1e-9);
        }
    }

    #[test]
    fn half_kilogram_reproduces_the_claimed_margins() {
        let m = margins(&paper_loop(0.5).unwrap()).unwrap();
        assert_eq!(m.gain_crossovers.len(), 1);
        assert_eq!(m.phase_crossovers.len(), 2);
        assert!((m.gain_crossovers[0].omega_radps - claimed::CROSSOVER_RADPS).abs() < 0.05);
        assert!((m.gain_crossovers[0].phase_margin_deg - claimed::PHASE_MARGIN_DEG).abs() < 1.0);
        assert!((m.phase_crossovers[0].omega_radps - 0.919).abs() < 0.01);
        assert!((m.phase_crossovers[1].omega_radps - 18.9).abs() < 0.1);
        assert!((m.phase_crossovers[1].gain_margin_db - claimed::GAIN_MARGIN_DB).abs() < 0.5);
        assert!(m.closed_loop_stable);
        // At 0.7 kg (Table I) the crossover drops to ≈3.1 rad/s and the upper GM rises to ≈20 dB.
        let m7 = margins(&paper_loop(0.7).unwrap()).unwrap();
        assert!((m7.gain_crossovers[0].omega_radps - 3.13).abs() < 0.01);
        assert!((m7.phase_crossovers[1].gain_margin_db - 20.0).abs() < 0.1);
        // The phase crossovers do not depend on the mass.
        assert!(
            (m7.phase_crossovers[0].omega_radps - m.phase_crossovers[0].omega_radps).abs() < 1e-9
        );
    }

    #[test]
    fn discrete_loop_tends_to_the_continuous_one() {
        let cont = margins(&paper_loop(0.7).unwrap()).unwrap();
        let fast = discrete_margins(&paper_discrete_loop(0.7, 2000.0, Method::TUSTIN, 0).unwrap())
            .unwrap();
        assert!(
            (fast.gain_crossovers[0].omega_radps - cont.gain_crossovers[0].omega_radps).abs()
                < 0.01
        );
        assert!(
            (fast.gain_crossovers[0].phase_margin_deg - cont.gain_crossovers[0].phase_margin_deg)
                .abs()
                < 0.5
        );
        // A computation delay at 100 Hz costs phase: ω_c·T·180/π ≈ 1.8°.
        let d0 =
            discrete_margins(&paper_discrete_loop(0.7, 100.0, Method::TUSTIN, 0).unwrap()).unwrap();
        let d1 =
            discrete_margins(&paper_discrete_loop(0.7, 100.0, Method::TUSTIN, 1).unwrap()).unwrap();
        let lost = d0.gain_crossovers[0].phase_margin_deg - d1.gain_crossovers[0].phase_margin_deg;
        let expect = d0.gain_crossovers[0].omega_radps * 0.01 * 180.0 / std::f64::consts::PI;
        assert!((lost - expect).abs() < 0.05, "{lost} vs {expect}");
        assert!(d1.closed_loop_stable);
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(paper_plant(0.0).is_err());
        assert!(RangeController::new(0.0, 5.0).is_err());
        assert!(RangeController::new(100.0, -1.0).is_err());
    }

    #[test]
    fn controller_holds_trim_thrust_bumplessly() {
        let mut c = RangeController::new(100.0, 8.0).unwrap();
        c.bumpless_start(1.2);
        for _ in 0..100 {
            assert!((c.step(50.0, 50.0) - 1.2).abs() < 1e-12);
        }
        for _ in 0..100 {
            let t = c.step(60.0, 50.0);
            assert!((0.0..=8.0).contains(&t));
        }
    }
}
