//! Discretisation of a continuous transfer function at a sample rate: Tustin (bilinear, with
//! optional pre-warping), zero-order hold and matched pole-zero; the result in coefficient form
//! and as second-order sections in f64. Used for the range compensator `C(s)` of eq. (18),
//! whose integrator must stay exactly at z = 1 (its own section) at any loop rate.
//!
//! - **Tustin**: `s = c (z − 1)/(z + 1)`, `c = 2/T`, or with pre-warping at ω₀,
//!   `c = ω₀ / tan(ω₀ T / 2)` (the response is then exact at ω₀). Coefficients by exact
//!   polynomial substitution `Σ bₖ cᵏ (z−1)ᵏ (z+1)ⁿ⁻ᵏ`; roots map as `z = (c + p)/(c − p)`,
//!   and each excess pole brings a zero at z = −1.
//! - **Zero-order hold**: `Φ = e^{AT}`, `Γ = ∫₀ᵀ e^{Aτ}dτ B` of the controllable realisation,
//!   then `den = det(zI − Φ)`, `num = det(zI − Φ + ΓC) + (D − 1) den` (the formula of
//!   `scipy.signal.ss2tf`). Poles map exactly, `z = e^{pT}`; the zeros (for the sections) are
//!   found in `u = z − 1` from `Φ − I = A Ψ`, `Ψ = ∫₀ᵀ e^{Aτ}dτ`, so they keep their digits
//!   when everything crowds z = 1 at high rates.
//! - **Matched pole-zero**: poles and zeros map as `z = e^{sT}`, zeros at infinity to z = −1
//!   (so the discrete filter has the same relative degree 0 as MATLAB's `matched`). The gain
//!   matches at DC; with `r` net poles at s = 0 it matches `lim s^r C(s)` with
//!   `lim ((z − 1)/T)^r C_d(z)` (the gain of `s·C` for an integrator), not the infinite DC gain.
//!
//! Coefficient form: `H(z) = (b₀ zⁿ + … + bₙ)/(zⁿ + a₁ zⁿ⁻¹ + … + aₙ)`, the same arrays read in
//! powers of z⁻¹. Sections: `[b0, b1, b2, 1, a1, a2]` rows in z⁻¹ (scipy's `sos` layout).

use crate::error::{ControlError, Result};
use crate::poly::{self, C64};
use crate::tf::TransferFunction;
use crate::timeresp::StateSpace;

/// Most samples of delay [`DiscreteTf::delayed`] adds. Every sample is a pole at `z = 0` that
/// the margin analysis carries into the `w` plane; in f64 the paper's loop at 100 Hz keeps its
/// exact phase loss (1.79° a sample) to 30 samples and loses its crossover at 31, so 24 leaves
/// a margin (0.24 s at 100 Hz, 24 ms at 1 kHz).
pub const MAX_DELAY_SAMPLES: usize = 24;

/// A discretisation method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Bilinear transform, optionally pre-warped at a frequency (rad/s).
    Tustin {
        /// Pre-warping frequency, rad/s (must be below the Nyquist frequency).
        prewarp_radps: Option<f64>,
    },
    /// Zero-order hold on the input (exact for piecewise-constant inputs).
    Zoh,
    /// Matched pole-zero.
    Matched,
}

impl Method {
    /// Plain Tustin without pre-warping.
    pub const TUSTIN: Method = Method::Tustin {
        prewarp_radps: None,
    };
}

/// A second-order section `(b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)`:
/// `[b0, b1, b2, 1, a1, a2]`.
pub type Section = [f64; 6];

/// A discrete-time transfer function and its factorisation.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteTf {
    /// Numerator, descending powers of z, same length as `den`.
    pub num: Vec<f64>,
    /// Denominator, descending powers of z, `den[0] = 1`.
    pub den: Vec<f64>,
    /// Sample time, s.
    pub dt_s: f64,
    /// Finite zeros in z.
    pub zeros: Vec<C64>,
    /// Poles in z.
    pub poles: Vec<C64>,
    /// Gain `k` of `k Π(z − zᵢ)/Π(z − pⱼ)`.
    pub gain: f64,
}

/// Sample time from a rate, with the crate's error for a bad rate.
pub fn sample_time_s(rate_hz: f64) -> Result<f64> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(ControlError::NonPositive {
            what: "sample rate (Hz)",
            value: rate_hz,
        });
    }
    Ok(1.0 / rate_hz)
}

