//! `sqrtf` for the firmware: one `vsqrt.f32` instruction on a Cortex-M4F
//! (`thumbv7em-none-eabihf`), `libm::sqrtf` everywhere else.
//!
//! Why a crate: `f32::sqrt` is not in `core` on stable Rust, and `libm::sqrtf` has no ARM path,
//! so on the M4F it runs the generic bit-by-bit routine (≈ 60 instructions a call, a sixth of the
//! agents' tick) where the FPU has an instruction. The inline assembly needs `unsafe`, and the
//! firmware crates `forbid(unsafe_code)` (which no module can lift), so it is this crate's one
//! function rather than a module of agent-core.
//!
//! Bit identity: IEEE 754 requires the square root to be correctly rounded, `vsqrt.f32`
//! implements it so (round to nearest, the FPSCR's default, which the firmware never changes),
//! and so does `libm::sqrtf`. Both give the same bits for every input, NaN payloads aside
//! (a NaN in gives a NaN out either way). The emulated-M4F replay (`scripts/firmware-qemu.sh`)
//! checks it where it matters: every root the agents take goes through this function, and their
//! outputs are bit-identical to the host's.
#![no_std]

/// √x, correctly rounded (NaN for x < 0 or NaN, +∞ for +∞, −0 for −0).
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[inline(always)]
pub fn sqrtf(x: f32) -> f32 {
    let bits: u32;
    // The operands go through core registers and s0 is saved and restored by hand: the `sreg`
    // register class (and an `s0` clobber) needs the `vfp2` target feature, which stable rustc
    // neither derives from the target's `+vfp4d16sp` nor lets a crate enable.
    // SAFETY: the hard-float ABI (`eabihf`) implies an FPU with single-precision VFP, so the
    // instructions exist; the asm touches no memory and no stack, leaves s0 as it found it and,
    // of the FPSCR, changes only the cumulative exception flags (which nothing reads).
    unsafe {
        core::arch::asm!(
            "vmov {save}, s0",
            "vmov s0, {x}",
            "vsqrt.f32 s0, s0",
            "vmov {r}, s0",
            "vmov s0, {save}",
            x = in(reg) x.to_bits(),
            r = lateout(reg) bits,
            save = out(reg) _,
            options(pure, nomem, nostack, preserves_flags)
        );
    }
    f32::from_bits(bits)
}

/// √x, correctly rounded (NaN for x < 0 or NaN, +∞ for +∞, −0 for −0).
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
#[inline(always)]
pub fn sqrtf(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// The Euclidean length of (x, y, z), summed as nalgebra's `Vector3::norm` sums it
/// (x² + y², then + z²), so it gives the same bits.
#[inline(always)]
pub fn norm3(x: f32, y: f32, z: f32) -> f32 {
    sqrtf(x * x + y * y + z * z)
}
