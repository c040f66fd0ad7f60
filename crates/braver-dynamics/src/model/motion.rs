//! The equations of motion (paper eqs. (4)–(9)): the Newton–Euler form on the quaternion
//! state that the simulator integrates, ṗ = R ν, ν̇ = F/m + Rᵀ g e_z − Ω × ν, q̇ = ½ q ⊗ Ω,
//! I Ω̇ = Γ − Ω × I Ω; the paper's Euler–Lagrange form m ξ̈ = R F + m g e_z (4) and
//! M(η) η̈ + C(η, η̇) η̇ = X(η)ᵀ Γ (9), the paper-faithful reference; and the RK4 step.

use super::Aircraft;
use super::Environment;
use super::loads::HeldInputs;
use crate::airframe::Airframe;
use crate::atmosphere::G0_MPS2;
use crate::error::DynamicsError;
use crate::frames::{self, Euler};
use crate::rk4::rk4_step;
use crate::state::{Controls, State, zero_if_finite3};
use nalgebra::{Matrix3, Quaternion, Vector3};

impl Aircraft {
    /// The time derivative of the state (Newton–Euler form on the quaternion state).
    pub fn derivative(&self, state: &State, controls: &Controls, env: &Environment) -> State {
        self.derivative_held(state, &self.held_inputs(state, controls, env))
    }

    #[inline(always)]
    pub(super) fn derivative_held(&self, state: &State, held: &HeldInputs) -> State {
        let rot = rotation_body_to_ned(&state.q_body_to_ned);
        let loads = self.loads_core(state, held, &rot, None);
        let q = state.q_body_to_ned;
        let nu = state.vel_body_mps;
        let om = state.omega_body_radps;
        // Rᵀ (0, 0, g): the third row of R.
        let gravity_body = Vector3::new(rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]) * G0_MPS2;
        State {
            pos_ned_m: rot * nu,
            vel_body_mps: loads.force_body_n * self.inv_mass_per_kg + gravity_body - om.cross(&nu),
            // nalgebra's general product measured faster here than one written out without the
            // zero real part.
            q_body_to_ned: q * Quaternion::from_imag(om) * 0.5,
            omega_body_radps: self
                .inertia_xz
                .angular_acceleration(&om, &loads.moment_body_nm),
            rotor_speed_radps: loads.rotor_accel_radps2,
        }
    }

    /// The paper's Euler–Lagrange accelerations (ξ̈ in NED, η̈) at a state given in generalised
    /// coordinates: position ξ, NED velocity ξ̇, Euler angles η, Euler rates η̇, rotor speed.
    #[allow(clippy::too_many_arguments)]
    pub fn euler_lagrange_accelerations(
        &self,
        xi_ned_m: &Vector3<f64>,
        xi_dot_ned_mps: &Vector3<f64>,
        eta: &Euler,
        eta_dot: &Euler,
        rotor_speed_radps: f64,
        controls: &Controls,
        env: &Environment,
    ) -> (Vector3<f64>, Euler) {
        let r = frames::r_body_to_ned(eta);
        let x = frames::euler_rates_to_body(eta);
        let state = State::from_euler(
            *xi_ned_m,
            r.transpose() * xi_dot_ned_mps,
            eta,
            x * eta_dot,
            rotor_speed_radps,
        );
        let loads = self.loads(&state, controls, env);
        let m = self.mass_kg();
        // (4): m ξ̈ = R (F_p + F_a) + m g e_z.
        let xi_ddot = (r * loads.force_body_n) / m + Vector3::new(0.0, 0.0, G0_MPS2);
        // (9): M η̈ + C η̇ = Xᵀ Γ.
        let mass_matrix = frames::euler_inertia(&self.inertia, eta);
        let tau = x.transpose() * loads.moment_body_nm
            - frames::coriolis(&self.inertia, eta, eta_dot) * eta_dot;
        let eta_ddot = mass_matrix
            .lu()
            .solve(&tau)
            .unwrap_or_else(|| Vector3::repeat(f64::NAN));
        (xi_ddot, eta_ddot)
    }

    /// One RK4 step of `dt` seconds from time `t_s`, with commands and air held over the step.
    ///
    /// The quaternion is re-normalised after the step. A non-finite input or result stops with
    /// [`DynamicsError::Diverged`] carrying the last finite state.
    pub fn step(
        &self,
        t_s: f64,
        state: &State,
        controls: &Controls,
        env: &Environment,
        dt_s: f64,
    ) -> Result<State, DynamicsError> {
        let diverged = |what| DynamicsError::Diverged {
            time_s: t_s,
            what,
            last_good: Box::new(*state),
        };
        // Checked before the step: a NaN throttle would otherwise read as "ESC off".
        if !controls.is_finite() {
            return Err(diverged("non-finite controls"));
        }
        let wind = &env.wind_ned_mps;
        let gust = &env.gust_rates_body_radps;
        if zero_if_finite3(wind) + zero_if_finite3(gust) != 0.0 {
            return Err(diverged("non-finite wind"));
        }
        // The clamped surfaces, their moments per pascal and the wind are the same in all four
        // stages: work them out once.
        let held = self.held_inputs(state, controls, env);
        let next = rk4_step(
            |_t, x: &State| self.derivative_held(x, &held),
            t_s,
            state,
            dt_s,
        )
        .normalized();
        if next.is_finite() {
            return Ok(next);
        }
        // A non-finite state gives a non-finite result: only then find out which it was.
        if !state.is_finite() {
            return Err(diverged("non-finite state"));
        }
        Err(diverged("the step produced a non-finite state"))
    }
}

