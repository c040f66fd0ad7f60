//! `braver analyze`: the paper's range loop (eqs. (17)–(18)) reproduced, claimed value beside
//! computed, or any loop `L(s) = num/den` typed in; optionally discretised at a loop rate.

use anyhow::{Context, bail};
use braver_control::discretize::{
    DiscreteTf, MAX_DELAY_SAMPLES, Method, discrete_margins, discretize,
};
use braver_control::range::{self, claimed};
use braver_control::timeresp::{self, StepInfo};
use braver_control::{Margins, TransferFunction, margins};
use braver_dynamics::Airframe;
use braver_dynamics::toml_location::show_number;
use serde_json::{Value, json};
use std::io::Write;

/// `writeln!` into a `String` (infallible).
macro_rules! say {
    ($buf:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($buf, $($arg)*);
    }};
}

/// Writes the report to stdout at once; a closed pipe (`| head`) is not an error.
fn emit(text: &str) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Discretisation method on the command line.
#[derive(clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodArg {
    /// Bilinear (Tustin); with `--prewarp` pre-warped at that frequency.
    Tustin,
    /// Zero-order hold.
    Zoh,
    /// Matched pole-zero.
    Matched,
}

/// Arguments of `braver analyze`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Airplane mass for the paper's loop, kg (default: the airframe's, 0.7 kg).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "num")]
    pub mass: Option<f64>,
    /// Loop rate, Hz: also analyse the discrete loop.
    #[arg(long, allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// Samples of computation delay in the discrete loop (at most 24).
    #[arg(long, default_value_t = 0, requires = "rate")]
    pub delay_samples: usize,
    /// Discretisation of the compensator (or of a typed-in loop).
    #[arg(long, value_enum, default_value_t = MethodArg::Tustin)]
    pub method: MethodArg,
    /// Tustin pre-warping frequency, rad/s.
    #[arg(long, allow_negative_numbers = true, requires = "rate")]
    pub prewarp: Option<f64>,
    /// Open-loop numerator coefficients, highest power first (e.g. `--num 1,2`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "den"
    )]
    pub num: Option<Vec<f64>>,
    /// Open-loop denominator coefficients, highest power first (e.g. `--den 1,3,2,0`).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "num"
    )]
    pub den: Option<Vec<f64>>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

impl Args {
    fn method_name(&self) -> String {
        match (self.method, self.prewarp) {
            (MethodArg::Tustin, Some(w)) => format!("tustin (pre-warped at {w} rad/s)"),
            (MethodArg::Tustin, None) => "tustin".into(),
            (MethodArg::Zoh, _) => "zoh".into(),
            (MethodArg::Matched, _) => "matched".into(),
        }
    }

    fn method(&self) -> Method {
        match self.method {
            MethodArg::Tustin => Method::Tustin {
                prewarp_radps: self.prewarp,
            },
            MethodArg::Zoh => Method::Zoh,
            MethodArg::Matched => Method::Matched,
        }
    }
}

/// The loop rates analysed, Hz: a loop slower than 0.1 Hz or faster than 100 kHz is no
/// airplane's (and past them the sampled plant is not computable in f64).
const MIN_RATE_HZ: f64 = 0.1;
const MAX_RATE_HZ: f64 = 1e5;

