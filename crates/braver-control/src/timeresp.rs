//! State-space form and exact time responses (step and impulse), used for the paper's claim
//! of a ≈2.5 s response of the range loop (Section IV-C).
//!
//! Responses are exact at the sample instants: with `Φ = e^{A·Δt}` and
//! `Γ = ∫₀^Δt e^{Aτ} dτ · B`, both taken from one matrix exponential of the augmented matrix
//! `[[A, B], [0, 0]]·Δt` (nalgebra's Padé scaling-and-squaring `Matrix::exp`), a step input
//! gives `x_{k+1} = Φ x_k + Γ` with no integration error.

use crate::error::{ControlError, Result};
use crate::tf::TransferFunction;
use nalgebra::{DMatrix, DVector, RowDVector};

/// The largest 1-norm of `A·Δt` whose exponential is taken. Padé scaling and squaring takes
/// about log2 of the norm squarings, and its error estimate raises the matrix to the 27th
/// power: past this bound the power overflows and the squaring count with it (a step response
/// of entries near 1e200 never returned). A norm of 1e6 is a pole a million times faster than
/// the sample time, which no sampled response resolves anyway.
pub const MAX_EXP_NORM: f64 = 1e6;

/// `e^M`, refused when `M` is not finite or its 1-norm is past [`MAX_EXP_NORM`].
fn bounded_exp(m: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let norm = m.iter().fold(0.0_f64, |acc, x| acc.max(x.abs())) * m.nrows() as f64;
    if !(norm.is_finite() && norm <= MAX_EXP_NORM) {
        return Err(ControlError::OutOfRange {
            what: "the matrix exponential",
            why: format!(
                "the system times the sample time has a norm of {}, more than {MAX_EXP_NORM:e} (its poles are too fast, or its coefficients too large, for the sample time)",
                braver_dynamics::toml_location::show_number(norm)
            ),
        });
    }
    Ok(m.exp())
}

/// A SISO state-space model `ẋ = A x + B u`, `y = C x + D u`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, n × n.
    pub a: DMatrix<f64>,
    /// Input vector, n.
    pub b: DVector<f64>,
    /// Output row, n.
    pub c: RowDVector<f64>,
    /// Feed-through.
    pub d: f64,
}

impl StateSpace {
    /// The controllable canonical realisation of a proper transfer function (the same
    /// realisation as `scipy.signal.tf2ss`).
    pub fn from_tf(tf: &TransferFunction) -> Self {
        let den = tf.den();
        let a0 = den[0];
        let n = den.len() - 1;
        let mut num = vec![0.0; n + 1 - tf.num().len().min(n + 1)];
        num.extend_from_slice(tf.num());
        let d = num[0] / a0;
        let mut a = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        let mut c = RowDVector::zeros(n);
        for i in 0..n {
            a[(0, i)] = -den[i + 1] / a0;
            c[i] = num[i + 1] / a0 - den[i + 1] / a0 * d;
        }
        for i in 1..n {
            a[(i, i - 1)] = 1.0;
        }
        if n > 0 {
            b[0] = 1.0;
        }
        Self { a, b, c, d }
    }

    /// Order n.
    pub fn order(&self) -> usize {
        self.b.len()
    }

    /// `Ψ = ∫₀^Δt e^{Aτ} dτ` (the top-right block of `exp([[A, I], [0, 0]]·Δt)`); then
    /// `Φ − I = A Ψ` and `Γ = Ψ B` without the cancellation of forming `e^{AΔt} − I`.
    pub fn exp_integral(&self, dt_s: f64) -> Result<DMatrix<f64>> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ControlError::NonPositive {
                what: "sample time",
                value: dt_s,
            });
        }
        let n = self.order();
        let mut m = DMatrix::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&(&self.a * dt_s));
        m.view_mut((0, n), (n, n))
            .copy_from(&(DMatrix::<f64>::identity(n, n) * dt_s));
        Ok(bounded_exp(&m)?.view((0, n), (n, n)).into_owned())
    }

    /// The zero-order-hold discretisation `(Φ, Γ)` at sample time `dt_s`.
    pub fn zoh(&self, dt_s: f64) -> Result<(DMatrix<f64>, DVector<f64>)> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ControlError::NonPositive {
                what: "sample time",
                value: dt_s,
            });
        }
        let n = self.order();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&(&self.a * dt_s));
        m.view_mut((0, n), (n, 1)).copy_from(&(&self.b * dt_s));
        let e = bounded_exp(&m)?;
        Ok((
            e.view((0, 0), (n, n)).into_owned(),
            e.view((0, n), (n, 1)).column(0).into_owned(),
        ))
    }
}

