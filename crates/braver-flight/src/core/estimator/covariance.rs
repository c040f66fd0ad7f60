//! The covariance prediction of the error-state filter, sparse and in place.

use super::{ACCEL_BIAS_WALK, Estimator, N, PITOT_SCALE_WALK, idx};
use nalgebra::{SMatrix, Vector3};

impl Estimator {
    /// P ← Φ P Φᵀ + Q for Φ = I + G, where G (F dt and the Gauss–Markov decay) touches only
    /// the position, velocity and GPS-error rows: position ← dt · velocity, velocity ←
    /// `dv_datt` · attitude + `dv_dbias` · accel bias, GPS error ← (decay − 1) · itself.
    ///
    /// In place and by those rows and columns only (the dense 16×16 products did 8192
    /// multiplications for ~600 that matter): first B = P Φᵀ column by column (the columns of
    /// the column-major storage are contiguous), then Φ B row by row, each in the order that
    /// reads only rows or columns not yet changed (position before velocity, whose sources,
    /// the attitude and the bias, never change). Only the 9 changed rows are then symmetrised
    /// and Q is diagonal. A test checks the result against the dense Φ P Φᵀ + Q.
    pub(super) fn propagate_covariance(
        &mut self,
        dt_s: f64,
        decay: f64,
        dv_datt: &SMatrix<f64, 3, 3>,
        dv_dbias: &Vector3<f64>,
    ) {
        let c = self.config;
        let m = self.markov_sigma();
        let p = self.p.as_mut_slice();
        let col = |c: usize| c * N;
        // B = P Φᵀ: column j of B is Σ_k Φ[j, k] · column k of P.
        for k in 0..3 {
            let (pos, vel) = (idx::POS + k, idx::VEL + k);
            for r in 0..N {
                p[col(pos) + r] += dt_s * p[col(vel) + r];
            }
        }
        for k in 0..3 {
            let vel = idx::VEL + k;
            let (a0, a1, a2, b) = (
                dv_datt[(k, 0)],
                dv_datt[(k, 1)],
                dv_datt[(k, 2)],
                dv_dbias[k],
            );
            for r in 0..N {
                p[col(vel) + r] += a0 * p[col(idx::ATT) + r]
                    + a1 * p[col(idx::ATT + 1) + r]
                    + a2 * p[col(idx::ATT + 2) + r]
                    + b * p[col(idx::ACCEL_BIAS_Z) + r];
            }
        }
        for k in 0..3 {
            let gb = idx::GPS_BIAS + k;
            for r in 0..N {
                p[col(gb) + r] *= decay;
            }
        }
        // Φ B: row i of the result is Σ_k Φ[i, k] · row k of B.
        for k in 0..3 {
            let (pos, vel) = (idx::POS + k, idx::VEL + k);
            for c in 0..N {
                p[col(c) + pos] += dt_s * p[col(c) + vel];
            }
        }
        for k in 0..3 {
            let vel = idx::VEL + k;
            let (a0, a1, a2, b) = (
                dv_datt[(k, 0)],
                dv_datt[(k, 1)],
                dv_datt[(k, 2)],
                dv_dbias[k],
            );
            for c in 0..N {
                let base = col(c);
                p[base + vel] += a0 * p[base + idx::ATT]
                    + a1 * p[base + idx::ATT + 1]
                    + a2 * p[base + idx::ATT + 2]
                    + b * p[base + idx::ACCEL_BIAS_Z];
            }
        }
        for k in 0..3 {
            let gb = idx::GPS_BIAS + k;
            for c in 0..N {
                p[col(c) + gb] *= decay;
            }
        }
        // The rows and columns that changed, made exactly symmetric; the others are untouched.
        for i in (idx::POS..idx::WIND).chain(idx::GPS_BIAS..N) {
            for j in 0..N {
                let m = 0.5 * (p[col(j) + i] + p[col(i) + j]);
                p[col(j) + i] = m;
                p[col(i) + j] = m;
            }
        }
        let q_markov = |k: usize| m[k] * m[k] * (1.0 - decay * decay);
        let attitude_walk = [
            c.tilt_walk_rad_per_rt_s,
            c.tilt_walk_rad_per_rt_s,
            c.heading_walk_rad_per_rt_s,
        ];
        for k in 0..3 {
            p[col(idx::VEL + k) + idx::VEL + k] += c.accel_noise_mps2_per_rt_hz.powi(2) * dt_s;
            p[col(idx::ATT + k) + idx::ATT + k] += attitude_walk[k].powi(2) * dt_s;
            p[col(idx::GPS_BIAS + k) + idx::GPS_BIAS + k] += q_markov(k);
        }
        for k in 0..2 {
            p[col(idx::WIND + k) + idx::WIND + k] += c.wind_walk_mps_per_rt_s.powi(2) * dt_s;
        }
        p[col(idx::ACCEL_BIAS_Z) + idx::ACCEL_BIAS_Z] += ACCEL_BIAS_WALK.powi(2) * dt_s;
        p[col(idx::PITOT_SCALE) + idx::PITOT_SCALE] += PITOT_SCALE_WALK.powi(2) * dt_s;
        p[col(idx::BARO_BIAS) + idx::BARO_BIAS] += c.baro_bias_walk_m_per_rt_s.powi(2) * dt_s;
        // Without fixes the Gauss–Markov terms decay geometrically; flushed before they turn
        // subnormal, whose arithmetic is tens of times slower (a real-time hazard after hours
        // of dead reckoning, and what a long benchmark of predictions alone would time). Only
        // the GPS-error rows and columns decay.
        for k in idx::GPS_BIAS..N {
            for j in 0..N {
                if p[col(j) + k].abs() < 1e-150 {
                    p[col(j) + k] = 0.0;
                    p[col(k) + j] = 0.0;
                }
            }
        }
    }
}
