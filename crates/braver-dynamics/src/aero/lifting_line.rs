//! The wing's span loadings by Prandtl's lifting line, solved by Glauert's Fourier series at
//! Multhopp's stations (Glauert, *The Elements of Aerofoil and Airscrew Theory*, 1926, ch. XI;
//! Multhopp, Luftfahrtforschung 15, 1938; as in Katz & Plotkin §8.1 and Anderson,
//! *Fundamentals of Aerodynamics* §5.3).
//!
//! With y = −(b/2) cos θ and the circulation Γ(θ) = 2 b V Σ Aₙ sin nθ, the monoplane equation
//! Σ Aₙ sin nθ (n μ + sin θ) = μ α(θ) sin θ, μ = a₀ c(θ) / 4b, holds at the stations
//! θᵢ = iπ/(N + 1). The downwash is w = V Σ n Aₙ sin nθ / sin θ, the section lift ρ V Γ, and its
//! force along x is ρ Γ (p y − w): the lift is normal to the local air, which the roll rate
//! tilts by p y / V and the trailing vortices by −w / V (the induced drag).
//!
//! Four loadings give the lateral derivatives of the wing, each linear in its rate (p̂ = pb/2V,
//! r̂ = rb/2V) about the loading of lift:
//! - roll rate: α = p̂ η (η = 2y/b), so C_lp; the yaw of the tilted lift, C_np ∝ C_L;
//! - yaw rate: each section meets the air at V (1 − r̂ η), which scales its circulation's
//!   forcing and its lift, C_lr ∝ C_L, and tilts no lift but moves the induced drag, C_nr ∝ C_L²;
//! - sideslip on dihedral panels: α = ±Γ β outboard of the break, C_lβ.
//!
//! The matrix depends on the planform alone: it is factored once, and the airframe's
//! coefficients are computed once per airframe, never in the step.

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Fourier terms (and stations) of the solution. Integrals of smooth loadings converge far
/// faster than this needs; the dihedral break's step in α sets it (the elliptic wing's closed
/// forms are met to 0.3 % with it, see the tests).
pub const TERMS: usize = 31;

/// Midpoint quadrature points in θ for the loads' integrals (their integrands are trigonometric
/// polynomials of degree up to 2·TERMS + 2, which this many midpoints integrate exactly).
const QUADRATURE: usize = 4 * TERMS;

/// The lateral derivatives of a wing by lifting line, per radian and per p̂, r̂.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpanLoadings {
    /// Lift slope of the wing, 1/rad.
    pub lift_slope_per_rad: f64,
    /// Span efficiency of the loading of lift, C_L² / (π A C_Di).
    pub span_efficiency: f64,
    /// Roll damping C_lp, per p̂.
    pub c_roll_p: f64,
    /// Dihedral effect of the panels with dihedral C_lβ, 1/rad.
    pub c_roll_beta: f64,
    /// Roll due to yaw rate per unit lift coefficient, C_lr / C_L.
    pub c_roll_r_per_c_lift: f64,
    /// Yaw due to roll rate per unit lift coefficient, C_np / C_L.
    pub c_yaw_p_per_c_lift: f64,
    /// Induced yaw damping per squared lift coefficient, C_nr / C_L².
    pub c_yaw_r_per_c_lift_squared: f64,
}

/// sin θ, 2 sin 2θ, …, sin Nθ by the recurrence sin (n+1)θ = 2 cos θ sin nθ − sin (n−1)θ (one
/// sine and one cosine per angle, not N: the solver runs once per airframe, also in Monte
/// Carlo campaigns of thousands).
fn sines(theta: f64, out: &mut [f64]) {
    let (s1, c1) = libm::sincos(theta);
    let (mut prev, mut cur) = (0.0, s1);
    for v in out.iter_mut() {
        *v = cur;
        let next = 2.0 * c1 * cur - prev;
        prev = cur;
        cur = next;
    }
}

/// An unswept wing's planform for the lifting line.
#[derive(Debug, Clone)]
pub struct LiftingLine {
    span_m: f64,
    area_m2: f64,
    /// μ = a₀ c / 4b at each station.
    mu: Vec<f64>,
    /// η = −cos θ of each station.
    eta: Vec<f64>,
    /// sin θ of each station.
    sin_theta: Vec<f64>,
    matrix: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// sin nθ at each quadrature point, row by row.
    quadrature_sines: Vec<f64>,
}