fn is_at_one(p: &C64) -> bool {
    (p - C64::new(1.0, 0.0)).norm() <= 1e-12
}

/// Maps each zero and pole of `cz` by `f`; each zero at infinity (relative degree) becomes a
/// zero at z = −1.
fn map_roots(cz: &crate::tf::Zpk, f: impl Fn(&C64) -> C64) -> (Vec<C64>, Vec<C64>) {
    let excess = cz.poles.len().saturating_sub(cz.zeros.len());
    let zeros = cz
        .zeros
        .iter()
        .map(&f)
        .chain(std::iter::repeat_n(C64::new(-1.0, 0.0), excess))
        .collect();
    (zeros, cz.poles.iter().map(&f).collect())
}

/// Discretises `tf` at `rate_hz` with `method`.
///
/// ```
/// use braver_control::{TransferFunction, discretize::{discretize, Method}};
/// let integrator = TransferFunction::new(&[1.0], &[1.0, 0.0]).unwrap();
/// let d = discretize(&integrator, 100.0, Method::Zoh).unwrap();
/// assert_eq!(d.den, vec![1.0, -1.0]);
/// assert!((d.num[1] - 0.01).abs() < 1e-15);
/// assert!(discretize(&integrator, 0.0, Method::Zoh).is_err());
/// ```
pub fn discretize(tf: &TransferFunction, rate_hz: f64, method: Method) -> Result<DiscreteTf> {
    let dt = sample_time_s(rate_hz)?;
    let n = tf.order();
    let cz = tf.zpk()?;
    match method {
        Method::Tustin { prewarp_radps } => {
            let c = match prewarp_radps {
                None => 2.0 / dt,
                Some(w0) => {
                    if !(w0.is_finite() && w0 > 0.0 && w0 * dt / 2.0 < std::f64::consts::FRAC_PI_2)
                    {
                        return Err(ControlError::OutOfRange {
                            what: "pre-warping frequency",
                            why: format!(
                                "{} rad/s must be positive and below the Nyquist frequency {} rad/s",
                                braver_dynamics::toml_location::show_number(w0),
                                std::f64::consts::PI / dt
                            ),
                        });
                    }
                    w0 / libm::tan(w0 * dt / 2.0)
                }
            };
            let zm1 = [1.0, -1.0];
            let zp1 = [1.0, 1.0];
            let subst = |p: &[f64]| -> Vec<f64> {
                // p given with degree ≤ n; Σ_k p_k c^k (z−1)^k (z+1)^(n−k)
                let mut out = vec![0.0; n + 1];
                let deg = p.len() - 1;
                for (i, &coef) in p.iter().enumerate() {
                    let k = deg - i;
                    let term = poly::scale(
                        &poly::mul(&poly::pow(&zm1, k), &poly::pow(&zp1, n - k)),
                        coef * c.powi(k as i32),
                    );
                    out = poly::add(&out, &term);
                }
                out
            };
            let num = subst(tf.num());
            let den = subst(tf.den());
            let a0 = den[0];
            if a0 == 0.0 || !a0.is_finite() {
                return Err(ControlError::OutOfRange {
                    what: "Tustin",
                    why: "a pole at s = c maps to z = ∞".into(),
                });
            }
            let (zeros, poles) = map_roots(&cz, |r| (c + r) / (c - r));
            let k = cz
                .zeros
                .iter()
                .fold(C64::new(cz.gain, 0.0), |acc, z| acc * (c - z))
                / cz.poles
                    .iter()
                    .fold(C64::new(1.0, 0.0), |acc, p| acc * (c - p));
            Ok(DiscreteTf {
                num: poly::scale(&num, 1.0 / a0),
                den: poly::scale(&den, 1.0 / a0),
                dt_s: dt,
                zeros,
                poles,
                gain: k.re,
            })
        }
        Method::Zoh => {
            let ss = StateSpace::from_tf(tf);
            let (phi, gam) = ss.zoh(dt)?;
            let den = poly::charpoly(&phi)?;
            let closed = &phi - &gam * &ss.c;
            let num = poly::add(&poly::charpoly(&closed)?, &poly::scale(&den, ss.d - 1.0));
            let poles: Vec<C64> = cz.poles.iter().map(|p| (p * dt).exp()).collect();
            // Zeros, accurately even when everything crowds z = 1: in u = z − 1, with
            // Φ − I = A Ψ (Ψ = ∫₀ᵀ e^{Aτ}dτ, no cancellation),
            // num(1 + u) = det(uI − AΨ + ΓC) + (D − 1) det(uI − AΨ).
            let a_psi = &ss.a * ss.exp_integral(dt)?;
            let den_u = poly::charpoly(&a_psi)?;
            let num_u = poly::add(
                &poly::charpoly(&(&a_psi - &gam * &ss.c))?,
                &poly::scale(&den_u, ss.d - 1.0),
            );
            // Ignore round-off-sized leading coefficients (the relative degree).
            let big = num_u.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let first = num_u
                .iter()
                .position(|v| v.abs() > 1e-13 * big)
                .unwrap_or(num_u.len() - 1);
            let core = &num_u[first..];
            let zeros = if big == 0.0 {
                Vec::new()
            } else {
                poly::roots(core)?.into_iter().map(|u| u + 1.0).collect()
            };
            let gain = if big == 0.0 { 0.0 } else { core[0] };
            Ok(DiscreteTf {
                num,
                den,
                dt_s: dt,
                zeros,
                poles,
                gain,
            })
        }
        Method::Matched => {
            let (zeros, poles) = map_roots(&cz, |r| (r * dt).exp());
            let origin = |r: &&C64| r.norm() == 0.0;
            let r = cz.poles.iter().filter(origin).count() as i32
                - cz.zeros.iter().filter(origin).count() as i32;
            // lim s^r C(s) as s → 0 over the non-zero roots.
            let c0 = cz
                .zeros
                .iter()
                .filter(|z| z.norm() != 0.0)
                .fold(C64::new(cz.gain, 0.0), |a, z| a * (-z))
                / cz.poles
                    .iter()
                    .filter(|p| p.norm() != 0.0)
                    .fold(C64::new(1.0, 0.0), |a, p| a * (-p));
            let d0 = zeros
                .iter()
                .filter(|z| !is_at_one(z))
                .fold(C64::new(1.0, 0.0), |a, z| a * (1.0 - z))
                / poles
                    .iter()
                    .filter(|p| !is_at_one(p))
                    .fold(C64::new(1.0, 0.0), |a, p| a * (1.0 - p));
            if d0.norm() == 0.0 || !d0.is_finite() {
                return Err(ControlError::Undefined(
                    "matched pole-zero: the discrete gain at z = 1 vanishes".into(),
                ));
            }
            let gain = (c0 / d0).re * dt.powi(r);
            let num = poly::scale(&poly::from_roots(&zeros), gain);
            let den = poly::from_roots(&poles);
            let mut padded = vec![0.0; den.len() - num.len()];
            padded.extend(num);
            Ok(DiscreteTf {
                num: padded,
                den,
                dt_s: dt,
                zeros,
                poles,
                gain,
            })
        }
    }
}

