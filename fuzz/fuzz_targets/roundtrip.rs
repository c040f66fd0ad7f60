//! Fuzz target: decode → encode → decode. Every UBX and CHR-6dm message the parsers take out of
//! arbitrary bytes encodes (through braver-io's encoders, the simulator's sensor path) to a frame
//! that decodes to the same message, alone.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "checks.rs"]
#[allow(dead_code)]
mod checks;

fuzz_target!(|data: &[u8]| checks::roundtrip(data));
