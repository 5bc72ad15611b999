#!/usr/bin/env bash
# The NUCLEO-G474RE board images (boards/nucleo-g474: one per machine, on the part's PAC): builds
# both in release (fat LTO), then for each
#   - fails if it contains f64 soft-float routines (`__aeabi_d*`: the M4F FPU is single precision);
#   - fails if it uses a heap allocator;
#   - prints flash (.vector_table + .text + .rodata + .data) and RAM (.data + .bss + .uninit) and
#     fails above 64 KiB of flash;
#   - lists the panic call sites it keeps (none expected);
# and then fails unless both images (and the board-only example) link with panic-never
# (`--features panic-never`: the link fails if any panic path survives), as the audit image does
# in scripts/panic-audit.sh.
#
#   bash scripts/board-images.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root/boards/nucleo-g474"

# shellcheck source=lib/elf-checks.sh
source "$root/scripts/lib/elf-checks.sh"
thumb_target board-images
elf_tools board-images

export CARGO_TARGET_DIR="${BOARD_IMAGES_TARGET_DIR:-$root/target/nucleo-g474}"

echo "board-images: building rcc and cpu (release, lto=fat)"
cargo build --release --target "$target" --bins

flash_max=$((64 * 1024))
fail=0
for image in rcc cpu; do
    elf="$CARGO_TARGET_DIR/$target/release/$image"
    soft_f64="$(elf_f64_routines "$elf")"
    if [[ -n "$soft_f64" ]]; then
        echo "board-images: FAILED: $image has f64 soft-float routines:" >&2
        echo "$soft_f64" | sed 's/^/    /' >&2
        fail=1
    else
        echo "board-images: $image: no f64 soft-float (__aeabi_d*)"
    fi
    if elf_uses_heap "$elf"; then
        echo "board-images: FAILED: $image uses a heap allocator" >&2
        fail=1
    fi
    elf_sections "$elf"
    flash=$(elf_flash)
    ram=$(elf_ram_static)
    printf 'board-images: %s: flash %d B (%s KiB of 64 KiB allowed): .vector_table %d + .text %d + .rodata %d + .data %d; RAM (static) %d B: .data %d + .bss %d + .uninit %d\n' \
        "$image" "$flash" "$(kib "$flash")" \
        "$(s .vector_table)" "$(s .text)" "$(s .rodata)" "$(s .data)" \
        "$ram" "$(s .data)" "$(s .bss)" "$(s .uninit)"
    if ((flash > flash_max)); then
        echo "board-images: FAILED: $image is over 64 KiB of flash" >&2
        fail=1
    fi

    # Panic calls the image keeps, by the source line the compiler attributes each to (the
    # innermost inlined frame; in LTO-merged code only an indication of where they come from).
    sites="$(elf_panic_calls "$elf" "$root" | cut -f2 | sed -E 's/:[0-9]+(:[0-9]+)?$//' |
        sed "s|.*/registry/src/[^/]*/||; s|^target/.*/out/|(generated) |" |
        sort | uniq -c | sort -rn)"
    echo "board-images: $image: panic call sites kept, by attributed source file:"
    echo "${sites:-      (none)}" | sed 's/^/    /'
done
((fail == 0)) || exit 1

echo "board-images: the panic-never link (--features panic-never)"
if log="$(cargo build --release --target "$target" --bins --examples --features panic-never 2>&1)"; then
    echo "board-images: panic-never: link OK: no panic path survives in rcc, cpu or board_only"
else
    echo "board-images: FAILED: the panic-never link (the panic call sites above are the paths left):" >&2
    echo "$log" | grep -E "panic-never|undefined symbol|error" | sort -u | head -n 8 | sed 's/^/    /' >&2
    exit 1
fi
echo "board-images: OK"