impl DiscreteTf {
    /// `H(z)` at a complex point.
    pub fn eval(&self, z: C64) -> C64 {
        poly::eval_c(&self.num, z) / poly::eval_c(&self.den, z)
    }

    /// The frequency response `H(e^{jωT})`.
    pub fn freq_response(&self, omega_radps: f64) -> C64 {
        self.eval(C64::from_polar(1.0, omega_radps * self.dt_s))
    }

    /// Second-order sections (see [`to_sections`]).
    pub fn sections(&self) -> Vec<Section> {
        to_sections(&self.zeros, &self.poles, self.gain)
    }

    /// Series connection (same sample time assumed).
    pub fn series(&self, other: &DiscreteTf) -> DiscreteTf {
        let num = poly::mul(&self.num, &other.num);
        let den = poly::mul(&self.den, &other.den);
        let mut zeros = self.zeros.clone();
        zeros.extend_from_slice(&other.zeros);
        let mut poles = self.poles.clone();
        poles.extend_from_slice(&other.poles);
        DiscreteTf {
            num,
            den,
            dt_s: self.dt_s,
            zeros,
            poles,
            gain: self.gain * other.gain,
        }
    }

    /// Multiplies by `z^{-k}` (k samples of pure delay), `k` at most [`MAX_DELAY_SAMPLES`]:
    /// each sample is a pole at `z = 0` that the margin analysis carries.
    pub fn delayed(&self, k: usize) -> Result<DiscreteTf> {
        if k > MAX_DELAY_SAMPLES {
            return Err(ControlError::OutOfRange {
                what: "delay_samples",
                why: format!("at most {MAX_DELAY_SAMPLES}, got {k}"),
            });
        }
        let mut den = self.den.clone();
        den.extend(std::iter::repeat_n(0.0, k));
        let mut num = vec![0.0; k];
        num.extend_from_slice(&self.num);
        let mut poles = self.poles.clone();
        poles.extend(std::iter::repeat_n(C64::new(0.0, 0.0), k));
        Ok(DiscreteTf {
            num,
            den,
            dt_s: self.dt_s,
            zeros: self.zeros.clone(),
            poles,
            gain: self.gain,
        })
    }

