//! Wind: a steady mean wind plus Dryden turbulence (MIL-F-8785C, low altitude).
//!
//! The paper simulates turbulence and names the von Kármán spectrum; the Dryden form is its
//! rational approximation, realisable with forming filters driven by white noise:
//!
//! - H_u(s) = σ_u √(2 L_u / (π V)) · 1 / (1 + (L_u/V) s)
//! - H_v(s) = σ_v √(L_v / (π V)) · (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)²  (and w with L_w, σ_w)
//! - rotational gusts (b the wing span):
//!   H_p(s) = σ_w √(0.8 / V) (π / 4b)^(1/6) L_w^(−1/3) / (1 + (4b / πV) s),
//!   H_q(s) = −(s / V) / (1 + (4b / πV) s) · H_w(s),
//!   H_r(s) = (s / V) / (1 + (3b / πV) s) · H_v(s).
//!
//! The signs are those of a frozen field flown through at V with loads that see Ω − ω_g: the
//! tail, l behind the C.G., meets the vertical gust l/V later, w_g(t − l/V) ≈ w_g − (l/V) ẇ_g,
//! which is the tail's share of a pitch rate q − q_g with q_g = −ẇ_g/V; the fin likewise meets
//! v_g − (l/V) v̇_g, the tail's share of r − r_g with r_g = +v̇_g/V. (MIL-F-8785C writes the
//! spectra, which fix only the magnitudes; the filters' signs follow from this convention.)
//!
//! Low-altitude scales (h in feet, 10 ≤ h ≤ 1000): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2;
//! intensities σ_w = 0.1 W₂₀ and σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4, W₂₀ the wind speed
//! at 20 ft.
//!
//! Below 1000 ft the specification aligns the linear gusts with the mean wind: u_g along the
//! mean wind's horizontal direction, v_g across it (to the right), w_g vertical (down). They are
//! generated in that frame and returned in NED, so the gust field does not turn with the
//! airplane (when the gusts were generated in body axes, a 90° bank turned σ_u into a vertical
//! gust). In calm mean air the frame points north. The rotational gusts belong to the airplane
//! (they are the spanwise and lengthwise gradients it meets) and are returned in body axes;
//! the loads see the body rates relative to them.
//!
//! The filters are discretised exactly (matrix exponential) for white noise held over each
//! step, at the nominal airspeed given at construction; [`Dryden::stationary_variances`] gives
//! the exact variances of that discrete process (a discrete Lyapunov solve). Sampling allocates
//! nothing; the generator is seeded, so runs repeat.

use crate::model::Environment;
use crate::seeded::{SimRng, sim_rng};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use rand::Rng;
use rand_distr::StandardNormal;
use std::f64::consts::PI;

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
    /// Wing span b of the airplane, for the rotational gusts, m.
    pub wing_span_m: f64,
}

impl DrydenParams {
    /// Length scales (L_u, L_v, L_w), m.
    pub fn length_scales_m(&self) -> Vector3<f64> {
        let h_ft = (self.altitude_m / FT).clamp(10.0, 1000.0);
        let l_uv = h_ft / libm::pow(0.177 + 0.000823 * h_ft, 1.2);
        Vector3::new(l_uv, l_uv, h_ft) * FT
    }

    /// Intensities (σ_u, σ_v, σ_w), m/s.
    pub fn intensities_mps(&self) -> Vector3<f64> {
        let h_ft = (self.altitude_m / FT).clamp(10.0, 1000.0);
        let sigma_w = 0.1 * self.wind_speed_at_20ft_mps;
        let sigma_uv = sigma_w / libm::pow(0.177 + 0.000823 * h_ft, 0.4);
        Vector3::new(sigma_uv, sigma_uv, sigma_w)
    }
}

