//! `braver hil`: the 6-DOF world at real-time pace and `braver fly` as a child process on
//! pseudo-terminals, byte for byte.

use super::common::AirframeArg;
use anyhow::Context;
use braver_sim::hil::{Fault, HilConfig, Stop, default_world, run};
use braver_sim::scenario::Scenario;

/// Arguments of `braver hil`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// A scenario to fly (a built-in name or a TOML file, as `braver sim --scenario`): its
    /// rates, integrator, wind, world airframe, gains, estimator, pilot and set-point schedule.
    /// Without it: the main job's upset in light turbulence, 20 s.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// Length of the run, s (default: the scenario's, or 20 s).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// A fault KIND:START_S:DURATION_S (kinds: gps, ahrs, pitot, garbage, close); repeatable.
    #[arg(long, value_name = "KIND:START_S:DURATION_S")]
    pub fault: Vec<Fault>,
    /// Seed of the turbulence and the sensor noise (default: the scenario's, or 1).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Directory for the child's configuration and flight log.
    #[arg(long, value_name = "DIR")]
    pub work_dir: Option<std::path::PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
    /// Give the child a ground link: its configuration's `[mavlink]` table with this URL
    /// (e.g. udpout:127.0.0.1:14550 to QGroundControl) and the default rates.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = braver_link::DEFAULT_URL)]
    pub mavlink: Option<String>,
    /// Give the child a live view: its `[foxglove]` table with this address.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = braver_flight::host::link_config::DEFAULT_FOXGLOVE_ADDRESS)]
    pub foxglove: Option<String>,
    /// How the child is stopped at the end: `term` (SIGTERM: it writes the safe outputs
    /// itself), `kill` (SIGKILL) or `freeze` (SIGSTOP): the output watchdog's test.
    #[arg(long, value_enum, default_value_t = StopArg::Term)]
    pub stop: StopArg,
    /// Extra arguments for `braver fly` (after `--`).
    #[arg(last = true)]
    pub fly_args: Vec<String>,
}

/// How `braver hil` stops its child.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopArg {
    /// SIGTERM.
    Term,
    /// SIGKILL.
    Kill,
    /// SIGSTOP, then SIGKILL half a second later.
    Freeze,
}

/// Runs `braver hil`.
pub fn run_cmd(args: &Args) -> anyhow::Result<()> {
    if let Some(d) = args.duration {
        anyhow::ensure!(
            d.is_finite() && d > 0.0 && d <= braver_sim::MAX_DURATION_S,
            "--duration must be within (0, {}] s, got {}",
            braver_sim::MAX_DURATION_S,
            braver_dynamics::toml_location::show_number(d)
        );
    }
    let aircraft = args.airframe.aircraft()?;
    let mut world = match &args.scenario {
        Some(name) => {
            let scenario = Scenario::load(name).context("--scenario")?;
            let world = scenario.config()?;
            // Kept in memory nowhere, but the child's log and the world run in real time.
            if args.duration.is_none() && world.duration_s > braver_sim::MAX_DURATION_S {
                anyhow::bail!(
                    "--scenario {name}: hil runs at most {} s in real time, the scenario lasts {} s (give --duration)",
                    braver_sim::MAX_DURATION_S,
                    world.duration_s
                );
            }
            world
        }
        None => default_world(20.0),
    };
    if let Some(d) = args.duration {
        world.duration_s = d;
    }
    if let Some(seed) = args.seed {
        world.seed = seed;
    }
    // A fault that starts after the run's end would never be injected: a run that claims to
    // test it must not pass in silence.
    if let Some(f) = args.fault.iter().find(|f| f.start_s >= world.duration_s) {
        anyhow::bail!(
            "--fault {}:{}:{} starts at {} s, not before the end of the run at {} s (--duration)",
            format!("{:?}", f.kind).to_lowercase(),
            f.start_s,
            f.duration_s,
            f.start_s,
            world.duration_s
        );
    }
    let work_dir = args
        .work_dir
        .clone()
        .unwrap_or_else(|| std::env::temp_dir().join(format!("braver-hil-{}", std::process::id())));
    let config = HilConfig {
        world,
        faults: args.fault.clone(),
        braver_exe: std::env::current_exe().context("finding the braver executable")?,
        fly_args: args.fly_args.clone(),
        work_dir,
        stop: match args.stop {
            StopArg::Term => Stop::Term,
            StopArg::Kill => Stop::Kill,
            StopArg::Freeze => Stop::Freeze,
        },
        mavlink: match &args.mavlink {
            Some(url) => {
                let c = braver_flight::host::link_config::MavlinkConfig {
                    url: url.clone(),
                    ..Default::default()
                };
                if let Some((_, m)) = c.first_violation() {
                    anyhow::bail!("--mavlink: {m}");
                }
                Some(c)
            }
            None => None,
        },
        foxglove: match &args.foxglove {
            Some(a) => {
                let c = braver_flight::host::link_config::FoxgloveConfig { address: a.clone() };
                c.host_port()
                    .map_err(|m| anyhow::anyhow!("--foxglove: {m}"))?;
                Some(c)
            }
            None => None,
        },
        airframe_path: args.airframe.airframe.clone(),
        rc: None,
    };
    let r = run(&aircraft, &config)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    println!(
        "braver hil: {:.0} s; fly ran {} cycles at {:.1} Hz, {} overruns, wake-up lateness p99 {:.0} µs",
        r.duration_s, r.cycles, r.rate_hz, r.overruns, r.lateness_p99_us
    );
    println!(
        "last {:.0} s: rms altitude error {:.2} m, rms bank {:.2} deg, rms airspeed error {:.2} m/s",
        r.duration_s.min(5.0),
        r.hold_rms_altitude_error_m,
        r.hold_rms_bank_deg,
        r.hold_rms_airspeed_error_mps
    );
    for t in &r.transitions {
        println!(
            "  t = {:7.3} s: {} {}",
            t.t_s,
            t.kind,
            t.source.as_deref().unwrap_or("")
        );
    }
    println!(
        "actuator commands received: {}; last pulses {:?} µs (safe {:?})",
        r.commands_received, r.last_pulses_us, r.safe_pulses_us
    );
    match r.safe_after_stop_ms {
        Some(ms) => println!("safe outputs on the wire {ms:.1} ms after the stopping signal"),
        None => println!("the safe outputs did not reach the wire within 0.5 s of the stop"),
    }
    println!("flight log of the child: {}", r.log_path.display());
    Ok(())
}
