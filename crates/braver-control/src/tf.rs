//! Continuous-time SISO transfer functions `N(s)/D(s)` (polynomial and zero-pole-gain forms),
//! their connections and frequency response. The paper's plant `G(s) = 1/(m s²)` and
//! compensator `C(s)` of eqs. (17)–(18) are built with these.

use crate::error::{ControlError, Result};
use crate::poly::{self, C64};

/// A continuous-time transfer function `N(s)/D(s)`, coefficients highest power first.
///
/// Invariants (checked by [`TransferFunction::new`]): coefficients finite, the denominator's
/// leading coefficient non-zero, `deg N ≤ deg D` (proper). Leading zeros of the numerator are
/// dropped.
///
/// ```
/// use braver_control::TransferFunction;
/// let g = TransferFunction::new(&[1.0, 2.0], &[1.0, 3.0, 2.0, 0.0]).unwrap();
/// assert_eq!(g.den(), &[1.0, 3.0, 2.0, 0.0]);
/// assert!(TransferFunction::new(&[1.0], &[0.0, 1.0]).is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    num: Vec<f64>,
    den: Vec<f64>,
}

/// Zero-pole-gain form `k Π(s − zᵢ) / Π(s − pⱼ)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Zpk {
    /// Zeros (complex ones in conjugate pairs).
    pub zeros: Vec<C64>,
    /// Poles (complex ones in conjugate pairs).
    pub poles: Vec<C64>,
    /// Gain `k` (the ratio of the leading coefficients).
    pub gain: f64,
}

/// One point of a Bode plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodePoint {
    /// Angular frequency, rad/s.
    pub omega_radps: f64,
    /// Magnitude |L(jω)| (linear).
    pub magnitude: f64,
    /// Magnitude in dB, `20 log10 |L|`.
    pub magnitude_db: f64,
    /// Phase in degrees, unwrapped along the sweep (continuous from the low-frequency end).
    pub phase_deg: f64,
}

/// The highest polynomial degree a transfer function given to [`TransferFunction::new`] may
/// have. The roots come from a companion matrix of that size (O(n³) work and O(n²) memory): 64
/// is far above any loop of a small airplane (the paper's range loop has degree 6) and keeps
/// every analysis to milliseconds, where degree 1000 took a minute and 20 000 ran out of memory.
pub const MAX_DEGREE: usize = 64;

pub(crate) fn check_finite(p: &[f64], what: &'static str) -> Result<()> {
    if p.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::NonFinite { what })
    }
}

impl TransferFunction {
    /// Builds `num(s)/den(s)` from coefficients, highest power first.
    ///
    /// Errors: empty or non-finite coefficients, a zero leading denominator coefficient, an
    /// all-zero denominator, or an improper ratio.
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self> {
        for (what, p) in [("numerator (num)", num), ("denominator (den)", den)] {
            if p.len() > MAX_DEGREE + 1 {
                return Err(ControlError::OutOfRange {
                    what,
                    why: format!(
                        "{} coefficients (degree {}) are more than the degree {MAX_DEGREE} this crate analyses",
                        p.len(),
                        p.len() - 1
                    ),
                });
            }
        }
        Self::unbounded(num, den)
    }

    /// [`TransferFunction::new`] without the degree bound, for the products of loops this
    /// crate forms itself (a loop and its feedback path, each within the bound).
    fn unbounded(num: &[f64], den: &[f64]) -> Result<Self> {
        if num.is_empty() {
            return Err(ControlError::EmptyPolynomial { which: "numerator" });
        }
        if den.is_empty() {
            return Err(ControlError::EmptyPolynomial {
                which: "denominator",
            });
        }
        check_finite(num, "numerator coefficients")?;
        check_finite(den, "denominator coefficients")?;
        if den.iter().all(|&c| c == 0.0) {
            return Err(ControlError::ZeroDenominator);
        }
        if den[0] == 0.0 {
            return Err(ControlError::ZeroLeadingDenominator);
        }
        let num = poly::trim_leading(num);
        let (dn, dd) = (poly::degree(&num), poly::degree(den));
        if dn > dd && num.iter().any(|&c| c != 0.0) {
            return Err(ControlError::Improper { num: dn, den: dd });
        }
        Ok(Self {
            num,
            den: den.to_vec(),
        })
    }