    /// The continuous transfer function in the bilinear `w` plane,
    /// `z = (1 + wT/2)/(1 − wT/2)`: the unit circle maps onto the imaginary axis with
    /// `ω_w = (2/T) tan(ωT/2)`, so the continuous margin routines apply unchanged
    /// (see [`discrete_margins`]).
    pub fn to_w_plane(&self) -> Result<TransferFunction> {
        // Factor by factor, from the zero-pole form (the expanded coefficients lose the
        // integrators when poles crowd z = 1): with h = T/2,
        // z − a = ((1 + a) h (w − w_a)) / (1 − w h), w_a = (a − 1)/((1 + a) h), and
        // z + 1 = 2/(1 − w h); so H(w) = k Π f_zᵢ / Π f_pⱼ · (1 − w h)^(n_p − n_z).
        let h = self.dt_s / 2.0;
        let one = C64::new(1.0, 0.0);
        let at_minus_one = |a: &C64| (a + 1.0).norm() <= 1e-8;
        let mut gain = C64::new(self.gain, 0.0);
        let mut zeros = Vec::new();
        let mut poles = Vec::new();
        for a in &self.zeros {
            if at_minus_one(a) {
                gain *= 2.0;
            } else {
                gain *= (one + a) * h;
                zeros.push((a - 1.0) / ((one + a) * h));
            }
        }
        for a in &self.poles {
            if at_minus_one(a) {
                gain /= 2.0;
            } else {
                gain /= (one + a) * h;
                poles.push((a - 1.0) / ((one + a) * h));
            }
        }
        let excess = self.poles.len() as i64 - self.zeros.len() as i64;
        if excess < 0 {
            return Err(ControlError::Improper {
                num: self.zeros.len(),
                den: self.poles.len(),
            });
        }
        for _ in 0..excess {
            gain *= -h;
            zeros.push(C64::new(1.0 / h, 0.0));
        }
        // Integrator poles land at exactly w = 0 only if z = 1 exactly; snap round-off.
        for p in &mut poles {
            if p.norm() < 1e-12 / h {
                *p = C64::new(0.0, 0.0);
            }
        }
        TransferFunction::from_zpk(&zeros, &poles, gain.re)
    }
}

/// Margins of a discrete loop `L(z)`, through the exact bilinear map to the `w` plane;
/// frequencies are converted back to true frequencies `ω = (2/T) atan(ω_w T/2)`, and the delay
/// margins recomputed as `PM/ω` (seconds; a delay of `PM/(ω T)` samples).
pub fn discrete_margins(l: &DiscreteTf) -> Result<crate::margins::Margins> {
    let w = l.to_w_plane()?;
    let mut m = crate::margins::margins(&w)?;
    let t = l.dt_s;
    let back = |ww: f64| {
        if ww.is_finite() {
            2.0 / t * libm::atan(ww * t / 2.0)
        } else {
            std::f64::consts::PI / t
        }
    };
    for g in &mut m.gain_crossovers {
        g.omega_radps = back(g.omega_radps);
        g.delay_margin_s = if g.phase_margin_deg > 0.0 {
            g.phase_margin_deg.to_radians() / g.omega_radps
        } else {
            0.0
        };
    }
    for p in &mut m.phase_crossovers {
        p.omega_radps = back(p.omega_radps);
    }
    m.delay_margin_s = m
        .gain_crossovers
        .iter()
        .map(|g| g.delay_margin_s)
        .fold(f64::INFINITY, f64::min);
    m.peak_sensitivity_omega_radps = back(m.peak_sensitivity_omega_radps);
    m.closed_loop_bandwidth_radps = m.closed_loop_bandwidth_radps.map(back);
    // Closed-loop stability carries over: |z| < 1 ⇔ Re w < 0.
    Ok(m)
}

