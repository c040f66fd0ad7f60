//! `braver sim` (the default job): a closed-loop flight of the airframe on the 6-DOF model.

use super::common::{AirframeArg, GainsArg};
use anyhow::Context;
use braver_dynamics::Aircraft;
use braver_flight::Mode;
use braver_sim::metrics::MetricsAccumulator;
use braver_sim::scenario::Scenario;
use braver_sim::scenario::overrides::{Value, name_violation};
use braver_sim::{Pilot, SAMPLE_COLUMNS, Sample, SimConfig, SimError};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `braver sim`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Fly a scenario: a built-in by name (`braver scenarios` lists them) or a scenario TOML
    /// file (default: upset-recovery, the main job); the flight options below change its
    /// values.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    #[command(flatten)]
    pub options: super::overrides::OverrideArgs,
    /// Fly this mission in auto (which it implies): a QGroundControl `.plan` file or a
    /// `QGC WPL 110` waypoint file, about the simulator's home (25.7250° N, 100.3130° W, 540 m).
    #[arg(long, value_name = "FILE")]
    pub mission: Option<PathBuf>,
    /// Fly the gains (`[gains]`) and the estimator (`[estimator]`) of this `braver fly`
    /// configuration, as the airplane will; --attitude-law, --roll-gains and --pitch-gains
    /// then replace what they name.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Write the flight (raw sensor bytes, estimate, set-points, commands, timing, counters) to
    /// this MCAP file, for Foxglove and replay.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Write every sample (control rate) to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
    #[command(flatten)]
    pub gains: GainsArg,
    #[command(flatten)]
    pub link: super::link::LinkArgs,
    #[command(flatten)]
    pub live: super::live::LiveArgs,
}

impl Default for Args {
    fn default() -> Self {
        <Self as clap::FromArgMatches>::from_arg_matches(
            &<Self as clap::Args>::augment_args(clap::Command::new("sim"))
                .get_matches_from(["sim"]),
        )
        .expect("the defaults parse")
    }
}

/// Options that contradict each other, refused naming both: one file as two outputs or as an
/// output and an input, and options that say what another one already decides.
fn refuse_contradictions(args: &Args) -> anyhow::Result<()> {
    let given = |keyword: &str| {
        args.options
            .given
            .iter()
            .find(|(o, _)| o.keyword == keyword)
            .map(|(o, v)| (o.flag, v))
    };
    if let (Some((no_sensors, _)), Some((sensors, v))) = (given("sensors"), given("sensor_model")) {
        anyhow::bail!(
            "{sensors} {v} and {no_sensors} contradict each other: {no_sensors} flies on the true state, with no sensors to model"
        );
    }
    if let (Some(mission), Some((pilot, v))) = (&args.mission, given("pilot"))
        && *v != Value::Name("auto".into())
    {
        anyhow::bail!(
            "{pilot} {v} and --mission {} contradict each other: a mission is flown in auto (leave out {pilot}, or give {pilot} auto)",
            mission.display()
        );
    }
    let outputs = [("--log", &args.log), ("--csv", &args.csv)];
    let inputs = [
        ("--airframe", &args.airframe.airframe),
        ("--mission", &args.mission),
        ("--config", &args.config),
    ];
    let scenario_file = args.scenario.as_ref().map(PathBuf::from);
    for (i, (out_flag, out)) in outputs.iter().enumerate() {
        let Some(out) = out else { continue };
        let others = outputs[i + 1..]
            .iter()
            .chain(&inputs)
            .map(|(f, p)| (*f, p.as_ref()))
            .chain([("--scenario", scenario_file.as_ref())]);
        for (flag, path) in others {
            if let Some(path) = path
                && braver_io::args::same_file(out, path)
            {
                anyhow::bail!(
                    "{out_flag} {} and {flag} {} are one file: {out_flag} would overwrite it",
                    out.display(),
                    path.display()
                );
            }
        }
    }
    Ok(())
}

/// Runs `braver sim`.
pub fn run_cmd(args: &Args) -> anyhow::Result<()> {
    refuse_contradictions(args)?;
    let aircraft = args.airframe.aircraft()?;
    let config = flight(args)?;
    fly(args, &aircraft, &config)
}