    /// For coefficients known valid at compile time (finite, `den[0] ≠ 0`, proper, no leading
    /// numerator zeros); checked in debug builds.
    pub(crate) fn from_valid_parts(num: Vec<f64>, den: Vec<f64>) -> Self {
        debug_assert!(Self::new(&num, &den).is_ok());
        Self { num, den }
    }

    /// Builds `k Π(s − zᵢ) / Π(s − pⱼ)`. Complex zeros and poles must come in conjugate pairs.
    pub fn from_zpk(zeros: &[C64], poles: &[C64], gain: f64) -> Result<Self> {
        if !gain.is_finite() || zeros.iter().chain(poles).any(|z| !z.is_finite()) {
            return Err(ControlError::NonFinite {
                what: "zeros, poles or gain",
            });
        }
        let num = poly::scale(&poly::from_roots(zeros), gain);
        Self::new(&num, &poly::from_roots(poles))
    }

    /// The static gain `k`.
    pub fn gain(k: f64) -> Result<Self> {
        Self::new(&[k], &[1.0])
    }

    /// Numerator coefficients, highest power first.
    pub fn num(&self) -> &[f64] {
        &self.num
    }

    /// Denominator coefficients, highest power first.
    pub fn den(&self) -> &[f64] {
        &self.den
    }

    /// Order (denominator degree).
    pub fn order(&self) -> usize {
        poly::degree(&self.den)
    }

    /// Zeros, poles and gain.
    pub fn zpk(&self) -> Result<Zpk> {
        let zeros = if self.num.iter().all(|&c| c == 0.0) {
            Vec::new()
        } else {
            poly::roots(&self.num)?
        };
        Ok(Zpk {
            zeros,
            poles: poly::roots(&self.den)?,
            gain: self.num[0] / self.den[0],
        })
    }

    /// Poles (roots of the denominator).
    pub fn poles(&self) -> Result<Vec<C64>> {
        poly::roots(&self.den)
    }

    /// `L(s)` at a complex point (may be infinite at a pole).
    pub fn eval(&self, s: C64) -> C64 {
        poly::eval_c(&self.num, s) / poly::eval_c(&self.den, s)
    }

    /// The frequency response `L(jω)`.
    pub fn freq_response(&self, omega_radps: f64) -> C64 {
        self.eval(C64::new(0.0, omega_radps))
    }

    /// Series connection `self · other`.
    pub fn series(&self, other: &Self) -> Self {
        Self {
            num: poly::mul(&self.num, &other.num),
            den: poly::mul(&self.den, &other.den),
        }
    }

    /// Parallel connection `self + other`.
    pub fn parallel(&self, other: &Self) -> Self {
        Self {
            num: poly::trim_leading(&poly::add(
                &poly::mul(&self.num, &other.den),
                &poly::mul(&other.num, &self.den),
            )),
            den: poly::mul(&self.den, &other.den),
        }
    }

    /// Negative feedback `self / (1 + self · other)` (`other` in the feedback path).
    pub fn feedback(&self, other: &Self) -> Result<Self> {
        let num = poly::mul(&self.num, &other.den);
        let den = poly::add(
            &poly::mul(&self.den, &other.den),
            &poly::mul(&self.num, &other.num),
        );
        let den = poly::trim_leading(&den);
        Self::unbounded(&num, &den)
    }

    /// Unity negative feedback `L / (1 + L)` (the complementary sensitivity).
    pub fn unity_feedback(&self) -> Result<Self> {
        let den = poly::trim_leading(&poly::add(&self.den, &self.num));
        Self::unbounded(&self.num, &den)
    }

