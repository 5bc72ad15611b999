#!/usr/bin/env bash
# The real agents on an emulated Cortex-M4F: replays the reference cell run, tick by tick, through
# both agents' `Agent::tick` compiled for thumbv7em-none-eabihf (release, fat LTO, as flashed) on
# QEMU's mps2-an386 (Cortex-M4 with FPU), and checks
#   - bit identity: every tick's output on the M4F (the three duties bit for bit, the enable,
#     every transmitted frame byte for byte) equals the host run's for the same input;
#   - the stack: the deepest use below the `tick` call, measured by painting the free stack, is
#     within STACK_BUDGET (default 8 KiB, half the 16 KiB reservation boards/firmware-image/memory.x
#     enforces at link time), and the whole image's high-water mark within the reservation.
# It also reports instructions per tick (QEMU's -icount shift=0: exact instruction counts, to
# SysTick's 40-instruction resolution; QEMU models no pipeline or wait states, so not cycles).
# Steps: qemu-system-arm (apt) and the rustup target if missing; the traces (`cell trace`, under
# target/firmware-qemu/); the image (boards/firmware-qemu/); the run under `timeout`. Exits
# non-zero on any output difference, an incomplete replay, a fault, or a stack over budget.
#
#   bash scripts/firmware-qemu.sh
#
# Environment: FWQEMU_HOST_TARGET_DIR (cargo target dir of the `cell` command; default the
# workspace's), FWQEMU_IMAGE_TARGET_DIR (default target/firmware-qemu-image), STACK_BUDGET
# (bytes, default 8192), FWQEMU_TIMEOUT (seconds, default 300).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
target=thumbv7em-none-eabihf
traces="$root/target/firmware-qemu"
host_target_dir="${FWQEMU_HOST_TARGET_DIR:-${CARGO_TARGET_DIR:-$root/target}}"
image_target_dir="${FWQEMU_IMAGE_TARGET_DIR:-$root/target/firmware-qemu-image}"
budget="${STACK_BUDGET:-8192}"
reservation=16384
timeout_s="${FWQEMU_TIMEOUT:-300}"
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi

log() { echo "firmware-qemu: $*" >&2; }
t0=$SECONDS

# 1. Tools.
if ! command -v qemu-system-arm >/dev/null; then
    log "installing qemu-system-arm"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
        qemu-system-arm >&2
fi
if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx "$target"; then
    log "adding the rustup target $target"
    rustup target add "$target" >&2
fi

# 2. The traces of the reference run (cell trace fails unless the run is inserted), and the
#    trace format's tests (also in the plain cargo test --workspace).
log "recording the reference run's agent traces"
(cd "$root" && CARGO_TARGET_DIR="$host_target_dir" \
    cargo run -q --release -p pkm-cell -- trace --out "$traces")
log "trace format tests"
(cd "$root" && CARGO_TARGET_DIR="$host_target_dir" \
    cargo test -q --release -p agent-trace >&2)

# 3. The image (release, fat LTO, one codegen unit: boards/firmware-qemu/Cargo.toml).
log "building the image"
(cd "$root/boards/firmware-qemu" && CARGO_TARGET_DIR="$image_target_dir" FWQEMU_TRACE_DIR="$traces" \
    cargo build -q --release --target "$target")
elf="$image_target_dir/$target/release/firmware-qemu"
t_built=$SECONDS

# 4. The replay.
log "replaying on qemu-system-arm -machine mps2-an386 -cpu cortex-m4"
out="$traces/qemu.log"
set +e
timeout "$timeout_s" qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 \
    -semihosting-config enable=on,target=native -kernel "$elf" </dev/null | tee "$out"
rc=${PIPESTATUS[0]}
set -e
t_run=$((SECONDS - t_built))

fail() {
    log "FAILED: $*"
    exit 1
}
[ "$rc" = 124 ] && fail "the replay did not finish within ${timeout_s} s"
result="$(grep '^RESULT ' "$out" | tail -n1 || true)"
[ -n "$result" ] || fail "no RESULT line (qemu exit $rc): the image faulted or panicked"
field() { echo "$result" | tr ' ' '\n' | sed -n "s/^$1=//p"; }

# The traces' own tick counts (header bytes 83..87, the last field of the 87-byte header:
# boards/agent-trace/src/lib.rs; its test the_header_has_its_documented_length).
trace_ticks() { od -An -t u4 -j 83 -N 4 "$1" | tr -d ' '; }
want_rcc="$(trace_ticks "$traces/rcc.trace")"
want_cpu="$(trace_ticks "$traces/cpu.trace")"
rcc_stack="$(field rcc_tick_stack)"
cpu_stack="$(field cpu_tick_stack)"
overall="$(field stack_overall)"
deepest=$((rcc_stack > cpu_stack ? rcc_stack : cpu_stack))

status=0
check() {
    if ! eval "$1"; then
        log "FAILED: $2"
        status=1
    fi
}
check '[ "$rc" = 0 ]' "the image exited with $rc"
check '[ "$(field rcc_ticks)" = "$want_rcc" ] && [ "$(field cpu_ticks)" = "$want_cpu" ]' \
    "replayed $(field rcc_ticks)/$want_rcc (rcc) and $(field cpu_ticks)/$want_cpu (cpu) ticks"
check '[ "$(field rcc_diff)" = 0 ] && [ "$(field cpu_diff)" = 0 ]' \
    "outputs differ from the host's on $(field rcc_diff) (rcc) and $(field cpu_diff) (cpu) ticks"
check '[ "$deepest" -le "$budget" ]' "tick stack $deepest bytes over the budget of $budget"
check '[ "$overall" -le "$reservation" ]' \
    "the image's stack high-water mark $overall bytes over the $reservation-byte reservation"
[ "$status" = 0 ] || exit 1

echo "firmware-qemu: OK: $want_rcc + $want_cpu ticks replayed on the M4F, outputs bit-identical to the host's"
echo "firmware-qemu: tick stack rcc $rcc_stack B, cpu $cpu_stack B: budget $budget B, margin $((budget - deepest)) B; image high-water $overall B of the $reservation B reservation"
echo "firmware-qemu: longest tick rcc $(field rcc_insns_max), cpu $(field cpu_insns_max) instructions"
echo "firmware-qemu: ${t_run} s in QEMU, $((SECONDS - t0)) s in all"
