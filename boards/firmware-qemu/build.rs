//! Puts memory.x where cortex-m-rt's link.x finds it, and points the image at the traces it
//! replays: `$FWQEMU_TRACE_DIR/{rcc,cpu}.trace` (scripts/firmware-qemu.sh sets it; default
//! `../../target/firmware-qemu`, where the script writes them).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    fs::write(out.join("memory.x"), include_bytes!("memory.x")).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");

    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    println!("cargo:rerun-if-env-changed=FWQEMU_TRACE_DIR");
    let dir = env::var_os("FWQEMU_TRACE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("../../target/firmware-qemu"));
    for (var, name) in [
        ("FWQEMU_RCC_TRACE", "rcc.trace"),
        ("FWQEMU_CPU_TRACE", "cpu.trace"),
    ] {
        let path = dir.join(name);
        println!("cargo:rerun-if-changed={}", path.display());
        let path = fs::canonicalize(&path).unwrap_or_else(|e| {
            // Without traces the image still builds (clippy, a check), and its replay fails:
            // an empty trace is a `Truncated` error, never a pass.
            println!(
                "cargo:warning={}: {e}: building with an empty trace; generate the traces \
                 first (scripts/firmware-qemu.sh does: cargo run --release -p pkm-cell \
                 -- trace --out {})",
                path.display(),
                dir.display()
            );
            let empty = out.join(name);
            fs::write(&empty, []).expect("write an empty trace");
            empty
        });
        println!("cargo:rustc-env={var}={}", path.display());
    }
}
