//! Stability margins of a loop `L(s) = N(s)/D(s)`: every gain crossover and every phase
//! crossover (the paper's range loop of eq. (18) is conditionally stable, with two phase
//! crossovers), the delay margin, the peak sensitivity and the closed-loop bandwidth.
//!
//! Method: exact polynomial conditions on the imaginary axis (the approach of MATLAB's
//! `allmargin` and python-control's `stability_margins`). Write `N(jω) = N_r(ω) + j N_i(ω)`
//! and likewise for `D`; then
//! - gain crossovers: `|N(jω)|² − |D(jω)|² = 0`, a real polynomial in ω (even, i.e. in ω²);
//! - phase crossovers: `Im(N(jω) D̄(jω)) = N_i D_r − N_r D_i = 0` with `Re L(jω) < 0`;
//! - peak sensitivity: the stationary points of `|D|² / |N + D|²` (its derivative's numerator
//!   is a polynomial), together with ω → 0 and ω → ∞;
//! - closed-loop bandwidth: the smallest ω > 0 with `|T(jω)| = 10^(−3/20)·|T(0)|`,
//!   `T = N/(N + D)`, i.e. `|N|² − 10^(−0.3)·|T(0)|²·|N + D|² = 0` (exactly −3 dB, as
//!   python-control's `bandwidth`).
//!
//! Positive real roots come from companion-matrix eigenvalues and are refined by Newton's
//! method (see [`crate::poly`]); no frequency grid is involved, so no crossing can be missed
//! between grid points.

use crate::error::Result;
use crate::poly::{self, C64};
use crate::tf::TransferFunction;

/// A frequency where `|L(jω)| = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainCrossover {
    /// Crossover frequency, rad/s.
    pub omega_radps: f64,
    /// Phase margin `mod(∠L, 360°) − 180°`, in degrees, in [−180, 180).
    pub phase_margin_deg: f64,
    /// Delay that would bring this crossover's phase to −180°: `PM / ω` (s); zero when the
    /// phase margin is not positive.
    pub delay_margin_s: f64,
}

/// A frequency where `L(jω)` crosses the negative real axis (phase −180° modulo 360°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseCrossover {
    /// Crossover frequency, rad/s (zero if `L(0)` is finite and negative).
    pub omega_radps: f64,
    /// Gain margin `1/|L(jω)|` (linear): the factor by which the gain may be multiplied
    /// (above 1) or divided (below 1) before the Nyquist plot passes through −1.
    pub gain_margin: f64,
    /// The same in dB.
    pub gain_margin_db: f64,
}

/// All margins of a loop. See the module documentation for the method.
#[derive(Debug, Clone, PartialEq)]
pub struct Margins {
    /// Every gain crossover, by increasing frequency.
    pub gain_crossovers: Vec<GainCrossover>,
    /// Every phase crossover, by increasing frequency.
    pub phase_crossovers: Vec<PhaseCrossover>,
    /// The smallest delay margin over the gain crossovers, s (∞ without a crossover).
    pub delay_margin_s: f64,
    /// Peak sensitivity `M_s = max_ω |1/(1 + L(jω))|`.
    pub peak_sensitivity: f64,
    /// Where the peak sensitivity occurs, rad/s (∞ if approached only as ω → ∞).
    pub peak_sensitivity_omega_radps: f64,
    /// The closed-loop (`L/(1+L)`) −3 dB bandwidth, rad/s; `None` if the gain never drops
    /// 3 dB below its DC value, or the closed loop's DC gain is not finite.
    pub closed_loop_bandwidth_radps: Option<f64>,
    /// Whether every closed-loop pole (root of `N + D`) has a negative real part.
    pub closed_loop_stable: bool,
}

impl Margins {
    /// The gain crossover with the smallest |phase margin| (MATLAB's `margin` choice).
    pub fn min_phase_margin(&self) -> Option<GainCrossover> {
        self.gain_crossovers.iter().copied().min_by(|a, b| {
            a.phase_margin_deg
                .abs()
                .total_cmp(&b.phase_margin_deg.abs())
        })
    }

    /// The phase crossover with the gain margin closest to 0 dB.
    pub fn min_gain_margin(&self) -> Option<PhaseCrossover> {
        self.phase_crossovers
            .iter()
            .copied()
            .min_by(|a, b| a.gain_margin_db.abs().total_cmp(&b.gain_margin_db.abs()))
    }
}

/// `P(jω)` split as real polynomials in ω: `(P_r, P_i)`, highest power first.
pub(crate) fn split_iw(p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = p.len();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    for (i, &c) in p.iter().enumerate() {
        let k = n - 1 - i; // power of s
        match k % 4 {
            0 => re[i] = c,
            1 => im[i] = c,
            2 => re[i] = -c,
            _ => im[i] = -c,
        }
    }
    (re, im)
}

/// `|P(jω)|²` as a real polynomial in ω.
pub(crate) fn abs2_iw(p: &[f64]) -> Vec<f64> {
    let (r, i) = split_iw(p);
    poly::add(&poly::mul(&r, &r), &poly::mul(&i, &i))
}

