//! `braver scenarios`: the built-in scenarios, or one of them as TOML.

use anyhow::Context;
use braver_sim::scenario::{BUILT_IN, Scenario};

/// Arguments of `braver scenarios`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print this built-in scenario's TOML as written (a starting point for your own file);
    /// with --json, every field of it with the defaults filled in.
    #[arg(long, value_name = "NAME")]
    pub show: Option<String>,
    /// Print the list (or the scenario of --show, whole) as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `braver scenarios`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    if let Some(name) = &args.show {
        let (_, text) = BUILT_IN.iter().find(|(n, _)| n == name).with_context(|| {
            format!(
                "--show: no built-in scenario {name:?} (built-ins: {})",
                BUILT_IN.map(|(n, _)| n).join(", ")
            )
        })?;
        if args.json {
            let s = Scenario::load(name)?;
            println!("{}", serde_json::to_string_pretty(&s)?);
        } else {
            print!("{text}");
        }
        return Ok(());
    }
    let mut list = Vec::new();
    for (name, _) in BUILT_IN {
        let s = Scenario::load(name)?;
        list.push(serde_json::json!({
            "name": s.name,
            "duration_s": s.duration_s,
            "description": s.description,
        }));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&list)?);
        return Ok(());
    }
    for s in &list {
        println!(
            "{:<16} {:>5} s  {}",
            s["name"].as_str().unwrap_or(""),
            s["duration_s"],
            s["description"].as_str().unwrap_or("")
        );
    }
    println!("(braver sim --scenario NAME|FILE; braver scenarios --show NAME prints one as TOML)");
    Ok(())
}
