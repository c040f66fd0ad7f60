//! Linearisation about a trim, by central differences on the non-singular state, with the
//! attitude perturbed by a body-frame rotation vector δθ (q = q₀ ⊗ exp(δθ/2)), whose rate is
//! δθ̇ = Ω + ½ δθ × Ω to first order. The error state is
//! `[n, e, d, u, v, w, δθx, δθy, δθz, p, q, r, ω_r]` and the inputs `[δa, δe, δr, δt]`;
//! [`linearize_euler`] gives the same system with the attitude as Euler-angle perturbations.

use crate::frames;
use crate::model::{Aircraft, Environment};
use crate::state::{Controls, State};
use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};

/// Number of error-state components.
pub const N_STATE: usize = 13;
/// Number of inputs.
pub const N_INPUT: usize = 4;
/// Names of the error-state components, in order.
pub const STATE_NAMES: [&str; N_STATE] = [
    "n",
    "e",
    "d",
    "u",
    "v",
    "w",
    "dtheta_x",
    "dtheta_y",
    "dtheta_z",
    "p",
    "q",
    "r",
    "rotor_speed",
];
/// Names of the error-state components of [`linearize_euler`], in order, with their units.
pub const EULER_STATE_NAMES: [&str; N_STATE] = [
    "north_m",
    "east_m",
    "down_m",
    "u_mps",
    "v_mps",
    "w_mps",
    "psi_rad",
    "theta_rad",
    "phi_rad",
    "p_radps",
    "q_radps",
    "r_radps",
    "rotor_speed_radps",
];
/// Names of the inputs, in order.
pub const INPUT_NAMES: [&str; N_INPUT] = ["aileron", "elevator", "rudder", "throttle"];

/// ẋ = A x + B u about a trim, in the error state described in the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// State matrix.
    pub a: SMatrix<f64, N_STATE, N_STATE>,
    /// Input matrix.
    pub b: SMatrix<f64, N_STATE, N_INPUT>,
}

fn perturbed(
    x0: &State,
    u0: &Controls,
    dx: &SVector<f64, N_STATE>,
    du: &SVector<f64, N_INPUT>,
) -> (State, Controls) {
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(dx[6], dx[7], dx[8]));
    let q = UnitQuaternion::new_normalize(x0.q_body_to_ned) * rot;
    let state = State {
        pos_ned_m: x0.pos_ned_m + Vector3::new(dx[0], dx[1], dx[2]),
        vel_body_mps: x0.vel_body_mps + Vector3::new(dx[3], dx[4], dx[5]),
        q_body_to_ned: q.into_inner(),
        omega_body_radps: x0.omega_body_radps + Vector3::new(dx[9], dx[10], dx[11]),
        rotor_speed_radps: x0.rotor_speed_radps + dx[12],
    };
    let controls = Controls {
        aileron_rad: u0.aileron_rad + du[0],
        elevator_rad: u0.elevator_rad + du[1],
        rudder_rad: u0.rudder_rad + du[2],
        throttle: u0.throttle + du[3],
    };
    (state, controls)
}

fn error_rate(
    aircraft: &Aircraft,
    x0: &State,
    u0: &Controls,
    dx: &SVector<f64, N_STATE>,
    du: &SVector<f64, N_INPUT>,
) -> SVector<f64, N_STATE> {
    let (state, controls) = perturbed(x0, u0, dx, du);
    let d = aircraft.derivative(&state, &controls, &Environment::default());
    let dtheta = Vector3::new(dx[6], dx[7], dx[8]);
    let att_rate = state.omega_body_radps + dtheta.cross(&state.omega_body_radps) * 0.5;
    let mut out = SVector::<f64, N_STATE>::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&d.pos_ned_m);
    out.fixed_rows_mut::<3>(3).copy_from(&d.vel_body_mps);
    out.fixed_rows_mut::<3>(6).copy_from(&att_rate);
    out.fixed_rows_mut::<3>(9).copy_from(&d.omega_body_radps);
    out[12] = d.rotor_speed_radps;
    out
}

/// Linearises the aircraft about a state and commands (central differences).
pub fn linearize(aircraft: &Aircraft, state: &State, controls: &Controls) -> Linearization {
    let mut a = SMatrix::<f64, N_STATE, N_STATE>::zeros();
    let mut b = SMatrix::<f64, N_STATE, N_INPUT>::zeros();
    let zu = SVector::<f64, N_INPUT>::zeros();
    let zx = SVector::<f64, N_STATE>::zeros();
    for j in 0..N_STATE {
        let h = if j == 12 { 1e-3 } else { 1e-6 };
        let mut e = zx;
        e[j] = h;
        let col = (error_rate(aircraft, state, controls, &e, &zu)
            - error_rate(aircraft, state, controls, &(-e), &zu))
            / (2.0 * h);
        a.set_column(j, &col);
    }
    for j in 0..N_INPUT {
        let h = 1e-6;
        let mut e = zu;
        e[j] = h;
        let col = (error_rate(aircraft, state, controls, &zx, &e)
            - error_rate(aircraft, state, controls, &zx, &(-e)))
            / (2.0 * h);
        b.set_column(j, &col);
    }
    Linearization { a, b }
}

/// [`linearize`] with the attitude as Euler-angle perturbations δη = X(η₀)⁻¹ δθ: the state
/// `[n, e, d, u, v, w, ψ, θ, φ, p, q, r, ω_r]` (a similarity transform of the attitude
/// block, so the eigenvalues are [`linearize`]'s), the inputs `[δa, δe, δr, δt]`.
pub fn linearize_euler(aircraft: &Aircraft, state: &State, controls: &Controls) -> Linearization {
    let lin = linearize(aircraft, state, controls);
    // δη = X⁻¹ δθ on the attitude block: z = T δx.
    let x = frames::euler_rates_to_body(&state.euler());
    let x_inv = x.try_inverse().unwrap_or_else(nalgebra::Matrix3::identity);
    let mut t = SMatrix::<f64, N_STATE, N_STATE>::identity();
    let mut t_inv = t;
    t.fixed_view_mut::<3, 3>(6, 6).copy_from(&x_inv);
    t_inv.fixed_view_mut::<3, 3>(6, 6).copy_from(&x);
    Linearization {
        a: t * lin.a * t_inv,
        b: t * lin.b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::{TrimRequest, trim};

    #[test]
    fn linearization_error_is_second_order() {
        // The nonlinear response to a perturbation differs from A δx by O(|δx|²).
        let ac = Aircraft::default();
        let t = trim(&ac, &TrimRequest::level(9.0)).unwrap();
        let lin = linearize(&ac, &t.state, &t.controls);
        let mut dx = SVector::<f64, N_STATE>::zeros();
        dx[3] = 0.1;
        dx[4] = 0.1;
        dx[5] = -0.1;
        dx[7] = 0.01;
        dx[10] = 0.02;
        let zu = SVector::<f64, N_INPUT>::zeros();
        let base = error_rate(&ac, &t.state, &t.controls, &SVector::zeros(), &zu);
        let err = |k: f64| {
            let d = dx * k;
            (error_rate(&ac, &t.state, &t.controls, &d, &zu) - base - lin.a * d).norm()
        };
        let (e1, e2) = (err(1.0), err(0.1));
        assert!(e1 / e2 > 50.0 && e1 / e2 < 200.0, "{e1} / {e2}");
        assert!(e2 < 1e-2 * (lin.a * dx * 0.1).norm());
    }
}
