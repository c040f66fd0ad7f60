//! Fuzz target: the crsf streaming parser never panics, and chunking never changes its output.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    common::check(braver_io::crsf::CrsfParser::default, data);
});
