//! Wind: a steady mean wind plus Dryden turbulence (MIL-F-8785C, low altitude).
//!
//! The paper simulates turbulence and names the von Kármán spectrum; the Dryden form is its
//! rational approximation, realisable with forming filters driven by white noise:
//!
//! - H_u(s) = σ_u √(2 L_u / (π V)) · 1 / (1 + (L_u/V) s)
//! - H_v(s) = σ_v √(L_v / (π V)) · (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)²  (and w with L_w, σ_w)
//!
//! Low-altitude scales (h in feet, 10 ≤ h ≤ 1000): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2;
//! intensities σ_w = 0.1 W₂₀ and σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4, W₂₀ the wind speed
//! at 20 ft. The filters are discretised exactly (matrix exponential) for white noise held over
//! each step, at the nominal airspeed given at construction. Gusts are along the body axes and
//! returned in NED. Sampling allocates nothing; the generator is seeded, so runs repeat.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

const FT: f64 = 0.3048;

/// Parameters of the Dryden model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenParams {
    /// Wind speed at 20 ft (6.1 m), m/s: 7.7 m/s is "light", 15 "moderate", 23 "severe".
    pub wind_speed_at_20ft_mps: f64,
    /// Altitude above ground, m (clamped to 3–300 m).
    pub altitude_m: f64,
    /// Nominal airspeed the filters are built for, m/s.
    pub airspeed_mps: f64,
}

impl DrydenParams {
    /// Length scales (L_u, L_v, L_w), m.
    pub fn length_scales_m(&self) -> Vector3<f64> {
        let h_ft = (self.altitude_m / FT).clamp(10.0, 1000.0);
        let l_uv = h_ft / (0.177 + 0.000823 * h_ft).powf(1.2);
        Vector3::new(l_uv, l_uv, h_ft) * FT
    }

    /// Intensities (σ_u, σ_v, σ_w), m/s.
    pub fn intensities_mps(&self) -> Vector3<f64> {
        let h_ft = (self.altitude_m / FT).clamp(10.0, 1000.0);
        let sigma_w = 0.1 * self.wind_speed_at_20ft_mps;
        let sigma_uv = sigma_w / (0.177 + 0.000823 * h_ft).powf(0.4);
        Vector3::new(sigma_uv, sigma_uv, sigma_w)
    }
}

/// One discretised forming filter, x' = Φ x + Γ n, gust = C x, n ~ N(0, 1) per step.
#[derive(Debug, Clone, Copy)]
struct Filter {
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    c: Vector2<f64>,
    x: Vector2<f64>,
}

impl Filter {
    /// First-order (u) or second-order (v, w) Dryden filter with time constant τ = L/V.
    fn new(sigma: f64, length_m: f64, airspeed_mps: f64, dt_s: f64, second_order: bool) -> Self {
        let tau = length_m / airspeed_mps;
        // MIL-F-8785C writes the spectra one-sided in ω with the forming filters above driven by
        // noise of spectral density π; for unit-intensity white noise (E[n(t)n(s)] = δ(t − s))
        // the gains carry √π, which gives the variances σ². The held sample over dt has
        // variance 1/dt, so Γ carries 1/√dt.
        let sigma = sigma * std::f64::consts::PI.sqrt();
        let (a, b, c) = if second_order {
            let k = sigma * (length_m / (std::f64::consts::PI * airspeed_mps)).sqrt();
            // (1 + √3 τ s) / (τ s + 1)²: controllable canonical form.
            let a = Matrix2::new(0.0, 1.0, -1.0 / (tau * tau), -2.0 / tau);
            let b = Vector2::new(0.0, 1.0);
            let c = Vector2::new(1.0 / (tau * tau), 3f64.sqrt() / tau) * k;
            (a, b, c)
        } else {
            let k = sigma * (2.0 * length_m / (std::f64::consts::PI * airspeed_mps)).sqrt();
            let a = Matrix2::new(-1.0 / tau, 0.0, 0.0, -1.0);
            let b = Vector2::new(1.0, 0.0);
            let c = Vector2::new(k / tau, 0.0);
            (a, b, c)
        };
        // Exact ZOH: exp([[A, B], [0, 0]] dt) = [[Φ, Γ], [0, 1]].
        let mut aug = Matrix3::zeros();
        aug.fixed_view_mut::<2, 2>(0, 0).copy_from(&a);
        aug.fixed_view_mut::<2, 1>(0, 2).copy_from(&b);
        let e = (aug * dt_s).exp();
        let phi = e.fixed_view::<2, 2>(0, 0).into_owned();
        let gamma = e.fixed_view::<2, 1>(0, 2).into_owned() / dt_s.sqrt();
        Self {
            phi,
            gamma,
            c,
            x: Vector2::zeros(),
        }
    }

