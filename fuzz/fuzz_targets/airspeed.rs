//! Fuzz target: the Pitot decoders never panic and return finite values or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| checks::airspeed(data));
