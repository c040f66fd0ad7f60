//! The integrators a simulation can step the airplane with, and the Adams–Bashforth method.
//!
//! [`Integrator::Rk4`] (the default) is [`crate::rk4`]: four evaluations of the loads a step,
//! global error O(dt⁴), nothing kept between steps. [`Integrator::AdamsBashforth3`] is the
//! explicit three-step Adams–Bashforth method
//!
//! x_{n+1} = x_n + dt (23 f_n − 16 f_{n−1} + 5 f_{n−2}) / 12,
//!
//! one evaluation a step and global error O(dt³), the family JSBSim integrates with by default
//! (FGPropagate: Adams–Bashforth 2 for the velocities, 3 for the positions, rectangular Euler
//! for the rotation). It remembers the last two derivatives, so a [`Stepper`] carries them; its
//! first two steps are RK4 steps, which start the history without losing the order. At 1 kHz it
//! is stable for every mode of the airframe: its region on the negative real axis reaches
//! dt λ = −6/11, and the fastest mode here, the roll subsidence, has dt λ ≈ −0.03.
//!
//! The derivative of a step is taken with that step's commands and air, so the history spans a
//! change of commands as JSBSim's does: the step after a change has an O(dt²) local error
//! rather than O(dt⁴), which over the 100 Hz commands of a flight leaves the method O(dt²).

use crate::error::DynamicsError;
use crate::model::{Aircraft, Environment};
use crate::state::{Controls, State};
use serde::{Deserialize, Serialize};

/// How the airplane's state is advanced over one physics step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta (four evaluations a step).
    #[default]
    Rk4,
    /// Third-order Adams–Bashforth (one evaluation a step after the first two).
    #[serde(rename = "adams-bashforth-3")]
    AdamsBashforth3,
}

impl Integrator {
    /// Every integrator by the name the options give it.
    pub const NAMES: [(&'static str, Integrator); 2] = [
        ("rk4", Integrator::Rk4),
        ("adams-bashforth-3", Integrator::AdamsBashforth3),
    ];

    /// The option's name.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::AdamsBashforth3 => "adams-bashforth-3",
        }
    }
}

impl std::str::FromStr for Integrator {
    type Err = String;

    /// An integrator by name; the error lists the names.
    fn from_str(s: &str) -> Result<Self, String> {
        Self::NAMES
            .iter()
            .find(|(name, _)| *name == s)
            .map(|(_, i)| *i)
            .ok_or_else(|| format!("must be rk4 or adams-bashforth-3, got {s:?}"))
    }
}

/// Steps an airplane with one [`Integrator`], holding what a multistep method remembers.
#[derive(Debug, Clone)]
pub struct Stepper {
    integrator: Integrator,
    /// f_{n−1} and f_{n−2}, the newest first; `known` of them are valid.
    history: [State; 2],
    known: usize,
}

impl Stepper {
    /// A stepper with no history.
    pub fn new(integrator: Integrator) -> Self {
        Self {
            integrator,
            history: [State::zero(); 2],
            known: 0,
        }
    }

    /// Its integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Forgets the history: call it when the state jumps (a reset, a state set from outside),
    /// or the next steps would extrapolate the old trajectory's derivatives.
    pub fn forget(&mut self) {
        self.known = 0;
    }