/// Computes every margin of the loop `L`.
///
/// ```
/// use braver_control::{margins, TransferFunction};
/// // L = 1 / (s (s+1) (s+2)) (2 + eps gain): phase crossover at √2 rad/s, GM = 6.
/// let l = TransferFunction::new(&[1.0], &[1.0, 3.0, 2.0, 0.0]).unwrap();
/// let m = margins(&l).unwrap();
/// assert!((m.phase_crossovers[0].omega_radps - 2f64.sqrt()).abs() < 1e-12);
/// assert!((m.phase_crossovers[0].gain_margin - 6.0).abs() < 1e-10);
/// ```
pub fn margins(l: &TransferFunction) -> Result<Margins> {
    let (num, den) = (l.num(), l.den());
    // Gain crossovers.
    let g = poly::sub(&abs2_iw(num), &abs2_iw(den));
    let mut gain_crossovers = Vec::new();
    for w in poly::positive_real_roots(&g)? {
        let phase = l.phase_deg(w)?;
        let pm = phase.rem_euclid(360.0) - 180.0;
        let delay = if pm > 0.0 { pm.to_radians() / w } else { 0.0 };
        gain_crossovers.push(GainCrossover {
            omega_radps: w,
            phase_margin_deg: pm,
            delay_margin_s: delay,
        });
    }
    // Phase crossovers.
    let (nr, ni) = split_iw(num);
    let (dr, di) = split_iw(den);
    let p = poly::sub(&poly::mul(&ni, &dr), &poly::mul(&nr, &di));
    let mut phase_crossovers = Vec::new();
    let l0 = l.dc_gain();
    if l0.is_finite() && l0 < 0.0 {
        phase_crossovers.push(PhaseCrossover {
            omega_radps: 0.0,
            gain_margin: 1.0 / l0.abs(),
            gain_margin_db: -20.0 * libm::log10(l0.abs()),
        });
    }
    for w in poly::positive_real_roots(&p)? {
        let lw = l.freq_response(w);
        if lw.re < 0.0 {
            let gm = 1.0 / lw.norm();
            phase_crossovers.push(PhaseCrossover {
                omega_radps: w,
                gain_margin: gm,
                gain_margin_db: 20.0 * libm::log10(gm),
            });
        }
    }
    let delay_margin_s = gain_crossovers
        .iter()
        .map(|c| c.delay_margin_s)
        .fold(f64::INFINITY, f64::min);

    // Peak sensitivity: stationary points of |D|²/|N+D|².
    let nd = poly::add(num, den);
    let sn = abs2_iw(den);
    let sd = abs2_iw(&nd);
    let stat = poly::sub(
        &poly::mul(&poly::deriv(&sn), &sd),
        &poly::mul(&poly::deriv(&sd), &sn),
    );
    let sens = |w: f64| {
        let s = C64::new(0.0, w);
        (poly::eval_c(den, s) / poly::eval_c(&nd, s)).norm()
    };
    // ω → ∞: |S| → |d0/(n0 + d0)| on the leading coefficients of equal degree.
    let s_inf = if num.len() == den.len() {
        (den[0] / (den[0] + num[0])).abs()
    } else {
        1.0
    };
    let (mut ms, mut ms_w) = (s_inf, f64::INFINITY);
    let s0 = sens(0.0);
    if s0.is_finite() && s0 > ms {
        (ms, ms_w) = (s0, 0.0);
    }
    for w in poly::positive_real_roots(&stat)? {
        let s = sens(w);
        if s.is_finite() && s > ms {
            (ms, ms_w) = (s, w);
        }
    }

    // Closed-loop bandwidth.
    let t0 = (poly::eval(num, 0.0) / poly::eval(&nd, 0.0)).abs();
    let closed_loop_bandwidth_radps = if t0.is_finite() && t0 > 0.0 {
        let level = libm::pow(10f64, -3.0 / 10.0) * t0 * t0;
        let b = poly::sub(&abs2_iw(num), &poly::scale(&sd, level));
        poly::positive_real_roots(&b)?.first().copied()
    } else {
        None
    };
    let closed_loop_stable = poly::roots(&poly::trim_leading(&nd))?
        .iter()
        .all(|z| z.re < 0.0);
    Ok(Margins {
        gain_crossovers,
        phase_crossovers,
        delay_margin_s,
        peak_sensitivity: ms,
        peak_sensitivity_omega_radps: ms_w,
        closed_loop_bandwidth_radps,
        closed_loop_stable,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_matches_direct_evaluation() {
        let p = [3.0, -1.0, 2.0, 5.0, 7.0];
        let (r, i) = split_iw(&p);
        let w = 1.37;
        let direct = poly::eval_c(&p, C64::new(0.0, w));
        assert!((poly::eval(&r, w) - direct.re).abs() < 1e-12);
        assert!((poly::eval(&i, w) - direct.im).abs() < 1e-12);
        assert!((poly::eval(&abs2_iw(&p), w) - direct.norm_sqr()).abs() < 1e-9);
    }

    #[test]
    fn first_order_loop_has_no_phase_crossover() {
        // L = 2/(s+1): |L| = 1 at ω = √3, phase −60°, PM = 120°.
        let l = TransferFunction::new(&[2.0], &[1.0, 1.0]).unwrap();
        let m = margins(&l).unwrap();
        assert!(m.phase_crossovers.is_empty());
        assert_eq!(m.gain_crossovers.len(), 1);
        let c = m.gain_crossovers[0];
        assert!((c.omega_radps - 3f64.sqrt()).abs() < 1e-12);
        assert!((c.phase_margin_deg - 120.0).abs() < 1e-9);
        assert!((c.delay_margin_s - 120f64.to_radians() / 3f64.sqrt()).abs() < 1e-12);
        assert!(m.closed_loop_stable);
        // T = 2/(s+3): |T|/T(0) = 10^(-3/20) at ω = 3 sqrt(10^0.3 − 1).
        let bw = m.closed_loop_bandwidth_radps.unwrap();
        assert!((bw - 3.0 * (libm::pow(10f64, 0.3) - 1.0).sqrt()).abs() < 1e-10);
        // S = (s+1)/(s+3): max |S| = 1 as ω → ∞.
        assert!((m.peak_sensitivity - 1.0).abs() < 1e-12);
    }

    #[test]
    fn exact_crossings_agree_with_a_dense_grid_on_random_loops() {
        // Random loops k (s − z₁)(s − z₂) / (s^i (s − p₁)(s − p₂)(s − p₃)), i ∈ {0, 1, 2}:
        // every sign change of |L| − 1 and of Im L (with Re L < 0) on a dense log grid
        // must be one of the exact crossings, and every exact crossing a sign change.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let grid = TransferFunction::logspace(1e-3, 1e3, 200_001);
        for case in 0..30 {
            let mut r = |lo: f64, hi: f64| lo * libm::pow(hi / lo, rnd());
            let zeros = [C64::new(-r(0.05, 20.0), 0.0), C64::new(-r(0.05, 20.0), 0.0)];
            let (pr, pi) = (-r(0.1, 30.0), r(0.1, 30.0));
            let poles_c = [
                C64::new(pr, pi),
                C64::new(pr, -pi),
                C64::new(-r(0.1, 50.0), 0.0),
            ];
            let integrators = case % 3;
            let mut poles = poles_c.to_vec();
            poles.extend(std::iter::repeat_n(C64::new(0.0, 0.0), integrators));
            let k = r(0.1, 1e4) * if case % 7 == 3 { -1.0 } else { 1.0 };
            let l = TransferFunction::from_zpk(&zeros, &poles, k).unwrap();
            let m = margins(&l).unwrap();
            let (mut gains, mut phases) = (Vec::new(), Vec::new());
            let mut prev: Option<(f64, C64)> = None;
            for &w in &grid {
                let v = l.freq_response(w);
                if let Some((w0, v0)) = prev {
                    if (v0.norm() - 1.0).signum() != (v.norm() - 1.0).signum() {
                        gains.push((w0, w));
                    }
                    if v0.im.signum() != v.im.signum() && (v0.re < 0.0 || v.re < 0.0) {
                        phases.push((w0, w));
                    }
                }
                prev = Some((w, v));
            }
            let found = |list: &[(f64, f64)], w: f64| {
                list.iter()
                    .any(|&(a, b)| a * (1.0 - 1e-9) <= w && w <= b * (1.0 + 1e-9))
            };
            let exact_g: Vec<f64> = m
                .gain_crossovers
                .iter()
                .map(|g| g.omega_radps)
                .filter(|w| (1e-3..1e3).contains(w))
                .collect();
            let exact_p: Vec<f64> = m
                .phase_crossovers
                .iter()
                .map(|p| p.omega_radps)
                .filter(|w| (1e-3..1e3).contains(w))
                .collect();
            assert_eq!(
                exact_g.len(),
                gains.len(),
                "case {case}: {exact_g:?} vs {gains:?}"
            );
            assert_eq!(
                exact_p.len(),
                phases.len(),
                "case {case}: {exact_p:?} vs {phases:?}"
            );
            for w in exact_g {
                assert!(found(&gains, w), "case {case}: gain crossover {w}");
                assert!((l.freq_response(w).norm() - 1.0).abs() < 1e-9);
            }
            for w in exact_p {
                assert!(found(&phases, w), "case {case}: phase crossover {w}");
                let v = l.freq_response(w);
                assert!(v.im.abs() < 1e-9 * v.norm() && v.re < 0.0);
            }
        }
    }

    #[test]
    fn delay_margin_really_destabilises() {
        // With e^{-sτ}, τ = the delay margin, L(jω_c) e^{-jω_c τ} = −1.
        let l = TransferFunction::new(&[4.0, 2.0], &[1.0, 2.0, 0.0]).unwrap();
        let m = margins(&l).unwrap();
        let c = m.gain_crossovers[0];
        let rot = C64::from_polar(1.0, -c.omega_radps * c.delay_margin_s);
        assert!((l.freq_response(c.omega_radps) * rot + 1.0).norm() < 1e-9);
    }
}
