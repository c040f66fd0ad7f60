//! Speed of the ground link: one telemetry message built from a snapshot and encoded as a
//! MAVLink 2 frame; one flight-core cycle with and without the link's loop side (snapshot
//! published, commands polled); and one simulated second (100 cycles) with no link and with a
//! live link thread sending its telemetry over UDP.

use braver_flight::Home;
use braver_flight::host::ground::{LinkLossAction, LinkWatchdog};
use braver_link::link::encode;
use braver_link::snapshot::{Snapshot, queues};
use braver_link::telemetry::{Rates, attitude, global_position};
use braver_link::{Link, LinkUrl};
use braver_sim::link::{GroundSide, run_linked};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "../tests/support/mod.rs"]
mod support;

fn bench_link(c: &mut Criterion) {
    let (aircraft, t) = support::trim_7();
    let mut core = support::core_in_flight(&aircraft, t, support::CRUISE);
    let mut m = support::off_track(&t);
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
    let config = braver_sim::SimConfig {
        duration_s: 1.0,
        ..braver_sim::SimConfig::default()
    };
    c.bench_function("link/simulated_second_without_link", |b| {
        b.iter(|| run_linked(&aircraft, &config, None, false, |_| {}, || false).map(|r| r.1))
    });
    let sink = std::net::UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
    let (loop_end, link_end) = queues();
    let link = Link::spawn(
        support::link_config(
            LinkUrl::UdpOut(sink.local_addr().expect("bound")),
            Rates { hz: [50.0; 9] },
            home,
        ),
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
