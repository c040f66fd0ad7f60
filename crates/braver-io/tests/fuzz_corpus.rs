//! The fuzz targets' committed seed corpus (`fuzz/corpus/<target>/`), replayed through the very
//! checks the targets run (`fuzz/fuzz_targets/checks.rs`), on the stable toolchain without
//! libFuzzer: every seed keeps passing in `cargo test`, and a crash input once found and added to
//! the corpus stays a regression test.

use std::fs;
use std::path::{Path, PathBuf};

#[path = "../../../fuzz/fuzz_targets/checks.rs"]
mod checks;

/// A fuzz target's check: panics on a bug.
type Check = fn(&[u8]);

/// Every fuzz target with its check, by the name of its file in `fuzz/fuzz_targets/`.
const TARGETS: [(&str, Check); 9] = [
    ("airspeed", checks::airspeed),
    ("chr6dm", checks::chr6dm),
    ("crsf", checks::crsf),
    ("gps", checks::gps),
    ("mcap_read", checks::mcap_read),
    ("nmea", checks::nmea),
    ("roundtrip", checks::roundtrip),
    ("sbus", checks::sbus),
    ("ubx", checks::ubx),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn sorted_entries(dir: &Path) -> Vec<PathBuf> {
    let mut entries: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .collect();
    entries.sort();
    entries
}

#[test]
fn every_fuzz_target_is_replayed() {
    let mut on_disk: Vec<String> = sorted_entries(&fuzz_dir().join("fuzz_targets"))
        .iter()
        .filter_map(|p| p.file_stem()?.to_str().map(str::to_owned))
        .filter(|name| name != "checks")
        .collect();
    on_disk.sort();
    let listed: Vec<&str> = TARGETS.iter().map(|(name, _)| *name).collect();
    assert_eq!(on_disk, listed, "fuzz targets without a replay entry here");
}

#[test]
fn every_seed_passes_its_targets_check() {
    for (name, check) in TARGETS {
        let seeds = sorted_entries(&fuzz_dir().join("corpus").join(name));
        assert!(
            !seeds.is_empty(),
            "fuzz target {name} has no committed seed"
        );
        for seed in seeds {
            let data = fs::read(&seed).unwrap_or_else(|e| panic!("{}: {e}", seed.display()));
            // A failing check names the seed, so the input is at hand to debug.
            let outcome = std::panic::catch_unwind(|| check(&data));
            assert!(outcome.is_ok(), "{name}: seed {} fails", seed.display());
        }
    }
}
