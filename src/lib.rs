//! Braver's composition layer: the flight controller that joins the control laws to an
//! airframe, and the closed-loop simulator that flies it on the 6-DOF model.
//!
//! The crates below know nothing of each other's insides: `braver-dynamics` models the
//! airplane, `braver-control` holds the laws, `braver-io` the wire formats. This crate wires
//! them together; the `braver` binary and the Python module call it.

pub mod flight;
pub mod flight_log;
pub mod nav;
pub mod replay;
pub mod sensors;
pub mod sim;
