//! `braver modes`: linearise about a trim and print the flight modes.

use super::common::AirframeArg;
use braver_dynamics::modes::flight_modes;
use braver_dynamics::trim::{TrimRequest, trim};

/// Arguments of `braver modes`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// True airspeed of the trim, m/s.
    #[arg(long, default_value_t = 10.0)]
    pub airspeed: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// Runs `braver modes`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let aircraft = args.airframe.aircraft()?;
    let t = trim(&aircraft, &TrimRequest::level(args.airspeed))?;
    let modes = flight_modes(&aircraft, &t);
    if args.json {
        let out = serde_json::json!({ "trim": t, "modes": modes });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "Flight modes of {} at {:.2} m/s (level trim, alpha {:.2} deg)",
        aircraft.airframe().name,
        args.airspeed,
        t.alpha_rad.to_degrees()
    );
    println!(
        "  {:18} {:>10} {:>10} {:>9} {:>8} {:>9} {:>9}",
        "mode", "Re (1/s)", "Im (rad/s)", "wn rad/s", "zeta", "tau (s)", "period s"
    );
    for m in modes.longitudinal.iter().chain(&modes.lateral) {
        let period = m
            .period_s
            .map_or_else(|| "-".to_string(), |p| format!("{p:.3}"));
        let note = if m.stable { "" } else { "  UNSTABLE" };
        println!(
            "  {:18} {:>10.4} {:>10.4} {:>9.4} {:>8.4} {:>9.4} {:>9}{note}",
            m.name,
            m.real_per_s,
            m.imag_radps,
            m.natural_frequency_radps,
            m.damping_ratio,
            m.time_constant_s,
            period
        );
    }
    println!(
        "  largest longitudinal/lateral coupling in A: {:.3e} (the propeller: gyroscopic moment, and the aileron that holds its torque)",
        modes.coupling
    );
    Ok(())
}
