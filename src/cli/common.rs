//! What several subcommands share: choosing the airframe.

use anyhow::Context;
use braver_dynamics::{Aircraft, Airframe};
use std::path::PathBuf;

/// `--airframe FILE`: an airframe TOML file instead of the embedded Braver.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct AirframeArg {
    /// Airframe TOML file (default: the embedded Braver, configs/braver.toml).
    #[arg(long, value_name = "FILE")]
    pub airframe: Option<PathBuf>,
}

impl AirframeArg {
    /// Loads the chosen airframe and builds its model.
    pub fn aircraft(&self) -> anyhow::Result<Aircraft> {
        let airframe = match &self.airframe {
            Some(path) => Airframe::from_file(path).context("loading the airframe")?,
            None => Airframe::default(),
        };
        Ok(Aircraft::new(airframe))
    }
}
