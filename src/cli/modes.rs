//! `braver modes`: linearise about a trim and print the flight modes.

use super::common::AirframeArg;
use anyhow::Context;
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
    /// Assess the modes against MIL-F-8785C (Class I, flight phases B and C, Levels 1-3)
    /// over an airspeed sweep.
    #[arg(long)]
    pub handling: bool,
    /// The sweep of `--handling`: FROM:TO:STEP in m/s.
    #[arg(
        long,
        value_name = "FROM:TO:STEP",
        default_value = "6:15:1",
        requires = "handling"
    )]
    pub airspeeds: String,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// Runs `braver modes`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let aircraft = args.airframe.aircraft()?;
    if args.handling {
        return handling(args, &aircraft);
    }
    let t = trim(&aircraft, &TrimRequest::level(args.airspeed)).with_context(|| {
        format!(
            "trimming at --airspeed {} m/s",
            braver_dynamics::toml_location::show_number(args.airspeed)
        )
    })?;
    let modes = flight_modes(&aircraft, &t)?;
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

/// The airspeeds of `FROM:TO:STEP`, each bounded.
pub fn sweep(text: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let [from, to, step] = parts.as_slice() else {
        anyhow::bail!("--airspeeds takes FROM:TO:STEP in m/s, got {text:?}");
    };
    let num = |s: &str| -> anyhow::Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("--airspeeds: {s:?} is not a number"))?;
        anyhow::ensure!(v.is_finite(), "--airspeeds: {s:?} is not finite");
        Ok(v)
    };
    let (from, to, step) = (num(from)?, num(to)?, num(step)?);
    anyhow::ensure!(
        (1.0..=100.0).contains(&from) && (from..=100.0).contains(&to),
        "--airspeeds: FROM and TO must be within 1..=100 m/s with FROM <= TO, got {from}:{to}"
    );
    anyhow::ensure!(
        step > 0.0 && (to - from) / step <= 1000.0,
        "--airspeeds: STEP must be positive and give at most 1000 airspeeds, got {step}"
    );
    let n = ((to - from) / step + 1e-9).floor() as usize;
    Ok((0..=n).map(|i| from + step * i as f64).collect())
}

fn handling(args: &Args, aircraft: &braver_dynamics::Aircraft) -> anyhow::Result<()> {
    use braver_dynamics::handling::{Phase, handling_qualities};
    let speeds = sweep(&args.airspeeds)?;
    let mut rows = Vec::new();
    let mut skipped = Vec::new();
    for &v in &speeds {
        for phase in [Phase::B, Phase::C] {
            match handling_qualities(aircraft, v, phase) {
                Ok(hq) => rows.push(hq),
                Err(e) => {
                    if phase == Phase::B {
                        skipped.push(format!("{v} m/s: {e}"));
                    }
                }
            }
        }
    }
    if args.json {
        let out = serde_json::json!({ "specification": "MIL-F-8785C, Class I", "rows": rows, "no_trim": skipped });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "Flying qualities of {} against MIL-F-8785C, Class I (level trim)",
        aircraft.airframe().name
    );
    println!(
        "  {:>6} {:>5} {:>7} {:>7} {:>6} {:>3} {:>7} {:>7} {:>7} {:>7} {:>7} {:>8} {:>5} {:>6}  limiting",
        "V m/s",
        "phase",
        "z_sp",
        "wn_sp",
        "CAP",
        "L",
        "z_ph",
        "z_dr",
        "zw_dr",
        "wn_dr",
        "tau_R",
        "T2_sp s",
        "level",
        "scaled"
    );
    let level = |l: Option<u8>| l.map_or_else(|| ">3".to_string(), |l| l.to_string());
    for hq in &rows {
        let v = |i: usize| hq.checks[i].value;
        let t2 = if v(8).is_infinite() {
            "stable".to_string()
        } else {
            format!("{:.1}", v(8))
        };
        println!(
            "  {:>6.1} {:>5} {:>7.3} {:>7.2} {:>6.2} {:>3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>8} {:>5} {:>6}  {}",
            hq.airspeed_mps,
            hq.phase.letter(),
            v(0),
            v(1),
            hq.cap_per_g_s2,
            level(hq.checks[1].level),
            v(2),
            v(4),
            v(5),
            v(6),
            v(7),
            t2,
            level(hq.level),
            level(hq.froude_scaled.as_ref().and_then(|f| f.level)),
            hq.limiting
        );
    }
    println!(
        "  wn_sp: short-period frequency (rad/s) against MIL-F-8785C 3.2.2.1.1's CAP = wn_sp^2/(n/alpha) lines, L its level"
    );
    println!(
        "  level: the verdict, against the full-size limits; scaled: the level of the same modes as a Froude-scaled model of a {} m Class I airplane (times x sqrt(b/b_ref): NASA TP-1435, AIAA 2005-1023)",
        braver_dynamics::handling::CLASS_I_REFERENCE_SPAN_M
    );
    for s in skipped {
        println!("  no trim at {s}");
    }
    Ok(())
}
