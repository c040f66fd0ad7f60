//! The ground link costs the control loop nothing: a flight with no link, with a link whose
//! thread never takes anything (stalled: its queues fill and the loop drops, counted), and with
//! a real link thread sending to a UDP port nobody listens on, runs the same cycles and flies
//! bit for bit the same trajectory. Measured by counting cycles and comparing samples, not by
//! wall time.

use braver_dynamics::Aircraft;
use braver_flight::host::ground::{LinkLossAction, LinkWatchdog};
use braver_link::snapshot::{SNAPSHOT_SLOTS, queues};
use braver_link::telemetry::Rates;
use braver_link::{Link, LinkUrl};
use braver_sim::link::{GroundSide, run_linked};

mod support;

fn watchdog() -> LinkWatchdog {
    LinkWatchdog::new(2.0, LinkLossAction::Return)
}

#[test]
fn an_absent_stalled_or_unheard_link_changes_nothing_in_the_loop() {
    let aircraft = Aircraft::default();
    let config = braver_sim::SimConfig {
        duration_s: 5.0,
        ..braver_sim::SimConfig::default()
    };
    // The flight with the link's loop side `ground` (or none), nothing observed or stopped.
    let fly = |ground: Option<&mut GroundSide>| {
        run_linked(&aircraft, &config, ground, false, |_| {}, || false).unwrap()
    };
    let (alone, none) = fly(None);
    assert_eq!(none.cycles, 500);
    assert_eq!(alone.samples.len(), 500);

    // Stalled: the link's end is held but never read.
    let (loop_end, _stalled_link_end) = queues();
    let mut ground = GroundSide::new(loop_end, watchdog());
    let (stalled, c) = fly(Some(&mut ground));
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
        support::link_config(
            LinkUrl::UdpOut(format!("127.0.0.1:{port}").parse().unwrap()),
            Rates::default(),
            Default::default(),
        ),
        link_end,
    )
    .unwrap();
    let mut ground = GroundSide::new(loop_end, watchdog());
    let (unheard, c) = fly(Some(&mut ground));
    let stats = link.stop();
    assert_eq!(c.cycles, 500);
    assert_eq!(unheard.samples, alone.samples);
    // No ground station: no heartbeat, so no link loss and no command.
    assert_eq!(c.commands, 0);
    assert!(!ground.watchdog.lost());
    assert!(stats.sent > 0, "{stats:?}");
    assert_eq!(stats.received, 0);
}

/// A mission, a current item and gains sent by the ground mid-flight are in the log (`/ground`)
/// and replay makes them again before the same cycle: every command comes back bit for bit.
/// Without the `/ground` records the replay departs from the flight at the upload.
#[test]
fn ground_sent_missions_and_gains_replay_bit_for_bit() {
    use braver_flight::core::autopilot::LoiterCircle;
    use braver_flight::core::log::FlightLog;
    use braver_flight::core::mission::{Mission, MissionItem};
    use braver_flight::host::ground::GroundCommand;
    use braver_flight::{Gains, Home};
    use braver_io::mcap_log::read_log_file;
    use braver_sim::replay::{ReplaySetup, replay};

    let aircraft = Aircraft::default();
    let config = braver_sim::SimConfig {
        duration_s: 6.0,
        ..braver_sim::SimConfig::default()
    };
    let home = Home::default();
    let corner = |n: f64, e: f64| {
        let (lat, lon) = home.lat_lon_deg(n, e);
        MissionItem::waypoint(lat, lon, 60.0)
    };
    let mission = Mission::from_items(&[
        corner(100.0, 50.0),
        corner(100.0, 150.0),
        corner(0.0, 150.0),
    ])
    .unwrap();
    let mut gains = Gains::default();
    gains.attitude.ks1.z *= 1.5;
    gains.guidance.period_s = 12.0;
    let upload_ns = 2_000_000_000;
    let moved_home = {
        let (lat, lon) = home.lat_lon_deg(0.0, 200.0);
        Home {
            lat_deg: lat,
            lon_deg: lon,
            h_msl_m: home.h_msl_m + 10.0,
        }
    };

    let path =
        std::env::temp_dir().join(format!("braver-ground-replay-{}.mcap", std::process::id()));
    let mut log = FlightLog::create(&path, true).unwrap();
    let (loop_end, mut link_end) = queues();
    let mut ground = GroundSide::new(loop_end, watchdog());
    let (result, c) = run_linked(
        &aircraft,
        &config,
        Some(&mut ground),
        false,
        |tick| {
            log.record(&tick.record);
            // After the cycle at 2 s: applied before the next one, as from the link thread.
            if tick.record.t_ns == upload_ns {
                for cmd in [
                    GroundCommand::SetMission(mission),
                    GroundCommand::SetCurrentItem(1),
                    GroundCommand::SetGains(gains),
                    GroundCommand::SetMode(2),
                    GroundCommand::LoiterAt {
                        circle: LoiterCircle {
                            center_ne_m: [150.0, 80.0],
                            radius_m: 50.0,
                            clockwise: false,
                        },
                        altitude_m: 60.0,
                    },
                    GroundCommand::SetHome(moved_home),
                ] {
                    link_end.commands.push((0, cmd)).unwrap();
                }
            }
        },
        || false,
    )
    .unwrap();
    log.finish().unwrap();
    assert_eq!((c.commands, c.refused), (6, 0));
    let contents = read_log_file(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let changed_at = upload_ns + 10_000_000;
    let ground_records: Vec<_> = contents
        .messages
        .iter()
        .filter(|m| m.topic == "/ground")
        .map(|m| m.log_time_ns)
        .collect();
    // Gains, three mission items, the current item, the loiter circle and the home, all
    // before the cycle after the upload.
    assert_eq!(ground_records, [changed_at; 7]);

    let setup = ReplaySetup::sim(Gains::default(), config.airspeed_mps);
    let same = replay(&aircraft, &contents, &setup).unwrap();
    assert_eq!(same.cycles.len(), result.samples.len());
    assert_eq!(
        same.first_difference_t_ns, None,
        "{:?}",
        same.max_abs_difference
    );
    assert_eq!(same.max_abs_difference, [0.0; 4]);

    let mut without = contents.clone();
    without.messages.retain(|m| m.topic != "/ground");
    let departed = replay(&aircraft, &without, &setup).unwrap();
    assert_eq!(departed.first_difference_t_ns, Some(changed_at));
}
