//! The ground link costs the control loop nothing: a flight with no link, with a link whose
//! thread never takes anything (stalled: its queues fill and the loop drops, counted), and with
//! a real link thread sending to a UDP port nobody listens on, runs the same cycles and flies
//! bit for bit the same trajectory. Measured by counting cycles and comparing samples, not by
//! wall time.

use braver::sim_link::{GroundSide, run_linked};
use braver::sim_options::SimOptions;
use braver_dynamics::Aircraft;
use braver_flight::Gains;
use braver_flight::ground::{LinkLossAction, LinkWatchdog};
use braver_link::params::Params;
use braver_link::snapshot::{SNAPSHOT_SLOTS, queues};
use braver_link::telemetry::Rates;
use braver_link::{Link, LinkConfig, LinkUrl};

fn watchdog() -> LinkWatchdog {
    LinkWatchdog::new(2.0, LinkLossAction::Return)
}

#[test]
fn an_absent_stalled_or_unheard_link_changes_nothing_in_the_loop() {
    let aircraft = Aircraft::default();
    let config = SimOptions {
        duration_s: 5.0,
        ..SimOptions::default()
    }
    .config()
    .unwrap();
    let (alone, none) = run_linked(&aircraft, &config, None, false, |_| {}, || false).unwrap();
    assert_eq!(none.cycles, 500);
    assert_eq!(alone.samples.len(), 500);

    // Stalled: the link's end is held but never read.
    let (loop_end, _stalled_link_end) = queues();
    let mut ground = GroundSide::new(loop_end, watchdog());
    let (stalled, c) = run_linked(
        &aircraft,
        &config,
        Some(&mut ground),
        false,
        |_| {},
        || false,
    )
    .unwrap();
    assert_eq!(c.cycles, 500);
    assert_eq!(stalled.samples, alone.samples);
    // The snapshot ring took its 256 and the loop dropped the rest instead of waiting.
    assert_eq!(c.dropped, 500 - SNAPSHOT_SLOTS as u64);
    assert_eq!(c.commands, 0);

    // A real link thread, sending to a port nobody listens on.
    let silent = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = silent.local_addr().unwrap().port();
    drop(silent);
    let (loop_end, link_end) = queues();
    let link = Link::spawn(
        LinkConfig {
            url: LinkUrl::UdpOut(format!("127.0.0.1:{port}").parse().unwrap()),
            rates: Rates::default(),
            home: Default::default(),
            params: Params {
                gains: Gains::default(),
                airspeed_mps: 7.0,
                altitude_m: 50.0,
            },
            mission: Default::default(),
        },
        link_end,
    )
    .unwrap();
    let mut ground = GroundSide::new(loop_end, watchdog());
    let (unheard, c) = run_linked(
        &aircraft,
        &config,
        Some(&mut ground),
        false,
        |_| {},
        || false,
    )
    .unwrap();
    let stats = link.stop();
    assert_eq!(c.cycles, 500);
    assert_eq!(unheard.samples, alone.samples);
    // No ground station: no heartbeat, so no link loss and no command.
    assert_eq!(c.commands, 0);
    assert!(!ground.watchdog.lost());
    assert!(stats.sent > 0, "{stats:?}");
    assert_eq!(stats.received, 0);
}
