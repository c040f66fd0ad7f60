//! What flies the airplane besides the flight controller's own modes: schedules of set-points
//! and open-loop control steps over time, and the paper's range loop on the throttle.

pub mod range;
pub mod schedule;