/// The flight: the scenario (the default one without `--scenario`) with the options, the
/// mission, the configuration's gains and estimator and the gain flags applied onto it,
/// checked as one scenario. Errors name the flag (or the scenario's file, line and field).
fn flight(args: &Args) -> anyhow::Result<SimConfig> {
    let mut scenario = match &args.scenario {
        Some(name) => Scenario::load(name).context("--scenario")?,
        None => Scenario::default(),
    };
    args.options.apply(&mut scenario)?;
    if let Some(path) = &args.config {
        let fly = braver_flight::host::config::FlyConfig::from_file(path).context("--config")?;
        scenario.gains = fly.gains;
        scenario.estimator = fly.estimator;
    }
    let mut gains = scenario
        .gains
        .gains()
        .map_err(|(field, message)| match &args.config {
            Some(path) => anyhow::anyhow!("{}: {field}: {message}", path.display()),
            None => name_violation((field, message)).into(),
        })?;
    args.gains.apply(&mut gains)?;
    scenario.gains = braver_flight::host::config::GainsConfig::from_gains(&gains);
    let mut loaded = scenario.load_files().context("--scenario")?;
    if let Some(path) = &args.mission {
        scenario.mission.file = None;
        loaded.mission = Some(
            braver_flight::host::mission_file::load(path, &braver_flight::Home::default())
                .context("--mission")?,
        );
    }
    let config = scenario.config_with(loaded).map_err(|v| {
        // An option's field names the flag; a scenario's own, the scenario.
        if let (Some(path), "mission.file") = (&args.mission, v.0.as_str()) {
            return anyhow::anyhow!("--mission {}: {}", path.display(), v.1);
        }
        let named = name_violation(v);
        match &args.scenario {
            Some(name) if named.keyword == "scenario" => {
                anyhow::anyhow!("{name}: {}", named.message)
            }
            _ => named.into(),
        }
    })?;
    Ok(config)
}