/// Sampled response: times and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sample times, s (`t_k = k Δt`).
    pub t_s: Vec<f64>,
    /// Output at each sample time.
    pub y: Vec<f64>,
}

/// Most samples a time response is computed on (two `f64` vectors of this length: 160 MB).
pub const MAX_SAMPLES: usize = 10_000_000;

fn grid(t_final_s: f64, n: usize) -> Result<(f64, usize)> {
    if !(t_final_s.is_finite() && t_final_s > 0.0) {
        return Err(ControlError::NonPositive {
            what: "final time",
            value: t_final_s,
        });
    }
    if !(2..=MAX_SAMPLES).contains(&n) {
        return Err(ControlError::OutOfRange {
            what: "number of samples n",
            why: format!("must be in 2..={MAX_SAMPLES}, got {n}"),
        });
    }
    Ok((t_final_s / (n - 1) as f64, n))
}

/// Unit-step response on `n` samples over `[0, t_final_s]`, exact at the samples.
pub fn step_response(tf: &TransferFunction, t_final_s: f64, n: usize) -> Result<Response> {
    let (dt, n) = grid(t_final_s, n)?;
    let ss = StateSpace::from_tf(tf);
    let (phi, gam) = ss.zoh(dt)?;
    let mut x = DVector::zeros(ss.order());
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        y.push((&ss.c * &x)[0] + ss.d);
        x = &phi * &x + &gam;
    }
    Ok(Response {
        t_s: (0..n).map(|k| k as f64 * dt).collect(),
        y,
    })
}

/// Unit-impulse response on `n` samples over `[0, t_final_s]`, exact at the samples; a
/// feed-through's Dirac part is not representable and is left out (`y(t) = C e^{At} B`).
pub fn impulse_response(tf: &TransferFunction, t_final_s: f64, n: usize) -> Result<Response> {
    let (dt, n) = grid(t_final_s, n)?;
    let ss = StateSpace::from_tf(tf);
    let (phi, _) = ss.zoh(dt)?;
    let mut x = ss.b.clone();
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        y.push((&ss.c * &x)[0]);
        x = &phi * &x;
    }
    Ok(Response {
        t_s: (0..n).map(|k| k as f64 * dt).collect(),
        y,
    })
}

/// Step-response characteristics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Time from the first crossing of 10 % to the first crossing of 90 % of the final value, s.
    pub rise_time_s: f64,
    /// Time after which the response stays within 2 % of the final value, s.
    pub settling_time_s: f64,
    /// Overshoot above the final value, percent of the final value (0 if none).
    pub overshoot_pct: f64,
    /// Largest |y|.
    pub peak: f64,
    /// When the peak occurs, s.
    pub peak_time_s: f64,
    /// The steady-state value (the exact DC gain).
    pub steady_state: f64,
}

/// A default horizon for a step response: ten times the slowest stable time constant
/// (at least 1 s, at most 10⁴ s).
pub fn default_horizon_s(tf: &TransferFunction) -> Result<f64> {
    let slow = tf
        .poles()?
        .iter()
        .map(|p| -p.re)
        .filter(|&s| s > 1e-9)
        .fold(f64::INFINITY, f64::min);
    Ok(if slow.is_finite() {
        (10.0 / slow).clamp(1.0, 1e4)
    } else {
        10.0
    })
}