/// One loading at the quadrature points: Γ / (2 b V) and w / V.
struct Loading {
    gamma: Vec<f64>,
    downwash: Vec<f64>,
}

/// The quadrature points θ_k = (k + ½) π / QUADRATURE.
fn quadrature_theta(k: usize) -> f64 {
    (k as f64 + 0.5) * PI / QUADRATURE as f64
}

impl LiftingLine {
    /// The planform of span `span_m` and area `area_m2` with chord `chord_m(η)` at η = 2y/b
    /// ∈ [−1, 1], of section lift slope `section_slope_per_rad`.
    pub fn new(
        span_m: f64,
        area_m2: f64,
        section_slope_per_rad: f64,
        chord_m: impl Fn(f64) -> f64,
    ) -> Self {
        let n = TERMS;
        let mut row = vec![0.0; n];
        let mut m = DMatrix::zeros(n, n);
        let (mut mu, mut eta, mut sin_theta) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let theta = (i + 1) as f64 * PI / (n + 1) as f64;
            sines(theta, &mut row);
            eta[i] = -libm::cos(theta);
            sin_theta[i] = row[0];
            mu[i] = section_slope_per_rad * chord_m(eta[i]) / (4.0 * span_m);
            for (k, sn) in row.iter().enumerate() {
                m[(i, k)] = sn * ((k + 1) as f64 * mu[i] + row[0]);
            }
        }
        let mut quadrature_sines = vec![0.0; QUADRATURE * n];
        for (k, chunk) in quadrature_sines.chunks_mut(n).enumerate() {
            sines(quadrature_theta(k), chunk);
        }
        Self {
            span_m,
            area_m2,
            mu,
            eta,
            sin_theta,
            matrix: m.lu(),
            quadrature_sines,
        }
    }

    /// The loading of an angle-of-attack distribution α(η), rad, and its A₁ and Σ n Aₙ².
    fn solve(&self, alpha_rad: impl Fn(f64) -> f64) -> (Loading, f64, f64) {
        self.solve_stations(|i| alpha_rad(self.eta[i]))
    }

    /// The loading of α given at each station by its index.
    fn solve_stations(&self, alpha_rad: impl Fn(usize) -> f64) -> (Loading, f64, f64) {
        let rhs = DVector::from_iterator(
            TERMS,
            (0..TERMS).map(|i| self.mu[i] * alpha_rad(i) * self.sin_theta[i]),
        );
        // The matrix is non-singular for any positive chord (its Fourier form is diagonally
        // dominant); a zero loading is the safe answer should it not be.
        let a = self
            .matrix
            .solve(&rhs)
            .unwrap_or_else(|| DVector::zeros(TERMS));
        let mut loading = Loading {
            gamma: vec![0.0; QUADRATURE],
            downwash: vec![0.0; QUADRATURE],
        };
        for (k, row) in self.quadrature_sines.chunks(TERMS).enumerate() {
            let (mut g, mut w) = (0.0, 0.0);
            for (j, (sn, an)) in row.iter().zip(a.iter()).enumerate() {
                g += an * sn;
                w += (j + 1) as f64 * an * sn;
            }
            loading.gamma[k] = g;
            loading.downwash[k] = w / row[0];
        }
        let induced = a
            .iter()
            .enumerate()
            .map(|(j, an)| (j + 1) as f64 * an * an)
            .sum();
        (loading, a[0], induced)
    }

    fn aspect_ratio(&self) -> f64 {
        self.span_m * self.span_m / self.area_m2
    }

    /// C_l of a section lift l = ρ V² 2b g(θ): C_l = −(1/q̄Sb) ∫ y l dy = (b²/S) ∫ cos θ sin θ g dθ,
    /// by the midpoint rule over the quadrature points (`g` takes the point's index and η).
    fn roll(&self, g: impl Fn(usize, f64) -> f64) -> f64 {
        let h = PI / QUADRATURE as f64;
        let sum: f64 = (0..QUADRATURE)
            .map(|k| {
                let (s, c) = libm::sincos(quadrature_theta(k));
                c * s * g(k, -c)
            })
            .sum();
        self.aspect_ratio() * sum * h
    }

    /// The wing's lateral derivatives, with dihedral `dihedral_rad` outboard of
    /// η₁ = `dihedral_start_span_fraction`.
    pub fn span_loadings(
        &self,
        dihedral_rad: f64,
        dihedral_start_span_fraction: f64,
    ) -> SpanLoadings {
        let ar = self.aspect_ratio();
        // Lift: a uniform 1 rad (an untwisted wing; its loading at any C_L is this one scaled).
        let (lift, a1, induced) = self.solve(|_| 1.0);
        let c_lift = PI * ar * a1;
        // Roll rate: α = p̂ η.
        let (roll, _, _) = self.solve(|eta| eta);
        // Yaw rate: a section meets the air at V (1 − r̂ η): the forcing −α η per unit r̂.
        let (yaw, _, _) = self.solve(|eta| -eta);
        // Sideslip on the dihedral panels: α = Γ β sign η for |η| > η₁. A step in α between two
        // stations would sit at one of them, up to half a station off (5 % of C_lβ at η₁ = 0.6);
        // each station takes the share of its cell (θ ± π/2(N + 1)) that lies outboard of the
        // break instead, which places the break between stations.
        let half_cell = 0.5 * PI / (TERMS + 1) as f64;
        let theta_break = libm::acos(dihedral_start_span_fraction.clamp(0.0, 1.0));
        let (dihedral, _, _) = self.solve_stations(|i| {
            let theta = (i + 1) as f64 * 2.0 * half_cell;
            // Distance from the nearer tip in θ (θ = 0 is the left tip, π the right).
            let from_tip = theta.min(PI - theta);
            let outboard =
                ((theta_break - (from_tip - half_cell)) / (2.0 * half_cell)).clamp(0.0, 1.0);
            // The middle station (η = 0 to round-off) is on neither panel.
            let side = if self.eta[i].abs() < 1e-9 {
                0.0
            } else {
                self.eta[i].signum()
            };
            dihedral_rad * side * outboard
        });
        let c_roll_p = self.roll(|k, _| roll.gamma[k]);
        let c_roll_beta = self.roll(|k, _| dihedral.gamma[k]);
        // C_lr: the loading of the forcing, and the lift's share of the local dynamic pressure:
        // ρ V (1 − r̂ η) Γ, −η Γ₀ more per r̂.
        let c_roll_r = self.roll(|k, eta| yaw.gamma[k] - eta * lift.gamma[k]);
        // C_np: F_x = ρ Γ (p y − w) linearised, Γ₀ (η − Δw) − ΔΓ w₀ per p̂; N = −∫ y F_x dy has
        // the form of the rolling moment.
        let c_yaw_p = self.roll(|k, eta| {
            lift.gamma[k] * (eta - roll.downwash[k]) - roll.gamma[k] * lift.downwash[k]
        });
        // C_nr (induced): F_x = −ρ Γ w linearised, −(ΔΓ w₀ + Γ₀ Δw) per r̂.
        let c_yaw_r =
            self.roll(|k, _| -(yaw.gamma[k] * lift.downwash[k] + lift.gamma[k] * yaw.downwash[k]));
        SpanLoadings {
            lift_slope_per_rad: c_lift,
            span_efficiency: c_lift * c_lift / (PI * ar * PI * ar * induced),
            c_roll_p,
            c_roll_beta,
            c_roll_r_per_c_lift: c_roll_r / c_lift,
            c_yaw_p_per_c_lift: c_yaw_p / c_lift,
            c_yaw_r_per_c_lift_squared: c_yaw_r / (c_lift * c_lift),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An elliptic wing of aspect ratio `ar` and section slope a₀, span 1 m.
    fn elliptic(ar: f64, a0: f64) -> LiftingLine {
        let b = 1.0;
        let s = b * b / ar;
        let c0 = 4.0 * s / (PI * b);
        LiftingLine::new(b, s, a0, |eta| c0 * (1.0 - eta * eta).max(0.0).sqrt())
    }

    #[test]
    fn the_elliptic_wing_meets_its_closed_forms() {
        // The elliptic wing's loadings are single Fourier terms, so its derivatives are closed
        // forms in μ₀ = a₀ / (π A) (derived from the same equation by hand):
        //   C_Lα = a₀ / (1 + μ₀),                 C_lp = −(a₀/8) / (1 + 2μ₀),
        //   C_lr / C_L = (1/8) [1 + (1 + μ₀)/(1 + 2μ₀)],   C_np / C_L = −(1/8) (1 − μ₀)/(1 + 2μ₀),
        //   C_nr / C_L² = −(3 / 8πA) (1 + μ₀)/(1 + 2μ₀),
        //   C_lβ = −(2/3π) a₀ Γ (1 − η₁²)^{3/2} / (1 + 2μ₀) for dihedral Γ outboard of η₁.
        // At a₀ = 2π, A = 6: C_lp = −0.4712 (= −πA / 4(A + 4), the textbook value).
        for (ar, a0) in [(6.0, 2.0 * PI), (6.0, 5.9), (10.0, 5.9), (4.0, 6.0)] {
            let mu = a0 / (PI * ar);
            let gamma = 0.1;
            for eta1 in [0.0, 0.6] {
                let l = elliptic(ar, a0).span_loadings(gamma, eta1);
                let close = |got: f64, want: f64, tol: f64, what: &str| {
                    assert!(
                        (got / want - 1.0).abs() < tol,
                        "A {ar} a0 {a0} η₁ {eta1} {what}: {got} vs {want}"
                    );
                };
                close(l.lift_slope_per_rad, a0 / (1.0 + mu), 1e-9, "C_Lα");
                close(l.span_efficiency, 1.0, 1e-9, "e");
                close(l.c_roll_p, -(a0 / 8.0) / (1.0 + 2.0 * mu), 1e-9, "C_lp");
                close(
                    l.c_roll_r_per_c_lift,
                    (1.0 + (1.0 + mu) / (1.0 + 2.0 * mu)) / 8.0,
                    1e-9,
                    "C_lr/C_L",
                );
                close(
                    l.c_yaw_p_per_c_lift,
                    -(1.0 - mu) / (1.0 + 2.0 * mu) / 8.0,
                    1e-9,
                    "C_np/C_L",
                );
                close(
                    l.c_yaw_r_per_c_lift_squared,
                    -3.0 / (8.0 * PI * ar) * (1.0 + mu) / (1.0 + 2.0 * mu),
                    1e-9,
                    "C_nr/C_L²",
                );
                // The dihedral's step in α: within 0.3 % with 31 terms (the series of a
                // step converges slowly).
                let want = -2.0 / (3.0 * PI) * a0 * gamma * libm::pow(1.0 - eta1 * eta1, 1.5)
                    / (1.0 + 2.0 * mu);
                close(l.c_roll_beta, want, 3e-3, "C_lβ");
            }
        }
        let textbook = elliptic(6.0, 2.0 * PI).span_loadings(0.0, 0.0).c_roll_p;
        assert!((textbook + PI * 6.0 / 40.0).abs() < 1e-9, "{textbook}");
    }

    #[test]
    fn a_rectangular_wing_damps_roll_more_than_an_elliptic_one_and_less_than_strips() {
        // The rectangular wing carries more of its lift near the tips than the elliptic wing:
        // more roll damping than −(a₀/8)/(1 + 2μ₀), less than strip theory's −a₀/6; its span
        // efficiency is below 1 (Glauert's δ ≈ 0.05 at A = 6).
        let (ar, a0) = (6.0, 5.9);
        let rect = LiftingLine::new(1.0, 1.0 / ar, a0, |_| 1.0 / ar).span_loadings(0.0, 0.0);
        let ell = elliptic(ar, a0).span_loadings(0.0, 0.0);
        assert!(
            rect.c_roll_p < ell.c_roll_p && rect.c_roll_p > -a0 / 6.0,
            "{rect:?}"
        );
        assert!(
            rect.span_efficiency > 0.93 && rect.span_efficiency < 0.97,
            "{rect:?}"
        );
        assert!(rect.lift_slope_per_rad < ell.lift_slope_per_rad);
    }
}
