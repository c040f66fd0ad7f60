//! What several subcommands share: choosing the airframe and the gains.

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
            Some(path) => Airframe::from_file(path).context("--airframe")?,
            None => Airframe::default(),
        };
        Ok(Aircraft::new(airframe))
    }
}

/// The attitude law and its gains on the command line.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct GainsArg {
    /// The attitude law: `natural-damping` (keeps the airplane's roll and pitch rate damping;
    /// the default) or `paper` (cancels every airframe moment, the paper's (10)); each with its
    /// own default gains, which --roll-gains and --pitch-gains replace.
    #[arg(long, value_name = "LAW", value_parser = attitude_law_arg)]
    pub attitude_law: Option<braver_flight::AttitudeLaw>,
    /// Roll gains k_s1,k_s2 of the attitude law (default 100,4.8 on top of the natural roll
    /// damping; 9,4.8 for the paper's law: ωn 3 rad/s, ζ 0.8).
    #[arg(
        long,
        value_name = "KS1,KS2",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub roll_gains: Option<Vec<f64>>,
    /// Pitch gains k_s1,k_s2 of the attitude law (default 20,4.8; 9,4.8 for the paper's law).
    #[arg(
        long,
        value_name = "KS1,KS2",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub pitch_gains: Option<Vec<f64>>,
}

impl GainsArg {
    /// The controller gains: the defaults with what was given.
    pub fn gains(&self) -> anyhow::Result<braver_flight::Gains> {
        let mut g = braver_flight::Gains::default();
        self.apply(&mut g)?;
        Ok(g)
    }

    /// Sets the given law and gains on `g`, leaving the others.
    pub fn apply(&self, g: &mut braver_flight::Gains) -> anyhow::Result<()> {
        if let Some(law) = self.attitude_law {
            g.law = law;
            g.attitude = law.default_gains();
        }
        for (given, axis, name) in [
            (&self.roll_gains, "roll", "--roll-gains"),
            (&self.pitch_gains, "pitch", "--pitch-gains"),
        ] {
            if let Some(v) = given {
                anyhow::ensure!(
                    v.len() == 2,
                    "{name} takes two numbers k_s1,k_s2, got {v:?}"
                );
                g.set_attitude_axis(axis, v[0], v[1])
                    .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
            }
        }
        Ok(())
    }
}

/// `--attitude-law`: a law by its configuration name.
fn attitude_law_arg(name: &str) -> Result<braver_flight::AttitudeLaw, String> {
    braver_flight::AttitudeLaw::from_name(name)
}