/// Step information from a sampled response and its known final value; crossing times are
/// linearly interpolated between samples.
pub fn step_info_from(resp: &Response, steady_state: f64) -> Result<StepInfo> {
    if !steady_state.is_finite() || steady_state == 0.0 {
        return Err(ControlError::Undefined(
            "step info needs a finite, non-zero final value".into(),
        ));
    }
    let (t, y) = (&resp.t_s, &resp.y);
    let yf = steady_state;
    let u: Vec<f64> = y.iter().map(|v| v / yf).collect(); // normalised, final value 1
    let cross = |level: f64| -> Option<f64> {
        for k in 0..u.len() {
            if u[k] >= level {
                if k == 0 {
                    return Some(t[0]);
                }
                let f = (level - u[k - 1]) / (u[k] - u[k - 1]);
                return Some(t[k - 1] + f * (t[k] - t[k - 1]));
            }
        }
        None
    };
    let (t10, t90) = match (cross(0.1), cross(0.9)) {
        (Some(a), Some(b)) => (a, b),
        _ => {
            return Err(ControlError::Undefined(
                "the response never reaches 90 % of its final value".into(),
            ));
        }
    };
    let last_out = u.iter().rposition(|v| (v - 1.0).abs() > 0.02);
    let settling = match last_out {
        None => t[0],
        Some(k) if k + 1 >= u.len() => {
            return Err(ControlError::Undefined(
                "the response has not settled within the horizon".into(),
            ));
        }
        Some(k) => {
            let e0 = (u[k] - 1.0).abs() - 0.02;
            let e1 = (u[k + 1] - 1.0).abs() - 0.02;
            t[k] + e0 / (e0 - e1) * (t[k + 1] - t[k])
        }
    };
    let (mut kp, mut peak) = (0, 0.0);
    for (k, v) in y.iter().enumerate() {
        if v.abs() > peak {
            (kp, peak) = (k, v.abs());
        }
    }
    let umax = u.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(StepInfo {
        rise_time_s: t90 - t10,
        settling_time_s: settling,
        overshoot_pct: ((umax - 1.0) * 100.0).max(0.0),
        peak,
        peak_time_s: t[kp],
        steady_state: yf,
    })
}

