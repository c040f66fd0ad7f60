//! Hardware in the loop, two processes: this process is the world (the 6-DOF model at real-time
//! pace, wind, and the three sensors as bytes), and `braver fly` runs as a child on
//! pseudo-terminals as if they were the airplane's ports. The GPS and AHRS bytes go down their
//! ptys at their rates; the Pitot's 4-byte reads go down a third pty in the stand-in frame of
//! `braver_io::pitot_link` (what the child's `stream` Pitot driver reads in place of the I²C
//! bus); the child's actuator bytes come back on a fourth and are decoded as a Pololu Maestro
//! would, turned into surface angles and throttle through the same channel map, and applied to
//! the model. Nothing is shared but bytes.
//!
//! With an RC script ([`crate::pilot::rc`]) a fifth pseudo-terminal carries a safety pilot's
//! receiver frames (S.BUS or CRSF) to the child, whose configuration gets the script's `[rc]`
//! table.
//!
//! Faults interrupt a device for a stretch of time: `gps`, `ahrs`, `pitot` (silence),
//! `garbage` (random bytes on the GPS port instead of its frames) and `close` (the GPS port
//! disappears and returns: the child sees the GPS through a symbolic link in the work
//! directory, which the world removes and points at a new pseudo-terminal).
//!
//! The faults are in `faults.rs`, the child's configuration in `child.rs`, and what a run gives
//! in `report.rs`; the run itself, the world's side, is here.

mod child;
mod faults;
mod report;

pub use faults::{Fault, FaultKind};
pub use report::{HilError, HilReport, TracePoint, Transition};

use crate::config::{MAX_DURATION_S, Pilot, SimConfig};
use crate::pilot::range::RangePilot;
use crate::pilot::schedule::Cursor;
use crate::world::World;
use crate::world::sensors::{SensorModel, SensorNoise};
use braver_dynamics::seeded::sim_rng;
use braver_dynamics::{Aircraft, Controls};
use braver_flight::Mode;
use braver_flight::host::config::{Channel, Function};
use braver_flight::host::link_config::{FoxgloveConfig, MavlinkConfig};
use braver_flight::host::rt::{monotonic_ns, sleep_until};
use braver_io::maestro::MaestroParser;
use braver_io::serial::{BytePort, SerialPort};
use rand::Rng;
use std::io::Read;
use std::os::fd::AsRawFd;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};

/// The world's SCHED_FIFO priority where allowed.
const WORLD_PRIORITY: u8 = 60;

/// Puts the calling thread's scheduler back as it was.
struct RestorePolicy(Option<(i32, i32)>);

impl Drop for RestorePolicy {
    fn drop(&mut self) {
        use braver_flight::host::rt::{ThreadPolicy, apply};
        let policy = match self.0 {
            Some((p, prio)) if p == nix::libc::SCHED_FIFO => {
                ThreadPolicy::Fifo(u8::try_from(prio).unwrap_or(1))
            }
            _ => ThreadPolicy::Normal,
        };
        let _ = apply(policy);
    }
}

/// How the child is stopped at the end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// SIGTERM: the child sets its outputs safe, flushes its log and reports.
    Term,
    /// SIGKILL: nothing runs; the log must still read back, and the output watchdog sets the
    /// outputs safe.
    Kill,
    /// SIGSTOP, then SIGKILL half a second later: the loop hangs with its process alive, and
    /// the output watchdog sets the outputs safe when the commands stop.
    Freeze,
}

/// A hardware-in-the-loop run.
#[derive(Debug, Clone)]
pub struct HilConfig {
    /// The world: duration, trim airspeed, upset, wind, turbulence, seed.
    pub world: SimConfig,
    /// Faults to inject.
    pub faults: Vec<Fault>,
    /// The `braver` executable to run `fly` from.
    pub braver_exe: PathBuf,
    /// Extra arguments for `braver fly`.
    pub fly_args: Vec<String>,
    /// Where the child's configuration and log go.
    pub work_dir: PathBuf,
    /// How the child is stopped.
    pub stop: Stop,
    /// The child's ground link (its configuration's `[mavlink]` table), if any.
    pub mavlink: Option<MavlinkConfig>,
    /// The child's live view (its `[foxglove]` table), if any.
    pub foxglove: Option<FoxgloveConfig>,
    /// The controller's airframe file, given to the child as `--airframe` (`None`: the
    /// embedded Braver, as the model passed to [`run`]).
    pub airframe_path: Option<PathBuf>,
    /// A safety pilot's RC transmitter, if any.
    pub rc: Option<crate::pilot::rc::RcScript>,
}

