//! Outer loops a user needs to fly with the paper's inner laws: altitude hold (a pitch
//! set-point for the attitude law (15)), heading hold (a roll set-point for a coordinated
//! turn), and airspeed hold (a thrust command, an alternative to the range loop (18)).
//!
//! Each is a small PI/P law with its output clamped; the integrators use **conditional
//! integration** (the integral is not advanced while the output is saturated in the direction
//! the error would push it), so they cannot wind up. Non-finite inputs return the last output
//! unchanged (and leave the state untouched).

use crate::attitude::wrap_pi;

/// Standard gravity used by the coordinated-turn relation, m/s².
pub const G0_MPS2: f64 = 9.806_65;

/// Altitude hold: `θ_d = θ_trim + clamp(k_p e + k_i ∫e − k_d ḣ)`, `e = h_ref − h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeHold {
    /// Proportional gain, rad/m.
    pub kp_rad_per_m: f64,
    /// Integral gain, rad/(m·s).
    pub ki_rad_per_m_s: f64,
    /// Climb-rate damping, rad/(m/s).
    pub kd_rad_per_mps: f64,
    /// Pitch at trim, rad.
    pub theta_trim_rad: f64,
    /// Largest pitch change from trim, rad.
    pub theta_limit_rad: f64,
    integral: f64,
    last: f64,
}

impl AltitudeHold {
    /// A hold with the given gains, trim pitch and pitch authority.
    pub fn new(
        kp_rad_per_m: f64,
        ki_rad_per_m_s: f64,
        kd_rad_per_mps: f64,
        theta_trim_rad: f64,
        theta_limit_rad: f64,
    ) -> Self {
        Self {
            kp_rad_per_m,
            ki_rad_per_m_s,
            kd_rad_per_mps,
            theta_trim_rad,
            theta_limit_rad: theta_limit_rad.abs(),
            integral: 0.0,
            last: theta_trim_rad,
        }
    }

    /// The pitch set-point, rad, for an altitude reference and measurement (m), the climb rate
    /// (m/s, positive up) and the period `dt_s`.
    pub fn pitch_setpoint(
        &mut self,
        altitude_ref_m: f64,
        altitude_m: f64,
        climb_rate_mps: f64,
        dt_s: f64,
    ) -> f64 {
        if ![altitude_ref_m, altitude_m, climb_rate_mps, dt_s]
            .iter()
            .all(|v| v.is_finite())
            || dt_s <= 0.0
        {
            return self.last;
        }
        let e = altitude_ref_m - altitude_m;
        let lim = self.theta_limit_rad;
        let unsat = self.kp_rad_per_m * e + self.ki_rad_per_m_s * self.integral
            - self.kd_rad_per_mps * climb_rate_mps;
        let pushing_out = (unsat >= lim && e > 0.0) || (unsat <= -lim && e < 0.0);
        if !pushing_out {
            self.integral += e * dt_s;
        }
        let out = self.kp_rad_per_m * e + self.ki_rad_per_m_s * self.integral
            - self.kd_rad_per_mps * climb_rate_mps;
        self.last = self.theta_trim_rad + out.clamp(-lim, lim);
        self.last
    }
}

/// Heading hold through a coordinated turn: `ψ̇_d = k_ψ wrap(ψ_ref − ψ)`,
/// `φ_d = atan(V ψ̇_d / g)`, clamped to the bank limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingHold {
    /// Heading-error to turn-rate gain, 1/s.
    pub k_psi_per_s: f64,
    /// Bank limit, rad.
    pub max_bank_rad: f64,
    last: f64,
}

impl HeadingHold {
    /// A heading hold.
    pub fn new(k_psi_per_s: f64, max_bank_rad: f64) -> Self {
        Self {
            k_psi_per_s,
            max_bank_rad: max_bank_rad.abs(),
            last: 0.0,
        }
    }

    /// The roll set-point, rad, for a heading reference and measurement (rad) at an airspeed.
    pub fn roll_setpoint(
        &mut self,
        heading_ref_rad: f64,
        heading_rad: f64,
        airspeed_mps: f64,
    ) -> f64 {
        if ![heading_ref_rad, heading_rad, airspeed_mps]
            .iter()
            .all(|v| v.is_finite())
        {
            return self.last;
        }
        let rate = self.k_psi_per_s * wrap_pi(heading_ref_rad - heading_rad);
        self.last = libm::atan(airspeed_mps.max(0.0) * rate / G0_MPS2)
            .clamp(-self.max_bank_rad, self.max_bank_rad);
        self.last
    }
}

