//! Butterworth low-pass pre-filters designed from a cut-off and the sample rate, for the
//! paper's 10 Hz Pitot bandwidth (Section IV-B: reject sensor noise above 10 Hz).
//!
//! Design: the analog prototype's poles `ω_a e^{jπ(2k + n − 1)/(2n)}`, k = 1…n, with the
//! cut-off pre-warped `ω_a = 2 f_s tan(π f_c / f_s)` so the digital filter is exactly −3.01 dB
//! at `f_c`; the bilinear map `z = (2f_s + p)/(2f_s − p)`, n zeros at z = −1, unit DC gain
//! (the design of `scipy.signal.butter(n, f_c, fs=f_s, output="sos")`).

use crate::discretize::{Section, to_sections};
use crate::error::{ControlError, Result};
use crate::poly::C64;

/// Highest sample rate a design accepts, Hz (a gigahertz: far past any control loop).
pub const MAX_RATE_HZ: f64 = 1e9;

/// Second-order sections of an order-`order` digital Butterworth low-pass.
///
/// ```
/// use braver_control::butterworth::lowpass;
/// use braver_control::sos::SosFilter;
/// let secs = lowpass(2, 10.0, 100.0).unwrap();
/// let mut f = SosFilter::<1>::new(&secs).unwrap();
/// let mut y = 0.0;
/// for _ in 0..200 { y = f.step(1.0); }
/// assert!((y - 1.0).abs() < 1e-12); // unit DC gain
/// assert!(lowpass(2, 60.0, 100.0).is_err()); // above Nyquist
/// ```
pub fn lowpass(order: usize, cutoff_hz: f64, rate_hz: f64) -> Result<Vec<Section>> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(ControlError::NonPositive {
            what: "rate_hz (sample rate, Hz)",
            value: rate_hz,
        });
    }
    // The pre-warp computes 2·rate_hz: past this the design overflows into NaN coefficients.
    if rate_hz > MAX_RATE_HZ {
        return Err(ControlError::OutOfRange {
            what: "rate_hz (sample rate, Hz)",
            why: format!("{rate_hz:e} Hz is above {MAX_RATE_HZ:e} Hz"),
        });
    }
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(ControlError::NonPositive {
            what: "cutoff_hz (cut-off frequency, Hz)",
            value: cutoff_hz,
        });
    }
    if cutoff_hz >= rate_hz / 2.0 {
        return Err(ControlError::OutOfRange {
            what: "cutoff_hz (cut-off frequency, Hz)",
            why: format!(
                "{cutoff_hz} Hz is not below the Nyquist frequency {} Hz",
                rate_hz / 2.0
            ),
        });
    }
    if order == 0 || order > 16 {
        return Err(ControlError::OutOfRange {
            what: "order (filter order)",
            why: format!("{order} is not in 1..=16"),
        });
    }
    let c = 2.0 * rate_hz;
    let wa = c * libm::tan(std::f64::consts::PI * cutoff_hz / rate_hz);
    let n = order as f64;
    let poles: Vec<C64> = (1..=order)
        .map(|k| {
            let th = std::f64::consts::PI * (2.0 * k as f64 + n - 1.0) / (2.0 * n);
            let p = C64::from_polar(wa, th);
            // Snap the real pole of odd orders exactly onto the real axis.
            let p = if p.im.abs() < 1e-9 * wa {
                C64::new(p.re, 0.0)
            } else {
                p
            };
            (c + p) / (c - p)
        })
        .collect();
    let zeros = vec![C64::new(-1.0, 0.0); order];
    // Unit gain at z = 1.
    let num1 = zeros.iter().fold(C64::new(1.0, 0.0), |a, z| a * (1.0 - z));
    let den1 = poles.iter().fold(C64::new(1.0, 0.0), |a, p| a * (1.0 - p));
    let gain = (den1 / num1).re;
    Ok(to_sections(&zeros, &poles, gain))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::discretize::eval_sections;

    #[test]
    fn magnitude_at_dc_cutoff_and_nyquist() {
        for order in 1..=6 {
            let secs = lowpass(order, 10.0, 100.0).unwrap();
            assert_eq!(secs.len(), order.div_ceil(2));
            let h = |f: f64| {
                eval_sections(
                    &secs,
                    C64::from_polar(1.0, 2.0 * std::f64::consts::PI * f / 100.0),
                )
                .norm()
            };
            assert!((h(0.0) - 1.0).abs() < 1e-12);
            assert!(
                (h(10.0) - 0.5f64.sqrt()).abs() < 1e-12,
                "{order}: {}",
                h(10.0)
            );
            assert!(h(49.999) < 1e-3);
            // Monotone decreasing magnitude (maximally flat, no ripple).
            let mut prev = 1.0 + 1e-12;
            for i in 0..500 {
                let v = h(i as f64 * 0.1);
                assert!(v <= prev + 1e-12);
                prev = v;
            }
        }
    }

    #[test]
    fn second_order_matches_the_closed_form() {
        // Bilinear of ω²/(s² + √2 ω s + ω²) with K = tan(π fc/fs):
        // b = K²/(1 + √2K + K²)·[1, 2, 1], a = [1, 2(K²−1)/(…), (1 − √2K + K²)/(…)].
        let k = libm::tan(std::f64::consts::PI * 10.0 / 100.0);
        let d = 1.0 + 2f64.sqrt() * k + k * k;
        let secs = lowpass(2, 10.0, 100.0).unwrap();
        let expected = [
            k * k / d,
            2.0 * k * k / d,
            k * k / d,
            1.0,
            2.0 * (k * k - 1.0) / d,
            (1.0 - 2f64.sqrt() * k + k * k) / d,
        ];
        for (a, b) in secs[0].iter().zip(expected) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn bad_designs_are_errors() {
        assert!(lowpass(2, 10.0, 0.0).is_err());
        assert!(lowpass(2, -1.0, 100.0).is_err());
        assert!(lowpass(0, 10.0, 100.0).is_err());
        assert!(lowpass(2, 50.0, 100.0).is_err());
        // A rate so high that 2·rate_hz overflows is refused by name, not designed into NaNs.
        let e = lowpass(2, 10.0, 1e308).unwrap_err().to_string();
        assert_eq!(e, "rate_hz (sample rate, Hz): 1e308 Hz is above 1e9 Hz");
        assert!(
            lowpass(2, 10.0, MAX_RATE_HZ)
                .unwrap()
                .iter()
                .flatten()
                .all(|c| c.is_finite())
        );
    }
}
