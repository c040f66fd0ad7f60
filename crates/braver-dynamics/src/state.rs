//! The integrated (non-singular) state of the airplane and its time derivative.
//!
//! Attitude is a quaternion (body to NED), so the state has no singularity at θ = ±90°; Euler
//! angles η = (ψ, θ, φ) of the paper are computed at the edges. The same type holds a state and
//! its derivative, so the integrator can combine them linearly without allocating.

use crate::frames::{self, Euler};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::ops::{Add, Mul};

/// 0 for a finite `x`, NaN for ±inf or NaN: a sum of these is 0 exactly when every term's `x`
/// is finite, which checks many values without a branch per value.
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the point: it is not 0 for ±inf or NaN.
pub(crate) fn zero_if_finite(x: f64) -> f64 {
    x - x
}

/// [`zero_if_finite`] summed over a vector's components.
#[inline(always)]
pub(crate) fn zero_if_finite3(v: &Vector3<f64>) -> f64 {
    zero_if_finite(v.x) + zero_if_finite(v.y) + zero_if_finite(v.z)
}

/// Position, velocity, attitude, body rates and rotor speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Position of the C.G. in NED, m.
    pub pos_ned_m: Vector3<f64>,
    /// Inertial velocity in body axes ν = (u, v, w), m/s.
    pub vel_body_mps: Vector3<f64>,
    /// Attitude quaternion, body to NED (not forced unit inside RK4 stages; see
    /// [`State::normalized`]).
    pub q_body_to_ned: Quaternion<f64>,
    /// Body rates Ω = (p, q, r), rad/s.
    pub omega_body_radps: Vector3<f64>,
    /// Rotor speed ω_r, rad/s (positive as the paper's Γ_gyro assumes).
    pub rotor_speed_radps: f64,
}

impl State {
    /// A state from Euler angles η = (ψ, θ, φ).
    pub fn from_euler(
        pos_ned_m: Vector3<f64>,
        vel_body_mps: Vector3<f64>,
        eta: &Euler,
        omega_body_radps: Vector3<f64>,
        rotor_speed_radps: f64,
    ) -> Self {
        let q = UnitQuaternion::from_euler_angles(eta[2], eta[1], eta[0]);
        Self {
            pos_ned_m,
            vel_body_mps,
            q_body_to_ned: q.into_inner(),
            omega_body_radps,
            rotor_speed_radps,
        }
    }

    /// The attitude as a unit quaternion.
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_quaternion(self.q_body_to_ned)
    }

    /// Euler angles η = (ψ, θ, φ) of the attitude.
    pub fn euler(&self) -> Euler {
        frames::euler_from_r(&self.attitude().to_rotation_matrix().into_inner())
    }

    /// Velocity in NED, m/s.
    pub fn vel_ned_mps(&self) -> Vector3<f64> {
        self.attitude() * self.vel_body_mps
    }

    /// Altitude above the NED origin, m.
    pub fn altitude_m(&self) -> f64 {
        -self.pos_ned_m.z
    }

    /// The same state with a unit quaternion (done after each integration step).
    pub fn normalized(mut self) -> Self {
        let n2 = self.q_body_to_ned.norm_squared();
        let excess = n2 - 1.0;
        if excess.abs() < 1e-8 {
            // Within 1e-8 of unit, as after any integration step from a unit quaternion: one
            // Newton step for 1/√n², (3 − n²)/2, leaves |q|² − 1 = −¾ excess² + O(excess³),
            // under 1e-16, without the square root and the division the next step waits for.
            self.q_body_to_ned *= 1.5 - 0.5 * n2;
        } else if n2 > 0.0 {
            self.q_body_to_ned /= n2.sqrt();
        }
        self
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        // Well-predicted branches beat a branch-free sum here: the sum's serial chain of adds
        // cost more than the 14 tests (measured on the RK4 step).
        self.pos_ned_m.iter().all(|x| x.is_finite())
            && self.vel_body_mps.iter().all(|x| x.is_finite())
            && self.q_body_to_ned.coords.iter().all(|x| x.is_finite())
            && self.omega_body_radps.iter().all(|x| x.is_finite())
            && self.rotor_speed_radps.is_finite()
    }

    /// The all-zero value (the zero of the derivative space, not a valid attitude).
    pub fn zero() -> Self {
        Self {
            pos_ned_m: Vector3::zeros(),
            vel_body_mps: Vector3::zeros(),
            q_body_to_ned: Quaternion::new(0.0, 0.0, 0.0, 0.0),
            omega_body_radps: Vector3::zeros(),
            rotor_speed_radps: 0.0,
        }
    }
}

impl Add for State {
    type Output = State;
    fn add(self, o: State) -> State {
        State {
            pos_ned_m: self.pos_ned_m + o.pos_ned_m,
            vel_body_mps: self.vel_body_mps + o.vel_body_mps,
            q_body_to_ned: self.q_body_to_ned + o.q_body_to_ned,
            omega_body_radps: self.omega_body_radps + o.omega_body_radps,
            rotor_speed_radps: self.rotor_speed_radps + o.rotor_speed_radps,
        }
    }
}

impl Mul<f64> for State {
    type Output = State;
    fn mul(self, k: f64) -> State {
        State {
            pos_ned_m: self.pos_ned_m * k,
            vel_body_mps: self.vel_body_mps * k,
            q_body_to_ned: self.q_body_to_ned * k,
            omega_body_radps: self.omega_body_radps * k,
            rotor_speed_radps: self.rotor_speed_radps * k,
        }
    }
}

/// Commands to the actuators.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Aileron deflection δa, rad; positive rolls right (positive rolling moment).
    pub aileron_rad: f64,
    /// Elevator deflection δe, rad; positive is trailing edge down (nose-down moment).
    pub elevator_rad: f64,
    /// Rudder deflection δr, rad; positive is trailing edge left (nose-left moment).
    pub rudder_rad: f64,
    /// Throttle δt in [0, 1]: the fraction of the battery voltage the ESC applies to the motor.
    pub throttle: f64,
}

impl Controls {
    /// True when every command is finite.
    pub fn is_finite(&self) -> bool {
        self.aileron_rad.is_finite()
            && self.elevator_rad.is_finite()
            && self.rudder_rad.is_finite()
            && self.throttle.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_quaternion(q: Quaternion<f64>) -> State {
        State {
            q_body_to_ned: q,
            ..State::zero()
        }
    }

    #[test]
    fn normalising_a_nearly_unit_quaternion_leaves_it_unit_to_the_last_bits() {
        // Within the Newton step's reach (|q|² − 1 < 1e-8) and far outside it.
        let unit = Quaternion::new(0.7, -0.1, 0.5, 0.5).normalize();
        for stretch in [1.0 + 4e-9, 1.0 - 4e-9, 1.0 + 3e-5, 0.5, 40.0] {
            let q = with_quaternion(unit * stretch).normalized().q_body_to_ned;
            assert!(
                (q.norm_squared() - 1.0).abs() < 4.5e-16,
                "{stretch}: {}",
                q.norm()
            );
            assert!((q - unit).norm() < 1e-15, "{stretch}: {q:?}");
        }
        // The zero quaternion is left alone rather than divided by zero.
        let zero = with_quaternion(Quaternion::new(0.0, 0.0, 0.0, 0.0)).normalized();
        assert_eq!(zero.q_body_to_ned, Quaternion::new(0.0, 0.0, 0.0, 0.0));
    }
}
