//! Fuzz target: the crash-tolerant log reader never panics on damaged files.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut file = mcap_magic();
    file.extend_from_slice(data);
    let _ = braver_io::mcap_log::read_log(&file);
    let _ = braver_io::mcap_log::read_log(data);
});

fn mcap_magic() -> Vec<u8> {
    b"\x89MCAP0\r\n".to_vec()
}