    /// The sensitivity `1 / (1 + L)`.
    pub fn sensitivity(&self) -> Result<Self> {
        let den = poly::trim_leading(&poly::add(&self.den, &self.num));
        Self::unbounded(&self.den, &den)
    }

    /// Number of poles at exactly `s = 0` (trailing zero denominator coefficients).
    pub fn integrators(&self) -> usize {
        self.den.iter().rev().take_while(|&&c| c == 0.0).count()
    }

    /// The DC gain `L(0)`; infinite (signed) with a pole at zero, NaN for 0/0.
    pub fn dc_gain(&self) -> f64 {
        let n = *self.num.last().unwrap_or(&0.0);
        let d = *self.den.last().unwrap_or(&0.0);
        n / d
    }

    /// Bode data on the given frequencies, phase unwrapped along the sweep.
    ///
    /// ```
    /// use braver_control::TransferFunction;
    /// let g = TransferFunction::new(&[1.0], &[1.0, 1.0]).unwrap();
    /// let b = g.bode(&[1.0]);
    /// assert!((b[0].magnitude_db + 3.0103).abs() < 1e-4);
    /// assert!((b[0].phase_deg + 45.0).abs() < 1e-9);
    /// ```
    pub fn bode(&self, omegas_radps: &[f64]) -> Vec<BodePoint> {
        let mut out = Vec::with_capacity(omegas_radps.len());
        self.bode_into(omegas_radps, &mut out);
        out
    }

    /// Like [`bode`](Self::bode) into a caller's buffer (cleared first), without allocating
    /// when its capacity suffices.
    pub fn bode_into(&self, omegas_radps: &[f64], out: &mut Vec<BodePoint>) {
        out.clear();
        let mut prev: Option<f64> = None;
        for &w in omegas_radps {
            let l = self.freq_response(w);
            let raw = libm::atan2(l.im, l.re).to_degrees();
            let phase = match prev {
                None => raw,
                Some(p) => raw + 360.0 * ((p - raw) / 360.0).round(),
            };
            prev = Some(phase);
            let mag = l.norm();
            out.push(BodePoint {
                omega_radps: w,
                magnitude: mag,
                magnitude_db: 20.0 * libm::log10(mag),
                phase_deg: phase,
            });
        }
    }

    /// The phase of `L(jω)` in degrees, continuous in ω from ω → 0⁺, computed exactly from the
    /// angles of the zeros and poles (no unwrapping ambiguity): `arg k + Σ arg(jω − zᵢ) − Σ arg(jω − pⱼ)`,
    /// with the low-frequency angle of a root at the origin taken as +90°.
    pub fn phase_deg(&self, omega_radps: f64) -> Result<f64> {
        let z = self.zpk()?;
        let jw = C64::new(0.0, omega_radps);
        let ang = |r: &C64| {
            let d = jw - r;
            libm::atan2(d.im, d.re)
        };
        let mut ph = if z.gain < 0.0 {
            -std::f64::consts::PI
        } else {
            0.0
        };
        ph += z.zeros.iter().map(ang).sum::<f64>();
        ph -= z.poles.iter().map(ang).sum::<f64>();
        Ok(ph.to_degrees())
    }

