//! Fuzz target: the sbus streaming parser never panics, and chunking never changes its output.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    common::check(braver_io::sbus::SbusParser::default, data);
});
