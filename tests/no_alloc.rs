//! The hard real-time path allocates nothing. A counting global allocator watches, each on its
//! own thread: one RK4 step of the full 6-DOF model with its loads; one flight-controller
//! cycle; the sensor encoding and the navigator; and braver-control's run-time pieces.

use braver_control::attitude::{AttitudeGains, Surfaces, attitude_law};
use braver_control::butterworth::lowpass;
use braver_control::outer::{AirspeedHold, AltitudeHold, HeadingHold};
use braver_control::range::RangeController;
use braver_control::sos::SosFilter;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_dynamics::{Aircraft, Environment};
use nalgebra::Vector3;
use std::hint::black_box;

mod support;

#[path = "../crates/braver-io/tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn six_dof_step_does_not_allocate() {
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(8.0)).unwrap();
    let env = Environment {
        wind_ned_mps: nalgebra::Vector3::new(2.0, -1.0, 0.3),
        ..Environment::default()
    };
    let mut state = t.state;
    let n = allocations(|| {
        for i in 0..1000 {
            state = aircraft
                .step(i as f64 * 1e-3, &state, &t.controls, &env, 1e-3)
                .unwrap();
        }
        std::hint::black_box(aircraft.loads(&state, &t.controls, &env));
    });
    assert_eq!(n, 0, "the 6-DOF step allocated {n} times");
    // The counter itself works: a Vec allocates.
    assert!(allocations(|| drop(std::hint::black_box(vec![1u8; 64]))) > 0);
}

#[test]
fn flight_controller_cycle_does_not_allocate() {
    use braver_flight::{FlightController, Gains};
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    let mut fc = FlightController::new(aircraft, t, Gains::default());
    let (mode, m) = support::manoeuvre();
    let n = allocations(|| {
        for _ in 0..1000 {
            std::hint::black_box(fc.update(&mode, std::hint::black_box(&m), 0.01));
        }
    });
    assert_eq!(n, 0, "the control cycle allocated {n} times");
}

