//! Speed of the 6-DOF model: one derivative evaluation, one RK4 step (four evaluations) and one
//! Adams–Bashforth 3 step (one evaluation, from a full history), chained as a flight steps.

use braver_dynamics::multistep::{Integrator, Stepper};
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Environment};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_dynamics(c: &mut Criterion) {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(10.0)).expect("the Braver trims at 10 m/s");
    let mut state = t.state;
    state.omega_body_radps.x = 0.2;
    state.vel_body_mps.y = 0.5;
    let env = Environment {
        wind_ned_mps: nalgebra::Vector3::new(1.0, -2.0, 0.1),
        ..Environment::default()
    };
    c.bench_function("dynamics/derivative", |b| {
        b.iter(|| aircraft.derivative(black_box(&state), black_box(&t.controls), black_box(&env)))
    });
    c.bench_function("dynamics/rk4_step", |b| {
        b.iter(|| {
            aircraft.step(
                0.0,
                black_box(&state),
                black_box(&t.controls),
                black_box(&env),
                1e-3,
            )
        })
    });
}

/// A flight's step follows the previous one (its state is the last result), and a multistep
/// method needs its history: the Adams–Bashforth step is measured flying on from itself.
fn bench_multistep(c: &mut Criterion) {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(10.0)).expect("the Braver trims at 10 m/s");
    let env = Environment::default();
    let mut stepper = Stepper::new(Integrator::AdamsBashforth3);
    let mut state = t.state;
    let mut time_s = 0.0;
    c.bench_function("dynamics/adams_bashforth_3_step", |b| {
        b.iter(|| {
            state = stepper
                .step(
                    &aircraft,
                    time_s,
                    &state,
                    black_box(&t.controls),
                    &env,
                    1e-3,
                )
                .expect("finite");
            time_s += 1e-3;
        })
    });
}

criterion_group!(benches, bench_dynamics, bench_multistep);
criterion_main!(benches);
