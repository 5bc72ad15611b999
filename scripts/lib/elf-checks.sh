# Checks of a thumbv7em ELF image shared by scripts/panic-audit.sh and scripts/board-images.sh
# (sourced, not run). Call elf_tools first: it finds the rustup llvm-tools and sets $nm, $size and
# $objdump; thumb_target sets $target.

# The M4F target, added to the toolchain if missing (rustup installs rust-toolchain.toml's
# targets only with the toolchain: one installed before without them needs it added); $1 prefixes
# the message. Sets $target.
thumb_target() {
    target=thumbv7em-none-eabihf
    if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx "$target"; then
        echo "$1: adding the rustup target $target" >&2
        rustup target add "$target" >&2
    fi
}

# Finds llvm-nm, llvm-size and llvm-objdump of the active toolchain; $1 prefixes the message.
elf_tools() {
    local bin t
    bin="$(ls -d "$(rustc --print sysroot)"/lib/rustlib/*/bin 2>/dev/null | head -n1)"
    nm="$bin/llvm-nm"
    size="$bin/llvm-size"
    objdump="$bin/llvm-objdump"
    for t in "$nm" "$size" "$objdump"; do
        [[ -x "$t" ]] || { echo "$1: $t missing (rustup component add llvm-tools)" >&2; return 1; }
    done
}

# The f64 soft-float routines (`__aeabi_d*` and the conversions to f64) the image contains:
# the M4F's FPU is single precision, so any f64 is slow software emulation.
elf_f64_routines() {
    "$nm" "$1" | awk '{print $NF}' | grep -E '^__aeabi_(d|f2d|i2d|ui2d|l2d|ul2d)' || true
}

# Succeeds if the image links a heap allocator (alloc leaked into the firmware graph).
elf_uses_heap() {
    "$nm" "$1" | awk '{print $NF}' | grep -qE '^__rust_(alloc|alloc_zeroed|realloc|dealloc)$'
}

# Fills the associative array `sec` (section name -> bytes) from llvm-size; `s NAME` reads it.
elf_sections() {
    declare -gA sec=()
    local name bytes
    while read -r name bytes _; do
        [[ "$name" == .* && "$bytes" =~ ^[0-9]+$ ]] && sec[$name]=$bytes
    done < <("$size" -A "$1")
    return 0
}
s() { echo "${sec[$1]:-0}"; }
kib() { awk -v b="$1" 'BEGIN { printf "%.1f", b / 1024 }'; }
# Flash and static RAM of the image read by elf_sections.
elf_flash() { echo $(($(s .vector_table) + $(s .text) + $(s .rodata) + $(s .data))); }
elf_ram_static() { echo $(($(s .data) + $(s .bss) + $(s .uninit))); }

# The panic calls the image keeps, one per line: "caller<TAB>source<TAB>callee", the source being
# the line the compiler attributes the call to (the innermost inlined frame outside the standard
# library; after LTO only an indication of where it comes from). $2: the repository root, cut
# from the paths.
elf_panic_calls() {
    "$objdump" -d -l -C --no-show-raw-insn "$1" |
        awk '/^[0-9a-f]+ <.*>:$/ { fn = substr($0, index($0, "<")); src = "?"; next }
             /^; \// { if ($2 !~ /^\/rustc\//) src = $2; next }
             fn !~ /^<core::panicking/ &&
             /\tb(l|lx|\.w)?\t.*<(core::panicking|core::option::(unwrap|expect)_failed|core::result::unwrap_failed|core::slice::index::|core::cell::panic_|__rustc::rust_begin_unwind)/ {
                 t = substr($0, index($0, "<")); sub(/ @.*/, "", t)
                 print fn "\t" src "\t" t }' |
        sed "s|$2/||g"
}