fn pty() -> Result<(SerialPort, serialport::TTYPort, String), HilError> {
    let (master, slave) = serialport::TTYPort::pair()
        .map_err(|e| HilError::Setup(format!("opening a pseudo-terminal: {e}")))?;
    let name = serialport::SerialPort::name(&slave)
        .ok_or_else(|| HilError::Setup("a pseudo-terminal without a name".into()))?;
    // serialport opens both ends without O_CLOEXEC: the child would inherit them, and a closed
    // master would never hang up (the `close` fault), so close them on exec.
    for fd in [master.as_raw_fd(), slave.as_raw_fd()] {
        // SAFETY: `fd` is open and owned by `master` or `slave`, which outlive this borrow.
        let borrowed = unsafe { std::os::fd::BorrowedFd::borrow_raw(fd) };
        nix::fcntl::fcntl(
            borrowed,
            nix::fcntl::FcntlArg::F_SETFD(nix::fcntl::FdFlag::FD_CLOEXEC),
        )
        .map_err(|e| HilError::Setup(format!("setting close-on-exec on a pseudo-terminal: {e}")))?;
    }
    Ok((SerialPort::from_port(Box::new(master)), slave, name))
}

/// The flight `config` with the realistic sensors' barometer removed: what a
/// hardware-in-the-loop run flies (and what an in-process flight compared with one must fly).
pub fn without_baro(mut config: SimConfig) -> SimConfig {
    if let Some(SensorModel::Realistic(m)) = config.sensors.as_mut() {
        m.baro.enabled = false;
    }
    config
}

