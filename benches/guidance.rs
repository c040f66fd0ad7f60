//! Speed of one L1 guidance step (a track and a circle), and of one whole flight-core cycle in
//! auto (sequencer, guidance, controller) against the same cycle in cruise.

use braver_dynamics::Aircraft;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::guidance::{L1Params, circle, track};
use braver_flight::mission::{Mission, MissionItem};
use braver_flight::{CoreConfig, FlightCore, Gains, Home, Measurement, Mode, SourceTimes, Start};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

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
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).expect("the Braver trims at 7 m/s");
    let home = Home::default();
    let items: Vec<MissionItem> = [(150.0, 0.0), (150.0, 150.0)]
        .iter()
        .map(|&(n, e)| {
            let (lat, lon) = home.lat_lon_deg(n, e);
            MissionItem::waypoint(lat, lon, 50.0)
        })
        .collect();
    let mission = Mission::from_items(&items).expect("a valid mission");
    let m = Measurement {
        t_ns: 0,
        sources: SourceTimes {
            last_good_ns: [Some(0); 3],
        },
        euler_rad: Vector3::new(0.05, t.theta_rad, 0.02),
        omega_body_radps: Vector3::new(0.01, 0.0, 0.0),
        altitude_m: 49.0,
        climb_rate_mps: 0.1,
        airspeed_mps: 7.1,
        rotor_speed_radps: t.rotor_speed_radps,
        specific_force_body_mps2: Vector3::new(0.1, 0.0, -9.8),
        pos_ned_m: Vector3::new(60.0, 4.0, -49.0),
        vel_ned_mps: Vector3::new(6.9, 0.4, 0.0),
    };
    for (name, mode) in [
        (
            "guidance/core_cycle_cruise",
            Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: 0.0,
                airspeed_mps: 7.0,
            },
        ),
        ("guidance/core_cycle_auto", Mode::Auto { airspeed_mps: 7.0 }),
    ] {
        let mut core = FlightCore::new(
            aircraft.clone(),
            t,
            CoreConfig {
                mode,
                gains: Gains::default(),
                home,
                failsafe: Default::default(),
                pitot: Default::default(),
                static_pressure_pa: 97_000.0,
                period_ns: 10_000_000,
                start: Start::InFlight,
                estimator: Default::default(),
            },
        );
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
