#!/usr/bin/env bash
# Every check a change must pass: format, lints, Rust tests, benches compile, Python tests.
# Needs only cargo and python3 (>= 3.9) with venv; Python packages come from PyPI.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo test"
cargo test --workspace
echo "== cargo doc (warnings are errors: broken links, private items)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
# The benches are type-checked by clippy --all-targets above; building them in release as well
# would cost a whole optimised build of the workspace, which CI's 15 minutes cannot spare.
echo "== fuzz: every target 5 s on the committed seed corpus (cargo-fuzz, libFuzzer)"
cargo fmt --manifest-path fuzz/Cargo.toml -- --check
FUZZ_SECONDS="${FUZZ_SECONDS:-5}" bash scripts/fuzz-ci.sh

echo "== python: build the module into a fresh virtual environment and run pytest"
venv="target/test-venv"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "./python[test]"
(cd python/tests && ../../"$venv"/bin/python -m pytest -q .)
