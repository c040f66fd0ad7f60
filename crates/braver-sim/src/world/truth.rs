//! The start of a flight and what the world derives from the true state at an instant: the
//! trim and upset, the air of each physics step (mean wind, Dryden turbulence, added
//! disturbances), and the true quantities the sensors measure.

use crate::config::{SimConfig, SimError};
use crate::world::sensors::Truth;
use braver_dynamics::frames::Euler;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::wind::{Dryden, DrydenParams, WindModel};
use braver_dynamics::{Aircraft, Controls, Environment, Loads, State};
use braver_flight::core::cycle::AIR_TEMPERATURE_K;
use nalgebra::{UnitQuaternion, Vector3};

/// The start of a flight: the trim, the upset state, and the wind (mean and Dryden, seeded)
/// stepped at the physics rate.
pub fn start(
    aircraft: &Aircraft,
    config: &SimConfig,
) -> Result<(braver_dynamics::trim::Trim, State, WindModel), SimError> {
    let t = trim(
        aircraft,
        &TrimRequest {
            airspeed_mps: config.airspeed_mps,
            flight_path_rad: 0.0,
            altitude_m: config.altitude_m,
        },
    )?;
    let state = upset(t.state, config);
    let dt_s = 1.0 / f64::from(config.physics_rate_hz.max(1));
    let wind = WindModel {
        mean_ned_mps: config.wind_ned_mps,
        turbulence: config.turbulence_w20_mps.map(|w20| {
            Dryden::new(
                DrydenParams {
                    wind_speed_at_20ft_mps: w20,
                    altitude_m: config.altitude_m,
                    airspeed_mps: config.airspeed_mps,
                    wing_span_m: aircraft.airframe().wing.span_m,
                },
                dt_s,
                config.seed,
            )
        }),
    };
    Ok((t, state, wind))
}

/// A trimmed state turned by the configuration's upset: its bank, and its pitch offset from
/// the trim pitch.
pub fn upset(mut state: State, config: &SimConfig) -> State {
    let eta0 = state.euler();
    let upset = UnitQuaternion::from_euler_angles(
        config.initial_roll_rad,
        eta0[1] + config.initial_pitch_offset_rad,
        eta0[0],
    );
    state.q_body_to_ned = upset.into_inner();
    state
}

/// The air of the next physics step at `t_s`: the wind, the added disturbance, and the
/// rotational gusts if asked for.
#[inline]
pub fn environment(wind: &mut WindModel, config: &SimConfig, t_s: f64) -> Environment {
    let env = wind.step();
    // Built whole rather than patched field by field in place: the patching compiled to
    // overlapping partial stores that the load of the result waited on (a store-forwarding
    // stall, 9 % of a bare flight's time).
    let wind_ned_mps = if config.disturbance.is_none() {
        env.wind_ned_mps
    } else {
        env.wind_ned_mps + config.disturbance.wind_ned_mps(t_s)
    };
    let gust_rates_body_radps = if config.rotational_gusts {
        env.gust_rates_body_radps
    } else {
        Vector3::zeros()
    };
    Environment {
        wind_ned_mps,
        gust_rates_body_radps,
    }
}

/// What the sensors measure of `state` at `time_ns`.
pub fn truth(
    aircraft: &Aircraft,
    state: &State,
    controls: &Controls,
    env: &Environment,
    time_ns: u64,
) -> Truth {
    InstantTruth::of(aircraft, state, controls, env).truth(aircraft, state, time_ns)
}

/// What a control instant derives from the true state once, for the sensors (or the truth
/// measurement), the controller and the sample alike: the loads and the two attitude forms
/// each need.
pub(crate) struct InstantTruth {
    pub loads: Loads,
    pub euler_rad: Euler,
    pub vel_ned_mps: Vector3<f64>,
    pub throttle: f64,
}

impl InstantTruth {
    pub fn of(aircraft: &Aircraft, state: &State, controls: &Controls, env: &Environment) -> Self {
        Self {
            loads: aircraft.loads(state, controls, env),
            euler_rad: state.euler(),
            vel_ned_mps: state.vel_ned_mps(),
            throttle: controls.throttle,
        }
    }

    /// What the sensors measure.
    pub fn truth(&self, aircraft: &Aircraft, state: &State, time_ns: u64) -> Truth {
        Truth {
            time_ns,
            pos_ned_m: state.pos_ned_m,
            vel_ned_mps: self.vel_ned_mps,
            euler_rad: self.euler_rad,
            omega_body_radps: state.omega_body_radps,
            specific_force_body_mps2: self.loads.force_body_n / aircraft.mass_kg(),
            dynamic_pressure_pa: self.loads.dynamic_pressure_pa,
            temperature_k: AIR_TEMPERATURE_K,
            home_pressure_pa: braver_flight::core::cycle::static_pressure_pa(
                aircraft.atmosphere().density_kgpm3(0.0),
            ),
            esc_current_a: esc_current_a(
                &aircraft.airframe().propulsion,
                self.throttle,
                state.rotor_speed_radps,
            ),
        }
    }
}

/// The current the ESC draws from the battery, A: the motor's i = (δt V − K_e ω) / R
/// (braver-dynamics' motor model) times the duty δt, none when the ESC does not switch or the
/// rotor would feed the battery.
pub fn esc_current_a(
    p: &braver_dynamics::airframe::Propulsion,
    throttle: f64,
    rotor_speed_radps: f64,
) -> f64 {
    let duty = throttle.clamp(0.0, 1.0);
    if duty.is_nan() || duty <= 0.0 {
        return 0.0;
    }
    let k_e = braver_dynamics::propulsion::motor_constant(p);
    let motor_a = (duty * p.battery_voltage_v - k_e * rotor_speed_radps) / p.motor_resistance_ohm;
    (duty * motor_a).max(0.0)
}
