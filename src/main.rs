//! The `braver` command line: simulation (the default job), analysis and the onboard loop.
//!
//! Each subcommand lives in its own file under `src/cli/`; this file only parses the command
//! line and dispatches. Errors are reported on stderr with their cause chain and a non-zero
//! exit code, never as a panic.

mod cli;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "braver",
    version,
    about = "Flight-control core for the Braver mini airplane"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a closed-loop flight on the 6-DOF model (the default when no subcommand is
    /// given).
    Sim(Box<cli::sim::Args>),
    /// List the built-in scenarios (`braver sim --scenario NAME`), or print one as TOML.
    Scenarios(cli::scenarios::Args),
    /// A Monte Carlo campaign: dispersed flights of a scenario on every core, the success
    /// rate and what matters most.
    MonteCarlo(cli::monte_carlo::Args),
    /// Replay a flight log's sensor bytes through the flight controller (same or changed
    /// gains) and compare its commands with the logged ones.
    Replay(cli::replay::Args),
    /// The onboard real-time loop on the airplane's computer: sensors, failsafes, controller,
    /// servos and ESC.
    Fly(Box<cli::fly::Args>),
    /// Hardware in the loop: the 6-DOF world at real-time pace and `braver fly` as a child on
    /// pseudo-terminals, with injected faults.
    Hil(Box<cli::hil::Args>),
    /// The output watchdog of `braver fly` (started by it; not for use by hand).
    #[command(hide = true, name = "fly-watchdog")]
    FlyWatchdog(cli::fly::WatchdogArgs),
    /// Trim the airframe for steady level or climbing flight at a given airspeed.
    Trim(cli::trim::Args),
    /// Linearise about a trim and print the flight modes.
    Modes(cli::modes::Args),
    /// Print the airframe and every aerodynamic derivative derived from its geometry.
    Airframe(cli::airframe::Args),
    /// Decode a captured serial dump (UBX, NMEA, CHR-6dm): one line per message, then the
    /// error counters.
    Decode(cli::decode::Args),
    /// Margins, crossovers and step info of the paper's range loop (or a typed-in loop),
    /// claimed beside computed; optionally discretised at a loop rate.
    Analyze(cli::analyze::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    if !matches!(
        cli.command,
        Some(Command::Fly(_)) | Some(Command::Hil(_)) | Some(Command::FlyWatchdog(_))
    ) {
        quiet_on_closed_pipe();
    }
    let result = match cli.command {
        Some(Command::Sim(args)) => cli::sim::run_cmd(&args),
        Some(Command::Scenarios(args)) => cli::scenarios::run(&args),
        Some(Command::MonteCarlo(args)) => cli::monte_carlo::run(&args),
        Some(Command::Replay(args)) => cli::replay::run(&args),
        Some(Command::Fly(args)) => cli::fly::run_cmd(&args),
        Some(Command::Hil(args)) => cli::hil::run_cmd(&args),
        Some(Command::FlyWatchdog(args)) => cli::fly::watchdog_cmd(&args),
        Some(Command::Trim(args)) => cli::trim::run(&args),
        Some(Command::Modes(args)) => cli::modes::run(&args),
        Some(Command::Airframe(args)) => cli::airframe::run(&args),
        Some(Command::Decode(args)) => cli::decode::run(&args),
        Some(Command::Analyze(args)) => cli::analyze::run(&args),
        None => cli::sim::run_cmd(&cli::sim::Args::default()),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {}", describe(&err));
            std::process::ExitCode::FAILURE
        }
    }
}

/// Lets a closed pipe (`braver monte-carlo | head`) end the program quietly, as it ends every
/// Unix tool, instead of making `println!` panic: Rust's runtime ignores SIGPIPE, and this puts
/// back its default action. Not for `fly`, its watchdog and `hil`, which must outlive a reader
/// that goes away.
fn quiet_on_closed_pipe() {
    use nix::sys::signal::{SigHandler, Signal, signal};
    // SAFETY: SIG_DFL installs no handler of ours, so no code of ours can run in signal
    // context, and this runs at start-up before any other thread exists.
    let _ = unsafe { signal(Signal::SIGPIPE, SigHandler::SigDfl) };
}

/// The error and its causes on one line, each cause once: library errors often repeat their
/// source in their own message, and printing the chain would say it twice.
fn describe(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}
