//! Speed of the navigation estimator (braver-flight `estimator.rs`): one prediction (strapdown
//! step and the 16-state covariance propagation), one GPS update (latency-compensated position
//! and velocity, two 3-D updates) and one Pitot air-velocity update.

use braver_flight::core::estimator::{Estimator, EstimatorConfig, GpsFix};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

/// An estimator after 10 s of straight and level flight at 7 m/s north.
fn flying() -> (Estimator, u64) {
    let mut e = Estimator::new(EstimatorConfig::default());
    let f = Vector3::new(0.0, 0.0, -9.80665);
    let mut t_ns = 0;
    for k in 1..=1000u64 {
        t_ns = k * 10_000_000;
        e.predict(t_ns, 0.01, &Vector3::zeros(), &f);
        if k % 20 == 0 {
            e.update_gps(t_ns, &fix(t_ns));
        }
        if k % 10 == 0 {
            e.update_airspeed(7.0);
        }
    }
    (e, t_ns)
}

fn fix(t_ns: u64) -> GpsFix {
    GpsFix {
        pos_ned_m: Vector3::new((t_ns as f64 / 1e9 - 0.15) * 7.0, 0.0, -50.0),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        h_acc_m: 1.87,
        v_acc_m: 3.1,
        s_acc_mps: 0.15,
    }
}

fn bench_estimator(c: &mut Criterion) {
    let f = Vector3::new(0.1, 0.0, -9.80665);
    let euler = Vector3::new(0.01, 0.05, 0.02);
    let (e0, t0) = flying();
    // From the same flying state each time (a long run of predictions alone would decay the
    // Gauss–Markov terms into subnormal numbers and time those instead).
    c.bench_function("estimator/predict", |b| {
        b.iter_batched_ref(
            || e0.clone(),
            |e| {
                e.predict(
                    black_box(t0 + 10_000_000),
                    0.01,
                    black_box(&euler),
                    black_box(&f),
                )
            },
            criterion::BatchSize::SmallInput,
        )
    });
    let gps = fix(t0);
    c.bench_function("estimator/gps_update", |b| {
        b.iter_batched_ref(
            || e0.clone(),
            |e| e.update_gps(black_box(t0), black_box(&gps)),
            criterion::BatchSize::SmallInput,
        )
    });
    c.bench_function("estimator/airspeed_update", |b| {
        b.iter_batched_ref(
            || e0.clone(),
            |e| e.update_airspeed(black_box(7.0)),
            criterion::BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench_estimator);
criterion_main!(benches);