    /// Logarithmically spaced frequencies from `lo` to `hi` rad/s (`n ≥ 2`).
    pub fn logspace(lo_radps: f64, hi_radps: f64, n: usize) -> Vec<f64> {
        let n = n.max(2);
        let (a, b) = (libm::log10(lo_radps), libm::log10(hi_radps));
        (0..n)
            .map(|i| libm::pow(10f64, a + (b - a) * i as f64 / (n - 1) as f64))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_is_an_error() {
        assert_eq!(
            TransferFunction::new(&[1.0], &[0.0, 1.0]),
            Err(ControlError::ZeroLeadingDenominator)
        );
        assert_eq!(
            TransferFunction::new(&[1.0], &[0.0]),
            Err(ControlError::ZeroDenominator)
        );
        assert!(matches!(
            TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0]),
            Err(ControlError::Improper { .. })
        ));
        assert!(matches!(
            TransferFunction::new(&[f64::NAN], &[1.0]),
            Err(ControlError::NonFinite { .. })
        ));
        assert!(matches!(
            TransferFunction::new(&[], &[1.0]),
            Err(ControlError::EmptyPolynomial { .. })
        ));
    }

    #[test]
    fn the_degree_is_bounded_and_the_argument_named() {
        let ones = |n: usize| vec![1.0; n];
        assert!(TransferFunction::new(&[1.0], &ones(MAX_DEGREE + 1)).is_ok());
        for (num, den, which) in [
            (ones(1), ones(MAX_DEGREE + 2), "denominator (den)"),
            (ones(1), ones(20_000), "denominator (den)"),
            (ones(MAX_DEGREE + 2), ones(3), "numerator (num)"),
        ] {
            match TransferFunction::new(&num, &den) {
                Err(ControlError::OutOfRange { what, why }) => {
                    assert_eq!(what, which);
                    assert!(why.contains("more than the degree 64"), "{why}");
                }
                other => panic!("{which}: {other:?}"),
            }
        }
        // The loops this crate forms from bounded ones may go past it (a loop of degree 64
        // closed over a path of degree 64).
        let l = TransferFunction::new(&[1.0], &ones(MAX_DEGREE + 1)).unwrap();
        assert_eq!(l.feedback(&l).unwrap().order(), 2 * MAX_DEGREE);
    }

    #[test]
    fn connections() {
        let a = TransferFunction::new(&[1.0], &[1.0, 1.0]).unwrap();
        let b = TransferFunction::new(&[2.0], &[1.0, 3.0]).unwrap();
        let s = C64::new(0.3, 1.7);
        assert!((a.series(&b).eval(s) - a.eval(s) * b.eval(s)).norm() < 1e-14);
        assert!((a.parallel(&b).eval(s) - (a.eval(s) + b.eval(s))).norm() < 1e-14);
        let fb = a.feedback(&b).unwrap().eval(s);
        assert!((fb - a.eval(s) / (1.0 + a.eval(s) * b.eval(s))).norm() < 1e-14);
        let t = a.unity_feedback().unwrap().eval(s);
        let sens = a.sensitivity().unwrap().eval(s);
        assert!((t + sens - 1.0).norm() < 1e-14);
    }

    #[test]
    fn zpk_round_trip() {
        let g = TransferFunction::from_zpk(
            &[C64::new(-2.0, 0.0)],
            &[
                C64::new(0.0, 0.0),
                C64::new(-1.0, 1.0),
                C64::new(-1.0, -1.0),
            ],
            3.0,
        )
        .unwrap();
        assert_eq!(g.integrators(), 1);
        let z = g.zpk().unwrap();
        assert!((z.gain - 3.0).abs() < 1e-15);
        assert!((z.zeros[0] + 2.0).norm() < 1e-12);
        assert_eq!(z.poles.len(), 3);
    }

    #[test]
    fn exact_phase_agrees_with_unwrapped_bode() {
        let g = TransferFunction::new(&[1.0, 2.0], &[1.0, 3.0, 2.0, 0.0, 0.0]).unwrap();
        let w = TransferFunction::logspace(1e-2, 1e2, 200);
        let b = g.bode(&w);
        let offset = b[0].phase_deg - g.phase_deg(w[0]).unwrap();
        assert!((offset / 360.0 - (offset / 360.0).round()).abs() < 1e-12);
        for p in &b {
            let exact = g.phase_deg(p.omega_radps).unwrap();
            assert!((p.phase_deg - offset - exact).abs() < 1e-9);
        }
    }
}