/// The simulated sensors' encoding (the realistic model, with a sustained 50 m GPS glitch from
/// 50 s on) and the onboard library's whole control cycle (parsers, navigator and its
/// estimator through prediction, fusion, gating and a re-initialisation, health monitor,
/// controller) over 10 000 cycles.
#[test]
fn sensor_encoding_and_the_flight_core_cycle_do_not_allocate() {
    use braver_flight::{CoreConfig, CycleInput, FlightCore, Mode, Start};
    use braver_sim::world::sensor_models::{GpsModel, RealisticModel};
    use braver_sim::world::sensors::{Home, SensorBytes, SensorModel, SensorSuite, Truth};
    use nalgebra::Vector3;
    let home = Home::default();
    let model = SensorModel::Realistic(RealisticModel {
        gps: GpsModel {
            glitch_start_s: 50.0,
            glitch_duration_s: 1000.0,
            glitch_ned_m: [50.0, 0.0, 0.0],
            ..GpsModel::default()
        },
        ..RealisticModel::default()
    });
    let mut suite = SensorSuite::new(home, model, 3);
    let aircraft = Aircraft::default();
    let t = trim(&aircraft, &TrimRequest::level(7.0)).unwrap();
    let mode = Mode::Cruise {
        altitude_m: 50.0,
        heading_rad: 0.2,
        airspeed_mps: 7.0,
    };
    let config = CoreConfig {
        rc: Some(braver_flight::core::rc::RcConfig {
            loss_action: braver_flight::core::rc::RcLossAction::Continue,
            ..Default::default()
        }),
        ..support::core_config(mode, home, *suite.pitot(), Start::InFlight)
    };
    let mut core = FlightCore::new(aircraft, t, config);
    // The safety pilot's receiver: auto, 1 s of fbwa with centred sticks, auto again, then
    // 1 s of silence (an RC loss and its release).
    let rc_frame = |mode_us: f64| {
        let mut f = braver_io::sbus::SbusFrame::default();
        f.channels[7] = braver_io::sbus::us_to_raw(mode_us);
        f.to_bytes()
    };
    let (rc_auto, rc_fbwa) = (rc_frame(2000.0), rc_frame(1500.0));
    let mut bytes = SensorBytes::default();
    let mut truth = Truth {
        time_ns: 0,
        pos_ned_m: Vector3::new(10.0, 5.0, -50.0),
        vel_ned_mps: Vector3::new(7.0, 0.0, 0.0),
        euler_rad: Vector3::new(0.1, 0.06, 0.0),
        omega_body_radps: Vector3::zeros(),
        specific_force_body_mps2: Vector3::new(0.2, 0.0, -9.8),
        dynamic_pressure_pa: 28.3,
        temperature_k: 298.15,
        // The core's static pressure at home, the barometer's zero.
        home_pressure_pa: 97_000.0,
        esc_current_a: 0.0,
    };
    let mut events = 0;
    let mut kinds = [None; 16];
    let n = allocations(|| {
        for k in 0..10_000u64 {
            truth.time_ns = k * 10_000_000;
            truth.pos_ned_m.x = 10.0 + 7.0 * truth.time_ns as f64 / 1e9;
            suite.sample(&truth, &mut bytes);
            let input = CycleInput {
                rc: match k {
                    2000..3000 => &rc_fbwa[..],
                    6000..7000 => &[],
                    _ => &rc_auto[..],
                },
                battery: None,
                ..bytes.cycle_input(truth.time_ns)
            };
            std::hint::black_box(core.cycle(&input));
            std::hint::black_box(core.record(input, 0, 0));
            while let Some(e) = core.pop_event() {
                if let Some(slot) = kinds.get_mut(events) {
                    *slot = Some(e.kind);
                }
                events += 1;
            }
        }
    });
    assert_eq!(n, 0, "the sensor path and the cycle allocated {n} times");
    assert_eq!(core.nav_counters().ahrs_samples, 10_000);
    assert_eq!(core.nav_counters().gps_fixes, 500);
    // The glitch: rejected for 5 s, then one re-initialisation (its event).
    let est = core.nav().estimator().counters();
    assert_eq!(est.resets, 1);
    assert!(est.gps_rejected >= 25, "{est:?}");
    // And the receiver's: auto, fbwa, auto, lost, regained.
    println!("events: {:?}", &kinds[..events.min(16)]);
    assert_eq!(events, 6);
    assert_eq!(core.rc().unwrap().parser().rc_counters().frames, 9_000);
}

/// The whole `braver fly` cycle ([`Onboard::step`]): non-blocking reads of the three
/// in-memory ports, the flight core, the pulses written to the output, the log enqueued (the
/// MCAP writer runs on its own thread), arming after one second, over 10 000 cycles.
#[test]
fn the_fly_cycle_with_in_memory_ports_does_not_allocate() {
    use braver_flight::core::log::FlightLog;
    let path = std::env::temp_dir().join(format!("braver-noalloc-{}.mcap", std::process::id()));
    let log = FlightLog::create(&path, false).unwrap();
    let (mut onboard, writes) =
        braver_sim::world::scripted::scripted_onboard(10_000, Some(log), Some(1.0));
    let n = allocations(|| {
        for k in 0..10_000u64 {
            black_box(onboard.step(k * 10_000_000, 0, false, 0));
        }
    });
    onboard.finish_log();
    std::fs::remove_file(&path).ok();
    assert_eq!(n, 0, "the fly cycle allocated {n} times");
    assert_eq!(writes.load(std::sync::atomic::Ordering::Relaxed), 10_000);
    assert_eq!(onboard.core().nav_counters().ahrs_samples, 10_000);
    assert_eq!(onboard.core().nav_counters().gps_fixes, 500);
    assert_eq!(onboard.core().nav_counters().pitot_samples, 1000);
    // Healthy after the 1 s release time; armed at the first cycle past --arm-after 1 s.
    assert!(onboard.core().armed());
    let kinds: Vec<_> = onboard.events().map(|e| e.kind).collect();
    use braver_flight::core::health::EventKind;
    assert_eq!(
        kinds,
        [
            EventKind::SourceHealthy,
            EventKind::SourceHealthy,
            EventKind::SourceHealthy,
            EventKind::Armed
        ]
    );
}

