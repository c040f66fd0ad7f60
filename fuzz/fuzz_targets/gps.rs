//! Fuzz target: the gps streaming parser never panics, and chunking never changes its output.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| checks::gps(data));
