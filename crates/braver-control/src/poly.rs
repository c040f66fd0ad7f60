//! Real polynomials, highest power first (the convention of MATLAB, numpy and the paper's
//! eqs. (17)–(18) transfer functions), and their roots.
//!
//! Roots are the eigenvalues of the companion matrix (nalgebra's real Schur decomposition),
//! computed on a scaled, monic copy of the polynomial for conditioning and then polished by a
//! few Newton steps on the original polynomial. Exact roots at zero (trailing zero
//! coefficients) are split off first, so an integrator is found exactly at `s = 0`.

use crate::error::{ControlError, Result};
use nalgebra::{Complex, DMatrix, Schur};

/// Complex number of f64 (re-exported from nalgebra / num-complex).
pub type C64 = Complex<f64>;

/// Removes leading zero coefficients (keeps at least one coefficient).
pub fn trim_leading(p: &[f64]) -> Vec<f64> {
    let first = p
        .iter()
        .position(|&c| c != 0.0)
        .unwrap_or(p.len().saturating_sub(1));
    if p.is_empty() {
        vec![0.0]
    } else {
        p[first..].to_vec()
    }
}

/// Degree of a polynomial whose leading coefficient is non-zero (0 for a constant).
pub fn degree(p: &[f64]) -> usize {
    p.len().saturating_sub(1)
}

