//! `braver fly`: the onboard real-time loop on the airplane's computer.

use anyhow::Context;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::core::cycle::{CoreConfig, FlightCore, Start, static_pressure_pa};
use braver_flight::core::log::FlightLog;
use braver_flight::host::config::FlyConfig;
use braver_flight::host::devices::OutputPath;
use braver_flight::host::onboard::{Onboard, run_safely, timing_test};
use braver_flight::host::rt;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use super::common::AirframeArg;

/// Arguments of `braver fly`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The configuration file (see configs/flight-example.toml).
    #[arg(long, value_name = "FILE", required_unless_present_any = ["print_config", "timing_test"])]
    pub config: Option<PathBuf>,
    /// Print the default configuration and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Compute and log every command without writing to the servos and ESC.
    #[arg(long)]
    pub dry_run: bool,
    /// Arm this many seconds after start, once the pre-arm checks pass (bench tests).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub arm_after: Option<f64>,
    /// Stop after this many seconds (default: until SIGINT/SIGTERM).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Run the empty loop for SECONDS and print its wake-up lateness, with and without
    /// SCHED_FIFO where allowed.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub timing_test: Option<f64>,
    /// Loop rate of --timing-test, Hz.
    #[arg(long, default_value_t = 1000)]
    pub rate: u32,
    /// Print the exit report as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// The control thread's name (the panic hook tells it from the helpers by it).
const CONTROL_THREAD: &str = "braver-control";

fn bounded(name: &str, v: Option<f64>, max: f64) -> anyhow::Result<()> {
    if let Some(x) = v {
        anyhow::ensure!(
            x.is_finite() && (0.0..=max).contains(&x),
            "{name} must be within 0..={max} s, got {}",
            braver_dynamics::toml_location::show_number(x)
        );
    }
    Ok(())
}

/// Arguments of the hidden `braver fly-watchdog`, which `braver fly` starts.
#[derive(clap::Args, Debug, Clone)]
pub struct WatchdogArgs {
    /// The flight's configuration (its `[actuators]` table).
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Write nothing to the hardware.
    #[arg(long)]
    pub dry_run: bool,
}

/// Runs the output watchdog for `braver fly`.
pub fn watchdog_cmd(args: &WatchdogArgs) -> anyhow::Result<()> {
    let config = FlyConfig::from_file(&args.config).context("--config")?;
    let report = braver_flight::host::watchdog::serve(&config, args.dry_run)
        .map_err(|e| anyhow::anyhow!("the output watchdog: {e}"))?;
    eprintln!(
        "output watchdog: {} commands, {} trips to the safe outputs, {} failed writes",
        report.commands, report.trips, report.failed
    );
    Ok(())
}