/// Flies `config` and prints its summary. The samples stream: each goes to the CSV file, the
/// summary's accumulators and (one in every fifteenth) the printed table as it is made, so a
/// flight of any length runs in fixed memory.
fn fly(args: &Args, aircraft: &Aircraft, config: &SimConfig) -> anyhow::Result<()> {
    let live = super::live::start(args.live.config().as_ref(), "--foxglove")?;
    let mut log = match (&args.log, &live) {
        (None, None) => None,
        (path, live) => Some(
            braver_flight::core::log::FlightLog::open(
                path.as_deref(),
                super::live::publisher(live.as_ref()),
                true,
            )
            .with_context(|| match path {
                Some(p) => format!("creating the flight log {}", p.display()),
                None => "starting the live view".into(),
            })?,
        ),
    };
    let world = config.world.aircraft(aircraft);
    let mut stream = SampleStream::new(args.csv.as_deref(), config, &world)?;
    let outcome = super::link::run(
        &args.link,
        aircraft,
        config,
        |tick| {
            if let Some(log) = log.as_mut() {
                log.record(&tick.record);
            }
        },
        |s| stream.push(s),
    )?;
    if let Some(log) = log {
        let stats = log.finish().with_context(|| match &args.log {
            Some(p) => format!("writing the flight log {}", p.display()),
            None => "the live view's writer".into(),
        })?;
        if let Some(path) = &args.log {
            eprintln!(
                "flight log: {} messages in {} ({} dropped)",
                stats.written,
                path.display(),
                stats.dropped
            );
        }
        if live.is_some() {
            eprintln!("foxglove: {} messages published", stats.published);
        }
    }
    if let Some(server) = live {
        server.stop();
    }
    let written = stream.finish_csv()?;
    let result = match outcome {
        Ok(r) => r,
        Err(e) => {
            if let (Some(path), SimError::Diverged { .. } | SimError::Ground { .. }) =
                (&args.csv, &e)
            {
                eprintln!("the {written} samples before it are in {}", path.display());
            }
            return match e {
                SimError::Diverged { source, .. } => Err(source).context("the simulation diverged"),
                e => Err(e.into()),
            };
        }
    };
    let last = &stream.last.context("no samples")?;
    let m = stream.metrics.finish(None);
    let window_s = m.hold_window_s;
    let max_surface_deg = m.max_surface_deflection_deg;
    let summary = serde_json::json!({
        "airframe": aircraft.airframe().name,
        "scenario": args.scenario,
        "duration_s": config.duration_s,
        "trim": result.trim,
        "final": last,
        "hold_rms_altitude_error_m": m.hold_rms_altitude_error_m,
        "hold_rms_bank_deg": m.hold_rms_bank_deg,
        "hold_rms_airspeed_error_mps": m.hold_rms_airspeed_error_mps,
        "hold_window_s": window_s,
        "max_surface_deflection_deg": max_surface_deg,
        "mission_items_reached": result
            .events
            .iter()
            .filter(|e| e.kind == braver_flight::core::health::EventKind::WaypointReached)
            .map(|e| serde_json::json!({"item": e.value, "t_s": e.t_ns as f64 / 1e9}))
            .collect::<Vec<_>>(),
        "metrics": m,
        // The estimator's final wind (null without sensors), beside the true mean wind.
        "wind_estimate_ne_mps": last.est_wind_ne_mps,
        "wind_mean_ned_mps": [config.wind_ned_mps.x, config.wind_ned_mps.y, config.wind_ned_mps.z],
        "sensor_path": {
            "gps_fixes": result.nav.gps_fixes,
            "ahrs_samples": result.nav.ahrs_samples,
            "pitot_samples": result.nav.pitot_samples,
            "pitot_rejected": result.nav.pitot_rejected,
            "gps_parser": result.parsers.0,
            "ahrs_parser": result.parsers.1,
        },
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    if let Some(name) = &args.scenario {
        println!("scenario: {name}");
    }
    println!(
        "Braver simulation: {} on the 6-DOF model, {:.0} s at {} Hz physics ({}) / {} Hz control",
        match config.pilot {
            Pilot::Controller(Mode::Cruise { .. }) => "cruise hold",
            Pilot::Controller(Mode::Level { .. }) => "wings-level hold",
            Pilot::Controller(Mode::Auto { .. }) => "mission (auto)",
            Pilot::Controller(Mode::Loiter { .. }) => "loiter",
            Pilot::Controller(Mode::Return { .. }) => "return to launch",
            Pilot::OpenLoop => "open loop",
        },
        config.duration_s,
        config.physics_rate_hz,
        config.integrator.name(),
        config.control_rate_hz
    );
    println!(
        "start: trim at {:.1} m/s (alpha {:.2} deg, throttle {:.2}), upset {:.0} deg bank, {:+.0} deg pitch; turbulence W20 = {} m/s",
        config.airspeed_mps,
        result.trim.alpha_rad.to_degrees(),
        result.trim.throttle,
        config.initial_roll_rad.to_degrees(),
        config.initial_pitch_offset_rad.to_degrees(),
        config.turbulence_w20_mps.unwrap_or(0.0)
    );
    if !config.world.is_model() {
        println!("the simulated airplane differs from the controller's model (scenario [world])");
    }
    println!(
        "{:>6} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "t s", "north m", "alt m", "V m/s", "roll", "pitch", "yaw", "elev", "thr"
    );
    for s in stream.table.iter().chain(std::iter::once(last)) {
        println!(
            "{:>6.1} {:>9.1} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8.3}",
            s.t_s,
            s.pos_ned_m[0],
            -s.pos_ned_m[2],
            s.airspeed_mps,
            s.euler_rad[2].to_degrees(),
            s.euler_rad[1].to_degrees(),
            s.euler_rad[0].to_degrees(),
            s.surfaces_rad[1].to_degrees(),
            s.throttle
        );
    }
    println!("(angles in degrees)");
    for e in &result.events {
        if e.kind == braver_flight::core::health::EventKind::WaypointReached {
            println!("{e}");
        }
    }
    if config.sensors.is_none() {
        println!("the controller read the true state (--no-sensors)");
    } else {
        println!(
            "sensor path: {} GPS fixes (UBX NAV-PVT), {} AHRS packets (CHR-6dm), {} Pitot reads (MS4525DO, {} rejected), {} barometer reads (BMP280, {} rejected); parser errors: GPS {}, AHRS {}",
            result.nav.gps_fixes,
            result.nav.ahrs_samples,
            result.nav.pitot_samples,
            result.nav.pitot_rejected,
            result.nav.baro_samples,
            result.nav.baro_rejected,
            result.parsers.0.errors(),
            result.parsers.1.errors()
        );
    }
    if config.sensors.is_some() {
        let w = last.est_wind_ne_mps;
        println!(
            "wind estimate at the end: {:.2} m/s north, {:.2} m/s east (mean wind {:.2}, {:.2}; the estimate includes the turbulence)",
            w[0], w[1], config.wind_ned_mps.x, config.wind_ned_mps.y
        );
    }
    println!(
        "last {window_s} s: rms altitude error {:.2} m, rms bank {:.2} deg, rms airspeed error {:.2} m/s; largest surface deflection {:.1} deg",
        summary["hold_rms_altitude_error_m"]
            .as_f64()
            .unwrap_or(f64::NAN),
        summary["hold_rms_bank_deg"].as_f64().unwrap_or(f64::NAN),
        summary["hold_rms_airspeed_error_mps"]
            .as_f64()
            .unwrap_or(f64::NAN),
        max_surface_deg
    );
    Ok(())
}

/// Where each sample goes as it is made.
struct SampleStream {
    csv: Option<(PathBuf, std::io::BufWriter<std::fs::File>)>,
    /// The first write error (reported after the flight; the flight itself goes on).
    csv_error: Option<std::io::Error>,
    written: u64,
    metrics: MetricsAccumulator,
    /// One row in every `table_every` samples: at most 16.
    table: Vec<Sample>,
    table_every: u64,
    count: u64,
    last: Option<Sample>,
}

impl SampleStream {
    fn new(
        csv: Option<&std::path::Path>,
        config: &SimConfig,
        world: &Aircraft,
    ) -> anyhow::Result<Self> {
        let csv = match csv {
            Some(path) => {
                let file = std::fs::File::create(path)
                    .with_context(|| format!("creating {}", path.display()))?;
                let mut w = std::io::BufWriter::new(file);
                let header: Vec<&str> = SAMPLE_COLUMNS.iter().map(|(name, _)| *name).collect();
                writeln!(w, "{}", header.join(","))
                    .with_context(|| format!("writing {}", path.display()))?;
                Some((path.to_path_buf(), w))
            }
            None => None,
        };
        let expected = (config.duration_s * f64::from(config.control_rate_hz)).round() as u64;
        Ok(Self {
            csv,
            csv_error: None,
            written: 0,
            metrics: MetricsAccumulator::new(config, world),
            table: Vec::with_capacity(16),
            table_every: (expected / 15).max(1),
            count: 0,
            last: None,
        })
    }

    fn push(&mut self, s: &Sample) {
        self.metrics.push(s);
        if self.count % self.table_every == 0 && self.table.len() < 16 {
            self.table.push(*s);
        }
        self.count += 1;
        self.last = Some(*s);
        if let (Some((_, w)), None) = (self.csv.as_mut(), &self.csv_error) {
            match csv_row(w, s) {
                Ok(()) => self.written += 1,
                Err(e) => self.csv_error = Some(e),
            }
        }
    }

    /// Flushes the CSV file; the number of rows written.
    fn finish_csv(&mut self) -> anyhow::Result<u64> {
        if let Some((path, mut w)) = self.csv.take() {
            if let Some(e) = self.csv_error.take() {
                return Err(e).with_context(|| format!("writing {}", path.display()));
            }
            w.flush()
                .with_context(|| format!("writing {}", path.display()))?;
        }
        Ok(self.written)
    }
}

fn csv_row(w: &mut impl Write, s: &Sample) -> std::io::Result<()> {
    for (i, (_, get)) in SAMPLE_COLUMNS.iter().enumerate() {
        if i > 0 {
            w.write_all(b",")?;
        }
        write!(w, "{}", get(s))?;
    }
    w.write_all(b"\n")
}
