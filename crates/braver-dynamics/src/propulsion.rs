//! Motor and propeller: the paper's F_p = (T_c, 0, 0), Γ_rot and Γ_gyro (Section III-B), with
//! the propeller's drag torque and a motor driven by a voltage.
//!
//! **Propeller.** With n = ω_r / 2π and the advance ratio J = V / (n D), thrust and torque are
//! T = ρ n² D⁴ C_T(J) and Q = ρ n² D⁵ C_Q(J), C_Q = C_P / 2π. Both coefficients are linear in J:
//! C_T(J) = C_T0 (1 − J / J₀), vanishing at J₀ (windmilling beyond), and C_P falls linearly
//! from C_P0 at J = 0 to C_P1 at J₀, as measured propellers of this size do.
//!
//! **Motor.** A DC machine behind its ESC: the throttle sets the average voltage δt V_batt, so
//! the current is i = (δt V_batt − K_e ω_r) / R and the torque τ_m = K_t (i − i₀), with
//! K_t = K_e = 60 / (2π K_v) and i₀ the no-load current. While it drives the motor, the ESC
//! switches synchronously (complementary PWM, the "damped light" of BLHeli_S, BLHeli_32 and
//! AM32, the firmware on hobby ESCs of this size), so the current may reverse and brakes a
//! rotor spinning faster than the voltage asks; at zero throttle it stops switching and the
//! propeller freewheels (no current below zero). The rotor obeys I_r ω̇_r = τ_m − Q, so at a fixed throttle the
//! rotor speeds up as the airplane does (Q falls with J), as on the real airplane, instead of
//! being held by a speed governor. The small-signal time constant I_r / (K_t² / R + ∂Q/∂ω) is
//! 0.107 s at full throttle for the Braver (static), near the 0.08 s lag it replaced.
//!
//! **Moments on the airframe.** The motor's stator pushes back on the airframe with −τ_m about
//! the spin axis: that is the paper's Γ_rot = I_r ω̇_r plus the steady drag torque Q it leaves
//! out (τ_m = I_r ω̇_r + Q). The paper's Γ_rot and Γ_gyro = (0, r I_r ω_r, −q I_r ω_r) correspond
//! to a rotor whose angular momentum points along −x_B (counter-clockwise seen from behind); the
//! model takes the sense of rotation from the airframe file (`propulsion.rotation`) and flips
//! both for the standard clockwise tractor, which rolls the airplane to the left.

use crate::airframe::Propulsion;
use std::f64::consts::{FRAC_1_PI, PI};

/// Below this rotor speed, rad/s, the no-load friction torque fades linearly to zero, so that
/// the model has no discontinuity at rest.
const FRICTION_FADE_RADPS: f64 = 10.0;

/// The power plant's constants, derived once from a [`Propulsion`]: the model runs four times
/// per RK4 step and keeps only multiplications on its critical path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerPlant {
    /// ρ-free thrust factor D⁴ C_T0, m⁴.
    thrust_k: f64,
    /// 1 / (D J₀), 1/m: n V / (D J₀) is the thrust's advance-ratio term.
    inv_d_j0: f64,
    /// ρ-free torque factors D⁵ C_P0 / 2π and D⁵ (dC_P/dJ) / (2π D), m⁵ and m⁴.
    torque_k0: f64,
    torque_k1: f64,
    /// K_t = K_e, N·m/A.
    k_t: f64,
    inv_resistance: f64,
    battery_voltage_v: f64,
    no_load_current_a: f64,
    inv_rotor_inertia: f64,
}

impl PowerPlant {
    /// The constants of a (validated) power plant.
    pub fn new(p: &Propulsion) -> Self {
        let d = p.propeller_diameter_m;
        let d4 = d * d * d * d;
        let slope_per_j = (p.zero_thrust_power_coefficient - p.static_power_coefficient)
            / p.zero_thrust_advance_ratio;
        Self {
            thrust_k: d4 * p.static_thrust_coefficient,
            inv_d_j0: 1.0 / (d * p.zero_thrust_advance_ratio),
            torque_k0: d4 * d * p.static_power_coefficient * (0.5 * FRAC_1_PI),
            torque_k1: d4 * slope_per_j * (0.5 * FRAC_1_PI),
            k_t: 60.0 / (2.0 * PI * p.motor_kv_rpm_per_v),
            inv_resistance: 1.0 / p.motor_resistance_ohm,
            battery_voltage_v: p.battery_voltage_v,
            no_load_current_a: p.motor_no_load_current_a,
            inv_rotor_inertia: 1.0 / p.rotor_inertia_kgm2,
        }
    }