/// Runs `braver fly`.
pub fn run_cmd(args: &Args) -> anyhow::Result<()> {
    if args.print_config {
        print!("{}", FlyConfig::defaults_toml());
        return Ok(());
    }
    bounded("--arm-after", args.arm_after, 86_400.0)?;
    bounded("--duration", args.duration, 86_400.0 * 30.0)?;
    bounded("--timing-test", args.timing_test, 3600.0)?;
    if let Some(seconds) = args.timing_test {
        // Zero seconds measures no cycle: a report of no wake-ups says nothing of the loop.
        anyhow::ensure!(
            seconds > 0.0,
            "--timing-test must be a positive number of seconds (within (0, 3600] s), got {seconds}"
        );
    }
    if let Some(seconds) = args.timing_test {
        anyhow::ensure!(
            (1..=10_000).contains(&args.rate),
            "--rate must be within 1..=10000 Hz, got {}",
            args.rate
        );
        return timing(seconds, args.rate, args.json);
    }
    let path = args.config.as_ref().context("--config is required")?;
    let config = FlyConfig::from_file(path).context("--config")?;
    let aircraft = args.airframe.aircraft()?;
    let t = trim(
        &aircraft,
        &TrimRequest::level(config.control.trim_airspeed_mps),
    )
    .context("trimming the airframe at the configured trim airspeed")?;
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("installing the signal handlers")?;
    }
    // A panic of a helper thread (the log writer, the ground link, the live view, an I/O thread)
    // is counted and becomes an event; the flight goes on, as PX4 and ArduPilot fly on when
    // their logger fails. The control thread's own panic is caught by `run_safely`, which
    // writes the safe outputs.
    {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if std::thread::current().name() != Some(CONTROL_THREAD) {
                braver_flight::host::onboard::HELPER_PANICS
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            default(info);
        }));
    }
    let safe_pulses = config.safe_pulses_us(&t);
    let outputs = if config.actuators.watchdog_timeout_s > 0.0 {
        let mut command = std::process::Command::new(
            std::env::current_exe().context("finding this program to start its watchdog")?,
        );
        command.arg("fly-watchdog").arg("--config").arg(path);
        if args.dry_run {
            command.arg("--dry-run");
        }
        OutputPath::Watchdog(command)
    } else {
        OutputPath::InProcess
    };
    let (devices, home) =
        braver_flight::host::devices::open(&config, args.dry_run, outputs, &safe_pulses)?;
    let period_ns = 1_000_000_000 / u64::from(config.control.rate_hz);
    let gains = config
        .gains
        .gains()
        .map_err(|(f, m)| anyhow::anyhow!("{f}: {m}"))?;
    let core = FlightCore::new(
        aircraft.clone(),
        t,
        CoreConfig {
            mode: config.mode(),
            gains,
            home,
            failsafe: config.failsafe,
            pitot: Default::default(),
            static_pressure_pa: static_pressure_pa(aircraft.atmosphere().density_kgpm3(0.0)),
            period_ns,
            start: Start::Disarmed,
            estimator: config.estimator,
            rc: config.rc,
        },
    );
    let log_path = config.log.as_ref().map(|l| {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from(l.path.replace("{t}", &secs.to_string()))
    });
    let live = super::live::start(config.foxglove.as_ref(), "[foxglove]")?;
    let log = match (&log_path, &live) {
        (None, None) => None,
        (p, live) => Some(
            FlightLog::open(p.as_deref(), super::live::publisher(live.as_ref()), false)
                .with_context(|| match p {
                    Some(p) => format!("creating the flight log {}", p.display()),
                    None => "starting the live view".into(),
                })?,
        ),
    };
    let mut onboard = Onboard::new(core, devices, &config, log, args.arm_after);
    let link = super::link::attach_to_fly(&mut onboard, &config, path, gains, home)?;
    // The loop runs on a thread of its own, the only one at its SCHED_FIFO priority and on its
    // CPU: the others (the link, the log writer, the live view) keep the normal scheduler they
    // were started with, and the I/O threads set theirs.
    let duration_ns = args.duration.map(|d| (d * 1e9) as u64);
    let (status, loop_result, threads) = std::thread::scope(|s| {
        let control = std::thread::Builder::new()
            .name(CONTROL_THREAD.into())
            .spawn_scoped(s, || {
                let status = rt::set_up(&config.rt);
                // Arming is refused without SCHED_FIFO unless the configuration allows it.
                onboard.set_realtime(status.fifo.is_ok());
                // Whatever ends the loop, the last command is the safe outputs.
                let result = run_safely(&mut onboard, period_ns, &stop, duration_ns);
                (status, result)
            })
            .context("starting the control thread")?;
        // Every thread, once the flight is under way (a second in, or at the end of a shorter
        // run), for the report: only the control thread may run at the loop's priority.
        for _ in 0..10 {
            if control.is_finished() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        let threads = rt::threads();
        control
            .join()
            .map(|(status, result)| (status, result, threads))
            .map_err(|_| anyhow::anyhow!("the control thread ended without its report"))
    })?;
    for w in status.warnings() {
        eprintln!("warning: {w}");
    }
    if !onboard.drain_outputs(std::time::Duration::from_millis(500)) {
        eprintln!("warning: the safe outputs may not have reached the output device");
    }
    let log_stats = onboard.finish_log();
    if let Some(server) = live {
        server.stop();
    }
    if let Some(link) = link {
        let s = link.stop();
        eprintln!(
            "ground link: {} messages sent, {} received ({} undecodable)",
            s.sent, s.received, s.undecodable
        );
    }
    let report = loop_result?;
    let events: Vec<_> = onboard.events().copied().collect();
    if args.json {
        let out = serde_json::json!({
            "report": report,
            "threads": threads,
            "helper_panics": braver_flight::host::onboard::HELPER_PANICS.load(std::sync::atomic::Ordering::Relaxed),
            "armed": onboard.core().armed(),
            "events": events,
            "ports": onboard.port_counters(),
            "nav": {
                "gps_fixes": onboard.core().nav_counters().gps_fixes,
                "ahrs_samples": onboard.core().nav_counters().ahrs_samples,
                "pitot_samples": onboard.core().nav_counters().pitot_samples,
            },
            "safe_pulses_us": onboard.pulses_us(),
            "rt_warnings": status.warnings(),
            "log": log_path,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "braver fly: {} cycles at {:.1} Hz, {} overruns, {} missed periods",
            report.cycles, report.rate_hz, report.overruns, report.missed_periods
        );
        println!("wake-up lateness: {}", report.lateness);
        println!("compute time:     {}", report.compute);
        for e in &events {
            println!("{e}");
        }
    }
    match (log_stats, &log_path) {
        (Some(stats), Some(p)) => {
            let stats = stats.with_context(|| format!("writing the flight log {}", p.display()))?;
            eprintln!(
                "flight log: {} messages in {} ({} dropped)",
                stats.written,
                p.display(),
                stats.dropped
            );
        }
        (Some(stats), None) => {
            stats.context("the live view's writer")?;
        }
        _ => {}
    }
    Ok(())
}

fn timing(seconds: f64, rate_hz: u32, json: bool) -> anyhow::Result<()> {
    let period_ns = 1_000_000_000 / u64::from(rate_hz);
    let normal = timing_test(period_ns, seconds);
    let status = rt::set_up(&rt::RtConfig::default());
    let fifo = status.fifo.is_ok().then(|| timing_test(period_ns, seconds));
    let _ = rt::set_normal();
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "rate_hz": rate_hz,
                "normal": { "lateness": normal.lateness.summary(), "overruns": normal.overruns, "missed_periods": normal.missed_periods },
                "fifo": fifo.as_ref().map(|f| serde_json::json!({ "lateness": f.lateness.summary(), "overruns": f.overruns, "missed_periods": f.missed_periods })),
                "rt_warnings": status.warnings(),
            }))?
        );
        return Ok(());
    }
    println!("empty loop at {rate_hz} Hz for {seconds} s; wake-up lateness:");
    println!(
        "  normal scheduler: {} ({} overruns)",
        normal.lateness.summary(),
        normal.overruns
    );
    match &fifo {
        Some(f) => println!(
            "  SCHED_FIFO 80:    {} ({} overruns)",
            f.lateness.summary(),
            f.overruns
        ),
        None => {
            for w in status.warnings() {
                println!("  {w}");
            }
        }
    }
    Ok(())
}
