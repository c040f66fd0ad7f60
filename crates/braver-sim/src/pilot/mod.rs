//! What flies the airplane besides the flight controller's own modes: schedules of set-points
//! and open-loop control steps over time, the paper's range loop on the throttle, and a
//! scripted safety pilot on an RC transmitter.

pub mod range;
pub mod rc;
pub mod schedule;
