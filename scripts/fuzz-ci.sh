#!/usr/bin/env bash
# Every fuzz target for a short, bounded time on the committed seed corpus (fuzz/corpus/,
# made by scripts/make-fuzz-corpus.py): libFuzzer through cargo-fuzz, on the stable toolchain
# with RUSTC_BOOTSTRAP=1 (the sanitizer flags need it). A crash fails the run and libFuzzer
# prints the input. New inputs go to target/fuzz-corpus/, never into the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-10}"
root="$PWD/target/cargo-fuzz"
if ! command -v cargo-fuzz >/dev/null 2>&1; then
  if [ ! -x "$root/bin/cargo-fuzz" ]; then
    # A debug build of the tool: it only drives cargo and libFuzzer, and builds in 47 s
    # instead of 73 s on the 2-core CI machine.
    cargo install cargo-fuzz --locked --quiet --debug --root "$root"
  fi
  export PATH="$root/bin:$PATH"
fi
cd fuzz
# Every target in one build (one cargo invocation compiles the shared instrumented code once and
# links the targets in parallel); each run below then finds its target built.
RUSTC_BOOTSTRAP=1 cargo fuzz build --codegen-units 16 > ../target/fuzz-build.log 2>&1 || {
  tail -60 ../target/fuzz-build.log
  exit 1
}
for target in $(cargo fuzz list); do
  work="../target/fuzz-corpus/$target"
  mkdir -p "$work"
  seeds="corpus/$target"
  [ -d "$seeds" ] || seeds=""
  echo "-- $target: ${seconds} s"
  status=0
  # 16 codegen units instead of cargo-fuzz's 1: the builds use both cores (cargo-fuzz's own
  # advice for faster builds, at the cost of somewhat slower runs, which seconds of fuzzing a
  # committed corpus can spare).
  RUSTC_BOOTSTRAP=1 cargo fuzz run --codegen-units 16 "$target" "$work" $seeds -- \
    -max_total_time="$seconds" -print_final_stats=1 > "$work.log" 2>&1 || status=$?
  grep -E "^(stat::number_of_executed_units|Done)" "$work.log" || true
  if [ "$status" -ne 0 ]; then
    tail -60 "$work.log"
    exit "$status"
  fi
done
