//! The `braver._braver` extension module: thin PyO3 bindings over the core crates.
//!
//! Each submodule converts Python/numpy types to the core's types, calls the core and converts
//! back; no flight logic lives here. The pure-Python package `braver` re-exports these and adds
//! plotting.

use pyo3::prelude::*;

mod args;
mod control;
mod convert;
mod dynamics;
mod files;
mod io;
mod mission;
mod monte_carlo;
mod options;
mod sim;
mod simulator;

#[pymodule]
fn _braver(m: &Bound<'_, PyModule>) -> PyResult<()> {
    dynamics::register(m)?;
    control::register(m)?;
    io::register(m)?;
    monte_carlo::register(m)?;
    options::register(m)?;
    sim::register(m)?;
    simulator::register(m)?;
    Ok(())
}