/// Evaluates `p(s)` at a complex point (Horner).
pub fn eval_c(p: &[f64], s: C64) -> C64 {
    p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Evaluates `p(x)` at a real point (Horner).
pub fn eval(p: &[f64], x: f64) -> f64 {
    p.iter().fold(0.0, |acc, &c| acc * x + c)
}

/// Evaluates a complex-coefficient polynomial at a complex point.
pub fn eval_cc(p: &[C64], s: C64) -> C64 {
    p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Product of two polynomials.
pub fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return vec![0.0];
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &x) in a.iter().enumerate() {
        for (j, &y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Sum of two polynomials (aligned at the constant term).
pub fn add(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (k, &x) in a.iter().rev().enumerate() {
        out[n - 1 - k] += x;
    }
    for (k, &x) in b.iter().rev().enumerate() {
        out[n - 1 - k] += x;
    }
    out
}

/// `a − b`.
pub fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    let nb: Vec<f64> = b.iter().map(|x| -x).collect();
    add(a, &nb)
}

/// `c · p`.
pub fn scale(p: &[f64], c: f64) -> Vec<f64> {
    p.iter().map(|x| x * c).collect()
}

/// Derivative `p'`.
pub fn deriv(p: &[f64]) -> Vec<f64> {
    let n = p.len();
    if n <= 1 {
        return vec![0.0];
    }
    p[..n - 1]
        .iter()
        .enumerate()
        .map(|(i, &c)| c * (n - 1 - i) as f64)
        .collect()
}

/// `p^k` for a small integer power.
pub fn pow(p: &[f64], k: usize) -> Vec<f64> {
    (0..k).fold(vec![1.0], |acc, _| mul(&acc, p))
}

/// The monic real polynomial with the given roots (complex roots must come in conjugate pairs;
/// the imaginary round-off of the product is dropped).
pub fn from_roots(roots: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (i, &x) in c.iter().enumerate() {
            next[i] += x;
            next[i + 1] -= x * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// All complex roots of `p` (leading coefficient non-zero). A polynomial of degree `n` has `n`
/// roots; trailing zero coefficients give exact roots at zero.
pub fn roots(p: &[f64]) -> Result<Vec<C64>> {
    if p.iter().any(|c| !c.is_finite()) {
        return Err(ControlError::NonFinite {
            what: "polynomial coefficients",
        });
    }
    let p = trim_leading(p);
    let mut out = Vec::with_capacity(degree(&p));
    let nz = p
        .iter()
        .rev()
        .take_while(|&&c| c == 0.0)
        .count()
        .min(degree(&p));
    out.extend(std::iter::repeat_n(C64::new(0.0, 0.0), nz));
    let q = &p[..p.len() - nz];
    let n = degree(q);
    if n == 0 {
        return Ok(out);
    }
    // Monic, with the variable scaled so that the constant term has unit magnitude:
    // s = σ t, σ = |a_n / a_0|^(1/n).
    let lead = q[0];
    let monic: Vec<f64> = q.iter().map(|c| c / lead).collect();
    let sigma = libm::pow(monic[n].abs(), 1.0 / n as f64);
    let sigma = if sigma.is_finite() && sigma > 0.0 {
        sigma
    } else {
        1.0
    };
    let mut comp = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        // coefficient of t^(n-1-k) after scaling: a_{k+1} / σ^(k+1)
        comp[(0, k)] = -monic[k + 1] / sigma.powi(k as i32 + 1);
    }
    for k in 1..n {
        comp[(k, k - 1)] = 1.0;
    }
    // The unshifted QR iteration can stall on symmetric spectra (e.g. roots ±a); if it does,
    // retry on the companion matrix of p(t + c), then shift the roots back.
    let eig = match Schur::try_new(comp.clone(), f64::EPSILON, 2_000) {
        Some(s) => s
            .complex_eigenvalues()
            .iter()
            .map(|t| *t * sigma)
            .collect::<Vec<_>>(),
        None => {
            let c = std::f64::consts::FRAC_1_PI; // an arbitrary, non-special shift
            let mut shifted = comp;
            for k in 0..n {
                shifted[(k, k)] -= c;
            }
            let s =
                Schur::try_new(shifted, f64::EPSILON, 10_000).ok_or(ControlError::NoConvergence)?;
            s.complex_eigenvalues()
                .iter()
                .map(|t| (*t + c) * sigma)
                .collect()
        }
    };
    let dq = deriv(q);
    for mut z in eig {
        // Newton polishing on the original polynomial; keep a step only if it helps.
        for _ in 0..4 {
            let f = eval_c(q, z);
            let df = eval_c(&dq, z);
            if df.norm() == 0.0 || !f.is_finite() {
                break;
            }
            let cand = z - f / df;
            if eval_c(q, cand).norm() < f.norm() {
                z = cand;
            } else {
                break;
            }
        }
        out.push(z);
    }
    Ok(out)
}

/// Eigenvalues of a real square matrix (real Schur decomposition).
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<C64>> {
    if m.nrows() == 0 {
        return Ok(Vec::new());
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFinite {
            what: "matrix entries",
        });
    }
    let s = Schur::try_new(m.clone(), f64::EPSILON, 10_000).ok_or(ControlError::NoConvergence)?;
    Ok(s.complex_eigenvalues().iter().copied().collect())
}

/// The characteristic polynomial `det(zI − M)` of a square matrix, from its eigenvalues (as
/// `numpy.poly`).
pub fn charpoly(m: &DMatrix<f64>) -> Result<Vec<f64>> {
    Ok(from_roots(&eigenvalues(m)?))
}

/// If `p` has only even powers (`p(x) = q(x²)`), returns `q`.
fn even_part(p: &[f64]) -> Option<Vec<f64>> {
    let n = degree(p);
    let mut q = Vec::with_capacity(n / 2 + 1);
    for (i, &c) in p.iter().enumerate() {
        let k = n - i;
        if k % 2 == 1 {
            if c != 0.0 {
                return None;
            }
        } else {
            q.push(c);
        }
    }
    Some(q)
}

/// The positive real roots of a real polynomial, sorted, each found from the companion
/// eigenvalues and refined by Newton's method on the real line.
///
/// An eigenvalue counts as real when its imaginary part is below `1e-6·max(1, |z|)` (a double
/// root, i.e. a tangency, may split into a pair with an imaginary part of order √ε); the pair
/// then yields one root.
pub fn positive_real_roots(p: &[f64]) -> Result<Vec<f64>> {
    let p = trim_leading(p);
    if degree(&p) == 0 {
        return Ok(Vec::new());
    }
    let dp = deriv(&p);
    let mut out: Vec<f64> = Vec::new();
    // Even (or odd = ω·even) polynomials, as the imaginary-axis conditions of the margins
    // are, are solved in x = ω² for accuracy: the roots ±ω collapse to one.
    let nz = p.iter().rev().take_while(|&&c| c == 0.0).count();
    let core = &p[..p.len() - nz];
    let candidates: Vec<C64> = match even_part(core) {
        Some(q) if degree(&q) > 0 => roots(&q)?
            .into_iter()
            .filter(|x| x.re > 0.0 && x.im.abs() <= 1e-6 * x.norm().max(1.0))
            .map(|x| C64::new(x.re.sqrt(), 0.0))
            .collect(),
        Some(_) => Vec::new(),
        None => roots(core)?,
    };
    for z in candidates {
        if z.im.abs() > 1e-6 * z.norm().max(1.0) || z.re <= 0.0 {
            continue;
        }
        let mut x = z.re;
        for _ in 0..8 {
            let f = eval(&p, x);
            let df = eval(&dp, x);
            if df == 0.0 || !f.is_finite() {
                break;
            }
            let cand = x - f / df;
            if cand > 0.0 && eval(&p, cand).abs() < f.abs() {
                x = cand;
            } else {
                break;
            }
        }
        if !out.iter().any(|&y| (y - x).abs() <= 1e-9 * x.max(1e-300)) {
            out.push(x);
        }
    }
    out.sort_by(|a, b| a.total_cmp(b));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_the_paper_compensator_denominator() {
        // s^4 + 120 s^3 + 4496 s^2 + 49920 s = s (s+20)(s+48)(s+52)
        let mut r = roots(&[1.0, 120.0, 4496.0, 49920.0, 0.0]).unwrap();
        r.sort_by(|a, b| b.re.total_cmp(&a.re));
        let expected = [0.0, -20.0, -48.0, -52.0];
        for (z, e) in r.iter().zip(expected) {
            assert!((z.re - e).abs() < 1e-9 && z.im.abs() < 1e-9, "{z}");
        }
        assert_eq!(r[0], C64::new(0.0, 0.0));
    }

    #[test]
    fn complex_roots_and_reconstruction() {
        let p = [2.0, 3.0, 5.0, 7.0, 11.0];
        let r = roots(&p).unwrap();
        assert_eq!(r.len(), 4);
        for z in &r {
            assert!(eval_c(&p, *z).norm() < 1e-10);
        }
        let back = scale(&from_roots(&r), 2.0);
        for (a, b) in back.iter().zip(p) {
            assert!((a - b).abs() < 1e-10);
        }
    }

    #[test]
    fn arithmetic() {
        assert_eq!(mul(&[1.0, 1.0], &[1.0, -1.0]), vec![1.0, 0.0, -1.0]);
        assert_eq!(add(&[1.0, 0.0, 0.0], &[2.0, 3.0]), vec![1.0, 2.0, 3.0]);
        assert_eq!(deriv(&[1.0, 2.0, 3.0]), vec![2.0, 2.0]);
        assert_eq!(pow(&[1.0, 1.0], 2), vec![1.0, 2.0, 1.0]);
        assert_eq!(trim_leading(&[0.0, 0.0, 1.0, 0.0]), vec![1.0, 0.0]);
    }

    #[test]
    fn positive_real_roots_only() {
        // (x-1)(x-2)(x+3)(x^2+1)
        let p = mul(
            &mul(
                &from_roots(&[C64::new(1.0, 0.0), C64::new(2.0, 0.0)]),
                &[1.0, 3.0],
            ),
            &[1.0, 0.0, 1.0],
        );
        let r = positive_real_roots(&p).unwrap();
        assert_eq!(r.len(), 2);
        assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn non_finite_is_an_error() {
        assert!(roots(&[1.0, f64::NAN]).is_err());
    }
}
