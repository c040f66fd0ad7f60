//! `braver trim`: steady level or climbing flight at an airspeed.

use super::common::AirframeArg;
use anyhow::Context;
use braver_dynamics::toml_location::show_number;
use braver_dynamics::trim::{TrimRequest, trim};

/// Arguments of `braver trim`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// True airspeed, m/s.
    #[arg(long, default_value_t = 7.0, allow_negative_numbers = true)]
    pub airspeed: f64,
    /// Flight-path angle, degrees (positive climbs).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub climb_deg: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// Runs `braver trim`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let aircraft = args.airframe.aircraft()?;
    let request = TrimRequest {
        airspeed_mps: args.airspeed,
        flight_path_rad: args.climb_deg.to_radians(),
        altitude_m: 0.0,
    };
    let t = trim(&aircraft, &request).with_context(|| {
        format!(
            "trimming at --airspeed {} m/s, --climb-deg {}",
            show_number(args.airspeed),
            show_number(args.climb_deg)
        )
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&t)?);
        return Ok(());
    }
    println!(
        "Trim of {} at {:.2} m/s, flight path {:.2} deg",
        aircraft.airframe().name,
        t.airspeed_mps,
        args.climb_deg
    );
    println!(
        "  angle of attack   {:8.3} deg (wing {:.3} deg; the paper: 5 deg at 7 m/s)",
        t.alpha_rad.to_degrees(),
        t.alpha_rad.to_degrees() + aircraft.airframe().wing.incidence_deg
    );
    println!("  pitch             {:8.3} deg", t.theta_rad.to_degrees());
    println!(
        "  elevator          {:8.3} deg",
        t.elevator_rad.to_degrees()
    );
    println!(
        "  aileron           {:8.3} deg (holds the motor's reaction torque)",
        t.aileron_rad.to_degrees()
    );
    println!("  throttle          {:8.3}", t.throttle);
    println!("  thrust            {:8.3} N", t.thrust_n);
    println!("  rotor speed       {:8.1} rad/s", t.rotor_speed_radps);
    println!("  lift coefficient  {:8.4}", t.lift_coefficient);
    println!("  dynamic pressure  {:8.3} Pa", t.dynamic_pressure_pa);
    println!("  residual          {:8.1e}", t.residual);
    Ok(())
}