/// The rotation body → NED of the unit quaternion q / |q| as a matrix, without forming |q|: the
/// RK4 stages carry quaternions that are not exactly unit, and R = I + 2 (w v̂ + v̂²) / |q|² is
/// the rotation of the normalised one.
#[inline]
pub fn rotation_body_to_ned(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let n2 = w * w + x * x + y * y + z * z;
    let s = if n2 > 0.0 { 2.0 / n2 } else { 0.0 };
    // s (x x), not (s x) x: the products form while the division runs.
    let (xx, yy, zz) = (s * (x * x), s * (y * y), s * (z * z));
    let (xy, xz, yz) = (s * (x * y), s * (x * z), s * (y * z));
    let (wx, wy, wz) = (s * (w * x), s * (w * y), s * (w * z));
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// Newton–Euler rigid-body derivative for a body force (no gravity) and moment; gravity is
/// added here. The rotor-speed component of the result is zero.
pub fn rigid_body_derivative(
    mass_kg: f64,
    inertia: &Matrix3<f64>,
    inertia_inv: &Matrix3<f64>,
    state: &State,
    force_body_n: &Vector3<f64>,
    moment_body_nm: &Vector3<f64>,
) -> State {
    let rot = rotation_body_to_ned(&state.q_body_to_ned);
    let q = state.q_body_to_ned;
    let nu = state.vel_body_mps;
    let om = state.omega_body_radps;
    // Rᵀ (0, 0, g): the third row of R.
    let gravity_body = Vector3::new(rot[(2, 0)], rot[(2, 1)], rot[(2, 2)]) * G0_MPS2;
    let q_dot = q * Quaternion::from_imag(om) * 0.5;
    State {
        pos_ned_m: rot * nu,
        vel_body_mps: force_body_n / mass_kg + gravity_body - om.cross(&nu),
        q_body_to_ned: q_dot,
        omega_body_radps: inertia_inv * (moment_body_nm - om.cross(&(inertia * om))),
        rotor_speed_radps: 0.0,
    }
}

/// The inertia tensor of an airplane symmetric about its x–z plane, I = [[A, 0, −E], [0, B, 0],
/// [−E, 0, C]] (the only kind an airframe file describes), and its inverse in closed form:
/// Euler's equation I Ω̇ = Γ − Ω × I Ω then costs a third of the general 3 × 3 products.
#[derive(Debug, Clone, Copy)]
pub(super) struct XzInertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    ixz: f64,
    /// I⁻¹ = [[C/Δ, 0, E/Δ], [0, 1/B, 0], [E/Δ, 0, A/Δ]], Δ = AC − E².
    inv_xx: f64,
    inv_yy: f64,
    inv_zz: f64,
    inv_xz: f64,
}

