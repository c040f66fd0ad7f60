//! The `braver fly` child's configuration: its devices on the world's pseudo-terminals, and
//! the flight's rate, gains, estimator, mode and set-point schedule as the simulator's flight
//! core would fly them.

use super::report::HilError;
use crate::config::{Pilot, SimConfig};
use crate::world::sensors::Home;
use braver_flight::Mode;
use braver_flight::core::schedule::SetPointToml;
use braver_flight::host::config::{
    FlyConfig, GainsConfig, LogConfig, ModeName, OutputDriver, PitotDriver,
};
use std::path::Path;

/// The child's configuration on the ptys: the flight's rate, gains, estimator, mode and
/// set-point schedule, as the simulator's flight core would fly them.
pub(super) fn fly_config(
    gps: &str,
    ahrs: &str,
    pitot: &str,
    act: &str,
    log: &Path,
    world: &SimConfig,
) -> Result<FlyConfig, HilError> {
    let mut c = FlyConfig::default();
    c.devices.gps.path = gps.into();
    c.devices.ahrs.path = ahrs.into();
    c.devices.pitot.driver = PitotDriver::Stream;
    c.devices.pitot.path = Some(pitot.into());
    c.devices.startup_timeout_s = 5.0;
    c.actuators.driver = OutputDriver::Maestro;
    c.actuators.path = Some(act.into());
    c.home = Some(Home::default());
    c.control.rate_hz = world.control_rate_hz;
    c.control.trim_airspeed_mps = world.airspeed_mps;
    c.control.airspeed_mps = world.airspeed_mps;
    c.control.altitude_m = world.altitude_m;
    match world.pilot {
        Pilot::Controller(Mode::Cruise {
            altitude_m,
            heading_rad,
            airspeed_mps,
        }) => {
            c.control.mode = ModeName::Cruise;
            c.control.altitude_m = altitude_m;
            c.control.heading_deg = heading_rad.to_degrees();
            c.control.airspeed_mps = airspeed_mps;
        }
        Pilot::Controller(Mode::Level { heading_rad }) => {
            c.control.mode = ModeName::Level;
            c.control.heading_deg = heading_rad.to_degrees();
        }
        // The world flies the open-loop schedule itself and ignores the child's commands.
        Pilot::OpenLoop => c.control.mode = ModeName::Level,
        Pilot::Controller(other) => {
            return Err(HilError::Setup(format!(
                "hil flies cruise, level, range and open-loop pilots; the child has no {} mode",
                other.name()
            )));
        }
    }
    c.gains = GainsConfig::from_gains(&world.gains);
    c.estimator = world.estimator;
    c.setpoint = world
        .schedule
        .setpoints
        .iter()
        .map(|s| SetPointToml {
            t_s: s.t_s,
            altitude_m: s.altitude_m,
            heading_deg: s.heading_rad.map(f64::to_degrees),
            airspeed_mps: s.airspeed_mps,
        })
        .collect();
    // In the air from the start: arm as soon as the sensors have been good for 0.3 s.
    c.failsafe.release_s = 0.3;
    // The tube is never at rest in a flight that starts in the air: no zero offset to take.
    c.failsafe.pitot.calibration_samples = 0;
    // The child shares the machine with the world and its tests, often without the
    // privileges SCHED_FIFO needs.
    c.failsafe.arm_without_realtime = true;
    c.log = Some(LogConfig {
        path: log.display().to_string(),
    });
    Ok(c)
}