/// One discretised forming filter of up to three states driven by one noise, with two outputs:
/// x' = Φ x + Γ n, (y₁, y₂) = (c₁·x, c₂·x), n ~ N(0, 1) per step.
#[derive(Debug, Clone, Copy)]
struct Filter {
    phi: Matrix3<f64>,
    gamma: Vector3<f64>,
    c1: Vector3<f64>,
    c2: Vector3<f64>,
    x: Vector3<f64>,
}

impl Filter {
    /// Exact zero-order-hold discretisation of ẋ = A x + B n(t) for a unit-intensity white
    /// noise held over each step (sample variance 1/dt, hence Γ / √dt).
    fn discretise(
        a: Matrix3<f64>,
        b: Vector3<f64>,
        c1: Vector3<f64>,
        c2: Vector3<f64>,
        dt_s: f64,
    ) -> Self {
        let mut aug = Matrix4::zeros();
        aug.fixed_view_mut::<3, 3>(0, 0).copy_from(&a);
        aug.fixed_view_mut::<3, 1>(0, 3).copy_from(&b);
        let e = (aug * dt_s).exp();
        Self {
            phi: e.fixed_view::<3, 3>(0, 0).into_owned(),
            gamma: e.fixed_view::<3, 1>(0, 3).into_owned() / dt_s.sqrt(),
            c1,
            c2,
            x: Vector3::zeros(),
        }
    }

    /// First order: y₁ = k / (1 + τ s) n; the two unused states decay and stay at zero.
    fn first_order(k: f64, tau: f64, dt_s: f64) -> Self {
        let a = Matrix3::from_diagonal(&Vector3::new(-1.0 / tau, -1.0, -1.0));
        Self::discretise(
            a,
            Vector3::x(),
            Vector3::new(k / tau, 0.0, 0.0),
            Vector3::zeros(),
            dt_s,
        )
    }

    /// Dryden v or w, y₁ = k (1 + √3 τ s) / (1 + τ s)² n, with its rotational companion
    /// y₂ = sign (s / V) / (1 + T s) y₁ = sign (y₁ − z) / (T V), T ż = y₁ − z.
    fn second_order_with_rate(k: f64, tau: f64, t_rate: f64, v: f64, sign: f64, dt_s: f64) -> Self {
        // Controllable canonical form of (1 + √3 τ s) / (τ s + 1)² in states (x₁, x₂), z third.
        let c = Vector3::new(k / (tau * tau), k * 3f64.sqrt() / tau, 0.0);
        let mut a = Matrix3::zeros();
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -1.0 / (tau * tau);
        a[(1, 1)] = -2.0 / tau;
        a[(2, 0)] = c[0] / t_rate;
        a[(2, 1)] = c[1] / t_rate;
        a[(2, 2)] = -1.0 / t_rate;
        let c2 = (c - Vector3::z()) * (sign / (t_rate * v));
        Self::discretise(a, Vector3::y(), c, c2, dt_s)
    }

    #[inline]
    fn step(&mut self, noise: f64) -> (f64, f64) {
        self.x = self.phi * self.x + self.gamma * noise;
        (self.c1.dot(&self.x), self.c2.dot(&self.x))
    }

    /// Stationary covariance of x: P = Φ P Φᵀ + Γ Γᵀ, by Smith's doubling (P ← P + A P Aᵀ,
    /// A ← A², which sums the series Σ Φᵏ Γ Γᵀ Φᵀᵏ in 2ⁿ terms).
    fn stationary_covariance(&self) -> Matrix3<f64> {
        let mut p = self.gamma * self.gamma.transpose();
        let mut a = self.phi;
        for _ in 0..64 {
            p += a * p * a.transpose();
            a = a * a;
        }
        p
    }

    /// Exact discrete autocovariance of (y₁, y₂) at a lag of k steps: cᵀ Φᵏ P c.
    fn autocovariance(&self, lag_steps: u32) -> (f64, f64) {
        let p = self.stationary_covariance();
        let phik = self.phi.pow(lag_steps);
        let m = phik * p;
        (self.c1.dot(&(m * self.c1)), self.c2.dot(&(m * self.c2)))
    }
}

