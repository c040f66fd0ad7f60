//! `braver monte-carlo`: a campaign of dispersed flights of a scenario on every core, its
//! success rate, its outcomes, the parameters that correlate most with failure, and each run
//! to CSV or Parquet; a progress bar on a terminal's stderr.

use super::common::AirframeArg;
use anyhow::Context;
use braver_sim::monte_carlo::{Campaign, Control, Dispersions, MAX_RUNS, summarize, to_csv};
use braver_sim::scenario::Scenario;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `braver monte-carlo`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The scenario: a built-in by name (`braver scenarios`) or a scenario TOML file.
    #[arg(long, value_name = "NAME|FILE", default_value = "upset-recovery")]
    pub scenario: String,
    /// Number of runs.
    #[arg(short = 'n', long = "runs", default_value_t = 100)]
    pub runs: usize,
    /// Seed of the campaign (run i draws from its own generator seeded by this and i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A dispersion of the simulated airplane, the wind or the sensors: NAME=SIGMA (relative
    /// standard deviation), NAME=normal:SIGMA or NAME=uniform:LO:HI; names: mass, inertia, cg,
    /// aero, aero.COEFFICIENT, wind, turbulence, turbulence_seed, sensors
    /// (docs/scenarios.md, "Monte Carlo"). Repeat for several.
    #[arg(long = "dispersion", short = 'd', value_name = "SPEC")]
    pub dispersions: Vec<String>,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Write every run (metrics and drawn parameters) to this file: Parquet when its name ends
    /// in `.parquet`, else CSV.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress bar (it is drawn on stderr only when stderr is a terminal).
    #[arg(long, short = 'q')]
    pub quiet: bool,
    #[command(flatten)]
    pub airframe: AirframeArg,
}

/// Runs `braver monte-carlo`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_RUNS).contains(&args.runs),
        "--runs (-n) must be within 1..={MAX_RUNS}, got {}",
        args.runs
    );
    if let Some(w) = args.workers {
        anyhow::ensure!(
            (1..=1024).contains(&w),
            "--workers must be within 1..=1024, got {w}"
        );
    }
    let mut dispersions = Dispersions::default();
    for spec in &args.dispersions {
        dispersions
            .add_spec(spec)
            .map_err(|e| anyhow::anyhow!("--dispersion: {e}"))?;
    }
    let aircraft = args.airframe.aircraft()?;
    let base = Scenario::load(&args.scenario)
        .context("--scenario")?
        .config()
        .context("--scenario")?;
    let control = Control::default();
    let finished = AtomicBool::new(false);
    let started = std::time::Instant::now();
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::with_draw_target(
            Some(args.runs as u64),
            ProgressDrawTarget::stderr_with_hz(10),
        );
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs  {per_sec}  {elapsed} elapsed, eta {eta}",
            )
            .expect("the template is valid"),
        );
        bar
    };
    let runs = std::thread::scope(|s| {
        s.spawn(|| {
            while !finished.load(Ordering::Relaxed) {
                bar.set_position(control.done.load(Ordering::Relaxed) as u64);
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            bar.set_position(control.done.load(Ordering::Relaxed) as u64);
            bar.finish();
        });
        let campaign = Campaign {
            aircraft: &aircraft,
            base: &base,
            dispersions: &dispersions,
            seed: args.seed,
        };
        let r = campaign.fly_range(0..args.runs, args.workers, &control);
        finished.store(true, Ordering::Relaxed);
        r
    })?;
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(path) = &args.out {
        let written = if path.extension().is_some_and(|e| e == "parquet") {
            super::runs_parquet::write(path, &runs)
        } else {
            std::fs::write(path, to_csv(&runs)).map_err(anyhow::Error::from)
        };
        written.with_context(|| format!("--out: writing {}", path.display()))?;
    }
    let summary = summarize(&runs);
    let workers = args.workers.unwrap_or_else(rayon::current_num_threads);
    if args.json {
        let out = serde_json::json!({
            "scenario": args.scenario,
            "seed": args.seed,
            "dispersions": args.dispersions,
            "workers": workers,
            "wall_s": wall_s,
            "flights_per_s": runs.len() as f64 / wall_s,
            "summary": summary,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{} runs of {} (seed {}) on {workers} workers in {wall_s:.1} s: {:.1} flights/s",
        runs.len(),
        args.scenario,
        args.seed,
        runs.len() as f64 / wall_s
    );
    println!("success rate {:.1} %", 100.0 * summary.success_rate);
    for (name, n) in summary.outcomes {
        println!("  {name:<11} {n}");
    }
    if !summary.failure_correlation.is_empty() {
        println!("correlation with failure (largest first):");
        for (name, c) in summary.failure_correlation.iter().take(8) {
            println!("  {name:<28} {c:+.3}");
        }
    }
    if let Some(path) = &args.out {
        println!("every run: {}", path.display());
    }
    Ok(())
}
