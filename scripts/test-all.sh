#!/usr/bin/env bash
# Every check a change must pass: format, lints, Rust tests, benches compile, Python tests.
# Needs only cargo and python3 (>= 3.9) with venv; Python packages come from PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage prints the seconds since the start, so that a slow CI run says where it went.
stage() { echo "== [$SECONDS s] $*"; }

# The Python tests' packages (the module's dependencies and its test extra, read from
# python/pyproject.toml) download and install in the background while the Rust stages build:
# the wait on the network and the unpacking overlap the compiling, and the Python stage below
# then installs only the module. With a Python older than 3.11 (no tomllib) nothing is
# prefetched and that stage installs them all.
venv="target/test-venv"
rm -rf "$venv"
python3 -m venv "$venv"
prefetch_pid=""
if "$venv/bin/python" - > target/test-requirements.txt <<'PY'
import sys
try:
    import tomllib
except ModuleNotFoundError:
    sys.exit(1)
with open("python/pyproject.toml", "rb") as f:
    project = tomllib.load(f)["project"]
print("\n".join(project["dependencies"] + project["optional-dependencies"]["test"]))
PY
then
  "$venv/bin/python" -m pip install --quiet -r target/test-requirements.txt \
    > target/test-prefetch.log 2>&1 &
  prefetch_pid=$!
  # A failed stage ends the script: the prefetch goes with it.
  trap 'kill "$prefetch_pid" 2>/dev/null || true' EXIT
fi
prefetch_done() {
  if [ -n "$prefetch_pid" ] && ! wait "$prefetch_pid"; then
    cat target/test-prefetch.log
    exit 1
  fi
  prefetch_pid=""
  trap - EXIT
}

stage "cargo fmt"
cargo fmt --all -- --check
stage "cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
stage "cargo test"
# The Python module's crate has no Rust tests (pytest tests it below, and clippy checks it above):
# building it here would compile pyo3, numpy and a second feature set of the braver library in
# debug only to run nothing.
cargo test --workspace --exclude braver-python --no-run
# The hardware-in-the-loop tests fly on the wall clock: the install must not share the two cores
# with them (on a loaded machine they miss the sensors' deadlines).
prefetch_done
cargo test --workspace --exclude braver-python
stage "the onboard binary compiles for aarch64 (static musl; rustup target, Zig from PyPI)"
# A check, not a build: an optimised cross build of the binary takes longer than CI can spare.
bash scripts/build-pi.sh --check aarch64-unknown-linux-musl
stage "cargo doc (warnings are errors: broken links, private items)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
# The benches are type-checked by clippy --all-targets above; building them in release as well
# would cost a whole optimised build of the workspace, which CI's 15 minutes cannot spare.
# The fuzz targets' committed corpus is replayed through the targets' own checks by `cargo test`
# above (crates/braver-io/tests/fuzz_corpus.rs). Fuzzing itself (libFuzzer, an instrumented
# release build of braver-io: 4 to 5 minutes on 2 cores before the first input) explores new
# inputs rather than tests known ones, so it runs when asked for: FUZZ_SECONDS=N per target.
cargo fmt --manifest-path fuzz/Cargo.toml -- --check
if [ "${FUZZ_SECONDS:-0}" != "0" ]; then
  stage "fuzz: every target ${FUZZ_SECONDS} s on the committed seed corpus (cargo-fuzz, libFuzzer)"
  bash scripts/fuzz-ci.sh
fi

stage "python: build the module into the virtual environment and run pytest"
# The module in cargo's dev profile, as `cargo test` built the crates above: what the two builds
# share (the dependencies with the same features, the build scripts) is compiled once, and the
# flight and simulation crates are optimised in that profile too (Cargo.toml). A release build
# compiled the whole tree a second time, with optimisations, for tests that spend most of their
# time in Python, in the oracles and on the wall clock.
MATURIN_PEP517_ARGS="--profile dev" "$venv/bin/python" -m pip install --quiet "./python[test]"
# The real MAVProxy for the ground-link tests, without the 0.6 GB of vtk and opencv its
# package declares for its map and camera modules (the tests load only its console modules).
"$venv/bin/python" -m pip install --quiet --no-deps "mavproxy>=1.8.75"
# Two pytest workers (pytest-xdist): many tests wait on real time (flights paced by the wall
# clock, ground stations, subprocesses), so two keep both cores busy. The slowest tests are
# named in the log, so a slow CI run says where its Python time went.
(cd python/tests && ../../"$venv"/bin/python -m pytest -q -n 2 --durations=15 .)
stage "done"