/// Groups zeros and poles into second-order sections in z⁻¹.
///
/// - every pole at z = 1 gets a section of its own (denominator `1 − z⁻¹`), placed last, so a
///   runtime filter can hold the integrator with anti-windup (see [`crate::sos`]);
/// - complex poles stay in conjugate pairs; real poles are paired by magnitude;
/// - complex zero pairs go to the section whose poles are nearest, then real zeros likewise,
///   at most two zeros a section; a missing zero (relative degree) becomes a `z⁻¹` delay;
/// - the overall gain goes into the first section.
///
/// Sections other than the integrators are ordered with the poles nearest the unit circle
/// last (as `scipy.signal.zpk2sos`).
pub fn to_sections(zeros: &[C64], poles: &[C64], gain: f64) -> Vec<Section> {
    // Pole groups.
    let mut integ = Vec::new();
    let mut cplx = Vec::new();
    let mut real = Vec::new();
    for p in poles {
        if is_at_one(p) {
            integ.push(vec![C64::new(1.0, 0.0)]);
        } else if p.im > 1e-12 * p.norm().max(1.0) {
            cplx.push(vec![*p, p.conj()]);
        } else if p.im.abs() <= 1e-12 * p.norm().max(1.0) {
            real.push(p.re);
        }
    }
    real.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let mut groups: Vec<Vec<C64>> = cplx;
    for pair in real.chunks(2) {
        groups.push(pair.iter().map(|&r| C64::new(r, 0.0)).collect());
    }
    groups.sort_by(|a, b| {
        let da = a
            .iter()
            .map(|p| (1.0 - p.norm()).abs())
            .fold(f64::INFINITY, f64::min);
        let db = b
            .iter()
            .map(|p| (1.0 - p.norm()).abs())
            .fold(f64::INFINITY, f64::min);
        db.total_cmp(&da)
    });
    groups.extend(integ);
    if groups.is_empty() {
        groups.push(Vec::new());
    }
    let mut assigned: Vec<Vec<C64>> = vec![Vec::new(); groups.len()];
    // Complex zero pairs first, then real zeros.
    let mut zc: Vec<C64> = zeros
        .iter()
        .copied()
        .filter(|z| z.im > 1e-12 * z.norm().max(1.0))
        .collect();
    let mut zr: Vec<C64> = zeros
        .iter()
        .copied()
        .filter(|z| z.im.abs() <= 1e-12 * z.norm().max(1.0))
        .map(|z| C64::new(z.re, 0.0))
        .collect();
    zc.sort_by(|a, b| (1.0 - b.norm()).abs().total_cmp(&(1.0 - a.norm()).abs()));
    zr.sort_by(|a, b| (1.0 - b.norm()).abs().total_cmp(&(1.0 - a.norm()).abs()));
    for z in zc {
        if let Some(i) = best_section(&groups, &assigned, &z, 2) {
            assigned[i].push(z);
            assigned[i].push(z.conj());
        } else {
            // No section has room for a pair: add a section with no poles.
            groups.push(Vec::new());
            assigned.push(vec![z, z.conj()]);
        }
    }
    for z in zr {
        if let Some(i) = best_section(&groups, &assigned, &z, 1) {
            assigned[i].push(z);
        } else {
            groups.push(Vec::new());
            assigned.push(vec![z]);
        }
    }
    // Build sections; relative degree becomes delays.
    let mut delays = poles.len().saturating_sub(zeros.len());
    let mut out: Vec<Section> = Vec::with_capacity(groups.len());
    for (g, z) in groups.iter().zip(&assigned) {
        let a = poly::from_roots(g);
        let mut b = poly::from_roots(z);
        while b.len() < 3 && delays > 0 {
            b.insert(0, 0.0);
            delays -= 1;
        }
        let mut sec = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        for (k, v) in b.iter().enumerate().take(3) {
            sec[k] = *v;
        }
        for (k, v) in a.iter().enumerate().skip(1).take(2) {
            sec[3 + k] = *v;
        }
        out.push(sec);
    }
    if let Some(first) = out.first_mut() {
        for v in first.iter_mut().take(3) {
            *v *= gain;
        }
    }
    out
}

/// The section (by pole group) with room for `need` more zeros whose poles are nearest `z`;
/// integrator sections only when nothing else has room.
fn best_section(groups: &[Vec<C64>], assigned: &[Vec<C64>], z: &C64, need: usize) -> Option<usize> {
    let cost = |i: usize| {
        let d = groups[i]
            .iter()
            .map(|p| (p - z).norm())
            .fold(1e200, f64::min);
        let integrator = groups[i].len() == 1 && is_at_one(&groups[i][0]);
        d + if integrator { 1e300 } else { 0.0 }
    };
    (0..groups.len())
        .filter(|&i| assigned[i].len() + need <= 2)
        .min_by(|&i, &j| cost(i).total_cmp(&cost(j)))
}