/// Runs `braver analyze`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    if let Some(r) = args.rate
        && !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&r)
    {
        bail!(
            "--rate must be within {MIN_RATE_HZ}..={MAX_RATE_HZ} Hz (a loop rate), got {}",
            show_number(r)
        );
    }
    if let Some(w) = args.prewarp
        && args.method != MethodArg::Tustin
    {
        bail!(
            "--prewarp {} is Tustin's pre-warping frequency: it does not apply to --method {}",
            show_number(w),
            args.method_name()
        );
    }
    if args.delay_samples > MAX_DELAY_SAMPLES {
        bail!(
            "--delay-samples must be at most {MAX_DELAY_SAMPLES}, got {} (past that the margins of the delayed loop are not computable in f64)",
            args.delay_samples
        );
    }
    match (&args.num, &args.den) {
        (Some(num), Some(den)) => custom(args, num, den),
        _ => paper(args),
    }
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn margins_json(m: &Margins) -> Value {
    json!({
        "gain_crossovers": m.gain_crossovers.iter().map(|g| json!({
            "omega_radps": g.omega_radps,
            "phase_margin_deg": g.phase_margin_deg,
            "delay_margin_s": g.delay_margin_s,
        })).collect::<Vec<_>>(),
        "phase_crossovers": m.phase_crossovers.iter().map(|p| json!({
            "omega_radps": p.omega_radps,
            "gain_margin": finite_or_null(p.gain_margin),
            "gain_margin_db": finite_or_null(p.gain_margin_db),
        })).collect::<Vec<_>>(),
        "delay_margin_s": finite_or_null(m.delay_margin_s),
        "peak_sensitivity": m.peak_sensitivity,
        "peak_sensitivity_omega_radps": finite_or_null(m.peak_sensitivity_omega_radps),
        "closed_loop_bandwidth_radps": m.closed_loop_bandwidth_radps,
        "closed_loop_stable": m.closed_loop_stable,
    })
}

fn step_json(s: &Result<StepInfo, String>) -> Value {
    match s {
        Err(why) => json!({ "undefined": why }),
        Ok(s) => json!({
            "rise_time_s": s.rise_time_s,
            "settling_time_s": s.settling_time_s,
            "overshoot_pct": s.overshoot_pct,
            "peak": s.peak,
            "peak_time_s": s.peak_time_s,
            "steady_state": s.steady_state,
        }),
    }
}

fn print_margins(out: &mut String, m: &Margins, indent: &str) {
    for g in &m.gain_crossovers {
        say!(
            out,
            "{indent}gain crossover  {:10.4} rad/s   phase margin {:8.3} deg   delay margin {:.4} s",
            g.omega_radps,
            g.phase_margin_deg,
            g.delay_margin_s
        );
    }
    if m.gain_crossovers.is_empty() {
        say!(out, "{indent}no gain crossover");
    }
    for p in &m.phase_crossovers {
        say!(
            out,
            "{indent}phase crossover {:10.4} rad/s   gain margin  {:8.3} dB ({})",
            p.omega_radps,
            p.gain_margin_db,
            if p.gain_margin < 1.0 {
                "gain may drop by this much"
            } else {
                "gain may rise by this much"
            }
        );
    }
    if m.phase_crossovers.is_empty() {
        say!(out, "{indent}no phase crossover (infinite gain margin)");
    }
    say!(
        out,
        "{indent}peak sensitivity {:.4} ({:.3} dB) at {:.4} rad/s",
        m.peak_sensitivity,
        20.0 * m.peak_sensitivity.log10(),
        m.peak_sensitivity_omega_radps
    );
    match m.closed_loop_bandwidth_radps {
        Some(b) => say!(out, "{indent}closed-loop -3 dB bandwidth {b:.4} rad/s"),
        None => say!(out, "{indent}closed-loop -3 dB bandwidth: none"),
    }
    say!(
        out,
        "{indent}closed loop {}",
        if m.closed_loop_stable {
            "stable"
        } else {
            "UNSTABLE"
        }
    );
}

fn print_step(out: &mut String, s: &Result<StepInfo, String>, indent: &str) {
    match s {
        Err(why) => say!(out, "{indent}step info: undefined ({why})"),
        Ok(s) => say!(
            out,
            "{indent}closed-loop step: rise (10-90 %) {:.3} s, settling (2 %) {:.3} s, overshoot {:.2} %, peak {:.4} at {:.3} s, final {:.4}",
            s.rise_time_s,
            s.settling_time_s,
            s.overshoot_pct,
            s.peak,
            s.peak_time_s,
            s.steady_state
        ),
    }
}

