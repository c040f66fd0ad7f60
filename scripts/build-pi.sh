#!/usr/bin/env bash
# Builds `braver` for the airplane's onboard computer (a Raspberry Pi or any aarch64 or armv7
# Linux board): static musl binaries that run on any distribution, whatever its glibc.
#
#   bash scripts/build-pi.sh                      # both default targets, release, into target/pi/
#   bash scripts/build-pi.sh aarch64-unknown-linux-musl
#   bash scripts/build-pi.sh --check aarch64-unknown-linux-musl   # type-check only (CI)
#
# Targets:
#   aarch64-unknown-linux-musl        64-bit: Pi 3, 4, 5, Zero 2 W on a 64-bit OS (static)
#   armv7-unknown-linux-musleabihf    32-bit: Pi 2, 3, 4, Zero 2 W on a 32-bit OS (static)
#   armv7-unknown-linux-gnueabihf.2.17
#                                     32-bit, dynamically linked against glibc >= 2.17 (any
#                                     Raspberry Pi OS since 2015): for a toolchain whose
#                                     armv7 musl standard library cannot be installed
#
# Everything it needs comes from the package registries, nothing by hand: the Rust standard
# library of each target through `rustup target add`, and the C cross compiler and linker
# (zstd's C sources need one) from PyPI: Zig's (`ziglang`) driven by `cargo-zigbuild`, in a
# virtual environment under target/zig-venv. A `.2.17`-style suffix is cargo-zigbuild's: the
# glibc version to link against.
set -euo pipefail
cd "$(dirname "$0")/.."

ZIGLANG_VERSION="0.17.1"
CARGO_ZIGBUILD_VERSION="0.24.1"

mode="build"
if [[ "${1:-}" == "--check" ]]; then
    mode="check"
    shift
fi
if [[ $# -eq 0 ]]; then
    set -- aarch64-unknown-linux-musl armv7-unknown-linux-musleabihf
fi

venv="target/zig-venv"
if ! "$venv/bin/python" -c "import ziglang" 2>/dev/null \
    || [[ "$("$venv/bin/cargo-zigbuild" --version 2>/dev/null)" != "cargo-zigbuild $CARGO_ZIGBUILD_VERSION" ]]; then
    echo "installing ziglang $ZIGLANG_VERSION and cargo-zigbuild $CARGO_ZIGBUILD_VERSION into $venv"
    python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet "ziglang==$ZIGLANG_VERSION" "cargo-zigbuild==$CARGO_ZIGBUILD_VERSION"
fi
# cargo-zigbuild runs Zig as `python3 -m ziglang`: the venv's python3 must come first.
export PATH="$PWD/$venv/bin:$PATH"

for target in "$@"; do
    triple="${target%%.[0-9]*}"   # the Rust target without cargo-zigbuild's glibc suffix
    if ! rustup target list --installed | grep -qx "$triple"; then
        rustup target add "$triple"
    fi
    if [[ "$mode" == "check" ]]; then
        echo "== cargo zigbuild check --target $target -p braver"
        cargo-zigbuild check --locked --target "$target" -p braver --bin braver
        continue
    fi
    echo "== cargo zigbuild --release --target $target -p braver"
    # No debug info in the onboard binary (the release profile keeps it for profiling benches
    # on the development machine): it would triple the file for a board's small SD card.
    CARGO_PROFILE_RELEASE_DEBUG=0 CARGO_PROFILE_RELEASE_STRIP=symbols \
        cargo-zigbuild zigbuild --locked --release --target "$target" -p braver --bin braver
    mkdir -p target/pi
    out="target/pi/braver-$triple"
    cp "target/$triple/release/braver" "$out"
    file "$out"
    ls -l "$out" | awk '{printf "%s: %.1f MiB\n", $NF, $5 / 1048576}'
done