/// Step information of a stable transfer function, on `n` samples over `t_final_s`
/// (use [`default_horizon_s`] when unsure).
///
/// ```
/// use braver_control::{TransferFunction, timeresp::step_info};
/// let g = TransferFunction::new(&[1.0], &[1.0, 1.0]).unwrap();
/// let info = step_info(&g, 10.0, 100_001).unwrap();
/// assert!((info.rise_time_s - 9f64.ln()).abs() < 1e-6); // ln 0.9/0.1
/// assert!((info.settling_time_s - 50f64.ln()).abs() < 1e-6);
/// ```
pub fn step_info(tf: &TransferFunction, t_final_s: f64, n: usize) -> Result<StepInfo> {
    if !tf.poles()?.iter().all(|p| p.re < 0.0) {
        return Err(ControlError::Undefined(
            "step info of an unstable or marginally stable system".into(),
        ));
    }
    let resp = step_response(tf, t_final_s, n)?;
    step_info_from(&resp, tf.dc_gain())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_count_is_bounded_and_named() {
        let g = TransferFunction::new(&[1.0], &[1.0, 1.0]).unwrap();
        let e = step_response(&g, 1.0, 100_000_000_000).unwrap_err();
        assert_eq!(
            e.to_string(),
            "number of samples n: must be in 2..=10000000, got 100000000000"
        );
        for n in [0, 1, MAX_SAMPLES + 1] {
            let want = format!("number of samples n: must be in 2..=10000000, got {n}");
            assert_eq!(step_response(&g, 1.0, n).unwrap_err().to_string(), want);
            assert_eq!(impulse_response(&g, 1.0, n).unwrap_err().to_string(), want);
            assert_eq!(step_info(&g, 1.0, n).unwrap_err().to_string(), want);
        }
        assert_eq!(step_response(&g, 1.0, 2).unwrap().y.len(), 2);
    }

    #[test]
    fn second_order_step_is_exact() {
        // ωn = 2, ζ = 0.3: y = 1 − e^{−ζωn t}(cos ωd t + ζ/√(1−ζ²) sin ωd t)
        let (wn, z) = (2.0f64, 0.3f64);
        let g = TransferFunction::new(&[wn * wn], &[1.0, 2.0 * z * wn, wn * wn]).unwrap();
        let r = step_response(&g, 8.0, 801).unwrap();
        let wd = wn * (1.0 - z * z).sqrt();
        for (t, y) in r.t_s.iter().zip(&r.y) {
            let exact = 1.0
                - libm::exp(-z * wn * t)
                    * (libm::cos(wd * t) + z / (1.0 - z * z).sqrt() * libm::sin(wd * t));
            assert!((y - exact).abs() < 1e-12, "{t} {y} {exact}");
        }
        let info = step_info(&g, 20.0, 200_001).unwrap();
        let os = 100.0 * libm::exp(-z * std::f64::consts::PI / (1.0 - z * z).sqrt());
        assert!((info.overshoot_pct - os).abs() < 1e-6);
        assert!((info.peak_time_s - std::f64::consts::PI / wd).abs() < 1e-4);
    }

    #[test]
    fn impulse_is_derivative_of_step() {
        let g = TransferFunction::new(&[1.0, 3.0], &[1.0, 2.0, 5.0, 4.0]).unwrap();
        let r = impulse_response(&g, 5.0, 6).unwrap();
        // y = C e^{At} B, via an independent matrix exponential at each time
        let ss = StateSpace::from_tf(&g);
        for (t, y) in r.t_s.iter().zip(&r.y) {
            let e = (&ss.a * *t).exp();
            assert!((y - (&ss.c * e * &ss.b)[0]).abs() < 1e-12);
        }
    }

    #[test]
    fn realisation_matches_the_transfer_function() {
        let g = TransferFunction::new(&[2.0, 1.0, 3.0], &[2.0, 4.0, 5.0, 1.0]).unwrap();
        let ss = StateSpace::from_tf(&g);
        let s = nalgebra::Complex::new(0.2, 1.3);
        let n = ss.order();
        let a = ss.a.map(|v| nalgebra::Complex::new(v, 0.0));
        let m = DMatrix::<nalgebra::Complex<f64>>::identity(n, n) * s - a;
        let inv = m.try_inverse().unwrap();
        let bc = ss.b.map(|v| nalgebra::Complex::new(v, 0.0));
        let cc = ss.c.map(|v| nalgebra::Complex::new(v, 0.0));
        let h = (cc * inv * bc)[0] + ss.d;
        assert!((h - g.eval(s)).norm() < 1e-12);
    }

    #[test]
    fn bad_horizon_and_unstable_systems_are_errors() {
        let g = TransferFunction::new(&[1.0], &[1.0, -1.0]).unwrap();
        assert!(step_info(&g, 10.0, 100).is_err());
        assert!(step_response(&g, -1.0, 100).is_err());
        assert!(step_response(&g, 1.0, 1).is_err());
    }

    #[test]
    fn a_matrix_exponential_past_its_bound_is_refused_not_spun_on() {
        // The paper's loop at m = 1e-200 kg: a gain of 1e205 in the closed loop, whose
        // exponential's scaling count overflowed (the step response never returned).
        let g = TransferFunction::new(&[1e205, 1.0], &[1.0, 120.0, 4496.0, 49920.0, 0.0]).unwrap();
        let e = step_response(&g.unity_feedback().unwrap(), 2.5, 1000).unwrap_err();
        assert!(
            matches!(&e, ControlError::OutOfRange { what: "the matrix exponential", why }
                if why.contains("more than 1e6")),
            "{e}"
        );
        // Within the bound the response is computed as before.
        let ss = StateSpace::from_tf(&TransferFunction::new(&[1.0], &[1.0, 1.0]).unwrap());
        assert!(ss.zoh(1e5).is_ok());
        assert!(ss.zoh(1e7).is_err());
    }
}