    /// One step of `dt_s` from `state` at `t_s`, with commands and air held over it. The
    /// errors are [`Aircraft::step`]'s: a non-finite input or result is
    /// [`DynamicsError::Diverged`] with the last finite state.
    pub fn step(
        &mut self,
        aircraft: &Aircraft,
        t_s: f64,
        state: &State,
        controls: &Controls,
        env: &Environment,
        dt_s: f64,
    ) -> Result<State, DynamicsError> {
        if self.integrator == Integrator::Rk4 {
            return aircraft.step(t_s, state, controls, env, dt_s);
        }
        let f = aircraft.derivative(state, controls, env);
        let next = if self.known < 2 {
            aircraft.step(t_s, state, controls, env, dt_s)?
        } else {
            let [f1, f2] = &self.history;
            let h = dt_s / 12.0;
            let next = (*state + f * (23.0 * h) + *f1 * (-16.0 * h) + *f2 * (5.0 * h)).normalized();
            if !next.is_finite() {
                // The RK4 step names what was not finite (the commands, the air or the state).
                return aircraft
                    .step(t_s, state, controls, env, dt_s)
                    .and_then(|_| {
                        Err(DynamicsError::Diverged {
                            time_s: t_s,
                            what: "the step produced a non-finite state",
                            last_good: Box::new(*state),
                        })
                    });
            }
            next
        };
        self.history = [f, self.history[0]];
        self.known = (self.known + 1).min(2);
        Ok(next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trim::{Trim, TrimRequest, trim};

    /// The airplane trimmed at 10 m/s, and that trim disturbed in roll, pitch and sideslip.
    fn disturbed() -> (Aircraft, Trim, State) {
        let aircraft = Aircraft::default();
        let t = trim(&aircraft, &TrimRequest::level(10.0)).expect("trims at 10 m/s");
        let mut state = t.state;
        state.omega_body_radps.x = 0.5;
        state.omega_body_radps.y = -0.2;
        state.vel_body_mps.y = 0.8;
        (aircraft, t, state)
    }

    /// `steps` steps of `dt_s` from `state` at the trim's commands in still air.
    fn fly_on(
        stepper: &mut Stepper,
        aircraft: &Aircraft,
        t: &Trim,
        mut state: State,
        steps: usize,
        dt_s: f64,
    ) -> State {
        for k in 0..steps {
            state = stepper
                .step(
                    aircraft,
                    k as f64 * dt_s,
                    &state,
                    &t.controls,
                    &Environment::default(),
                    dt_s,
                )
                .expect("finite");
        }
        state
    }

    /// Flies the disturbed airplane for `duration_s`.
    fn fly(integrator: Integrator, dt_s: f64, duration_s: f64) -> State {
        let (aircraft, t, state) = disturbed();
        let steps = (duration_s / dt_s).round() as usize;
        fly_on(
            &mut Stepper::new(integrator),
            &aircraft,
            &t,
            state,
            steps,
            dt_s,
        )
    }

    fn distance(a: &State, b: &State) -> f64 {
        (a.pos_ned_m - b.pos_ned_m).norm()
            + (a.vel_body_mps - b.vel_body_mps).norm()
            + (a.q_body_to_ned - b.q_body_to_ned).norm()
            + (a.omega_body_radps - b.omega_body_radps).norm()
    }

    #[test]
    fn adams_bashforth_3_converges_at_third_order_to_the_rk4_flight() {
        // Two seconds of the disturbed airplane; the RK4 flight at 0.25 ms is the reference
        // (its own error, O(dt⁴), is ~1e-13 here).
        let reference = fly(Integrator::Rk4, 2.5e-4, 2.0);
        let errors: Vec<f64> = [4e-3, 2e-3, 1e-3]
            .iter()
            .map(|&dt| distance(&fly(Integrator::AdamsBashforth3, dt, 2.0), &reference))
            .collect();
        for pair in errors.windows(2) {
            // Third order: halving the step divides the error by 8 (7–9 allowed).
            let ratio = pair[0] / pair[1];
            assert!(
                (7.0..9.0).contains(&ratio),
                "errors {errors:?}, ratio {ratio}"
            );
        }
        // At the simulator's 1 kHz, 2 s of flight end 1.4e-7 from RK4's (m, m/s, rad/s).
        assert!(errors[2] < 2e-7, "{errors:?}");
    }

    #[test]
    fn rk4_through_the_stepper_is_the_aircrafts_step() {
        let (aircraft, t, mut s) = disturbed();
        let via_stepper = fly(Integrator::Rk4, 1e-3, 0.5);
        for k in 0..500 {
            s = aircraft
                .step(
                    k as f64 * 1e-3,
                    &s,
                    &t.controls,
                    &Environment::default(),
                    1e-3,
                )
                .expect("finite");
        }
        assert_eq!(via_stepper, s);
    }

    #[test]
    fn forgetting_restarts_with_rk4_steps() {
        let (aircraft, t, _) = disturbed();
        let mut ab = Stepper::new(Integrator::AdamsBashforth3);
        let s = fly_on(&mut ab, &aircraft, &t, t.state, 10, 1e-3);
        ab.forget();
        // The first two steps after forgetting are RK4 steps, exactly.
        let mut rk4 = Stepper::new(Integrator::Rk4);
        let expected = fly_on(&mut rk4, &aircraft, &t, s, 2, 1e-3);
        assert_eq!(fly_on(&mut ab, &aircraft, &t, s, 2, 1e-3), expected);
    }

    #[test]
    fn a_non_finite_command_is_named_as_rk4_names_it() {
        let (aircraft, t, _) = disturbed();
        let mut ab = Stepper::new(Integrator::AdamsBashforth3);
        let s = fly_on(&mut ab, &aircraft, &t, t.state, 3, 1e-3);
        let mut bad = t.controls;
        bad.elevator_rad = f64::NAN;
        match ab.step(&aircraft, 0.003, &s, &bad, &Environment::default(), 1e-3) {
            Err(DynamicsError::Diverged {
                what, last_good, ..
            }) => {
                assert_eq!(what, "non-finite controls");
                assert_eq!(*last_good, s);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn names_round_trip_and_a_bad_one_lists_them() {
        #[derive(Deserialize)]
        struct Table {
            integrator: Integrator,
        }
        for (name, i) in Integrator::NAMES {
            assert_eq!(name.parse::<Integrator>(), Ok(i));
            assert_eq!(i.name(), name);
            // Configuration files spell it the same way.
            let t: Table = toml::from_str(&format!("integrator = \"{name}\"")).unwrap();
            assert_eq!(t.integrator, i);
        }
        assert_eq!(
            "euler".parse::<Integrator>(),
            Err("must be rk4 or adams-bashforth-3, got \"euler\"".into())
        );
    }
}
