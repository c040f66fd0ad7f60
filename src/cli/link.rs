//! `braver sim --mavlink URL [--realtime]`: the simulation with a MAVLink ground link, the
//! link's options as flags mapped onto the fly configuration's `[mavlink]` table
//! ([`MavlinkConfig`], one check for both).

use anyhow::Context;
use braver_dynamics::Aircraft;
use braver_flight::Home;
use braver_flight::host::ground::{LinkLossAction, LinkWatchdog};
use braver_flight::host::link_config::MavlinkConfig;
use braver_link::params::Params;
use braver_link::telemetry::Rates;
use braver_link::{Link, LinkConfig, LinkUrl};
use braver_sim::link::{GroundSide, LinkHooks};
use braver_sim::{ControlTick, Sample, SimConfig, SimError, SimResult, run_streamed};

/// Who to fly for when the ground station falls silent.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum LossArg {
    /// Fly home and circle over it.
    Return,
    /// Circle where the loss happened.
    Loiter,
    /// Carry on.
    Continue,
}

/// The ground link's flags.
#[derive(clap::Args, Debug, Clone)]
pub struct LinkArgs {
    /// MAVLink 2 ground link: udpout:HOST:PORT (QGroundControl listens on 127.0.0.1:14550),
    /// udpin:HOST:PORT or serial:DEVICE:BAUD.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = braver_link::DEFAULT_URL)]
    pub mavlink: Option<String>,
    /// Pace the simulation to the wall clock (someone is watching).
    #[arg(long)]
    pub realtime: bool,
    /// Silence of the ground station's heartbeat that counts as a lost link, s.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub link_loss_s: f64,
    /// What to do when the link is lost.
    #[arg(long, value_enum, default_value_t = LossArg::Return)]
    pub link_loss_action: LossArg,
    /// A waypoint uploaded lower than this above home is refused, m.
    #[arg(long, default_value_t = MavlinkConfig::default().min_waypoint_alt_m, allow_negative_numbers = true)]
    pub min_waypoint_alt_m: f64,
    /// A telemetry stream's rate, e.g. attitude_hz=20 (the `[mavlink]` table's names).
    #[arg(long, value_name = "NAME=HZ", requires = "mavlink")]
    pub telemetry: Vec<String>,
}

impl LinkArgs {
    /// The `[mavlink]` table these flags make, checked.
    pub fn config(&self) -> anyhow::Result<MavlinkConfig> {
        let mut c = MavlinkConfig {
            url: self.mavlink.clone().unwrap_or_default(),
            link_loss_s: self.link_loss_s,
            min_waypoint_alt_m: self.min_waypoint_alt_m,
            link_loss_action: match self.link_loss_action {
                LossArg::Return => LinkLossAction::Return,
                LossArg::Loiter => LinkLossAction::Loiter,
                LossArg::Continue => LinkLossAction::Continue,
            },
            ..MavlinkConfig::default()
        };
        for t in &self.telemetry {
            let (name, hz) = t
                .split_once('=')
                .with_context(|| format!("--telemetry {t:?}: expected NAME=HZ"))?;
            let hz: f64 = hz
                .parse()
                .with_context(|| format!("--telemetry {t:?}: {hz:?} is not a number"))?;
            let slot = match name {
                "heartbeat_hz" => &mut c.heartbeat_hz,
                "sys_status_hz" => &mut c.sys_status_hz,
                "attitude_hz" => &mut c.attitude_hz,
                "position_hz" => &mut c.position_hz,
                "gps_hz" => &mut c.gps_hz,
                "vfr_hud_hz" => &mut c.vfr_hud_hz,
                "servo_hz" => &mut c.servo_hz,
                "mission_hz" => &mut c.mission_hz,
                "nav_hz" => &mut c.nav_hz,
                other => anyhow::bail!("--telemetry: unknown stream {other:?}"),
            };
            *slot = hz;
        }
        if let Some((field, message)) = c.first_violation() {
            let flag = match field {
                "url" => "--mavlink".to_string(),
                "link_loss_s" => "--link-loss-s".to_string(),
                "min_waypoint_alt_m" => "--min-waypoint-alt-m".to_string(),
                f => format!("--telemetry {f}"),
            };
            anyhow::bail!("{flag}: {message}");
        }
        Ok(c)
    }
}