    #[inline]
    fn step(&mut self, noise: f64) -> f64 {
        self.x = self.phi * self.x + self.gamma * noise;
        self.c.dot(&self.x)
    }
}

/// Dryden turbulence along the body axes.
#[derive(Debug, Clone)]
pub struct Dryden {
    params: DrydenParams,
    filters: [Filter; 3],
    rng: SmallRng,
}

impl Dryden {
    /// A turbulence generator for a fixed step `dt_s`, seeded for repeatable runs.
    pub fn new(params: DrydenParams, dt_s: f64, seed: u64) -> Self {
        let l = params.length_scales_m();
        let s = params.intensities_mps();
        let v = params.airspeed_mps.max(1.0);
        Self {
            params,
            filters: [
                Filter::new(s.x, l.x, v, dt_s, false),
                Filter::new(s.y, l.y, v, dt_s, true),
                Filter::new(s.z, l.z, v, dt_s, true),
            ],
            rng: SmallRng::seed_from_u64(seed),
        }
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &DrydenParams {
        &self.params
    }

    /// Advances one step and returns the gust (u_g, v_g, w_g) in body axes, m/s.
    pub fn step_body(&mut self) -> Vector3<f64> {
        let mut out = Vector3::zeros();
        for (k, f) in self.filters.iter_mut().enumerate() {
            let n: f64 = self.rng.sample(StandardNormal);
            out[k] = f.step(n);
        }
        out
    }
}

/// Mean wind plus optional turbulence.
#[derive(Debug, Clone)]
pub struct WindModel {
    /// Steady wind in NED (the direction the air moves to), m/s.
    pub mean_ned_mps: Vector3<f64>,
    /// Turbulence, if any.
    pub turbulence: Option<Dryden>,
}

impl WindModel {
    /// Still air.
    pub fn calm() -> Self {
        Self {
            mean_ned_mps: Vector3::zeros(),
            turbulence: None,
        }
    }

    /// Advances one step; `r_body_to_ned` orients the body-axis gusts. Returns the wind in NED.
    pub fn step(&mut self, r_body_to_ned: &nalgebra::UnitQuaternion<f64>) -> Vector3<f64> {
        let gust = self
            .turbulence
            .as_mut()
            .map_or_else(Vector3::zeros, |t| t.step_body());
        self.mean_ned_mps + r_body_to_ned * gust
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> DrydenParams {
        DrydenParams {
            wind_speed_at_20ft_mps: 15.0,
            altitude_m: 50.0,
            airspeed_mps: 10.0,
        }
    }

    #[test]
    fn gust_variances_match_the_spectrum() {
        // 4000 s at 100 Hz: some 200 correlation times of u and v (τ = L/V ≈ 20 s at 10 m/s)
        // and 2500 of w, enough for a 15 % check of each variance.
        let dt = 0.01;
        let mut d = Dryden::new(params(), dt, 7);
        let n = 400_000;
        let mut sum2 = Vector3::zeros();
        for _ in 0..n {
            let g = d.step_body();
            sum2 += g.component_mul(&g);
        }
        let var = sum2 / n as f64;
        let sigma = params().intensities_mps();
        for k in 0..3 {
            let ratio = var[k] / (sigma[k] * sigma[k]);
            assert!(
                (ratio - 1.0).abs() < 0.15,
                "axis {k}: variance ratio {ratio}"
            );
        }
    }

    #[test]
    fn scales_follow_mil_f_8785c() {
        let p = DrydenParams {
            wind_speed_at_20ft_mps: 15.0,
            altitude_m: 1000.0 * FT,
            airspeed_mps: 10.0,
        };
        // At 1000 ft the low-altitude model meets the medium-altitude one: L = 1000 ft, σ_u = σ_w.
        let l = p.length_scales_m();
        assert!((l.x / FT - 1000.0).abs() < 5.0 && (l.z / FT - 1000.0).abs() < 1e-9);
        let s = p.intensities_mps();
        assert!((s.x / s.z - 1.0).abs() < 0.01);
    }

    #[test]
    fn same_seed_same_gusts() {
        let mut a = Dryden::new(params(), 1e-3, 42);
        let mut b = Dryden::new(params(), 1e-3, 42);
        for _ in 0..1000 {
            assert_eq!(a.step_body(), b.step_body());
        }
        let mut calm = WindModel::calm();
        assert_eq!(
            calm.step(&nalgebra::UnitQuaternion::identity()),
            Vector3::zeros()
        );
    }
}
