//! The plant's own f64 kinematics (used in its dynamics) and the firmware's f32 kinematics (used
//! by the controllers) are written independently; on the nominal geometry they must agree to
//! f32 precision over the working space.
#![allow(clippy::needless_range_loop)] // parallel fixed arrays, indexed by leg
use host_plant::PlantParams;
use host_plant::cpu_dynamics::CpuModel;
use host_plant::drive::DriveAxis;
use host_plant::plant::rotation_xyz;
use host_plant::rcc_dynamics::RccModel;
use nalgebra::{Matrix3, Vector3};

#[test]
fn rcc_limb_lengths_agree_with_the_firmware() {
    let params = PlantParams::reference();
    let model = RccModel::new(&params.rcc, DriveAxis::reflected_mass(&params.drive), 1.0);
    let g = firmware_rcc::kinematics::RccGeometry::REFERENCE;
    let mut worst = 0.0f64;
    for ix in -4..=4 {
        for iy in -4..=4 {
            for iz in 0..=4 {
                let p = Vector3::new(
                    f64::from(ix) * 0.015,
                    f64::from(iy) * 0.015,
                    0.26 + f64::from(iz) * 0.02,
                );
                let legs = model.legs(&p);
                let pf = p.map(|x| x as f32);
                if let Ok(j) = firmware_rcc::kinematics::inverse(&g, &pf) {
                    for i in 0..3 {
                        worst = worst.max((legs[i].d - f64::from(j.d[i])).abs());
                    }
                }
            }
        }
    }
    println!("3-RCC: largest |d_plant − d_firmware| = {worst:.2e} m");
    assert!(worst > 0.0 && worst < 2e-6, "{worst}");
}

#[test]
fn cpu_slides_agree_with_the_firmware() {
    let params = PlantParams::reference();
    let model = CpuModel::new(&params.cpu, DriveAxis::reflected_mass(&params.drive), 1.0);
    let g = firmware_cpu::kinematics::CpuGeometry::REFERENCE;
    let mut worst = 0.0f64;
    for a in -2..=2 {
        for b in -2..=2 {
            for c in -2..=2 {
                let e = [
                    f64::from(a) * 0.15,
                    f64::from(b) * 0.15,
                    f64::from(c) * 0.15,
                ];
                let q = rotation_xyz(&e);
                let legs = model.legs(&q);
                let r: Matrix3<f32> = firmware_cpu::kinematics::rotation_from_euler(&Vector3::new(
                    e[0] as f32,
                    e[1] as f32,
                    e[2] as f32,
                ));
                if let Ok(af) = firmware_cpu::kinematics::inverse(&g, &r) {
                    for i in 0..3 {
                        worst = worst.max((legs[i].a - f64::from(af[i])).abs());
                    }
                }
            }
        }
    }
    println!("3-CPU: largest |a_plant − a_firmware| = {worst:.2e} m");
    assert!(worst > 0.0 && worst < 2e-6, "{worst}");
}