/// Runs the simulation, with the link if `--mavlink` was given, paced if `--realtime`.
pub fn run(
    args: &LinkArgs,
    aircraft: &Aircraft,
    config: &SimConfig,
    observer: impl FnMut(&ControlTick<'_>),
    on_sample: impl FnMut(&Sample),
) -> anyhow::Result<Result<SimResult, SimError>> {
    if !(args.link_loss_s.is_finite() && (1.0..=600.0).contains(&args.link_loss_s)) {
        anyhow::bail!(
            "--link-loss-s: must be within 1..=600 s, got {}",
            braver_dynamics::toml_location::show_number(args.link_loss_s)
        );
    }
    let Some(_) = &args.mavlink else {
        let mut hooks = LinkHooks::new(None, args.realtime, || false);
        return Ok(run_streamed(
            aircraft, config, observer, &mut hooks, on_sample,
        ));
    };
    let mc = args.config()?;
    let url: LinkUrl = mc.url.parse().context("--mavlink")?;
    let (airspeed, altitude) = match config.pilot {
        braver_sim::Pilot::Controller(m) => {
            let t = m.targets();
            (
                t.airspeed_mps.unwrap_or(config.airspeed_mps),
                t.altitude_m.unwrap_or(config.altitude_m),
            )
        }
        braver_sim::Pilot::OpenLoop => (config.airspeed_mps, config.altitude_m),
    };
    let (loop_end, link_end) = braver_link::snapshot::queues();
    let link = Link::spawn(
        LinkConfig {
            url,
            rates: Rates::of(&mc),
            home: Home::default(),
            params: Params {
                gains: config.gains,
                airspeed_mps: airspeed,
                altitude_m: altitude,
            },
            mission: config.mission.unwrap_or_default(),
            min_altitude_m: mc.min_waypoint_alt_m,
        },
        link_end,
    )?;
    let mut ground = GroundSide::new(
        loop_end,
        LinkWatchdog::new(mc.link_loss_s, mc.link_loss_action),
    );
    let mut hooks = LinkHooks::new(Some(&mut ground), args.realtime, || false);
    let outcome = run_streamed(aircraft, config, observer, &mut hooks, on_sample);
    // Let the last snapshots and events go out before the link stops.
    std::thread::sleep(std::time::Duration::from_millis(100));
    let stats = link.stop();
    let counters = hooks.counters;
    eprintln!(
        "ground link {}: {} messages sent, {} received ({} undecodable), {} commands applied ({} refused), {} snapshots or events not taken",
        mc.url,
        stats.sent,
        stats.received,
        stats.undecodable,
        counters.commands,
        counters.refused,
        counters.dropped
    );
    Ok(outcome)
}

/// `braver fly` with a `[mavlink]` table: the link thread started and hooked into the loop.
pub fn attach_to_fly(
    onboard: &mut braver_flight::host::onboard::Onboard,
    config: &braver_flight::host::config::FlyConfig,
    config_path: &std::path::Path,
    gains: braver_flight::Gains,
    home: Home,
) -> anyhow::Result<Option<Link>> {
    let Some(mc) = &config.mavlink else {
        return Ok(None);
    };
    let url: LinkUrl = mc
        .url
        .parse()
        .with_context(|| format!("{}: mavlink.url", config_path.display()))?;
    let (loop_end, link_end) = braver_link::snapshot::queues();
    let link = Link::spawn(
        LinkConfig {
            url,
            rates: Rates::of(mc),
            home,
            params: Params {
                gains,
                airspeed_mps: config.control.airspeed_mps,
                altitude_m: config.control.altitude_m,
            },
            mission: Default::default(),
            min_altitude_m: mc.min_waypoint_alt_m,
        },
        link_end,
    )?;
    onboard.set_ground(Box::new(GroundSide::new(
        loop_end,
        LinkWatchdog::new(mc.link_loss_s, mc.link_loss_action),
    )));
    Ok(Some(link))
}
