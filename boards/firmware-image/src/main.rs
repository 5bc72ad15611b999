//! The panic audit: a Cortex-M4F image (STM32G474-class memory map) that calls every public
//! firmware entry point and links `panic-never` as its panic handler. `panic-never` references an
//! undefined symbol from the handler, so the link fails if any panic path survives optimisation.
//!
//! Every input goes through `core::hint::black_box`, so the optimiser cannot constant-fold a
//! call and delete a panic path that real inputs could reach. Results go through `black_box` too,
//! so no call is dead code. The image never runs on hardware; it only has to link.
//!
//! Built by `scripts/panic-audit.sh` (release, fat LTO, one codegen unit).
#![no_std]
#![no_main]
// Results are handed to `black_box` to keep the calls alive; nothing inspects them.
#![allow(unused_must_use)]

use core::hint::black_box;
use cortex_m_rt::entry;
use nalgebra::{Matrix3, Vector3};
#[cfg(all(feature = "panic-never", not(feature = "find-panics")))]
use panic_never as _;

/// Diagnosis build only: lets the image link so the audit can list the surviving panic calls.
#[cfg(feature = "find-panics")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}

mod agents;
mod kinematics;
mod protocol_calls;

#[entry]
fn main() -> ! {
    let mut agents = agents::Agents::new();
    loop {
        agents::audit(&mut agents);
        protocol_calls::audit();
        kinematics::audit_rcc();
        kinematics::audit_cpu();
        black_box(());
    }
}

/// An opaque f32 (the optimiser may not assume its value).
fn f(v: f32) -> f32 {
    black_box(v)
}

/// An opaque vector.
fn v3(x: f32, y: f32, z: f32) -> Vector3<f32> {
    black_box(Vector3::new(x, y, z))
}

/// An opaque matrix.
fn m3(m: Matrix3<f32>) -> Matrix3<f32> {
    black_box(m)
}
