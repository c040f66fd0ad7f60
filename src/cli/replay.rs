//! `braver replay`: a flight log's sensor bytes through the flight controller again, with the
//! same or changed gains, and its commands compared with the logged ones.

use super::common::{AirframeArg, GainsArg};
use anyhow::Context;
use braver_io::mcap_log::LogReader;
use braver_sim::replay::{ReplaySetup, replay_stream};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `braver replay`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The MCAP flight log (from `braver sim --log`).
    pub log: PathBuf,
    /// The `braver fly` configuration the flight was flown with (its gains, trim airspeed, home
    /// and failsafes); without it, those of `braver sim`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Airspeed the flight was trimmed at, m/s (ignored with --config).
    #[arg(long, default_value_t = 7.0)]
    pub airspeed: f64,
    /// Write logged and replayed commands per cycle to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
    #[command(flatten)]
    pub gains: GainsArg,
}

/// Runs `braver replay`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let aircraft = args.airframe.aircraft()?;
    anyhow::ensure!(
        args.airspeed.is_finite() && args.airspeed > 0.0 && args.airspeed < 100.0,
        "--airspeed must be within (0, 100) m/s, got {}",
        braver_dynamics::toml_location::show_number(args.airspeed)
    );
    if let Some(csv) = &args.csv {
        anyhow::ensure!(
            !braver_io::args::same_file(csv, &args.log),
            "--csv {} is the log being replayed ({}): it would overwrite it",
            csv.display(),
            args.log.display()
        );
    }
    let mut setup = match &args.config {
        Some(path) => {
            let config =
                braver_flight::host::config::FlyConfig::from_file(path).context("--config")?;
            ReplaySetup::fly(&config, braver_flight::Home::default()).map_err(anyhow::Error::msg)?
        }
        None => ReplaySetup::sim(args.gains.gains()?, args.airspeed),
    };
    args.gains.apply(&mut setup.gains)?;
    // The log streams by a chunk at a time: a long flight replays in bounded memory.
    let mut reader =
        LogReader::open(&args.log).with_context(|| format!("reading {}", args.log.display()))?;
    let mut csv = match &args.csv {
        Some(path) => {
            let file = std::fs::File::create(path)
                .with_context(|| format!("creating {}", path.display()))?;
            let mut w = std::io::BufWriter::new(file);
            writeln!(
                w,
                "t_s,logged_aileron_rad,logged_elevator_rad,logged_rudder_rad,logged_throttle,replayed_aileron_rad,replayed_elevator_rad,replayed_rudder_rad,replayed_throttle"
            )?;
            Some((w, path))
        }
        None => None,
    };
    let mut csv_error = None;
    let outcome = replay_stream(&aircraft, reader.by_ref(), &setup, |c| {
        if let Some((w, _)) = csv.as_mut() {
            let (l, r) = (c.logged, c.replayed);
            if let Err(e) = writeln!(
                w,
                "{},{},{},{},{},{},{},{},{}",
                c.t_ns as f64 / 1e9,
                l.aileron_rad,
                l.elevator_rad,
                l.rudder_rad,
                l.throttle,
                r.aileron_rad,
                r.elevator_rad,
                r.rudder_rad,
                r.throttle
            ) {
                csv_error.get_or_insert(e);
            }
        }
    });
    if let Some(why) = reader.end().and_then(|e| e.stopped_by.as_ref()) {
        // A second log after the first is not a log cut short: refused, not half replayed.
        if matches!(why, braver_io::mcap_log::ReadStop::TrailingData { .. }) {
            anyhow::bail!("{}: {why}", args.log.display());
        }
        eprintln!(
            "note: {} is cut short ({why}); replayed its complete chunks",
            args.log.display()
        );
    }
    let report = outcome.with_context(|| format!("replaying {}", args.log.display()))?;
    if let Some((mut w, path)) = csv {
        if let Some(e) = csv_error {
            return Err(e).with_context(|| format!("writing {}", path.display()));
        }
        w.flush()
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let d = report.max_abs_difference;
    let first_s = report.first_difference_t_ns.map(|t| t as f64 / 1e9);
    if args.json {
        let out = serde_json::json!({
            "cycles": report.cycles,
            "max_abs_difference": {
                "aileron_rad": d[0], "elevator_rad": d[1], "rudder_rad": d[2], "throttle": d[3],
            },
            "first_difference_s": first_s,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "Replayed {} control cycles of {}",
        report.cycles,
        args.log.display()
    );
    match first_s {
        None => println!("every command identical to the log"),
        Some(t) => {
            println!("commands first differ at t = {t:.3} s; largest differences:");
            println!("  aileron  {:.4} deg", d[0].to_degrees());
            println!("  elevator {:.4} deg", d[1].to_degrees());
            println!("  rudder   {:.4} deg", d[2].to_degrees());
            println!("  throttle {:.4}", d[3]);
        }
    }
    Ok(())
}