/// Step info of the closed loop `L/(1+L)`, or why it is undefined.
fn closed_loop_step(l: &TransferFunction) -> anyhow::Result<Result<StepInfo, String>> {
    let t = l.unity_feedback()?;
    let horizon = timeresp::default_horizon_s(&t)?;
    Ok(timeresp::step_info(&t, horizon, 200_001).map_err(|e| e.to_string()))
}

fn print_discrete(out: &mut String, d: &DiscreteTf, label: &str) {
    say!(out, "  {label}, T = {} s", d.dt_s);
    say!(out, "    num (z^n ... z^0): {:?}", d.num);
    say!(out, "    den (z^n ... z^0): {:?}", d.den);
    say!(out, "    sections [b0 b1 b2 a0 a1 a2] in z^-1:");
    for s in d.sections() {
        say!(
            out,
            "      [{:+.12e} {:+.12e} {:+.12e} {} {:+.12e} {:+.12e}]",
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5]
        );
    }
}

fn discrete_json(d: &DiscreteTf) -> Value {
    json!({
        "dt_s": d.dt_s,
        "num": d.num,
        "den": d.den,
        "sections": d.sections(),
    })
}

fn paper(args: &Args) -> anyhow::Result<()> {
    let airframe_mass = Airframe::default().mass.mass_kg;
    let mass = args.mass.unwrap_or(airframe_mass);
    let l = range::paper_loop(mass).map_err(|e| anyhow::anyhow!("--mass: {e}"))?;
    // The discrete loop first: a bad --rate or --prewarp is refused before the seconds of
    // the continuous analysis.
    let discrete = match args.rate {
        None => None,
        Some(rate) => {
            let dl = range::paper_discrete_loop(mass, rate, args.method(), args.delay_samples)
                .with_context(|| discretising(args, rate))?;
            let dm = discrete_margins(&dl).with_context(|| discretising(args, rate))?;
            let dc = discretize(&range::paper_compensator(), rate, args.method())
                .with_context(|| discretising(args, rate))?;
            Some((rate, dm, dc))
        }
    };
    let m = margins(&l).with_context(|| format!("the margins at --mass {}", show_number(mass)))?;
    let step = closed_loop_step(&l)
        .with_context(|| format!("the closed loop at --mass {}", show_number(mass)))?;
    let phase_at = l.phase_deg(claimed::CROSSOVER_RADPS)?;
    // The mass that puts the crossover at the claimed 4.21 rad/s: |C(jω)| = m ω².
    let w = claimed::CROSSOVER_RADPS;
    let mass_for_claim = range::paper_compensator().freq_response(w).norm() / (w * w);
    let upper_gm = m
        .phase_crossovers
        .iter()
        .rev()
        .find(|p| p.gain_margin > 1.0)
        .copied();
    let lower_gm = m
        .phase_crossovers
        .iter()
        .find(|p| p.gain_margin < 1.0)
        .copied();
    let pm = m.min_phase_margin();
    if args.json {
        let mut out = json!({
            "loop": "paper range loop L(s) = C(s) / (m s^2), K = 103510",
            "mass_kg": mass,
            "airframe_mass_kg": airframe_mass,
            "mass_that_gives_the_claimed_crossover_kg": mass_for_claim,
            "claimed": {
                "crossover_radps": claimed::CROSSOVER_RADPS,
                "phase_margin_deg": claimed::PHASE_MARGIN_DEG,
                "gain_margin_db": claimed::GAIN_MARGIN_DB,
                "phase_crossovers_radps": claimed::PHASE_CROSSOVERS_RADPS,
                "magnitude_at_phase_crossovers_db": claimed::MAGNITUDE_AT_PHASE_CROSSOVERS_DB,
                "phase_at_4_21_radps_deg": claimed::PHASE_AT_CROSSOVER_DEG,
                "response_time_s": claimed::RESPONSE_TIME_S,
            },
            "computed": {
                "margins": margins_json(&m),
                "phase_at_4_21_radps_deg": phase_at,
                "closed_loop_step": step_json(&step),
            },
        });
        if let Some((rate, dm, dc)) = &discrete {
            out["discrete"] = json!({
                "rate_hz": rate,
                "method": args.method_name(),
                "delay_samples": args.delay_samples,
                "compensator": discrete_json(dc),
                "margins": margins_json(dm),
            });
        }
        return emit(&(serde_json::to_string_pretty(&out)? + "\n"));
    }
    let mut out = String::new();
    say!(
        out,
        "Range loop of the paper (eqs. 17-18): L(s) = C(s) / (m s^2), K = 103510"
    );
    say!(
        out,
        "  C(s) = K (s^2 + 1.695 s + 0.7087) / (s^4 + 120 s^3 + 4496 s^2 + 49920 s), m = {mass} kg{}",
        if args.mass.is_none() {
            " (the airframe's)"
        } else {
            ""
        }
    );
    say!(out, "");
    say!(
        out,
        "  {:<34} {:>12} {:>14}",
        "quantity",
        "paper",
        "computed"
    );
    let row = |out: &mut String, name: &str, paper: String, computed: String| {
        say!(out, "  {name:<34} {paper:>12} {computed:>14}");
    };
    let f = |x: Option<f64>, d: usize| x.map_or("-".to_string(), |v| format!("{v:.d$}"));
    row(
        &mut out,
        "gain crossover (rad/s)",
        "4.21".into(),
        f(pm.map(|g| g.omega_radps), 3),
    );
    row(
        &mut out,
        "phase margin (deg)",
        "46".into(),
        f(pm.map(|g| g.phase_margin_deg), 2),
    );
    row(
        &mut out,
        "upper gain margin (dB)",
        "16.8".into(),
        f(upper_gm.map(|p| p.gain_margin_db), 2),
    );
    row(
        &mut out,
        "  at phase crossover (rad/s)",
        "18.7".into(),
        f(upper_gm.map(|p| p.omega_radps), 3),
    );
    row(
        &mut out,
        "lower gain margin (dB)",
        "-18.5".into(),
        f(lower_gm.map(|p| p.gain_margin_db), 2),
    );
    row(
        &mut out,
        "  at phase crossover (rad/s)",
        "0.919".into(),
        f(lower_gm.map(|p| p.omega_radps), 3),
    );
    row(
        &mut out,
        "phase at 4.21 rad/s (deg)",
        "-134".into(),
        format!("{phase_at:.2}"),
    );
    row(
        &mut out,
        "closed-loop -3 dB bandwidth (rad/s)",
        "-".into(),
        f(m.closed_loop_bandwidth_radps, 3),
    );
    row(
        &mut out,
        "delay margin (s)",
        "-".into(),
        format!("{:.4}", m.delay_margin_s),
    );
    row(
        &mut out,
        "peak sensitivity",
        "-".into(),
        format!("{:.4}", m.peak_sensitivity),
    );
    row(
        &mut out,
        "response time (s)",
        "~2.5".into(),
        f(step.as_ref().ok().map(|s| s.settling_time_s), 3),
    );
    say!(
        out,
        "  (\"response time\" computed as the 2 % settling time of the closed-loop step)"
    );
    print_step(&mut out, &step, "  ");
    say!(out, "");
    say!(
        out,
        "  Note: the paper's crossover of 4.21 rad/s needs m = {mass_for_claim:.4} kg (K/m = {:.4e}), not the",
        range::PAPER_K / mass_for_claim
    );
    say!(
        out,
        "  {airframe_mass} kg of its Table I; its margins (PM 46 deg, GM 16.8 dB) follow from m ~ 0.5 kg."
    );
    say!(
        out,
        "  The -18.5 dB lower margin is the Fig. 4 magnitude at 0.913 rad/s read as a margin; the phase"
    );
    say!(
        out,
        "  crossovers (0.915 and 18.9 rad/s) do not depend on m. Run with --mass 0.5 to see the claim."
    );
    if let Some((rate, dm, dc)) = &discrete {
        say!(out, "");
        say!(
            out,
            "Discrete loop at {rate} Hz: compensator by {}, plant by zero-order hold, {} sample(s) of delay",
            args.method_name(),
            args.delay_samples
        );
        print_margins(&mut out, dm, "  ");
        print_discrete(&mut out, dc, "compensator C(z)");
    }
    emit(&out)
}