/// The same cycle on the real port path: the GPS, AHRS and Pitot bytes written into
/// pseudo-terminals by another thread, each port served by its I/O thread, the pulses leaving
/// through the output thread to a Maestro on a fourth pseudo-terminal. Over 10 000 cycles the
/// control thread allocates nothing, and every byte and command arrives.
#[test]
fn the_fly_cycle_on_pseudo_terminals_does_not_allocate() {
    use braver_flight::host::onboard::Devices;
    use braver_flight::host::output_thread::OutputThread;
    use braver_flight::host::port_thread::PortThread;
    use braver_flight::host::rt::ThreadPolicy;
    use braver_io::maestro::MaestroParser;
    use braver_io::pitot_link::{StandInPitot, encode};
    use braver_io::pwm::MaestroOutput;
    use braver_io::serial::{BytePort, SerialPort};
    use std::sync::Arc;
    use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
    const CYCLES: usize = 10_000;
    // The device end is opened by its path, as `braver fly` opens a port (raw mode: no byte
    // of a binary frame is taken for a control character); the pair's own slave end stays
    // open beside it so that the terminal lives.
    let mut slaves = Vec::new();
    let mut pty = || {
        let (mut master, slave) = serialport::TTYPort::pair().expect("a pseudo-terminal");
        let name = serialport::SerialPort::name(&slave).expect("its name");
        slaves.push(slave);
        // The world's end waits as long as it must for room (a loaded machine may keep the
        // reader's I/O thread away from the terminal for longer than a serial write's usual
        // 100 ms), writing every byte once.
        serialport::SerialPort::set_timeout(&mut master, std::time::Duration::from_secs(20))
            .unwrap();
        (master, SerialPort::open(&name, 115_200).unwrap())
    };
    let served = |name: &str, port: SerialPort| {
        let reopen: braver_flight::host::port_thread::Reopen = Box::new(|| {
            Err(braver_io::serial::PortError::Io(
                std::io::ErrorKind::NotFound.into(),
            ))
        });
        PortThread::spawn(
            name,
            Box::new(port),
            reopen,
            Vec::new(),
            ThreadPolicy::Normal,
        )
        .unwrap()
    };
    let (mut gps_m, gps_s) = pty();
    let (mut ahrs_m, ahrs_s) = pty();
    let (mut pitot_m, pitot_s) = pty();
    let (act_m, act_s) = pty();
    let mut act_m = SerialPort::from_port(Box::new(act_m));
    let maestro = MaestroOutput::new(served("t-maestro", act_s), Default::default(), 4).unwrap();
    let ahrs_port = served("t-ahrs", ahrs_s);
    let ahrs_health = ahrs_port.health();
    let devices = Devices {
        gps: Box::new(served("t-gps", gps_s)),
        ahrs: Box::new(ahrs_port),
        pitot: Box::new(StandInPitot::new(served("t-pitot", pitot_s))),
        output: Box::new(OutputThread::spawn(Box::new(maestro), ThreadPolicy::Normal).unwrap()),
        port_health: [None, None, None, None, None],
        output_health: None,
        watchdog: None,
        rc: None,
        baro: None,
    };
    let (gps, ahrs, pitot) = braver_sim::world::scripted::level_flight_scripts(CYCLES);
    let mut onboard = braver_sim::world::scripted::onboard_on(devices, None, Some(1.0));
    // The world's side: cycle k's bytes go out once the loop has run cycle k - 1.
    let done = Arc::new(AtomicU64::new(0));
    let d = Arc::clone(&done);
    let fed = Arc::new(AtomicU64::new(0));
    let f = Arc::clone(&fed);
    let feeder = std::thread::spawn(move || {
        for k in 0..CYCLES {
            while d.load(Ordering::Acquire) < k as u64 {
                std::thread::sleep(std::time::Duration::from_micros(100));
            }
            std::io::Write::write_all(&mut gps_m, gps.cycle(k)).unwrap();
            std::io::Write::write_all(&mut ahrs_m, ahrs.cycle(k)).unwrap();
            if let Ok(read) = <[u8; 4]>::try_from(pitot.cycle(k)) {
                std::io::Write::write_all(&mut pitot_m, &encode(read)).unwrap();
            }
            f.store(k as u64 + 1, Ordering::Release);
        }
        // The terminals stay open until the loop is done: a closed master end hangs up the
        // terminal, and bytes still unread are lost with it.
        (gps_m, ahrs_m, pitot_m)
    });
    // The actuators' side counts the Maestro commands that arrive.
    let commands = Arc::new(AtomicUsize::new(0));
    let last_target = Arc::new(AtomicU64::new(0));
    let (c, l) = (Arc::clone(&commands), Arc::clone(&last_target));
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s = Arc::clone(&stop);
    let actuators = std::thread::spawn(move || {
        let mut parser = MaestroParser::default();
        let mut buf = [0u8; 4096];
        while !s.load(Ordering::Acquire) {
            let n = act_m.poll_read(&mut buf).unwrap_or(0);
            parser.feed(&buf[..n], |cmd| {
                if let Some((_, targets)) = cmd.targets() {
                    c.fetch_add(1, Ordering::Relaxed);
                    l.store(u64::from(targets[3]), Ordering::Relaxed);
                }
            });
            if n == 0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
    });
    // 1 ms apart (ten times the loop's own rate; the loop time is still 10 ms a cycle), and
    // once the feeder has written everything, 100 cycles more for the last bytes on their way.
    let n = allocations(|| {
        let mut after = 0;
        for k in 0..3 * CYCLES {
            black_box(onboard.step(k as u64 * 10_000_000, 0, false, 0));
            done.store(k as u64 + 1, Ordering::Release);
            if fed.load(Ordering::Acquire) == CYCLES as u64 {
                after += 1;
                if after == 100 {
                    break;
                }
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    });
    let _terminals = feeder.join().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(50));
    stop.store(true, Ordering::Release);
    actuators.join().unwrap();
    assert_eq!(n, 0, "the fly cycle on ptys allocated {n} times");
    assert_eq!(ahrs_health.lost.load(Ordering::Relaxed), 0);
    let nav = onboard.core().nav_counters();
    assert_eq!(nav.ahrs_samples, CYCLES as u64);
    assert_eq!(nav.gps_fixes, 500);
    // A burst of more than a cycle's room (8 reads, after the feeder was held up for most of
    // a second) is counted as dropped: every read is either flown on or counted.
    assert_eq!(
        nav.pitot_samples + onboard.port_counters().pitot_dropped,
        1000
    );
    assert!(onboard.core().armed());
    // Newest wins: commands may be superseded on the way, never corrupted, and the last one
    // is the loop's last (the throttle's target, in quarter microseconds).
    let got = commands.load(Ordering::Relaxed);
    assert!(got > CYCLES / 2, "{got} commands arrived");
    let throttle_us = onboard.pulses_us()[3];
    assert_eq!(
        last_target.load(Ordering::Relaxed) as f64 / 4.0,
        (throttle_us * 4.0).round() / 4.0
    );
}

/// braver-control's run-time pieces: the range compensator (SOS cascade with saturation and
/// anti-windup, including non-finite inputs and a bumpless restart), a Butterworth
/// pre-filter, the attitude law with its allocation, and the outer loops.
#[test]
fn control_loop_pieces_do_not_allocate() {
    // Set-up may allocate.
    let mut range = RangeController::new(100.0, 4.0).unwrap();
    let mut prefilter = SosFilter::<2>::new(&lowpass(4, 10.0, 100.0).unwrap()).unwrap();
    let aircraft = Aircraft::default();
    let inertia = *aircraft.inertia_body();
    let travel = aircraft.surface_travel_rad();
    let gains = AttitudeGains::default();
    let mut altitude = AltitudeHold::new(0.1, 0.02, 0.25, 0.05, 0.3);
    let mut heading = HeadingHold::new(0.4, 0.4);
    let mut airspeed = AirspeedHold::new(2.0, 1.0, 0.6, 4.0);

    let mut acc = 0.0;
    let allocations = allocations(|| {
        for k in 0..10_000 {
            let t = k as f64 * 0.01;
            let x = if k % 997 == 0 {
                f64::NAN
            } else {
                (t * 0.7).sin() * 3.0
            };
            let measured = prefilter.step(x);
            acc += range.step(7.0 * t + 2.0, 7.0 * t + measured);
            if k == 5000 {
                range.bumpless_start(1.0);
            }
            let surfaces = Surfaces {
                moment_per_rad: aircraft.surface_moment_per_rad(20.0 + (t * 0.1).sin()),
                travel_rad: travel,
            };
            let eta = Vector3::new(0.1 * t.sin(), 0.2 * t.cos(), 0.5 * (0.3 * t).sin());
            let out = attitude_law(
                &gains,
                black_box(&eta),
                &Vector3::new(0.1, -0.2, 0.3),
                &Vector3::new(0.0, altitude.pitch_setpoint(50.0, 49.0, 0.1, 0.01), 0.0),
                &inertia,
                &surfaces,
            );
            acc += out.aileron_rad + heading.roll_setpoint(1.0, eta[0], 7.0);
            acc += airspeed.thrust(7.0, 6.8, 0.01);
        }
    });
    assert!(black_box(acc).is_finite());
    assert_eq!(
        allocations, 0,
        "the control loop allocated {allocations} times"
    );
    assert_eq!(range.nonfinite_count(), 0);
    assert!(prefilter.nonfinite_count() > 0);
}

/// The guided modes inside the flight core: auto along a four-waypoint mission (L1 tracks, the
/// sequencer, item changes), loiter and return, a new mission and a current-item change taken
/// between cycles, over 10 000 cycles of a point-mass airplane flying the banks asked.
#[test]
fn the_guided_modes_and_mission_changes_do_not_allocate() {
    use braver_flight::Mode;
    use braver_flight::core::health::EventKind;
    let (aircraft, t) = support::trim_7();
    let mission = support::through(
        &[(150.0, 0.0), (150.0, 150.0), (0.0, 150.0), (0.0, 0.0)],
        50.0,
    );
    let mut core = support::core_in_flight(&aircraft, t, Mode::Auto { airspeed_mps: 7.0 });
    core.set_mission(&mission);
    let (mut pos, mut course) = ([0.0f64, 0.0f64], 0.0f64);
    let (mut reached, mut changes) = (0, 0);
    let n = allocations(|| {
        for k in 0..10_000u64 {
            let t_ns = k * 10_000_000;
            match k {
                5000 => core.set_mode(Mode::Loiter {
                    altitude_m: 50.0,
                    airspeed_mps: 7.0,
                }),
                6000 => core.set_mode(Mode::Return {
                    altitude_m: 50.0,
                    airspeed_mps: 7.0,
                }),
                7000 => {
                    core.set_mission(black_box(&mission));
                    core.set_mode(Mode::Auto { airspeed_mps: 7.0 });
                }
                8000 => assert!(core.set_current_item(2)),
                _ => {}
            }
            let m = support::steady(&t, t_ns, Vector3::new(pos[0], pos[1], -50.0), course);
            black_box(core.cycle_measured(&m, false));
            // The point mass turns at the rate of the bank asked.
            let bank = core.controller().status().euler_setpoint_rad[2];
            course += 9.80665 * bank.tan() / 7.0 * 0.01;
            pos = [pos[0] + 0.07 * course.cos(), pos[1] + 0.07 * course.sin()];
            while let Some(e) = core.pop_event() {
                match e.kind {
                    EventKind::WaypointReached => reached += 1,
                    EventKind::ModeChanged => changes += 1,
                    _ => {}
                }
            }
        }
    });
    assert_eq!(n, 0, "the guided modes allocated {n} times");
    // 50 s of auto at 7 m/s: the first two corners of the 150 m square (at about 19 and 40 s);
    // the restarted mission is still on its way to item 2 when the run ends.
    assert_eq!(reached, 2);
    assert_eq!(core.autopilot().current_item(), 2);
    assert_eq!(changes, 3);
}

/// The loop's side of the ground link: every cycle a snapshot of the core published, the
/// events handed over, the commands that arrived applied (modes, speed, gains, a whole mission,
/// heartbeats) and the watchdog checked, over 10 000 cycles with the link thread's end kept
/// busy (commands pushed, snapshots drained) outside the counted region.
#[test]
fn the_ground_links_loop_side_does_not_allocate() {
    use braver_flight::Gains;
    use braver_flight::host::ground::{GroundCommand, LinkLossAction, LinkWatchdog, apply};
    use braver_link::snapshot::{Snapshot, queues};
    let (aircraft, t) = support::trim_7();
    let mission = support::through(&[(100.0, 0.0)], 50.0);
    let mut core = support::core_in_flight(&aircraft, t, support::CRUISE);
    let (mut loop_end, mut link_end) = queues();
    let mut watchdog = LinkWatchdog::new(2.0, LinkLossAction::Return);
    let commands = [
        GroundCommand::Heartbeat,
        GroundCommand::SetMission(mission),
        GroundCommand::SetMode(2),
        GroundCommand::ChangeAirspeed(8.0),
        GroundCommand::SetGains(Gains::default()),
        GroundCommand::SetMode(3),
        GroundCommand::ChangeAltitude(60.0),
        GroundCommand::SetMode(1),
    ];
    let (mut applied, mut published) = (0, 0);
    let mut total = 0;
    for k in 0..10_000u64 {
        // The link thread's side, not counted: a command every 10th cycle, snapshots taken.
        if k % 10 == 0 {
            let c = commands[(k / 10) as usize % commands.len()];
            link_end.commands.push((k as u32, c)).unwrap();
        }
        while link_end.snapshots.pop().is_ok() {
            published += 1;
        }
        while link_end.outcomes.pop().is_ok() {}
        while link_end.events.pop().is_ok() {}
        let t_ns = k * 10_000_000;
        let m = support::steady(&t, t_ns, Vector3::new(0.07 * k as f64, 0.0, -50.0), 0.0);
        total += allocations(|| {
            while let Some((token, c)) = loop_end.command() {
                let outcome = apply(&mut core, &c, &mut watchdog, t_ns).err();
                loop_end.outcome(token, outcome);
                applied += 1;
            }
            watchdog.check(&mut core, t_ns);
            black_box(core.cycle_measured(&m, false));
            loop_end.publish(&Snapshot::of(&core));
            while let Some(e) = core.pop_event() {
                loop_end.event(&e);
            }
        });
    }
    assert_eq!(total, 0, "the link's loop side allocated {total} times");
    while link_end.snapshots.pop().is_ok() {
        published += 1;
    }
    assert_eq!(applied, 1000);
    assert_eq!(published, 10_000);
    assert_eq!(loop_end.dropped(), 0);
}
