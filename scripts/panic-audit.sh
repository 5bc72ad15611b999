#!/usr/bin/env bash
# Panic audit of the firmware (firmware-image/): builds the thumbv7em image in release with fat
# LTO, linking `panic-never` as the panic handler, so the LINK FAILS if any panic path survives
# in any firmware entry point the image calls. Then:
#   - fails if the image uses a heap allocator (alloc leaked into the firmware graph);
#   - fails if the image contains f64 soft-float routines (`__aeabi_d*`: the M4F FPU is single
#     precision, so any f64 is slow software emulation) and names the functions that call them;
#   - prints flash (.vector_table + .text + .rodata + .data) and RAM (.data + .bss + .uninit +
#     the stack reservation from memory.x) and checks them against the part (512 KiB / 128 KiB).
#
#   bash scripts/panic-audit.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root/boards/firmware-image"

# shellcheck source=lib/elf-checks.sh
source "$root/scripts/lib/elf-checks.sh"
thumb_target panic-audit
elf_tools panic-audit

export CARGO_TARGET_DIR="${PANIC_AUDIT_TARGET_DIR:-$root/target/firmware-image}"
elf="$CARGO_TARGET_DIR/$target/release/firmware-image"

# Lists the panic calls left in a diagnosis build (plain panic handler), with the source line
# the compiler attributes each to (after inlining, the innermost inlined frame).
list_panics() {
    echo "panic-audit: diagnosis build (find-panics) to locate the panicking branches" >&2
    cargo build --release --target "$target" --no-default-features --features find-panics >&2 || return 0
    elf_panic_calls "$elf" "$root" |
        awk -F '\t' '{ print "    in " $1 "\n        after " $2 "\n        calls " $3 }' |
        awk '!seen[$0]++' | head -n 120 >&2
}

echo "panic-audit: building firmware-image (release, lto=fat, panic-never)"
if ! cargo build --release --target "$target"; then
    cat >&2 <<'MSG'
panic-audit: FAILED to build or link firmware-image.
If the linker reports "undefined symbol: error(panic-never): your program contains at least one
panicking branch", a panic path survives in the firmware (an unwrap/expect, an index or slice that
can go out of bounds, an integer division by a possible zero, a failed assert...): make that code
return a typed error instead. The branches the compiler kept:
MSG
    list_panics
    exit 1
fi

echo "panic-audit: link OK: no panic path survives"

soft_f64="$(elf_f64_routines "$elf")"
if [[ -n "$soft_f64" ]]; then
    echo "panic-audit: FAILED: f64 soft-float routines in the image:" >&2
    echo "$soft_f64" | sed 's/^/    /' >&2
    dis="$(mktemp)"
    "$objdump" -d -C --no-show-raw-insn "$elf" > "$dis"
    echo "panic-audit: called from (and, one level up, by):" >&2
    # Pass 1: functions that call an f64 routine. Pass 2: their callers outside that set.
    awk -v pat='<__aeabi_(d|f2d|i2d|ui2d|l2d|ul2d)' '
        FNR == 1 { pass++ }
        /^[0-9a-f]+ <.*>:$/ { fn = substr($0, index($0, "<")); sub(/>:$/, ">", fn); next }
        pass == 1 && $0 ~ "\tbl?(\\.w)?\t.*" pat { if (fn !~ /^<__aeabi_/) f64[fn]++ }
        pass == 2 && /\tbl?(\.w)?\t/ {
            t = substr($0, index($0, "<")); sub(/ @.*/, "", t); sub(/\+0x[0-9a-f]+>$/, ">", t)
            if ((t in f64) && !(fn in f64)) up[fn " -> " t]++
        }
        END {
            for (f in f64) printf "    %4d  %s\n", f64[f], f
            for (u in up) printf "          %s\n", u
        }' "$dis" "$dis" | sort -r >&2
    rm -f "$dis"
    exit 1
fi
echo "panic-audit: no f64 soft-float (__aeabi_d*) in the image"

if elf_uses_heap "$elf"; then
    echo "panic-audit: FAILED: the image uses a heap allocator (alloc in the firmware graph)" >&2
    exit 1
fi
echo "panic-audit: no heap allocator in the image"

elf_sections "$elf"
stack_reserve=$((16 * 1024)) # keep in step with _stack_reserve in firmware-image/memory.x
flash=$(elf_flash)
ram_static=$(elf_ram_static)
ram=$((ram_static + stack_reserve))
flash_max=$((512 * 1024))
ram_max=$((128 * 1024))
printf 'panic-audit: flash %d B (%s KiB of %d KiB): .vector_table %d + .text %d + .rodata %d + .data %d\n' \
    "$flash" "$(kib "$flash")" $((flash_max / 1024)) \
    "$(s .vector_table)" "$(s .text)" "$(s .rodata)" "$(s .data)"
printf 'panic-audit: RAM %d B (%s KiB of %d KiB): .data %d + .bss %d + .uninit %d + stack reservation %d\n' \
    "$ram" "$(kib "$ram")" $((ram_max / 1024)) \
    "$(s .data)" "$(s .bss)" "$(s .uninit)" "$stack_reserve"
if ((flash > flash_max || ram > ram_max)); then
    echo "panic-audit: FAILED: image does not fit the part" >&2
    exit 1
fi
echo "panic-audit: OK"
