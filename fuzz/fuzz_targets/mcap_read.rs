//! Fuzz target: the crash-tolerant log reader never panics on damaged files.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| checks::mcap_read(data));