/// Runs the world of `config.world` (any flight a scenario describes: its rates, integrator,
/// wind, disturbances and world airframe) and a `braver fly` child for its duration. The world
/// is the simulator's own [`World`]; the child flies the controller's side of the flight (its
/// rate, gains, estimator, mode and set-point schedule). The world flies two pilots itself, as
/// the simulator does: the open-loop schedule (the child's commands ignored) and the paper's
/// range loop on the throttle (the child's throttle ignored). A flight without simulated
/// sensors gets noise-free ones: the child can only fly on bytes. No pseudo-terminal carries a
/// barometer yet, so the world flies without one ([`without_baro`]) and the child's altitude is
/// the GPS's.
pub fn run(aircraft: &Aircraft, config: &HilConfig) -> Result<HilReport, HilError> {
    let mut world_config = config.world.clone();
    if !(world_config.duration_s.is_finite()
        && world_config.duration_s > 0.0
        && world_config.duration_s <= MAX_DURATION_S)
    {
        return Err(HilError::Setup(format!(
            "--duration must be within (0, {MAX_DURATION_S}] s, got {}",
            world_config.duration_s
        )));
    }
    if world_config.control_rate_hz == 0
        || world_config.physics_rate_hz % world_config.control_rate_hz.max(1) != 0
    {
        return Err(HilError::Setup(format!(
            "the control rate {} Hz must divide the physics rate {} Hz",
            world_config.control_rate_hz, world_config.physics_rate_hz
        )));
    }
    if world_config.mission.is_some() {
        return Err(HilError::Setup(
            "hil flies no mission: the child's configuration has none".into(),
        ));
    }
    world_config
        .sensors
        .get_or_insert(SensorModel::White(SensorNoise::NONE));
    let world_config = without_baro(world_config);
    let (mut world, t) = World::new(aircraft, &world_config)?;
    let (gps_m, gps_s, gps_pts) = pty()?;
    let mut gps_dev = Some((gps_m, gps_s));
    let (mut ahrs_m, _ahrs_s, ahrs_name) = pty()?;
    let (mut pitot_m, _pitot_s, pitot_name) = pty()?;
    let (mut act_m, _act_s, act_name) = pty()?;
    std::fs::create_dir_all(&config.work_dir)
        .map_err(|e| HilError::Setup(format!("{}: {e}", config.work_dir.display())))?;
    let log_path = config.work_dir.join("hil-fly.mcap");
    let gps_link = config.work_dir.join("gps.tty");
    let _ = std::fs::remove_file(&gps_link);
    std::os::unix::fs::symlink(&gps_pts, &gps_link)
        .map_err(|e| HilError::Setup(format!("{}: {e}", gps_link.display())))?;
    let gps_name = gps_link.display().to_string();
    let mut fly = child::fly_config(
        &gps_name,
        &ahrs_name,
        &pitot_name,
        &act_name,
        &log_path,
        &world_config,
    )?;
    let mut rc_port = None;
    if let Some(script) = &config.rc {
        let (m, s, name) = pty()?;
        fly.rc = Some(script.config);
        fly.devices.rc = Some(braver_flight::host::config::RcDevice { path: name });
        rc_port = Some((m, s, crate::pilot::rc::RcPilot::new(script.clone())));
    }
    let mut rc_bytes = Vec::new();
    fly.mavlink = config.mavlink.clone();
    fly.foxglove = config.foxglove.clone();
    let config_path = config.work_dir.join("hil-fly.toml");
    std::fs::write(&config_path, fly.to_toml())
        .map_err(|e| HilError::Setup(format!("{}: {e}", config_path.display())))?;
    let mut range = world_config
        .range
        .map(|r| {
            RangePilot::new(
                r,
                aircraft,
                f64::from(world_config.physics_rate_hz),
                world.state().pos_ned_m.x,
                world_config.airspeed_mps + world_config.wind_ned_mps.x,
                t.thrust_n,
            )
        })
        .transpose()
        .map_err(HilError::Setup)?;
    let mut fly_command = Command::new(&config.braver_exe);
    fly_command
        .arg("fly")
        .arg("--config")
        .arg(&config_path)
        .args(["--arm-after", "0", "--json"]);
    if let Some(path) = &config.airframe_path {
        fly_command.arg("--airframe").arg(path);
    }
    // The child ends with this process: SIGTERM (its outputs safe, its log closed) when the
    // thread that starts it ends, which is the thread that runs the whole flight.
    let parent = std::process::id();
    // SAFETY: the closure runs in the forked child before exec, where only async-signal-safe
    // calls may be made: prctl and getppid are plain system calls, and nothing allocates (the
    // error is a raw OS error). The getppid check closes the race of a parent that died before
    // the prctl.
    unsafe {
        use std::os::unix::process::CommandExt;
        fly_command.pre_exec(move || {
            nix::sys::prctl::set_pdeathsig(nix::sys::signal::Signal::SIGTERM)
                .map_err(|e| std::io::Error::from_raw_os_error(e as i32))?;
            if nix::unistd::getppid().as_raw() as u32 != parent {
                return Err(std::io::Error::from_raw_os_error(nix::libc::ESRCH));
            }
            Ok(())
        });
    }
    let mut child: Child = fly_command
        .args(&config.fly_args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| HilError::Setup(format!("starting {}: {e}", config.braver_exe.display())))?;

    let channels: Vec<Channel> = [
        Function::Aileron,
        Function::Elevator,
        Function::Rudder,
        Function::Throttle,
    ]
    .iter()
    .filter_map(|f| fly.channel(*f).copied())
    .collect();
    let safe = Controls {
        throttle: 0.0,
        ..t.controls
    };
    let safe_pulses: Vec<f64> = channels
        .iter()
        .zip([
            safe.aileron_rad,
            safe.elevator_rad,
            safe.rudder_rad,
            safe.throttle,
        ])
        .map(|(c, x)| c.pulse_us(x))
        .collect();
    let mut rng = sim_rng(world_config.seed ^ 0x6A5B);
    let mut parser = MaestroParser::default();
    let mut pulses = vec![f64::NAN; 24];
    let mut controls = *world.trim_controls();
    let mut commanded = controls;
    let mut commands = 0u64;
    let mut rx = [0u8; 512];
    let mut tail = Vec::new();
    // The set-points in force, followed on the world's side as the child follows them, so
    // that the hold errors are measured against what the child holds.
    let mut mode = match world_config.pilot {
        Pilot::Controller(m) => Some(m),
        Pilot::OpenLoop => None,
    };
    let mut cursor = Cursor::default();
    let rate_hz = f64::from(world_config.physics_rate_hz);
    let steps = (world_config.duration_s * rate_hz).round() as u64;
    let per_control = u64::from(world_config.physics_rate_hz / world_config.control_rate_hz);
    let duration_s = world_config.duration_s;
    // 10 Hz, or every control instant if the control rate is lower.
    let trace_every = (per_control * u64::from(world_config.control_rate_hz / 10).max(1)).max(1);
    let mut trace = Vec::with_capacity((steps / trace_every + 1) as usize);
    // The world stands in for hardware, which a loaded computer cannot delay: where allowed it
    // runs at SCHED_FIFO 60, below the child's loop (80) and I/O threads (70), so that a
    // compile beside it starves neither. Set after the child is started, which must not inherit
    // it; the thread's own policy comes back at the end.
    let before = braver_flight::host::rt::policy_of(0);
    let _ =
        braver_flight::host::rt::apply(braver_flight::host::rt::ThreadPolicy::Fifo(WORLD_PRIORITY));
    let _restore = RestorePolicy(before);
    let started = monotonic_ns();
    let (mut world_lag_max_ns, mut world_late_instants) = (0u64, 0u64);
    let mut first_command_s = None;
    let apply = |pulses: &[f64], controls: &mut Controls| {
        let get = |i: usize| {
            pulses
                .get(usize::from(channels[i].index))
                .copied()
                .filter(|p| p.is_finite())
        };
        if let (Some(a), Some(e), Some(r), Some(th)) = (get(0), get(1), get(2), get(3)) {
            *controls = Controls {
                aileron_rad: channels[0].command(a),
                elevator_rad: channels[1].command(e),
                rudder_rad: channels[2].command(r),
                throttle: channels[3].command(th),
            };
        }
    };
    for k in 0..steps {
        let t_ns = world.time_ns();
        let t_s = world.time_s();
        let env = world.air();
        // The true airspeed of this step, where a control instant has derived it already.
        let mut airspeed_mps = None;
        if k % per_control == 0 {
            // Real-time pace: the child's clock is the wall clock.
            sleep_until(started + t_ns);
            // How far the world itself fell behind (a loaded machine starving this process):
            // its sensors' bytes are that late, which the child rightly sees as a silent source.
            let lag_ns = monotonic_ns().saturating_sub(started + t_ns);
            world_lag_max_ns = world_lag_max_ns.max(lag_ns);
            world_late_instants += u64::from(lag_ns > 100_000_000);
            let instant = world.instant(&controls, &env);
            world.sense(&instant);
            let active = |kind| {
                config
                    .faults
                    .iter()
                    .any(|f| f.kind == kind && f.active(t_s))
            };
            match (active(FaultKind::Close), gps_dev.is_some()) {
                (true, true) => {
                    gps_dev = None;
                    let _ = std::fs::remove_file(&gps_link);
                }
                (false, false) => {
                    let (m, sl, pts) = match pty() {
                        Ok(p) => p,
                        Err(e) => {
                            let _ = child.kill();
                            let _ = child.wait();
                            return Err(e);
                        }
                    };
                    let _ = std::os::unix::fs::symlink(&pts, &gps_link);
                    gps_dev = Some((m, sl));
                }
                _ => {}
            }
            let mut no_gps = SerialPortSink;
            let gps_m: &mut dyn BytePort = match gps_dev.as_mut() {
                Some((m, _)) => m,
                None => &mut no_gps,
            };
            if let Some(bytes) = world.sensor_bytes() {
                if active(FaultKind::Garbage) {
                    let n = 40;
                    let junk: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                    let _ = gps_m.write_all(&junk);
                } else if !active(FaultKind::Gps) && bytes.gps_len > 0 {
                    let _ = gps_m.write_all(&bytes.gps[..bytes.gps_len]);
                }
                if !active(FaultKind::Ahrs) && bytes.ahrs_len > 0 {
                    let _ = ahrs_m.write_all(&bytes.ahrs[..bytes.ahrs_len]);
                }
                if let Some(read) = bytes.pitot.filter(|_| !active(FaultKind::Pitot)) {
                    let _ = pitot_m.write_all(&braver_io::pitot_link::encode(read));
                }
            }
            if let Some((port, _, pilot)) = rc_port.as_mut() {
                rc_bytes.clear();
                let state = world.state();
                pilot.frames_due(t_ns, state.euler().into(), t.theta_rad, &mut rc_bytes);
                if !rc_bytes.is_empty() {
                    let _ = port.write_all(&rc_bytes);
                }
            }
            // What the child wrote to its GPS and AHRS (start-up commands) is read and dropped.
            let _ = gps_m.poll_read(&mut rx);
            let _ = ahrs_m.poll_read(&mut rx);
            commands += read_actuators(&mut act_m, &mut parser, &mut rx, &mut pulses);
            if commands > 0 && first_command_s.is_none() {
                first_command_s = Some(t_s);
            }
            apply(&pulses, &mut commanded);
            controls = match world_config.pilot {
                Pilot::OpenLoop if !world_config.schedule.controls.is_empty() => {
                    let travel = world.aircraft().surface_travel_rad();
                    cursor.controls_at(
                        &world_config.schedule,
                        t_s,
                        world.trim_controls(),
                        travel.into(),
                    )
                }
                Pilot::OpenLoop => *world.trim_controls(),
                Pilot::Controller(_) => commanded,
            };
            if let Some(m) = mode
                && let Some(next) = cursor.setpoints_due(&world_config.schedule, t_s, m)
            {
                mode = Some(next);
            }
            // The air data do not depend on the commands just read, so the instant the sensors
            // sampled serves the trace and the hold errors too.
            let air = instant.loads.air;
            airspeed_mps = Some(air.airspeed_mps);
            let state = world.state();
            if k % trace_every == 0 {
                trace.push(TracePoint {
                    t_s,
                    altitude_m: state.altitude_m(),
                    euler_rad: state.euler().into(),
                    airspeed_mps: air.airspeed_mps,
                });
            }
            if t_s >= duration_s - duration_s.min(5.0) {
                let (alt_sp, v_sp) = match mode {
                    Some(Mode::Cruise {
                        altitude_m,
                        airspeed_mps,
                        ..
                    }) => (altitude_m, airspeed_mps),
                    _ => (world_config.altitude_m, world_config.airspeed_mps),
                };
                tail.push((
                    state.altitude_m() - alt_sp,
                    state.euler()[2].to_degrees(),
                    air.airspeed_mps - v_sp,
                ));
            }
        }
        if let Some(range) = range.as_mut() {
            // The range loop on the true state: the world's pilot, not the child's.
            let state = world.state();
            let airspeed_mps = airspeed_mps
                .unwrap_or_else(|| world.instant(&controls, &env).loads.air.airspeed_mps);
            controls.throttle = range.step(aircraft, t_s, state.pos_ned_m.x, airspeed_mps).1;
        }
        if let Err(e) = world.step(&controls, &env) {
            let _ = child.kill();
            let _ = child.wait();
            return Err(HilError::Setup(format!("the world diverged: {e}")));
        }
    }
    let pid = nix::unistd::Pid::from_raw(child.id() as i32);
    let sig = match config.stop {
        Stop::Term => nix::sys::signal::Signal::SIGTERM,
        Stop::Kill => nix::sys::signal::Signal::SIGKILL,
        Stop::Freeze => nix::sys::signal::Signal::SIGSTOP,
    };
    let _ = nix::sys::signal::kill(pid, sig);
    let signalled = std::time::Instant::now();
    // How long until the actuator port carries the safe outputs (the loop's last command after
    // SIGTERM, the watchdog's after SIGKILL or SIGSTOP): the figure for the run's report.
    let mut safe_after_stop_ms = None;
    while signalled.elapsed() < std::time::Duration::from_millis(500) {
        commands += read_actuators(&mut act_m, &mut parser, &mut rx, &mut pulses);
        let safe_now = channels.iter().zip(&safe_pulses).all(|(c, safe)| {
            pulses
                .get(usize::from(c.index))
                .is_some_and(|p| (p - safe).abs() <= 0.25)
        });
        if safe_now && safe_after_stop_ms.is_none() {
            safe_after_stop_ms = Some(signalled.elapsed().as_secs_f64() * 1e3);
            if config.stop != Stop::Freeze {
                break;
            }
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    if config.stop == Stop::Freeze {
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGKILL);
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGCONT);
    }
    let mut stdout = String::new();
    let mut stderr = String::new();
    if let Some(mut out) = child.stdout.take() {
        let _ = out.read_to_string(&mut stdout);
    }
    if let Some(mut err) = child.stderr.take() {
        let _ = err.read_to_string(&mut stderr);
    }
    let status = child
        .wait()
        .map_err(|e| HilError::Setup(format!("waiting for braver fly: {e}")))?;
    // The last bytes the child wrote before it ended.
    std::thread::sleep(std::time::Duration::from_millis(50));
    commands += read_actuators(&mut act_m, &mut parser, &mut rx, &mut pulses);
    let fly_report = match config.stop {
        Stop::Term => {
            if !status.success() {
                return Err(HilError::Child {
                    status: status.to_string(),
                    stderr,
                });
            }
            serde_json::from_str::<serde_json::Value>(&stdout).map_err(|e| HilError::Child {
                status: format!("{status}, its report unreadable ({e})"),
                stderr: stderr.clone(),
            })?
        }
        Stop::Kill | Stop::Freeze => serde_json::Value::Null,
    };
    // The child's times count from its loop's start, which follows the world's by its start-up
    // (loading the binary, opening the ports, the first frames: tens to hundreds of
    // milliseconds); both clocks are this machine's CLOCK_MONOTONIC, so the child's start puts
    // its transitions on the world's time, where the faults are.
    let child_start_s = fly_report["report"]["start_monotonic_ns"]
        .as_u64()
        .map_or(0.0, |t| t.saturating_sub(started) as f64 / 1e9);
    let transitions = fly_report["events"]
        .as_array()
        .map(|events| {
            events
                .iter()
                .map(|e| Transition {
                    t_s: e["t_ns"].as_f64().unwrap_or(f64::NAN) / 1e9 + child_start_s,
                    kind: e["kind"].as_str().unwrap_or("").to_string(),
                    source: e["source"].as_str().map(str::to_string),
                    value: e["value"].as_f64(),
                })
                .collect()
        })
        .unwrap_or_default();
    let rms = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        (tail.iter().map(|s| f(s).powi(2)).sum::<f64>() / tail.len().max(1) as f64).sqrt()
    };
    let last_pulses_us = channels
        .iter()
        .map(|c| {
            pulses
                .get(usize::from(c.index))
                .copied()
                .unwrap_or(f64::NAN)
        })
        .collect();
    let loop_report = &fly_report["report"];
    Ok(HilReport {
        duration_s,
        cycles: loop_report["cycles"].as_u64().unwrap_or(0),
        rate_hz: loop_report["rate_hz"].as_f64().unwrap_or(0.0),
        overruns: loop_report["overruns"].as_u64().unwrap_or(0),
        lateness_p99_us: loop_report["lateness"]["p99_us"]
            .as_f64()
            .unwrap_or(f64::NAN),
        fly: fly_report,
        transitions,
        commands_received: commands,
        last_pulses_us,
        safe_pulses_us: safe_pulses,
        safe_after_stop_ms,
        world_lag_max_ms: world_lag_max_ns as f64 / 1e6,
        world_late_instants,
        first_command_s,
        hold_rms_altitude_error_m: rms(&|s| s.0),
        hold_rms_bank_deg: rms(&|s| s.1),
        hold_rms_airspeed_error_mps: rms(&|s| s.2),
        trace,
        log_path,
        fly_stderr: stderr,
    })
}

