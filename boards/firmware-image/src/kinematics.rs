//! Every public kinematics function of both machines, with opaque geometry and inputs.

use super::{f, m3, v3};
use core::hint::black_box;
use firmware_cpu::kinematics as cpu;
use firmware_rcc::kinematics as rcc;
use nalgebra::Matrix3;

pub fn audit_rcc() {
    let g = black_box(rcc::RccGeometry::REFERENCE);
    let p = v3(0.0, 0.0, 0.30);
    let force = v3(0.0, 0.0, f(-10.0));
    let d = black_box([f(0.3), f(0.3), f(0.3)]);
    black_box(g.e());
    black_box(g.legs());
    black_box(rcc::RccGeometry::with_sides(f(0.1), f(0.2)));
    black_box(rcc::inverse(&g, &p));
    black_box(rcc::inverse_any(&g, &p));
    black_box(rcc::jacobian(&g, &p));
    black_box(rcc::jacobian_det(&g, &p));
    black_box(rcc::actuator_forces(&g, &p, &force));
    black_box(rcc::check_workspace(&g, &p));
    black_box(rcc::forward(&g, &d));
    black_box(rcc::forward_warm(&g, &d, &p));
    let j = m3(Matrix3::identity());
    black_box(rcc::singular_values_3x3(&j));
    black_box(rcc::inverse_condition(&j));
}

pub fn audit_cpu() {
    let g = black_box(cpu::CpuGeometry::REFERENCE);
    let e = v3(f(0.1), f(-0.05), f(0.02));
    let r = cpu::rotation_from_euler(&e);
    let r_d = m3(Matrix3::identity());
    let a = black_box([f(0.15), f(0.15), f(0.15)]);
    let tau = v3(f(0.0), f(0.1), f(0.0));
    black_box(cpu::CpuGeometry::with_offsets(f(0.15), f(0.05)));
    black_box(r);
    black_box(cpu::euler_from_rotation(&r));
    black_box(cpu::inverse(&g, &r));
    black_box(cpu::inverse_any(&g, &r));
    black_box(cpu::jacobian(&g, &r));
    black_box(cpu::jacobian_det_ratio(&r));
    black_box(cpu::euler_rate_map(&e));
    black_box(cpu::jacobian_euler(&g, &e));
    black_box(cpu::forward(&g, &a));
    black_box(cpu::forward_candidates(&g, &a));
    black_box(cpu::forward_warm(&g, &a, &r_d));
    black_box(cpu::actuator_forces(&g, &r, &tau));
    black_box(cpu::orientation_error(&r, &r_d));
    black_box(cpu::rotation_angle(&r));
    black_box(cpu::check_workspace(&g, &r));
    black_box(cpu::is_rotation(&r));
    black_box(cpu::singular_values_3x3(&r));
    black_box(cpu::inverse_condition(&r));
}