impl XzInertia {
    pub(super) fn new(airframe: &Airframe) -> Self {
        let m = &airframe.mass;
        let (a, b, c, e) = (m.ixx_kgm2, m.iyy_kgm2, m.izz_kgm2, m.ixz_kgm2);
        // A validated airframe has a positive-definite tensor, so Δ > 0 and B > 0.
        let det = a * c - e * e;
        Self {
            ixx: a,
            iyy: b,
            izz: c,
            ixz: e,
            inv_xx: c / det,
            inv_yy: 1.0 / b,
            inv_zz: a / det,
            inv_xz: e / det,
        }
    }

    /// Ω̇ = I⁻¹ (Γ − Ω × I Ω), rad/s².
    #[inline(always)]
    pub(super) fn angular_acceleration(
        &self,
        om: &Vector3<f64>,
        moment_nm: &Vector3<f64>,
    ) -> Vector3<f64> {
        let h = Vector3::new(
            self.ixx * om.x - self.ixz * om.z,
            self.iyy * om.y,
            self.izz * om.z - self.ixz * om.x,
        );
        let m = moment_nm - om.cross(&h);
        Vector3::new(
            self.inv_xx * m.x + self.inv_xz * m.z,
            self.inv_yy * m.y,
            self.inv_xz * m.x + self.inv_zz * m.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::test_rng::Rng;

    use crate::frames::euler_rates_to_body_dot;

    #[test]
    fn the_plane_symmetric_inertia_solves_eulers_equation_as_the_full_tensor_does() {
        // A large product of inertia, so that a sign or a swapped entry shows.
        let mut af = Airframe::default();
        af.mass.ixz_kgm2 = 0.4 * af.mass.ixx_kgm2.min(af.mass.izz_kgm2);
        let inertia = af.inertia_body();
        let inverse = inertia.try_inverse().expect("positive definite");
        let xz = XzInertia::new(&af);
        let mut rng = Rng(7);
        for _ in 0..100 {
            let om = rng.vec(-5.0, 5.0);
            let moment = rng.vec(-2.0, 2.0);
            let full = inverse * (moment - om.cross(&(inertia * om)));
            let fast = xz.angular_acceleration(&om, &moment);
            assert!(
                (fast - full).norm() <= 1e-12 * full.norm(),
                "{fast} vs {full}"
            );
        }
    }

    #[test]
    fn euler_lagrange_and_newton_euler_agree() {
        let ac = Aircraft::default();
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        for _ in 0..200 {
            let eta = Vector3::new(
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.4, 1.4),
                rng.uniform(-3.0, 3.0),
            );
            let eta_dot = rng.vec(-2.0, 2.0);
            let xi = rng.vec(-100.0, 100.0);
            let r = frames::r_body_to_ned(&eta);
            let nu = Vector3::new(
                rng.uniform(4.0, 20.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 3.0),
            );
            let xi_dot = r * nu;
            let rotor = rng.uniform(0.0, 900.0);
            let (controls, env) = rng.controls_and_air();
            let (xi_ddot, eta_ddot) = ac
                .euler_lagrange_accelerations(&xi, &xi_dot, &eta, &eta_dot, rotor, &controls, &env);

            let x = frames::euler_rates_to_body(&eta);
            let state = State::from_euler(xi, nu, &eta, x * eta_dot, rotor);
            let dot = ac.derivative(&state, &controls, &env);
            let omega = state.omega_body_radps;
            let xi_ddot_ne = r * (dot.vel_body_mps + omega.cross(&nu));
            let eta_ddot_ne = x
                .lu()
                .solve(&(dot.omega_body_radps - euler_rates_to_body_dot(&eta, &eta_dot) * eta_dot))
                .unwrap();
            let scale = 1.0 + xi_ddot.norm();
            assert!(
                (xi_ddot - xi_ddot_ne).norm() < 1e-9 * scale,
                "{xi_ddot} vs {xi_ddot_ne}"
            );
            let scale = 1.0 + eta_ddot.norm();
            assert!(
                (eta_ddot - eta_ddot_ne).norm() < 1e-9 * scale,
                "{eta_ddot} vs {eta_ddot_ne}"
            );
        }
    }

    fn torque_free(
        inertia: Matrix3<f64>,
        omega0: Vector3<f64>,
        seconds: f64,
        dt: f64,
    ) -> Vec<State> {
        let inv = inertia.try_inverse().unwrap();
        let mut s = State::from_euler(
            Vector3::zeros(),
            Vector3::zeros(),
            &Vector3::zeros(),
            omega0,
            0.0,
        );
        let mut out = vec![s];
        let steps = (seconds / dt).round() as usize;
        for i in 0..steps {
            s = rk4_step(
                |_t, x: &State| {
                    let mut d = rigid_body_derivative(
                        1.0,
                        &inertia,
                        &inv,
                        x,
                        &Vector3::zeros(),
                        &Vector3::zeros(),
                    );
                    // No gravity either: a free body.
                    d.vel_body_mps = -x.omega_body_radps.cross(&x.vel_body_mps);
                    d
                },
                i as f64 * dt,
                &s,
                dt,
            )
            .normalized();
            out.push(s);
        }
        out
    }

    #[test]
    fn torque_free_body_conserves_energy_and_momentum() {
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.025, 0.032, 0.055));
        let omega0 = Vector3::new(1.0, 2.0, -1.5);
        let states = torque_free(inertia, omega0, 10.0, 1e-3);
        let energy = |s: &State| 0.5 * s.omega_body_radps.dot(&(inertia * s.omega_body_radps));
        // |h| is frame-independent; h in NED is conserved as a vector too.
        let h_ned = |s: &State| s.attitude() * (inertia * s.omega_body_radps);
        let (e0, h0) = (energy(&states[0]), h_ned(&states[0]));
        let worst = |f: &dyn Fn(&State) -> f64| states.iter().map(f).fold(0.0, f64::max);
        let energy_err = worst(&|s| ((energy(s) - e0) / e0).abs());
        let h_norm_err = worst(&|s| ((h_ned(s).norm() - h0.norm()) / h0.norm()).abs());
        let h_vec_err = worst(&|s| (h_ned(s) - h0).norm() / h0.norm());
        // Over 10 s at 1 ms: measured 1.2e-14 (energy), 6.9e-15 (|h|) and 2.3e-13 (the vector
        // h_NED, which the test used to hold only to 1e-7). Held to 1e-11, well above round-off
        // growth and far below any integration defect.
        assert!(energy_err < 1e-11, "energy {energy_err:e}");
        assert!(h_norm_err < 1e-11, "|h| {h_norm_err:e}");
        assert!(h_vec_err < 1e-11, "h_NED {h_vec_err:e}");
    }

    #[test]
    fn rotation_about_the_intermediate_axis_flips() {
        // Dzhanibekov: spin about the intermediate axis (y) with a tiny perturbation.
        let inertia = Matrix3::from_diagonal(&Vector3::new(0.025, 0.032, 0.055));
        let states = torque_free(inertia, Vector3::new(1e-3, 5.0, 1e-3), 20.0, 1e-3);
        let q0 = states[0].omega_body_radps.y;
        let min_q = states
            .iter()
            .map(|s| s.omega_body_radps.y)
            .fold(f64::MAX, f64::min);
        assert!(
            min_q < -0.9 * q0,
            "the spin about y never reversed (min {min_q})"
        );
        // Spin about the major axis (z) stays put.
        let states = torque_free(inertia, Vector3::new(1e-3, 1e-3, 5.0), 20.0, 1e-3);
        assert!(states.iter().all(|s| s.omega_body_radps.z > 4.9));
    }

    #[test]
    fn rotation_matrix_is_that_of_the_normalised_quaternion() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for _ in 0..500 {
            let q = Quaternion::new(
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
                rng.uniform(-2.0, 2.0),
            );
            let reference = nalgebra::UnitQuaternion::new_normalize(q)
                .to_rotation_matrix()
                .into_inner();
            assert!((rotation_body_to_ned(&q) - reference).amax() < 1e-14);
        }
    }

    #[test]
    fn non_finite_state_is_an_error() {
        let ac = Aircraft::default();
        let mut s = State::from_euler(
            Vector3::zeros(),
            Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            Vector3::zeros(),
            500.0,
        );
        let env = Environment::default();
        s.omega_body_radps.x = f64::NAN;
        let err = ac
            .step(1.5, &s, &Controls::default(), &env, 1e-3)
            .unwrap_err();
        let DynamicsError::Diverged { time_s, .. } = err;
        assert_eq!(time_s, 1.5);
        let good = State::from_euler(
            Vector3::zeros(),
            Vector3::new(10.0, 0.0, 0.0),
            &Vector3::zeros(),
            Vector3::zeros(),
            500.0,
        );
        let bad_controls = Controls {
            throttle: f64::INFINITY,
            ..Controls::default()
        };
        assert!(ac.step(0.0, &good, &bad_controls, &env, 1e-3).is_err());
        // A state that overflows in one step is caught and the last good state kept.
        let mut huge = good;
        huge.vel_body_mps.x = 1e300;
        match ac.step(0.0, &huge, &Controls::default(), &env, 1e-3) {
            Err(DynamicsError::Diverged { last_good, .. }) => assert_eq!(*last_good, huge),
            Ok(s) => panic!("overflow not detected: {s:?}"),
        }
        // Every one of the 14 components, each of inf, −inf and NaN, is named as the state's
        // fault; a NaN throttle (which the motor model would read as "off") and a NaN gust are
        // named as theirs.
        let what = |r: Result<State, DynamicsError>| match r {
            Err(DynamicsError::Diverged { what, .. }) => what,
            Ok(_) => "accepted",
        };
        for i in 0..14 {
            for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
                let mut s = good;
                match i {
                    0..=2 => s.pos_ned_m[i] = bad,
                    3..=5 => s.vel_body_mps[i - 3] = bad,
                    6..=9 => s.q_body_to_ned.coords[i - 6] = bad,
                    10..=12 => s.omega_body_radps[i - 10] = bad,
                    _ => s.rotor_speed_radps = bad,
                }
                assert!(!s.is_finite());
                let w = what(ac.step(0.0, &s, &Controls::default(), &env, 1e-3));
                assert_eq!(w, "non-finite state", "component {i} = {bad}");
            }
        }
        let nan_throttle = Controls {
            throttle: f64::NAN,
            ..Controls::default()
        };
        let w = what(ac.step(0.0, &good, &nan_throttle, &env, 1e-3));
        assert_eq!(w, "non-finite controls");
        let gusty = Environment {
            gust_rates_body_radps: Vector3::new(0.0, f64::NAN, 0.0),
            ..Environment::default()
        };
        let w = what(ac.step(0.0, &good, &Controls::default(), &gusty, 1e-3));
        assert_eq!(w, "non-finite wind");
        // Large but finite values are finite.
        let mut big = good;
        big.pos_ned_m = Vector3::new(1e307, -1e307, 1e307);
        assert!(big.is_finite());
    }
}
