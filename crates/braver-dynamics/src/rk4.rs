//! The classical fourth-order Runge–Kutta step, fixed step, generic over the state.
//!
//! Any `Copy` type with `+` and `* f64` (an nalgebra vector, [`crate::State`]) is a state; the
//! step lives on the stack and allocates nothing. The global error is O(dt⁴).

use std::ops::{Add, Mul};

/// One RK4 step of `ẋ = f(t, x)` from `(t, x)` over `dt`.
///
/// ```
/// use braver_dynamics::rk4::rk4_step;
/// // ẋ = −x from x = 1: one step of 0.1 s against e^{−0.1}.
/// let x = rk4_step(|_t, x: &f64| -x, 0.0, &1.0, 0.1);
/// assert!((x - (-0.1f64).exp()).abs() < 1e-6);
/// ```
#[inline]
pub fn rk4_step<S, F>(mut f: F, t: f64, x: &S, dt: f64) -> S
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
    F: FnMut(f64, &S) -> S,
{
    let h2 = 0.5 * dt;
    let k1 = f(t, x);
    let k2 = f(t + h2, &(*x + k1 * h2));
    let k3 = f(t + h2, &(*x + k2 * h2));
    let k4 = f(t + dt, &(*x + k3 * dt));
    *x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator x'' = −x: integrate to t = 2 and compare with the exact solution.
    fn global_error(dt: f64) -> f64 {
        let steps = (2.0 / dt).round() as usize;
        let mut x = Vector2::new(1.0, 0.0);
        let mut t = 0.0;
        for _ in 0..steps {
            x = rk4_step(|_t, s: &Vector2<f64>| Vector2::new(s[1], -s[0]), t, &x, dt);
            t += dt;
        }
        (x - Vector2::new(libm::cos(t), -libm::sin(t))).norm()
    }

    #[test]
    fn global_error_falls_sixteen_fold_when_dt_halves() {
        for dt in [0.1, 0.05, 0.025] {
            let ratio = global_error(dt) / global_error(dt / 2.0);
            assert!((ratio - 16.0).abs() < 1.0, "dt {dt}: ratio {ratio}");
        }
    }

    #[test]
    fn time_dependent_rhs_is_exact_for_cubics() {
        // ẋ = 3t², exact x = t³: RK4 integrates cubics in t exactly.
        let x = rk4_step(|t, _x: &f64| 3.0 * t * t, 1.0, &1.0, 0.5);
        assert!((x - 1.5f64.powi(3)).abs() < 1e-12);
    }
}