    /// Thrust, N, at rotor speed, axial airspeed and density.
    #[inline]
    pub fn thrust_n(&self, rotor_speed_radps: f64, airspeed_mps: f64, density_kgpm3: f64) -> f64 {
        let n = rotor_speed_radps * (0.5 * FRAC_1_PI);
        // T = ρ D⁴ C_T0 (n² − n V / (D J₀)): the linear C_T(J) written without dividing by n.
        density_kgpm3 * self.thrust_k * (n * n.abs() - n.abs() * airspeed_mps * self.inv_d_j0)
    }

    /// The propeller's drag torque Q, N·m, resisting the rotation.
    #[inline]
    pub fn propeller_torque_nm(
        &self,
        rotor_speed_radps: f64,
        airspeed_mps: f64,
        density_kgpm3: f64,
    ) -> f64 {
        let n = rotor_speed_radps * (0.5 * FRAC_1_PI);
        // Q = ρ D⁵ (C_P0 n² + (dC_P/dJ) n V / D) / 2π, again without dividing by n.
        density_kgpm3 * n.abs() * (self.torque_k0 * n + self.torque_k1 * airspeed_mps)
    }

    /// The motor's shaft torque τ_m, N·m, at a throttle in [0, 1] (clamped) and rotor speed.
    #[inline]
    pub fn motor_torque_nm(&self, throttle: f64, rotor_speed_radps: f64) -> f64 {
        let volts = throttle.clamp(0.0, 1.0) * self.battery_voltage_v;
        // Off, the ESC's body diodes pass current only into the battery when the back-EMF
        // exceeds its voltage, which the rotor of a throttled-down airplane never does.
        let current = if volts > 0.0 {
            (volts - self.k_t * rotor_speed_radps) * self.inv_resistance
        } else {
            0.0
        };
        let fade = (rotor_speed_radps * (1.0 / FRICTION_FADE_RADPS)).clamp(-1.0, 1.0);
        self.k_t * (current - self.no_load_current_a * fade)
    }

    /// Rotor acceleration ω̇_r = (τ_m − Q) / I_r, rad/s², and the motor torque τ_m, N·m.
    #[inline]
    pub fn rotor_dynamics(
        &self,
        throttle: f64,
        rotor_speed_radps: f64,
        airspeed_mps: f64,
        density_kgpm3: f64,
    ) -> (f64, f64) {
        let motor = self.motor_torque_nm(throttle, rotor_speed_radps);
        let drag = self.propeller_torque_nm(rotor_speed_radps, airspeed_mps, density_kgpm3);
        ((motor - drag) * self.inv_rotor_inertia, motor)
    }
}

