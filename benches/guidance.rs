//! Speed of one L1 guidance step (a track and a circle), and of one whole flight-core cycle in
//! auto (sequencer, guidance, controller) against the same cycle in cruise.

use braver_flight::Mode;
use braver_flight::core::guidance::{L1Params, circle, track};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/support/mod.rs"]
mod support;

fn bench_guidance(c: &mut Criterion) {
    let p = L1Params::default();
    c.bench_function("guidance/l1_track", |b| {
        b.iter(|| {
            track(
                &p,
                black_box([0.0, 0.0]),
                black_box([150.0, 0.0]),
                black_box([60.0, 4.0]),
                black_box([6.9, 0.4]),
            )
        })
    });
    c.bench_function("guidance/l1_circle", |b| {
        b.iter(|| {
            circle(
                &p,
                black_box([0.0, 0.0]),
                30.0,
                true,
                black_box([31.0, 4.0]),
                black_box([-0.5, 6.9]),
            )
        })
    });
    let (aircraft, t) = support::trim_7();
    let mission = support::through(&[(150.0, 0.0), (150.0, 150.0)], 50.0);
    let m = support::off_track(&t);
    for (name, mode) in [
        ("guidance/core_cycle_cruise", support::CRUISE),
        ("guidance/core_cycle_auto", Mode::Auto { airspeed_mps: 7.0 }),
    ] {
        let mut core = support::core_in_flight(&aircraft, t, mode);
        core.set_mission(&mission);
        let mut m = m;
        c.bench_function(name, |b| {
            b.iter(|| {
                m.t_ns += 10_000_000;
                m.sources.last_good_ns = [Some(m.t_ns); 3];
                core.cycle_measured(black_box(&m), false)
            })
        });
    }
}

criterion_group!(benches, bench_guidance);
criterion_main!(benches);
