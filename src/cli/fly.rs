//! `braver fly`: the onboard real-time loop on the airplane's computer.

use anyhow::Context;
use braver_dynamics::trim::{TrimRequest, trim};
use braver_flight::core::cycle::{CoreConfig, FlightCore, Start, static_pressure_pa};
use braver_flight::core::log::FlightLog;
use braver_flight::host::config::FlyConfig;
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
    /// Arm this many seconds after start, once every sensor is healthy (bench tests).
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

fn bounded(name: &str, v: Option<f64>, max: f64) -> anyhow::Result<()> {
    if let Some(x) = v {
        anyhow::ensure!(
            x.is_finite() && (0.0..=max).contains(&x),
            "{name} must be within 0..={max} s, got {x}"
        );
    }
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
        anyhow::ensure!(
            (1..=10_000).contains(&args.rate),
            "--rate must be within 1..=10000 Hz, got {}",
            args.rate
        );
        return timing(seconds, args.rate, args.json);
    }
    let path = args.config.as_ref().context("--config is required")?;
    let config = FlyConfig::from_file(path)?;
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
    // A panic in any thread stops the loop, which then writes the safe outputs.
    {
        let stop = Arc::clone(&stop);
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            stop.store(true, std::sync::atomic::Ordering::SeqCst);
            default(info);
        }));
    }
    let (devices, home) = braver_flight::host::devices::open(&config, args.dry_run)?;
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
    let status = rt::set_up(&config.rt);
    for w in status.warnings() {
        eprintln!("warning: {w}");
    }
    let mut onboard = Onboard::new(core, devices, &config, log, args.arm_after);
    let link = super::link::attach_to_fly(&mut onboard, &config, path, gains, home)?;
    // Whatever ends the loop, the last bytes on the wire are the safe outputs.
    let loop_result = run_safely(
        &mut onboard,
        period_ns,
        &stop,
        args.duration.map(|d| (d * 1e9) as u64),
    );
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
            "braver fly: {} cycles at {:.1} Hz, {} overruns",
            report.cycles, report.rate_hz, report.overruns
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
                "normal": { "lateness": normal.lateness.summary(), "overruns": normal.overruns },
                "fifo": fifo.as_ref().map(|f| serde_json::json!({ "lateness": f.lateness.summary(), "overruns": f.overruns })),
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
