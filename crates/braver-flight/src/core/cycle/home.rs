//! The home a ground station moves in flight (MAVLink's DO_SET_HOME and SET_HOME_POSITION, as
//! ArduPlane serves them): the navigation origin stays where the flight started
//! ([`crate::core::home`]), and the new home becomes, from the next cycle, the point return
//! circles, where a mission's return to launch flies, the geofence's centre and the reference
//! of its ceiling, and the reference of the mission items' altitudes.

use super::FlightCore;
use crate::core::home::{Home, HomeOffset, HomeRefusal};

impl FlightCore {
    /// The home now (the navigation origin until a ground station moves it).
    pub fn home(&self) -> &Home {
        &self.home
    }

    /// Moves home to `home` (between cycles); refused, with nothing changed, when it is no
    /// position or is farther than [`crate::core::home::MAX_HOME_DISTANCE_M`] from the origin.
    pub fn set_home(&mut self, home: Home) -> Result<(), HomeRefusal> {
        let offset = HomeOffset::of(&home, &self.config.home)?;
        self.home = home;
        self.autopilot.set_home(offset);
        self.health.set_home(offset);
        self.changes_pending.home = true;
        Ok(())
    }
}
