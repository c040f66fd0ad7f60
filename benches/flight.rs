//! Speed of one control cycle of the flight controller (attitude law, outer loops, airframe
//! moment cancellation and allocation), of one whole `braver fly` cycle with in-memory ports,
//! and of one simulated second (1000 physics steps, 100 control cycles).

use braver_dynamics::Aircraft;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::{FlightController, Gains};
use braver_sim::{Pilot, SimConfig, run};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/support/mod.rs"]
mod support;

fn bench_flight(c: &mut Criterion) {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).expect("the Braver trims at 7 m/s");
    let mut fc = FlightController::new(aircraft.clone(), t, Gains::default());
    let (mode, m) = support::manoeuvre();
    c.bench_function("flight/controller_cycle", |b| {
        b.iter(|| fc.update(&mode, black_box(&m), 0.01))
    });
    // One whole `braver fly` cycle: the three in-memory ports carrying a cycle's bytes (a
    // 100-byte NAV-PVT every 20th cycle, a 43-byte SENSOR_DATA every cycle, a Pitot read every
    // 10th), parse, navigate, failsafes, control, pulses, log enqueue; armed.
    let path = std::env::temp_dir().join(format!("braver-bench-{}.mcap", std::process::id()));
    let log =
        braver_flight::core::log::FlightLog::create(&path, false).expect("a log in the temp dir");
    let (mut onboard, _) =
        braver_sim::world::scripted::scripted_onboard(2000, Some(log), Some(1.0));
    let mut t_ns = 0u64;
    for _ in 0..200 {
        onboard.step(t_ns, 0, false, 0);
        t_ns += 10_000_000;
    }
    assert!(onboard.core().armed());
    c.bench_function("flight/fly_cycle", |b| {
        b.iter(|| {
            t_ns += 10_000_000;
            onboard.step(black_box(t_ns), 0, false, 0)
        })
    });
    onboard.finish_log();
    std::fs::remove_file(&path).ok();
    let config = SimConfig {
        duration_s: 1.0,
        pilot: Pilot::Controller(mode),
        ..SimConfig::default()
    };
    c.bench_function("flight/simulated_second", |b| {
        b.iter(|| run(&aircraft, black_box(&config)).map(|r| r.samples.len()))
    });
}

criterion_group!(benches, bench_flight);
criterion_main!(benches);
