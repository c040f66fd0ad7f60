//! Speed of braver-control's real-time pieces and of the analysis: one step of the paper's
//! range compensator as second-order sections (target < 20 ns), one evaluation of the
//! saturated attitude law including the allocation to the surfaces (target < 200 ns), and a
//! 1000-point Bode sweep of the paper's loop.

use braver_control::attitude::{AttitudeGains, Surfaces, attitude_law};
use braver_control::range::{RangeController, paper_loop};
use braver_control::{BodePoint, TransferFunction};
use braver_dynamics::Aircraft;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench_control(c: &mut Criterion) {
    let mut range = RangeController::new(100.0, 8.0).expect("the paper's compensator at 100 Hz");
    range.bumpless_start(1.0);
    let mut k = 0u32;
    c.bench_function("control/sos_compensator_step", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            // A small varying error keeps the filter out of saturation.
            let err = if k & 1 == 0 { 1e-3 } else { -1e-3 };
            range.step(black_box(100.0 + err), black_box(100.0))
        })
    });

    let aircraft = Aircraft::default();
    let inertia = *aircraft.inertia_body();
    let surfaces = Surfaces {
        moment_per_rad: aircraft.surface_moment_per_rad(40.0),
        travel_rad: aircraft.surface_travel_rad(),
    };
    let gains = AttitudeGains::default();
    let eta = Vector3::new(0.3, 0.17, 0.52);
    let eta_dot = Vector3::new(0.05, -0.1, 0.4);
    let eta_d = Vector3::new(0.3, 0.05, 0.0);
    c.bench_function("control/attitude_law_with_allocation", |b| {
        b.iter(|| {
            attitude_law(
                black_box(&gains),
                black_box(&eta),
                black_box(&eta_dot),
                black_box(&eta_d),
                black_box(&inertia),
                black_box(&surfaces),
            )
        })
    });

    let l = paper_loop(0.7).expect("the paper's loop");
    let omegas = TransferFunction::logspace(1e-2, 1e3, 1000);
    let mut out: Vec<BodePoint> = Vec::with_capacity(1000);
    c.bench_function("control/bode_1000_points", |b| {
        b.iter(|| {
            l.bode_into(black_box(&omegas), &mut out);
            out.len()
        })
    });
}

criterion_group!(benches, bench_control);
criterion_main!(benches);
