//! `braver airframe`: the airframe and every derivative derived from its geometry.

use super::common::AirframeArg;

/// Arguments of `braver airframe`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Airspeed at which to give the dimensional control effectiveness, m/s.
    #[arg(long, default_value_t = 7.0)]
    pub airspeed: f64,
    /// Print JSON instead of a listing.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// Runs `braver airframe`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let aircraft = args.airframe.aircraft()?;
    let rho = aircraft.atmosphere().density_kgpm3(0.0);
    let qbar = 0.5 * rho * args.airspeed * args.airspeed;
    let per_rad = aircraft.surface_moment_per_rad(qbar);
    let derivatives = serde_json::to_value(aircraft.aero())?;
    let effectiveness = serde_json::json!({
        "airspeed_mps": args.airspeed,
        "dynamic_pressure_pa": qbar,
        "roll_moment_per_aileron_nm_per_rad": per_rad.x,
        "pitch_moment_per_elevator_nm_per_rad": per_rad.y,
        "yaw_moment_per_rudder_nm_per_rad": per_rad.z,
    });
    if args.json {
        let out = serde_json::json!({
            "airframe": aircraft.airframe(),
            "derivatives": derivatives,
            "control_effectiveness": effectiveness,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let af = aircraft.airframe();
    println!(
        "{}: {:.3} kg, S {:.3} m^2, b {:.3} m, c {:.3} m, AR {:.2}",
        af.name,
        af.mass.mass_kg,
        af.wing.area_m2,
        af.wing.span_m,
        af.wing.chord_m,
        af.aspect_ratio()
    );
    println!("Derived aerodynamic quantities (radians; rates per p b/2V, q c/2V, r b/2V):");
    if let serde_json::Value::Object(map) = &derivatives {
        for (name, value) in map {
            println!("  {name:28} {:>12.5}", value.as_f64().unwrap_or(f64::NAN));
        }
    }
    println!(
        "Control effectiveness at {:.2} m/s (q = {:.3} Pa):",
        args.airspeed, qbar
    );
    println!("  roll  per aileron  {:>10.5} N m/rad", per_rad.x);
    println!("  pitch per elevator {:>10.5} N m/rad", per_rad.y);
    println!("  yaw   per rudder   {:>10.5} N m/rad", per_rad.z);
    Ok(())
}
