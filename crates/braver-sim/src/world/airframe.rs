//! The simulated airplane as distinct from the flight controller's model of it. The airframe
//! given to a simulation is the controller's model; the world flies that airframe, or another
//! airframe file, with the scale factors of a [`Dispersion`] applied. With neither, the world
//! is the model itself (bit for bit the flight of before this split).

use braver_dynamics::dispersion::Dispersion;
use braver_dynamics::{Aircraft, Airframe};

/// What the world flies.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WorldAirframe {
    /// Another airframe for the world (`None`: the controller's).
    pub airframe: Option<Airframe>,
    /// Scale factors and C.G. shift on the world's airframe.
    pub dispersion: Dispersion,
}

impl WorldAirframe {
    /// Whether the world is the controller's model.
    pub fn is_model(&self) -> bool {
        self.airframe.is_none() && self.dispersion.is_nominal()
    }

    /// The simulated airplane, given the controller's model.
    pub fn aircraft(&self, model: &Aircraft) -> Aircraft {
        if self.is_model() {
            return model.clone();
        }
        self.dispersion
            .apply(self.airframe.as_ref().unwrap_or(model.airframe()))
    }
}