/// Airspeed hold: `T = T_trim + clamp(k_p e + k_i ∫e)` within `[0, T_max]`, `e = V_ref − V`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirspeedHold {
    /// Proportional gain, N/(m/s).
    pub kp_n_per_mps: f64,
    /// Integral gain, N/m.
    pub ki_n_per_m: f64,
    /// Thrust at trim, N.
    pub thrust_trim_n: f64,
    /// Thrust limit, N.
    pub thrust_max_n: f64,
    integral: f64,
    last: f64,
}

impl AirspeedHold {
    /// An airspeed hold.
    pub fn new(kp_n_per_mps: f64, ki_n_per_m: f64, thrust_trim_n: f64, thrust_max_n: f64) -> Self {
        Self {
            kp_n_per_mps,
            ki_n_per_m,
            thrust_trim_n,
            thrust_max_n: thrust_max_n.abs(),
            integral: 0.0,
            last: thrust_trim_n,
        }
    }

    /// The thrust command, N.
    pub fn thrust(&mut self, airspeed_ref_mps: f64, airspeed_mps: f64, dt_s: f64) -> f64 {
        if ![airspeed_ref_mps, airspeed_mps, dt_s]
            .iter()
            .all(|v| v.is_finite())
            || dt_s <= 0.0
        {
            return self.last;
        }
        let e = airspeed_ref_mps - airspeed_mps;
        let raw = self.thrust_trim_n + self.kp_n_per_mps * e + self.ki_n_per_m * self.integral;
        let pushing_out = (raw >= self.thrust_max_n && e > 0.0) || (raw <= 0.0 && e < 0.0);
        if !pushing_out {
            self.integral += e * dt_s;
        }
        let t = self.thrust_trim_n + self.kp_n_per_mps * e + self.ki_n_per_m * self.integral;
        self.last = t.clamp(0.0, self.thrust_max_n);
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinated_turn_bank() {
        let mut h = HeadingHold::new(0.2, 0.6);
        // 0.1 rad error → ψ̇ = 0.02 rad/s; at 10 m/s, tan φ = 10·0.02/g.
        let phi = h.roll_setpoint(0.1, 0.0, 10.0);
        assert!((phi - libm::atan(0.2f64 / G0_MPS2)).abs() < 1e-12);
        // Large error: clamped; across ±π the short way.
        assert_eq!(h.roll_setpoint(2.0, -2.0, 20.0), -0.6);
        assert_eq!(h.roll_setpoint(f64::NAN, 0.0, 10.0), -0.6);
    }

    #[test]
    fn altitude_hold_does_not_wind_up() {
        let mut a = AltitudeHold::new(0.05, 0.02, 0.1, 0.05, 0.2);
        // A large climb request for a long time saturates without winding the integral up.
        for _ in 0..10_000 {
            assert!((a.pitch_setpoint(100.0, 0.0, 0.0, 0.01) - 0.25).abs() < 1e-12);
        }
        // Once at altitude, the output leaves saturation at once.
        let theta = a.pitch_setpoint(100.0, 100.0, 0.0, 0.01);
        assert!(theta < 0.25, "{theta}");
        // Climb-rate damping lowers the pitch.
        let mut b = AltitudeHold::new(0.05, 0.0, 0.1, 0.0, 0.2);
        assert!(b.pitch_setpoint(0.0, 0.0, 1.0, 0.01) < 0.0);
    }

    #[test]
    fn airspeed_hold_closes_on_a_first_order_airplane() {
        // m V̇ = T − D(V), D = 0.02 V²: PI settles at the reference, thrust within limits.
        let (m, dt) = (0.7, 0.01);
        let mut v = 8.0;
        let mut h = AirspeedHold::new(1.0, 0.5, 0.02 * 64.0, 4.0);
        for _ in 0..6000 {
            let t = h.thrust(10.0, v, dt);
            assert!((0.0..=4.0).contains(&t));
            v += (t - 0.02 * v * v) / m * dt;
        }
        assert!((v - 10.0).abs() < 1e-3, "{v}");
        assert_eq!(h.thrust(f64::INFINITY, v, dt), h.thrust(f64::NAN, v, dt));
    }
}