/// Reads what the child wrote to the Maestro, as a Maestro would: each target sets its
/// channel's pulse (µs). Returns the target commands decoded.
fn read_actuators(
    port: &mut SerialPort,
    parser: &mut MaestroParser,
    rx: &mut [u8],
    pulses_us: &mut [f64],
) -> u64 {
    let mut commands = 0;
    while let Ok(n) = port.poll_read(rx) {
        if n == 0 {
            break;
        }
        parser.feed(&rx[..n], |cmd| {
            if let Some((first, targets)) = cmd.targets() {
                for (i, q) in targets.iter().enumerate() {
                    if let Some(p) = pulses_us.get_mut(usize::from(first) + i) {
                        *p = f64::from(*q) / 4.0;
                    }
                }
                commands += 1;
            }
        });
    }
    commands
}

/// Where the GPS's bytes go while its port is gone.
struct SerialPortSink;

impl BytePort for SerialPortSink {
    fn poll_read(&mut self, _buf: &mut [u8]) -> Result<usize, braver_io::serial::PortError> {
        Ok(0)
    }

    fn write_all(&mut self, _data: &[u8]) -> Result<(), braver_io::serial::PortError> {
        Ok(())
    }
}

/// The default world of `braver hil`: the main job's upset and turbulence, 20 s.
pub fn default_world(duration_s: f64) -> SimConfig {
    SimConfig {
        duration_s,
        sensors: Some(SensorModel::default()),
        ..SimConfig::default()
    }
}
