//! Speed of the ground link: one telemetry message built from a snapshot and encoded as a
//! MAVLink 2 frame; one flight-core cycle with and without the link's loop side (snapshot
//! published, commands polled); and one simulated second (100 cycles) with no link and with a
//! live link thread sending its telemetry over UDP.

use braver::sim_link::{GroundSide, run_linked};
use braver::sim_options::SimOptions;
use braver_dynamics::Aircraft;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::ground::{LinkLossAction, LinkWatchdog};
use braver_flight::{CoreConfig, FlightCore, Gains, Home, Measurement, Mode, SourceTimes, Start};
use braver_link::link::encode;
use braver_link::params::Params;
use braver_link::snapshot::{Snapshot, queues};
use braver_link::telemetry::{Rates, attitude, global_position};
use braver_link::{Link, LinkConfig, LinkUrl};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench_link(c: &mut Criterion) {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).expect("the Braver trims at 7 m/s");
    let mut core = FlightCore::new(
        aircraft.clone(),
        t,
        CoreConfig {
            mode: Mode::Cruise {
                altitude_m: 50.0,
                heading_rad: 0.0,
                airspeed_mps: 7.0,
            },
            gains: Gains::default(),
            home: Home::default(),
            failsafe: Default::default(),
            pitot: Default::default(),
            static_pressure_pa: 97_000.0,
            period_ns: 10_000_000,
            start: Start::InFlight,
            estimator: Default::default(),
        },
    );
    let mut m = Measurement {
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
    core.cycle_measured(&m, false);
    let snapshot = Snapshot::of(&core);
    let home = Home::default();
    let mut frame = Vec::with_capacity(300);
    c.bench_function("link/encode_attitude", |b| {
        b.iter(|| encode(&attitude(black_box(&snapshot)), 7, &mut frame))
    });
    c.bench_function("link/encode_global_position_int", |b| {
        b.iter(|| encode(&global_position(black_box(&snapshot), &home), 7, &mut frame))
    });
    c.bench_function("link/core_cycle_without_link", |b| {
        b.iter(|| {
            m.t_ns += 10_000_000;
            m.sources.last_good_ns = [Some(m.t_ns); 3];
            core.cycle_measured(black_box(&m), false)
        })
    });
    let (mut loop_end, mut link_end) = queues();
    c.bench_function("link/core_cycle_with_link", |b| {
        b.iter(|| {
            m.t_ns += 10_000_000;
            m.sources.last_good_ns = [Some(m.t_ns); 3];
            while loop_end.command().is_some() {}
            let out = core.cycle_measured(black_box(&m), false);
            loop_end.publish(&Snapshot::of(&core));
            // The link thread's side, so that the ring never fills.
            let _ = link_end.snapshots.pop();
            out
        })
    });
    let config = SimOptions {
        duration_s: 1.0,
        ..SimOptions::default()
    }
    .config()
    .expect("the main job's options");
    c.bench_function("link/simulated_second_without_link", |b| {
        b.iter(|| run_linked(&aircraft, &config, None, false, |_| {}, || false).map(|r| r.1))
    });
    let sink = std::net::UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let (loop_end, link_end) = queues();
    let link = Link::spawn(
        LinkConfig {
            url: LinkUrl::UdpOut(sink.local_addr().expect("bound")),
            rates: Rates { hz: [50.0; 9] },
            home,
            params: Params {
                gains: Gains::default(),
                airspeed_mps: 7.0,
                altitude_m: 50.0,
            },
            mission: Default::default(),
        },
        link_end,
    )
    .expect("a UDP link");
    let mut ground = GroundSide::new(loop_end, LinkWatchdog::new(10.0, LinkLossAction::Return));
    c.bench_function("link/simulated_second_with_link", |b| {
        b.iter(|| {
            run_linked(
                &aircraft,
                &config,
                Some(&mut ground),
                false,
                |_| {},
                || false,
            )
            .map(|r| r.1)
        })
    });
    link.stop();
}

criterion_group!(benches, bench_link);
criterion_main!(benches);