/// The gusts of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gust {
    /// Linear gusts (u_g along the mean wind, v_g across it, w_g down), m/s.
    pub linear_wind_axes_mps: Vector3<f64>,
    /// Rotational gusts (p_g, q_g, r_g) in body axes, rad/s.
    pub rates_body_radps: Vector3<f64>,
}

/// Dryden turbulence: linear gusts in the mean-wind frame, rotational gusts in body axes.
#[derive(Debug, Clone)]
pub struct Dryden {
    params: DrydenParams,
    /// u (and nothing), v and r, w and q, p.
    filters: [Filter; 4],
    rng: SimRng,
}

impl Dryden {
    /// A turbulence generator for a fixed step `dt_s`, seeded for repeatable runs.
    pub fn new(params: DrydenParams, dt_s: f64, seed: u64) -> Self {
        let l = params.length_scales_m();
        let s = params.intensities_mps();
        let v = params.airspeed_mps.max(1.0);
        let b = params.wing_span_m.max(1e-3);
        // MIL-F-8785C writes the spectra one-sided in ω with the forming filters above driven by
        // noise of spectral density π; for unit-intensity white noise the gains carry √π, which
        // gives the variances σ².
        let sqrt_pi = PI.sqrt();
        let k_u = s.x * sqrt_pi * (2.0 * l.x / (PI * v)).sqrt();
        let k_v = s.y * sqrt_pi * (l.y / (PI * v)).sqrt();
        let k_w = s.z * sqrt_pi * (l.z / (PI * v)).sqrt();
        let k_p = s.z * sqrt_pi * (0.8 / v).sqrt() * libm::pow(PI / (4.0 * b), 1.0 / 6.0)
            / libm::pow(l.z, 1.0 / 3.0);
        let t_pq = 4.0 * b / (PI * v);
        let t_r = 3.0 * b / (PI * v);
        Self {
            params,
            filters: [
                Filter::first_order(k_u, l.x / v, dt_s),
                // r_g = +v̇_g / V and q_g = −ẇ_g / V (lagged), module notes.
                Filter::second_order_with_rate(k_v, l.y / v, t_r, v, 1.0, dt_s),
                Filter::second_order_with_rate(k_w, l.z / v, t_pq, v, -1.0, dt_s),
                Filter::first_order(k_p, t_pq, dt_s),
            ],
            rng: sim_rng(seed),
        }
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &DrydenParams {
        &self.params
    }

    /// Advances one step.
    pub fn step(&mut self) -> Gust {
        let mut n = Vector4::zeros();
        for k in 0..4 {
            n[k] = self.rng.sample(StandardNormal);
        }
        let (u, _) = self.filters[0].step(n[0]);
        let (v, r) = self.filters[1].step(n[1]);
        let (w, q) = self.filters[2].step(n[2]);
        let (p, _) = self.filters[3].step(n[3]);
        Gust {
            linear_wind_axes_mps: Vector3::new(u, v, w),
            rates_body_radps: Vector3::new(p, q, r),
        }
    }

    /// Exact stationary variances of the discrete process: ((u, v, w) in m²/s², (p, q, r) in
    /// rad²/s²). For small steps they approach σ² of the continuous spectra.
    pub fn stationary_variances(&self) -> (Vector3<f64>, Vector3<f64>) {
        let f = &self.filters;
        let ac: Vec<(f64, f64)> = f.iter().map(|x| x.autocovariance(0)).collect();
        (
            Vector3::new(ac[0].0, ac[1].0, ac[2].0),
            Vector3::new(ac[3].0, ac[2].1, ac[1].1),
        )
    }

    /// Exact autocovariances of the linear gusts (u, v, w) at a lag of `lag_steps` steps.
    pub fn linear_autocovariance(&self, lag_steps: u32) -> Vector3<f64> {
        Vector3::new(
            self.filters[0].autocovariance(lag_steps).0,
            self.filters[1].autocovariance(lag_steps).0,
            self.filters[2].autocovariance(lag_steps).0,
        )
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

    /// The mean-wind frame → NED rotation: x along the mean wind's horizontal direction
    /// (north in calm air), y to its right, z down.
    pub fn wind_axes_to_ned(&self) -> Matrix3<f64> {
        let h = Vector3::new(self.mean_ned_mps.x, self.mean_ned_mps.y, 0.0);
        let n = h.norm();
        let (c, s) = if n > 1e-9 {
            (h.x / n, h.y / n)
        } else {
            (1.0, 0.0)
        };
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Advances one step: the wind in NED and the rotational gusts, as the loads take them.
    pub fn step(&mut self) -> Environment {
        match self.turbulence.as_mut() {
            None => Environment {
                wind_ned_mps: self.mean_ned_mps,
                gust_rates_body_radps: Vector3::zeros(),
            },
            Some(t) => {
                let g = t.step();
                let rot = self.wind_axes_to_ned();
                Environment {
                    wind_ned_mps: self.mean_ned_mps + rot * g.linear_wind_axes_mps,
                    gust_rates_body_radps: g.rates_body_radps,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Low and fast, so that the correlation times are short (τ_u = L_u / V ≈ 2.7 s,
    /// τ_w ≈ 0.4 s) and 80 runs give ~5 × 10⁴ independent stretches of u.
    fn params() -> DrydenParams {
        DrydenParams {
            wind_speed_at_20ft_mps: 15.0,
            altitude_m: 10.0,
            airspeed_mps: 25.0,
            wing_span_m: 1.32,
        }
    }

    /// Sample variances of NED (north, east, down) wind and body (p, q, r) over many seeds,
    /// with the lag-k products of the NED components, after a burn-in of 30 τ_u.
    fn sample(
        mean: Vector3<f64>,
        dt: f64,
        seeds: u64,
        steps: usize,
        lags: &[usize],
    ) -> Vec<Vector3<f64>> {
        let burn = (30.0 * 2.7 / dt) as usize;
        let mut sums = vec![Vector3::zeros(); 2 + lags.len()];
        let mut count = 0.0;
        let mut lag_count = vec![0.0; lags.len()];
        for seed in 0..seeds {
            let mut wind = WindModel {
                mean_ned_mps: mean,
                turbulence: Some(Dryden::new(params(), dt, 1000 + seed)),
            };
            let mut history: Vec<Vector3<f64>> = Vec::with_capacity(steps);
            for i in 0..burn + steps {
                let env = wind.step();
                if i < burn {
                    continue;
                }
                let g = env.wind_ned_mps - mean;
                sums[0] += g.component_mul(&g);
                sums[1] += env
                    .gust_rates_body_radps
                    .component_mul(&env.gust_rates_body_radps);
                for (j, &lag) in lags.iter().enumerate() {
                    if history.len() >= lag {
                        let old = history[history.len() - lag];
                        sums[2 + j] += g.component_mul(&old);
                        lag_count[j] += 1.0;
                    }
                }
                history.push(g);
                count += 1.0;
            }
        }
        let mut out = vec![sums[0] / count, sums[1] / count];
        for j in 0..lags.len() {
            out.push(sums[2 + j] / lag_count[j]);
        }
        out
    }

    #[test]
    fn gust_variances_and_spectra_match_the_discrete_filters() {
        // 80 seeds × 20 000 steps of 0.1 s: the sample variance of u has a relative standard
        // error of √(2 τ_u / T) ≈ 0.6 %, so a 2.5 % tolerance fails a 5 % error by > 4 σ. The
        // shape is checked by the autocovariance at 1, 5 and 27 steps (≈ τ_w, 1.2 τ_w, τ_u)
        // against cᵀ Φᵏ P c.
        let dt = 0.1;
        let lags = [1usize, 5, 27];
        let mean = Vector3::new(3.0, 4.0, 0.0); // towards 53° east of north
        let stats = sample(mean, dt, 80, 20_000, &lags);
        let d = Dryden::new(params(), dt, 0);
        let (lin, rot) = d.stationary_variances();
        // NED → mean-wind frame: variances along (north, east) mix u and v by the heading.
        let (c, s) = (0.6, 0.8);
        let ned_var = Vector3::new(
            c * c * lin.x + s * s * lin.y,
            s * s * lin.x + c * c * lin.y,
            lin.z,
        );
        for k in 0..3 {
            let r = stats[0][k] / ned_var[k];
            assert!((r - 1.0).abs() < 0.025, "NED axis {k}: variance ratio {r}");
            let r = stats[1][k] / rot[k];
            assert!((r - 1.0).abs() < 0.025, "rate axis {k}: variance ratio {r}");
        }
        for (j, &lag) in lags.iter().enumerate() {
            let ac = d.linear_autocovariance(lag as u32);
            let want_down = ac.z;
            let want_north = c * c * ac.x + s * s * ac.y;
            let got = stats[2 + j];
            assert!(
                (got.z - want_down).abs() < 0.025 * lin.z,
                "w lag {lag}: {} vs {want_down}",
                got.z
            );
            assert!(
                (got.x - want_north).abs() < 0.025 * ned_var.x,
                "north lag {lag}: {} vs {want_north}",
                got.x
            );
        }
        // The discrete variances are close to the continuous σ² (the step is ≤ τ / 4).
        let sigma = params().intensities_mps();
        for k in 0..3 {
            assert!(
                (lin[k] / (sigma[k] * sigma[k]) - 1.0).abs() < 0.05,
                "{k}: {}",
                lin[k]
            );
        }
    }

    #[test]
    fn linear_gusts_stay_with_the_mean_wind() {
        // σ_u ≈ 1.9 σ_w at 10 m: the vertical gust keeps σ_w whatever the airplane does (the
        // generator no longer sees the attitude), and the along-wind axis carries σ_u.
        let d = Dryden::new(params(), 0.1, 0);
        let (lin, _) = d.stationary_variances();
        assert!(lin.x > 3.0 * lin.z, "{lin}");
        let east = Vector3::new(0.0, 6.0, 0.0);
        let stats = sample(east, 0.1, 20, 20_000, &[]);
        // Along the wind (east): u; across (north): v; down: w.
        assert!((stats[0].y / lin.x - 1.0).abs() < 0.05, "{}", stats[0]);
        assert!((stats[0].x / lin.y - 1.0).abs() < 0.05, "{}", stats[0]);
        assert!((stats[0].z / lin.z - 1.0).abs() < 0.05, "{}", stats[0]);
        let m = WindModel {
            mean_ned_mps: east,
            turbulence: None,
        };
        let x = m.wind_axes_to_ned() * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-15);
    }

    #[test]
    fn scales_follow_mil_f_8785c() {
        let p = DrydenParams {
            wind_speed_at_20ft_mps: 15.0,
            altitude_m: 1000.0 * FT,
            airspeed_mps: 10.0,
            wing_span_m: 1.32,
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
            assert_eq!(a.step(), b.step());
        }
        let mut calm = WindModel::calm();
        assert_eq!(calm.step(), Environment::default());
    }

    /// Least-squares slope of `y` on `x` and their correlation coefficient.
    fn slope_and_correlation(x: &[f64], y: &[f64]) -> (f64, f64) {
        let (sxx, syy, sxy) = x.iter().zip(y).fold((0.0, 0.0, 0.0), |(a, b, c), (x, y)| {
            (a + x * x, b + y * y, c + x * y)
        });
        (sxy / sxx, sxy / (sxx * syy).sqrt())
    }

    #[test]
    fn rotational_gusts_are_the_frozen_fields_gradients() {
        // A frozen field flown through at V: q_g is −ẇ_g/V and r_g is +v̇_g/V, each through the
        // filter's lag 1/(1 + T s) (T = 4b/πV for q, 3b/πV for r). Both are rebuilt here from
        // the linear gusts' own derivatives; the filters gave the opposite signs before
        // (slopes −1).
        let p = params();
        let dt = 1e-3;
        let v = p.airspeed_mps;
        let (t_q, t_r) = (
            4.0 * p.wing_span_m / (PI * v),
            3.0 * p.wing_span_m / (PI * v),
        );
        let mut dryden = Dryden::new(p, dt, 7);
        let gusts: Vec<Gust> = (0..200_000).map(|_| dryden.step()).collect();
        let (lag_q, lag_r) = (libm::exp(-dt / t_q), libm::exp(-dt / t_r));
        let (mut zq, mut zr) = (0.0, 0.0);
        let (mut q_ref, mut q, mut r_ref, mut r) = (vec![], vec![], vec![], vec![]);
        for k in 1..gusts.len() {
            let d = (gusts[k].linear_wind_axes_mps - gusts[k - 1].linear_wind_axes_mps) / dt;
            zq = lag_q * zq + (1.0 - lag_q) * (-d.z / v);
            zr = lag_r * zr + (1.0 - lag_r) * (d.y / v);
            if k > 20_000 {
                q_ref.push(zq);
                q.push(gusts[k].rates_body_radps.y);
                r_ref.push(zr);
                r.push(gusts[k].rates_body_radps.z);
            }
        }
        let (slope_q, corr_q) = slope_and_correlation(&q_ref, &q);
        let (slope_r, corr_r) = slope_and_correlation(&r_ref, &r);
        assert!(
            (slope_q - 1.0).abs() < 0.02 && corr_q > 0.99,
            "q: {slope_q} {corr_q}"
        );
        assert!(
            (slope_r - 1.0).abs() < 0.02 && corr_r > 0.99,
            "r: {slope_r} {corr_r}"
        );
    }

    #[test]
    fn the_pitch_gust_rate_gives_the_tails_frozen_gradient_moment() {
        // The tail, l_h behind the C.G., meets a frozen vertical gust field l_h/V later than
        // the C.G.: w_g − (l_h/V) ẇ_g, an angle of attack (l_h/V²) ẇ_g above the C.G.'s, whose
        // lift q̄ η_h S_h a_h Δα_t pitches the nose down about the C.G. The model, given the
        // C.G.'s gust and q_g = −ẇ_g/V, must give that moment.
        use crate::trim::{TrimRequest, trim};
        let aircraft = crate::Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
        let v = t.airspeed_mps;
        let w_dot = 2.0; // m/s², a gust growing downward
        let still = Environment::default();
        let gusty = Environment {
            gust_rates_body_radps: Vector3::new(0.0, -w_dot / v, 0.0),
            ..still
        };
        let m = |env: &Environment| {
            aircraft
                .loads_at_alpha_rate(&t.state, &t.controls, env, 0.0)
                .moment_body_nm
        };
        let dm = m(&gusty) - m(&still);
        let af = aircraft.airframe();
        let ht = &af.horizontal_tail;
        let qbar = 0.5 * aircraft.atmosphere().density_kgpm3(t.state.pos_ned_m.z) * v * v;
        let d_alpha_tail = ht.arm_m * w_dot / (v * v);
        let tail_lift = qbar
            * ht.efficiency
            * ht.chord_m
            * ht.span_m
            * aircraft.aero().tail_lift_slope_per_rad
            * d_alpha_tail;
        let expected = -ht.arm_m * tail_lift;
        assert!(expected < 0.0);
        assert!(
            (dm.y - expected).abs() < 1e-3 * expected.abs(),
            "{} vs {expected}",
            dm.y
        );
    }
}
