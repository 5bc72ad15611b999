#!/usr/bin/env bash
# Where the agents' tick instructions go: per-function instruction counts of the QEMU replay
# (scripts/firmware-qemu.sh's image and traces), from a TCG plugin that counts every executed
# instruction by address inside the two agents' `Agent::tick` calls (scripts/firmware-profile/
# pcprof.c), symbolized with llvm-nm and llvm-addr2line. Needs gcc, python3 and llvm-nm /
# llvm-addr2line (Debian: llvm); run scripts/firmware-qemu.sh first (it builds the image).
#
#   bash scripts/firmware-profile.sh [ELF]
#
# Writes target/firmware-profile/{rcc,cpu}.txt (per tick: functions, inline stacks, source
# lines) and prints each agent's summary line. The counts are exact (QEMU executes the image's
# instructions; the replay's SysTick figures agree to their 40-instruction resolution).
# FWPROF_TICKS=N or N-M: the per-function counts of ticks N..=M only (the summary's mean and
# max stay over all ticks), e.g. FWPROF_TICKS=0 for the first tick.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
elf="${1:-$root/target/firmware-qemu-image/thumbv7em-none-eabihf/release/firmware-qemu}"
out="$root/target/firmware-profile"
mkdir -p "$out"
[ -f "$elf" ] || { echo "firmware-profile: no image at $elf (run scripts/firmware-qemu.sh)" >&2; exit 1; }
gcc -O2 -shared -fPIC -o "$out/libpcprof.so" "$root/scripts/firmware-profile/pcprof.c"

range=""
if [ -n "${FWPROF_TICKS:-}" ]; then
    range=",first=${FWPROF_TICKS%-*},last=${FWPROF_TICKS#*-}"
fi

# The two monomorphized `call_tick`s (one per agent) and the replay loop that calls them.
mapfile -t ticks < <(llvm-nm -n "$elf" | awk '/ t .*replay9call_tick/ {print "0x"$1}')
[ "${#ticks[@]}" = 2 ] || { echo "firmware-profile: expected two call_tick functions" >&2; exit 1; }
read -r lo hi < <(llvm-nm -S -n "$elf" | python3 -c '
import sys
r = [(int(p[0], 16), int(p[0], 16) + int(p[1], 16))
     for p in (l.split() for l in sys.stdin) if len(p) == 4 and "replay6replay" in p[3]]
print(min(a for a, _ in r), max(b for _, b in r))')

qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic -icount shift=0 \
    -semihosting-config enable=on,target=native -kernel "$elf" \
    -plugin "$out/libpcprof.so,out=$out/pcprof.txt,tick0=${ticks[0]},tick1=${ticks[1]},callerlo=$lo,callerhi=$hi$range" \
    </dev/null >"$out/qemu.log"
for b in 0 1; do
    python3 "$root/scripts/firmware-profile/symbolize.py" "$elf" "$out/pcprof.txt" $b >"$out/bank$b.txt"
    case "$(head -n1 "$out/bank$b.txt")" in
        3-CPU*) mv "$out/bank$b.txt" "$out/cpu.txt"; head -n1 "$out/cpu.txt" ;;
        *) mv "$out/bank$b.txt" "$out/rcc.txt"; head -n1 "$out/rcc.txt" ;;
    esac
done
echo "firmware-profile: per-function counts in $out/rcc.txt and $out/cpu.txt"
