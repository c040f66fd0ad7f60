//! Throughput of Monte Carlo campaigns: 100 30-second flights of `upset-recovery` (every
//! aerodynamic coefficient of the world dispersed ±20 %, each run its own turbulence seed) on
//! 1 and 2 worker threads. Flights per second = 100 / the time per iteration.

use braver_dynamics::Aircraft;
use braver_sim::monte_carlo::{Campaign, Control, Dispersions};
use braver_sim::scenario::Scenario;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_campaign(c: &mut Criterion) {
    let aircraft = Aircraft::default();
    let base = Scenario::load("upset-recovery")
        .and_then(|s| s.config())
        .expect("the built-in loads");
    let mut d = Dispersions::default();
    for spec in ["aero=uniform:0.8:1.2", "turbulence_seed=1"] {
        d.add_spec(spec).expect("a valid dispersion");
    }
    let campaign = Campaign {
        aircraft: &aircraft,
        base: &base,
        dispersions: &d,
        seed: 1,
    };
    let mut group = c.benchmark_group("monte_carlo");
    group.sample_size(10);
    for workers in [1, 2] {
        group.bench_function(
            format!("upset_recovery_100_flights_{workers}_workers"),
            |b| {
                b.iter(|| {
                    campaign
                        .fly_range(0..100, Some(workers), &Control::default())
                        .expect("the campaign runs")
                })
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_campaign);
criterion_main!(benches);