/// What a discretisation error is about: the options that set it.
fn discretising(args: &Args, rate: f64) -> String {
    let prewarp = args.prewarp.map_or(String::new(), |w| {
        format!(", --prewarp {} rad/s", show_number(w))
    });
    format!(
        "--rate {} Hz, --method {}{prewarp}, --delay-samples {}",
        show_number(rate),
        clap::ValueEnum::to_possible_value(&args.method)
            .map_or(String::new(), |v| v.get_name().to_string()),
        args.delay_samples
    )
}

fn custom(args: &Args, num: &[f64], den: &[f64]) -> anyhow::Result<()> {
    let l = TransferFunction::new(num, den).context("the open loop --num/--den")?;
    let m = margins(&l).context("the margins of the open loop --num/--den")?;
    let step = closed_loop_step(&l).context("the closed loop of --num/--den")?;
    let discrete = match args.rate {
        None => None,
        Some(rate) => {
            let d =
                discretize(&l, rate, args.method()).with_context(|| discretising(args, rate))?;
            let dm = discrete_margins(&d.delayed(args.delay_samples)?)
                .with_context(|| discretising(args, rate))?;
            Some((rate, d, dm))
        }
    };
    if args.json {
        let mut out = json!({
            "num": l.num(),
            "den": l.den(),
            "margins": margins_json(&m),
            "closed_loop_step": step_json(&step),
        });
        if let Some((rate, d, dm)) = &discrete {
            out["discrete"] = json!({
                "rate_hz": rate,
                "method": args.method_name(),
                "delay_samples": args.delay_samples,
                "loop": discrete_json(d),
                "margins": margins_json(dm),
            });
        }
        return emit(&(serde_json::to_string_pretty(&out)? + "\n"));
    }
    let mut out = String::new();
    say!(out, "Open loop L(s) = {:?} / {:?}", l.num(), l.den());
    print_margins(&mut out, &m, "  ");
    print_step(&mut out, &step, "  ");
    if let Some((rate, d, dm)) = &discrete {
        say!(out, "");
        say!(
            out,
            "Discretised at {rate} Hz by {}, {} sample(s) of delay",
            args.method_name(),
            args.delay_samples
        );
        print_discrete(&mut out, d, "L(z)");
        print_margins(&mut out, dm, "  ");
    }
    emit(&out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn run_with(argv: &[&str]) -> anyhow::Result<()> {
        let cli = Cli::try_parse_from(std::iter::once("analyze").chain(argv.iter().copied()))?;
        run(&cli.args)
    }

    #[test]
    fn delay_samples_is_bounded_with_the_flag_named() {
        for argv in [
            &["--rate", "100", "--delay-samples", "100000000"][..],
            &["--rate", "100", "--delay-samples", "25"],
            &[
                "--num",
                "1",
                "--den",
                "1,1",
                "--rate",
                "100",
                "--delay-samples",
                "25",
            ],
        ] {
            let e = run_with(argv).unwrap_err().to_string();
            let given = argv[argv.len() - 1];
            assert_eq!(
                e,
                format!(
                    "--delay-samples must be at most 24, got {given} (past that the margins of the delayed loop are not computable in f64)"
                ),
                "{argv:?}"
            );
        }
        // The limit itself is analysed (closed loop unstable by then, but computed).
        run_with(&["--rate", "100", "--delay-samples", "24", "--json"]).unwrap();
    }
}
