//! The runtime second-order-section filter: the form in which the discretised range
//! compensator `C(s)` of eq. (18) and the 10 Hz sensor pre-filters run in the control loop.
//!
//! - Allocation-free, panic-free, `N` sections fixed at compile time; transposed direct form II
//!   in f64 per section.
//! - **Output saturation** to `[min, max]`.
//! - **Anti-windup by back-calculation on the last section** ([`AntiWindup::BackCalculation`]):
//!   the recursion of the last section is fed the *saturated* output instead of its
//!   unsaturated value. Designs from [`crate::discretize`] put the integrator (the pole at
//!   z = 1, in a section of its own) last, so this is back-calculation with a tracking gain of
//!   one per sample: each sample the integrator state is set consistent with the output
//!   actually applied, so it cannot wind up while saturated, and the output leaves saturation
//!   as soon as the input (the tracking error) changes sign. The stable upstream sections
//!   cannot wind up.
//! - **Bumpless start** ([`SosFilter::bumpless_start`]) from a given output.
//! - **Non-finite input**: the filter holds its last output, leaves its state untouched, and
//!   counts the event ([`SosFilter::nonfinite_count`]); NaN never enters the state. If the
//!   output itself overflows (an unstable design), the filter restarts bumplessly at its last
//!   output and counts the event too.

use crate::discretize::Section;
use crate::error::{ControlError, Result};

/// How a saturated output acts on the filter state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AntiWindup {
    /// None: the state evolves on the unsaturated output (for comparison; integrators wind up).
    None,
    /// Back-calculation on the last section (see the module documentation).
    BackCalculation,
}

/// A cascade of `N` second-order sections with saturation and anti-windup.
///
/// ```
/// use braver_control::sos::SosFilter;
/// // Accumulator y[k] = y[k-1] + x[k], saturated to ±1.5.
/// let mut f = SosFilter::<1>::new(&[[1.0, 0.0, 0.0, 1.0, -1.0, 0.0]]).unwrap()
///     .with_limits(-1.5, 1.5).unwrap();
/// assert_eq!(f.step(1.0), 1.0);
/// assert_eq!(f.step(1.0), 1.5); // saturated, state held at 1.5
/// assert_eq!(f.step(-1.0), 0.5); // leaves saturation at once
/// assert_eq!(f.step(f64::NAN), 0.5); // held
/// assert_eq!(f.nonfinite_count(), 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SosFilter<const N: usize> {
    sections: [Section; N],
    state: [[f64; 2]; N],
    min: f64,
    max: f64,
    anti_windup: AntiWindup,
    last_output: f64,
    nonfinite: u64,
    saturated: bool,
}

impl<const N: usize> SosFilter<N> {
    /// A filter from exactly `N` sections `[b0, b1, b2, a0, a1, a2]` (normalised so that
    /// `a0 = 1`), unbounded output, back-calculation anti-windup.
    ///
    /// Errors: a different number of sections, non-finite coefficients, `a0 = 0`.
    pub fn new(sections: &[Section]) -> Result<Self> {
        if sections.len() != N {
            return Err(ControlError::SectionCount {
                expected: N,
                got: sections.len(),
            });
        }
        let mut s = [[0.0; 6]; N];
        for (dst, src) in s.iter_mut().zip(sections) {
            if src.iter().any(|v| !v.is_finite()) {
                return Err(ControlError::NonFinite {
                    what: "section coefficients",
                });
            }
            if src[3] == 0.0 {
                return Err(ControlError::OutOfRange {
                    what: "section",
                    why: "a0 must be non-zero".into(),
                });
            }
            for (d, v) in dst.iter_mut().zip(src) {
                *d = v / src[3];
            }
        }
        Ok(Self {
            sections: s,
            state: [[0.0; 2]; N],
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            anti_windup: AntiWindup::BackCalculation,
            last_output: 0.0,
            nonfinite: 0,
            saturated: false,
        })
    }

    /// Saturates the output to `[min, max]` (`min < max`, not NaN; infinities allowed).
    pub fn with_limits(mut self, min: f64, max: f64) -> Result<Self> {
        if min.is_nan() || max.is_nan() || min >= max {
            return Err(ControlError::OutOfRange {
                what: "output limits",
                why: format!("need min < max, got [{min}, {max}]"),
            });
        }
        self.min = min;
        self.max = max;
        Ok(self)
    }

    /// Chooses the anti-windup scheme.
    pub fn with_anti_windup(mut self, anti_windup: AntiWindup) -> Self {
        self.anti_windup = anti_windup;
        self
    }

    /// The normalised sections.
    pub fn sections(&self) -> &[Section; N] {
        &self.sections
    }

