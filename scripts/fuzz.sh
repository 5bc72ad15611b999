#!/usr/bin/env bash
# Fuzz the protocol decoder (cargo-fuzz target `decode`, fuzz/fuzz_targets/decode.rs).
#
#   bash scripts/fuzz.sh [SECONDS]      # default 300
#
# Needs a nightly toolchain and cargo-fuzz (`rustup toolchain install nightly`,
# `cargo install cargo-fuzz`). The corpus is seeded with the golden frames
# (protocol/tests/golden/frames.txt) so the fuzzer starts from valid messages of every ID.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-300}"
corpus=fuzz/corpus/decode
mkdir -p "$corpus"
# Seed: each golden frame as [id lo, id hi, payload...].
grep -v '^#' protocol/tests/golden/frames.txt | while read -r name frame; do
    id="${frame%%##*}"
    data="${frame#*##0}"
    hex="$(printf '%04x' "$((16#$id))" | sed -E 's/^(..)(..)$/\2\1/')$data"
    # shellcheck disable=SC2059  # the format string is the escaped bytes
    printf "$(printf '%s' "$hex" | sed 's/../\\x&/g')" > "$corpus/seed-$name"
done
exec cargo +nightly fuzz run decode "$corpus" -- -max_total_time="$secs" -print_final_stats=1