/// Evaluates a cascade of sections at a complex `z`, section by section (accurate even when
/// the poles crowd z = 1, unlike the expanded coefficient form).
pub fn eval_sections(sections: &[Section], z: C64) -> C64 {
    let zi = z.inv();
    sections.iter().fold(C64::new(1.0, 0.0), |acc, s| {
        acc * (s[0] + zi * (s[1] + zi * s[2])) / (s[3] + zi * (s[4] + zi * s[5]))
    })
}

/// The product of sections as one transfer function in z⁻¹: `(b, a)` of length `2·n + 1`.
pub fn sections_to_tf(sections: &[Section]) -> (Vec<f64>, Vec<f64>) {
    sections.iter().fold((vec![1.0], vec![1.0]), |(b, a), s| {
        (poly::mul(&b, &s[..3]), poly::mul(&a, &s[3..]))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_bounded_and_named() {
        let d = discretize(&compensator(), 100.0, Method::TUSTIN).unwrap();
        for k in [MAX_DELAY_SAMPLES + 1, 1_000_000_000] {
            assert_eq!(
                d.delayed(k).unwrap_err().to_string(),
                format!("delay_samples: at most 24, got {k}")
            );
        }
        let most = d.delayed(MAX_DELAY_SAMPLES).unwrap();
        assert_eq!(most.poles.len(), d.poles.len() + MAX_DELAY_SAMPLES);
        assert_eq!(most.den.len(), d.den.len() + MAX_DELAY_SAMPLES);
    }

    fn compensator() -> TransferFunction {
        let k = 103_510.0;
        TransferFunction::new(
            &[k, k * 1.695, k * 0.7087],
            &[1.0, 120.0, 4496.0, 49920.0, 0.0],
        )
        .unwrap()
    }

    fn check_sections_match(d: &DiscreteTf) {
        for w in [0.3, 1.0, 5.0, 30.0] {
            let z = C64::from_polar(1.0, w * d.dt_s);
            let (x, y) = (eval_sections(&d.sections(), z), d.eval(z));
            assert!(
                (x - y).norm() <= 1e-9 * y.norm(),
                "{w} dt {}: {x} vs {y}",
                d.dt_s
            );
        }
        // The product of the sections is the coefficient form.
        let (b, a) = sections_to_tf(&d.sections());
        let z = C64::from_polar(1.0, 2.0 * d.dt_s);
        let h = poly::eval_c(&b, z) / poly::eval_c(&a, z);
        assert!((h - d.eval(z)).norm() <= 1e-8 * h.norm());
    }

    #[test]
    fn tustin_matches_its_definition() {
        let g = compensator();
        for (method, c) in [
            (Method::TUSTIN, 200.0),
            (
                Method::Tustin {
                    prewarp_radps: Some(20.0),
                },
                20.0 / libm::tan(20.0f64 * 0.005),
            ),
        ] {
            let d = discretize(&g, 100.0, method).unwrap();
            for w in [0.1, 2.0, 40.0] {
                let z = C64::from_polar(1.0, w * 0.01);
                let s = (z - 1.0) / (z + 1.0) * c;
                assert!((d.eval(z) - g.eval(s)).norm() < 1e-9 * g.eval(s).norm());
            }
            check_sections_match(&d);
        }
        // Pre-warped: exact at ω₀.
        let d = discretize(
            &g,
            100.0,
            Method::Tustin {
                prewarp_radps: Some(20.0),
            },
        )
        .unwrap();
        assert!(
            (d.freq_response(20.0) - g.freq_response(20.0)).norm()
                < 1e-9 * g.freq_response(20.0).norm()
        );
    }

    #[test]
    fn integrator_is_exact_and_alone() {
        for method in [Method::TUSTIN, Method::Zoh, Method::Matched] {
            for rate in [100.0, 1000.0, 10_000.0] {
                let d = discretize(&compensator(), rate, method).unwrap();
                let secs = d.sections();
                let last = secs.last().unwrap();
                assert_eq!(
                    (last[3], last[4], last[5]),
                    (1.0, -1.0, 0.0),
                    "{method:?} {rate}"
                );
                assert_eq!(
                    secs.iter().filter(|s| s[4] == -1.0 && s[5] == 0.0).count(),
                    1
                );
                if rate == 100.0 {
                    check_sections_match(&d);
                }
                if method == Method::TUSTIN {
                    // The cascade stays accurate at high rates, where the coefficient form
                    // (poles crowding z = 1) loses digits.
                    for w in [0.3, 5.0] {
                        let z = C64::from_polar(1.0, w / rate);
                        let exact = compensator().eval((z - 1.0) / (z + 1.0) * 2.0 * rate);
                        assert!((eval_sections(&secs, z) - exact).norm() < 1e-7 * exact.norm());
                    }
                }
            }
        }
    }

    #[test]
    fn zoh_sections_stay_accurate_at_high_rates() {
        // Against the exact ZOH response C (zI − Φ)⁻¹ Γ + D by a complex solve.
        let c = compensator();
        let ss = StateSpace::from_tf(&c);
        for rate in [100.0, 1000.0, 10_000.0] {
            let secs = discretize(&c, rate, Method::Zoh).unwrap().sections();
            let (phi, gam) = ss.zoh(1.0 / rate).unwrap();
            let n = ss.order();
            for w in [0.1, 1.0, 10.0, 100.0] {
                let z = C64::from_polar(1.0, w / rate);
                let m =
                    nalgebra::DMatrix::<C64>::identity(n, n) * z - phi.map(|v| C64::new(v, 0.0));
                let x = m.lu().solve(&gam.map(|v| C64::new(v, 0.0))).unwrap();
                let exact = (ss.c.map(|v| C64::new(v, 0.0)) * x)[0] + ss.d;
                let err = ((eval_sections(&secs, z) - exact) / exact).norm();
                assert!(err < 1e-7, "{rate} Hz, {w} rad/s: {err:e}");
            }
        }
    }

    #[test]
    fn zoh_is_exact_for_a_step() {
        // ZOH of 1/(s+a): b = (1 − e^{−aT})/a, pole e^{−aT}.
        let a = 3.0;
        let g = TransferFunction::new(&[1.0], &[1.0, a]).unwrap();
        let d = discretize(&g, 50.0, Method::Zoh).unwrap();
        let e = libm::exp(-a * 0.02f64);
        assert!((d.den[1] + e).abs() < 1e-15);
        assert!((d.num[1] - (1.0 - e) / a).abs() < 1e-15);
        assert!(d.num[0].abs() < 1e-15);
    }

    #[test]
    fn matched_handles_the_integrator_gain() {
        // C(s) = K/(s (s + a)): s·C → K/a at s = 0; discrete ((z−1)/T)·C_d(z) → the same at z = 1.
        let (k, a) = (5.0, 4.0);
        let g = TransferFunction::new(&[k], &[1.0, a, 0.0]).unwrap();
        let d = discretize(&g, 20.0, Method::Matched).unwrap();
        let z = C64::new(1.0 + 1e-7, 0.0);
        let lim = (d.eval(z) * (z - 1.0) / d.dt_s).re;
        assert!((lim - k / a).abs() < 1e-5, "{lim}");
        // No integrator: DC gains equal.
        let g = TransferFunction::new(&[2.0, 6.0], &[1.0, 5.0, 4.0]).unwrap();
        let d = discretize(&g, 20.0, Method::Matched).unwrap();
        assert!((d.eval(C64::new(1.0, 0.0)).re - 1.5).abs() < 1e-12);
    }

    #[test]
    fn bad_rate_is_an_error() {
        let g = compensator();
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                discretize(&g, r, Method::Zoh),
                Err(ControlError::NonPositive { .. })
            ));
        }
        assert!(
            discretize(
                &g,
                100.0,
                Method::Tustin {
                    prewarp_radps: Some(1000.0)
                }
            )
            .is_err()
        );
    }

    #[test]
    fn w_plane_preserves_the_frequency_response() {
        let d = discretize(&compensator(), 100.0, Method::Zoh).unwrap();
        let w = d.to_w_plane().unwrap();
        for om in [0.5, 3.0, 25.0] {
            let ww = 2.0 / d.dt_s * libm::tan(om * d.dt_s / 2.0);
            let (x, y) = (w.freq_response(ww), d.freq_response(om));
            assert!((x - y).norm() < 1e-9 * y.norm());
        }
    }
}