/// Thrust, N, at rotor speed `rotor_speed_radps`, axial airspeed and density.
pub fn thrust_n(
    p: &Propulsion,
    rotor_speed_radps: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> f64 {
    PowerPlant::new(p).thrust_n(rotor_speed_radps, airspeed_mps, density_kgpm3)
}

/// The propeller's aerodynamic (drag) torque Q, N·m, about its spin axis, resisting the
/// rotation, at rotor speed, axial airspeed and density.
pub fn propeller_torque_nm(
    p: &Propulsion,
    rotor_speed_radps: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> f64 {
    PowerPlant::new(p).propeller_torque_nm(rotor_speed_radps, airspeed_mps, density_kgpm3)
}

/// Torque and back-EMF constant K_t = K_e, N·m/A = V·s/rad.
pub fn motor_constant(p: &Propulsion) -> f64 {
    PowerPlant::new(p).k_t
}

/// The motor's shaft torque τ_m, N·m, at a throttle in [0, 1] (clamped) and rotor speed.
pub fn motor_torque_nm(p: &Propulsion, throttle: f64, rotor_speed_radps: f64) -> f64 {
    PowerPlant::new(p).motor_torque_nm(throttle, rotor_speed_radps)
}

/// Rotor acceleration ω̇_r = (τ_m − Q) / I_r, rad/s², at a throttle, rotor speed, axial
/// airspeed and density; also returns the motor torque τ_m, N·m.
pub fn rotor_dynamics(
    p: &Propulsion,
    throttle: f64,
    rotor_speed_radps: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> (f64, f64) {
    PowerPlant::new(p).rotor_dynamics(throttle, rotor_speed_radps, airspeed_mps, density_kgpm3)
}

/// Rotor speed, rad/s, that gives `thrust_n` at an airspeed, or `None` if no positive speed
/// does (the thrust asked is below the windmilling minimum).
pub fn rotor_speed_for_thrust(
    p: &Propulsion,
    thrust_n: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> Option<f64> {
    let d = p.propeller_diameter_m;
    let k = density_kgpm3 * d.powi(4) * p.static_thrust_coefficient;
    let b = airspeed_mps / (d * p.zero_thrust_advance_ratio);
    // k (n² − b n) = T  →  n = (b + √(b² + 4T/k)) / 2.
    let disc = b * b + 4.0 * thrust_n / k;
    if disc < 0.0 {
        return None;
    }
    let n = 0.5 * (b + disc.sqrt());
    (n >= 0.0).then_some(2.0 * PI * n)
}

/// The throttle that holds the rotor steady at `rotor_speed_radps` (τ_m = Q) at an axial
/// airspeed and density. Not clamped: above 1 the motor cannot hold that speed; at or below 0
/// the propeller windmills at least that fast unpowered.
pub fn throttle_for_rotor_speed(
    p: &Propulsion,
    rotor_speed_radps: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> f64 {
    let k = motor_constant(p);
    let fade = (rotor_speed_radps / FRICTION_FADE_RADPS).clamp(-1.0, 1.0);
    let torque = propeller_torque_nm(p, rotor_speed_radps, airspeed_mps, density_kgpm3);
    let current = torque / k + p.motor_no_load_current_a * fade;
    let volts = k * rotor_speed_radps + current * p.motor_resistance_ohm;
    // At or below zero the ESC is off and the propeller windmills at least this fast.
    (volts / p.battery_voltage_v).max(0.0)
}

/// The rotor speed, rad/s, that a throttle holds in steady state at an axial airspeed and
/// density (τ_m = Q), found by bisection; 0 if the motor cannot turn the propeller.
pub fn steady_rotor_speed_radps(
    p: &Propulsion,
    throttle: f64,
    airspeed_mps: f64,
    density_kgpm3: f64,
) -> f64 {
    let net = |w: f64| {
        motor_torque_nm(p, throttle, w) - propeller_torque_nm(p, w, airspeed_mps, density_kgpm3)
    };
    // The no-load speed bounds the answer: above it the motor gives no torque.
    let mut hi = throttle.clamp(0.0, 1.0) * p.battery_voltage_v / motor_constant(p);
    let mut lo = 0.0;
    if hi <= 0.0 {
        return 0.0;
    }
    // net(0) ≥ 0 (no drag at rest) and net(hi) < 0 (no current, only drag and friction).
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if net(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The largest thrust, N, the power plant holds at an axial airspeed and density (full
/// throttle, steady rotor).
pub fn max_thrust_n(p: &Propulsion, airspeed_mps: f64, density_kgpm3: f64) -> f64 {
    let w = steady_rotor_speed_radps(p, 1.0, airspeed_mps, density_kgpm3);
    thrust_n(p, w, airspeed_mps, density_kgpm3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Airframe;

    const RHO: f64 = 1.1549;

    #[test]
    fn thrust_falls_with_airspeed_and_inverts() {
        let p = Airframe::default().propulsion;
        let w = 942.0;
        let t0 = thrust_n(&p, w, 0.0, RHO);
        let t7 = thrust_n(&p, w, 7.0, RHO);
        assert!(t0 > 5.0 && t0 < 10.0, "static thrust {t0}");
        assert!(t7 < t0);
        let back = rotor_speed_for_thrust(&p, t7, 7.0, RHO).unwrap();
        assert!((back - w).abs() < 1e-9);
        // Zero thrust at J = J0.
        let n = w / (2.0 * PI);
        let v0 = p.zero_thrust_advance_ratio * n * p.propeller_diameter_m;
        assert!(thrust_n(&p, w, v0, RHO).abs() < 1e-9);
    }

    #[test]
    fn full_throttle_static_speed_and_thrust_are_the_documented_ones() {
        // configs/braver.toml: about 9000 rpm (942 rad/s) and 7 N static.
        let p = Airframe::default().propulsion;
        let w = steady_rotor_speed_radps(&p, 1.0, 0.0, RHO);
        assert!(
            (w - 942.0).abs() < 2.0,
            "static full-throttle speed {w} rad/s"
        );
        let t = max_thrust_n(&p, 0.0, RHO);
        assert!((t - 7.09).abs() < 0.05, "static thrust {t} N");
        // Torque against the hand computation: C_P0 / 2π ρ n² D⁵ at 942 rad/s.
        let n = 942.0 / (2.0 * PI);
        let q = 0.045 / (2.0 * PI) * RHO * n * n * 0.2286f64.powi(5);
        assert!((propeller_torque_nm(&p, 942.0, 0.0, RHO) - q).abs() < 1e-12);
        assert!((q - 0.1160).abs() < 1e-3, "{q}");
    }

    #[test]
    fn at_fixed_throttle_the_rotor_speeds_up_with_airspeed() {
        let p = Airframe::default().propulsion;
        let w0 = steady_rotor_speed_radps(&p, 0.5, 0.0, RHO);
        let w7 = steady_rotor_speed_radps(&p, 0.5, 7.0, RHO);
        let w14 = steady_rotor_speed_radps(&p, 0.5, 14.0, RHO);
        assert!(w0 < w7 && w7 < w14, "{w0} {w7} {w14}");
    }

    #[test]
    fn steady_throttle_and_steady_speed_are_inverse() {
        let p = Airframe::default().propulsion;
        for &(w, v) in &[(300.0, 0.0), (428.0, 7.0), (700.0, 12.0), (900.0, 3.0)] {
            let throttle = throttle_for_rotor_speed(&p, w, v, RHO);
            assert!(throttle > 0.0 && throttle < 1.0, "{throttle}");
            let (accel, motor) = rotor_dynamics(&p, throttle, w, v, RHO);
            assert!(accel.abs() < 1e-9, "ω̇ {accel} at the steady throttle");
            assert!((motor - propeller_torque_nm(&p, w, v, RHO)).abs() < 1e-12);
            let back = steady_rotor_speed_radps(&p, throttle, v, RHO);
            assert!((back - w).abs() < 1e-6, "{back} vs {w}");
        }
    }

    #[test]
    fn the_esc_brakes_while_driving_and_freewheels_when_off() {
        let p = Airframe::default().propulsion;
        let k = motor_constant(&p);
        // Driving at 10 % but spinning at 900 rad/s: the current reverses and brakes.
        let braking = motor_torque_nm(&p, 0.1, 900.0);
        let expected = k
            * ((0.1 * p.battery_voltage_v - k * 900.0) / p.motor_resistance_ohm
                - p.motor_no_load_current_a);
        assert!(
            (braking - expected).abs() < 1e-12 && braking < -0.3,
            "{braking}"
        );
        // Off: only friction.
        let friction = -k * p.motor_no_load_current_a;
        assert!((motor_torque_nm(&p, 0.0, 900.0) - friction).abs() < 1e-15);
        assert_eq!(motor_torque_nm(&p, 0.0, 0.0), 0.0);
        assert_eq!(steady_rotor_speed_radps(&p, 0.0, 0.0, RHO), 0.0);
        let (accel, _) = rotor_dynamics(&p, 0.0, 0.0, 0.0, RHO);
        assert_eq!(accel, 0.0);
    }

    #[test]
    fn small_signal_time_constant_is_near_the_old_lag() {
        // I_r / (K_t²/R + ∂Q/∂ω) at full throttle, static (the friction has faded in):
        // K_t²/R = 5.49e-4 and ∂Q/∂ω = 2Q/ω = 2.46e-4 N·m·s, so 0.107 s, near the 0.08 s
        // first-order lag the model had before the motor was modelled.
        let p = Airframe::default().propulsion;
        let w = steady_rotor_speed_radps(&p, 1.0, 0.0, RHO);
        let h = 1e-3;
        let (ap, _) = rotor_dynamics(&p, 1.0, w + h, 0.0, RHO);
        let (am, _) = rotor_dynamics(&p, 1.0, w - h, 0.0, RHO);
        let tau = -2.0 * h / (ap - am);
        let k = motor_constant(&p);
        let closed = p.rotor_inertia_kgm2
            / (k * k / p.motor_resistance_ohm + 2.0 * propeller_torque_nm(&p, w, 0.0, RHO) / w);
        assert!((tau - closed).abs() < 1e-6, "{tau} vs {closed}");
        assert!((tau - 0.107).abs() < 1e-3, "time constant {tau} s");
    }
}