    /// One sample: filters `x`, returns the (saturated) output.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        if !x.is_finite() {
            self.nonfinite = self.nonfinite.saturating_add(1);
            return self.last_output;
        }
        let mut u = x;
        let last = N.saturating_sub(1);
        let mut y_out = x;
        for (i, (sec, st)) in self.sections.iter().zip(self.state.iter_mut()).enumerate() {
            let y = sec[0] * u + st[0];
            let y_fb = if i == last {
                let ys = y.clamp(self.min, self.max);
                self.saturated = ys != y;
                y_out = ys;
                if self.anti_windup == AntiWindup::BackCalculation {
                    ys
                } else {
                    y
                }
            } else {
                y
            };
            st[0] = sec[1] * u - sec[4] * y_fb + st[1];
            st[1] = sec[2] * u - sec[5] * y_fb;
            u = y;
        }
        if N == 0 {
            y_out = x.clamp(self.min, self.max);
        }
        if !y_out.is_finite() || self.state.iter().flatten().any(|v| !v.is_finite()) {
            self.nonfinite = self.nonfinite.saturating_add(1);
            let (inp, out) = (0.0, self.last_output);
            self.bumpless_start(inp, out);
            return self.last_output;
        }
        self.last_output = y_out;
        y_out
    }

    /// Zeroes the state (output 0, counters kept).
    pub fn reset(&mut self) {
        self.state = [[0.0; 2]; N];
        self.last_output = 0.0;
        self.saturated = false;
    }

    /// Bumpless start: sets the state as if the filter had long seen the constant `input`
    /// and was producing `output`, so that the next [`step`](Self::step) with `input` returns
    /// `output` (clamped to the limits). Upstream sections are put at their steady state for
    /// `input` (zero output if a section's DC gain is infinite); the last section is set to
    /// produce `output`. With an integrator last and `input = 0` (zero tracking error) this is
    /// an exact equilibrium: the output then stays at `output`.
    pub fn bumpless_start(&mut self, input: f64, output: f64) {
        let input = if input.is_finite() { input } else { 0.0 };
        let output = if output.is_finite() {
            output.clamp(self.min, self.max)
        } else {
            0.0
        };
        let last = N.saturating_sub(1);
        let mut u = input;
        for (i, (sec, st)) in self.sections.iter().zip(self.state.iter_mut()).enumerate() {
            let y = if i == last {
                output
            } else {
                let sa = sec[3] + sec[4] + sec[5];
                let g = (sec[0] + sec[1] + sec[2]) / sa;
                if g.is_finite() { g * u } else { 0.0 }
            };
            st[1] = sec[2] * u - sec[5] * y;
            st[0] = y - sec[0] * u;
            u = y;
        }
        self.last_output = output;
        self.saturated = false;
    }

    /// The last output returned.
    pub fn last_output(&self) -> f64 {
        self.last_output
    }

    /// How many non-finite inputs (or overflowing outputs) were rejected since creation.
    pub fn nonfinite_count(&self) -> u64 {
        self.nonfinite
    }

    /// Whether the last output was clamped.
    pub fn is_saturated(&self) -> bool {
        self.saturated
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::{Method, discretize};

    /// The paper's compensator by Tustin at 100 Hz.
    fn paper_sections_100hz() -> Vec<Section> {
        discretize(&crate::range::paper_compensator(), 100.0, Method::TUSTIN)
            .unwrap()
            .sections()
    }

    #[test]
    fn impulse_response_matches_direct_recursion() {
        // H = (1 + 0.5 z^-1)/(1 - 0.9 z^-1 + 0.2 z^-2) · (0.3)/(1 - 0.5 z^-1)
        let secs = [
            [1.0, 0.5, 0.0, 1.0, -0.9, 0.2],
            [0.3, 0.0, 0.0, 1.0, -0.5, 0.0],
        ];
        let mut f = SosFilter::<2>::new(&secs).unwrap();
        let (b, a) = crate::discretize::sections_to_tf(&secs);
        let mut x_hist = [0.0f64; 64];
        let mut y_hist = [0.0f64; 64];
        x_hist[0] = 1.0;
        for k in 0..64 {
            let mut y = 0.0;
            for (j, bj) in b.iter().enumerate() {
                if k >= j {
                    y += bj * x_hist[k - j];
                }
            }
            for (j, aj) in a.iter().enumerate().skip(1) {
                if k >= j {
                    y -= aj * y_hist[k - j];
                }
            }
            y_hist[k] = y;
            let got = f.step(x_hist[k]);
            assert!((got - y).abs() < 1e-14, "{k}: {got} vs {y}");
        }
    }

    #[test]
    fn wrong_section_count_and_bad_coefficients_are_errors() {
        assert!(matches!(
            SosFilter::<2>::new(&[[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]]),
            Err(ControlError::SectionCount { .. })
        ));
        assert!(SosFilter::<1>::new(&[[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]]).is_err());
        assert!(SosFilter::<1>::new(&[[f64::NAN, 0.0, 0.0, 1.0, 0.0, 0.0]]).is_err());
        let f = SosFilter::<1>::new(&[[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]]).unwrap();
        assert!(f.with_limits(1.0, -1.0).is_err());
        assert!(f.with_limits(f64::NAN, 1.0).is_err());
    }

    #[test]
    fn nonfinite_input_holds_and_counts() {
        let mut f = SosFilter::<1>::new(&[[0.5, 0.5, 0.0, 1.0, -0.5, 0.0]]).unwrap();
        f.step(1.0);
        let y = f.step(1.0);
        let snapshot = f;
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(f.step(bad), y);
        }
        assert_eq!(f.nonfinite_count(), 3);
        // State untouched: the next sample is what it would have been.
        let mut g = snapshot;
        assert_eq!(f.step(0.7), g.step(0.7));
    }

    #[test]
    fn anti_windup_recovers_faster() {
        // A PI-like section (1.2 − z⁻¹)/(1 − z⁻¹), output limited to [−1, 1]: 200 samples of
        // positive error, then a negative one.
        let base = SosFilter::<1>::new(&[[1.2, -1.0, 0.0, 1.0, -1.0, 0.0]])
            .unwrap()
            .with_limits(-1.0, 1.0)
            .unwrap();
        let mut aw = base;
        let mut wound = base.with_anti_windup(AntiWindup::None);
        for _ in 0..200 {
            aw.step(1.0);
            wound.step(1.0);
        }
        assert!(aw.is_saturated() && wound.is_saturated());
        let leave = |f: &mut SosFilter<1>| (0..1000).position(|_| f.step(-1.0) < 1.0);
        let (a, w) = (leave(&mut aw).unwrap(), leave(&mut wound).unwrap());
        // With back-calculation the output leaves the limit at once; without, the integrator
        // must first unwind what it accumulated (0.2 per sample for 200 samples).
        assert_eq!(a, 0);
        assert!(w >= 190, "{w}");
    }

    #[test]
    fn anti_windup_bounds_the_overshoot_of_the_paper_loop() {
        // The paper's compensator at 100 Hz on the exact ZOH double integrator 1/(m s²),
        // m = 0.7 kg, 5 m step, thrust authority ±2 N around trim.
        let secs = paper_sections_100hz();
        let run = |aw: AntiWindup, limit: f64| {
            let mut f = SosFilter::<3>::new(&secs)
                .unwrap()
                .with_limits(-limit, limit)
                .unwrap()
                .with_anti_windup(aw);
            let (m, dt) = (0.7, 0.01);
            let (mut x, mut v, mut peak) = (0.0f64, 0.0f64, 0.0f64);
            for _ in 0..6000 {
                let t = f.step(5.0 - x);
                x += v * dt + 0.5 * t / m * dt * dt;
                v += t / m * dt;
                peak = peak.max(x);
            }
            ((peak - 5.0) / 5.0 * 100.0, (5.0 - x).abs())
        };
        let (os_lin, err_lin) = run(AntiWindup::BackCalculation, f64::INFINITY);
        let (os_aw, err_aw) = run(AntiWindup::BackCalculation, 2.0);
        let (os_none, _) = run(AntiWindup::None, 2.0);
        assert!(err_lin < 1e-6 && err_aw < 1e-6);
        assert!((30.0..50.0).contains(&os_lin), "{os_lin}");
        assert!(os_aw < os_lin, "{os_aw}");
        assert!(os_none > 10.0 * os_lin, "{os_none}");
    }

    #[test]
    fn bumpless_start_holds_the_output() {
        let secs = paper_sections_100hz();
        let mut f = SosFilter::<3>::new(&secs)
            .unwrap()
            .with_limits(0.0, 10.0)
            .unwrap();
        f.bumpless_start(0.0, 2.5);
        for _ in 0..1000 {
            assert!((f.step(0.0) - 2.5).abs() < 1e-12);
        }
        // A stable low-pass started at steady state for a constant input stays there.
        let mut lp = SosFilter::<1>::new(&[[0.1, 0.1, 0.0, 1.0, -0.8, 0.0]]).unwrap();
        lp.bumpless_start(3.0, 3.0);
        for _ in 0..100 {
            assert!((lp.step(3.0) - 3.0).abs() < 1e-12);
        }
        lp.reset();
        assert_eq!(lp.step(0.0), 0.0);
    }
}
