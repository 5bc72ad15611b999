//! Physical sanity of the parameters: each struct checks its own fields (keys relative to it),
//! [`PlantParams::validate`] checks them all and puts each key in its section.

// Range guards are written `!(x > lo && …)` on purpose: a NaN fails them and is rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::check::{closed, finite, integer, invalid, open_closed, stroke, vec_closed};
use super::{
    Chamfer, ChamferKind, ContactParams, CpuParams, DriveParams, EncoderParams, FrictionParams,
    InitialState, IntegratorParams, ParamError, PartsParams, PlacementParams, PlantParams,
    RccParams,
};

impl PlantParams {
    /// Checks every range and cross-condition, then that the run starts with the peg above the
    /// hole part; the error names the field by its dotted path.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.rcc.validate().map_err(|e| e.within("rcc"))?;
        self.cpu.validate().map_err(|e| e.within("cpu"))?;
        self.placement
            .validate()
            .map_err(|e| e.within("placement"))?;
        self.parts.validate().map_err(|e| e.within("parts"))?;
        self.contact.validate().map_err(|e| e.within("contact"))?;
        self.friction.validate().map_err(|e| e.within("friction"))?;
        self.drive.validate().map_err(|e| e.within("drive"))?;
        self.encoder.validate().map_err(|e| e.within("encoder"))?;
        self.initial
            .validate(&self.rcc)
            .map_err(|e| e.within("initial"))?;
        validate_period_us(self.period_us)?;
        self.integrator
            .validate()
            .map_err(|e| e.within("integrator"))?;
        self.validate_start()
    }
}

/// The control period: 100 µs … 100 ms (key `period_us`).
pub fn validate_period_us(period_us: u32) -> Result<(), ParamError> {
    integer(
        "period_us",
        u64::from(period_us),
        100,
        100_000,
        "[100, 100000]",
    )
}

impl RccParams {
    /// Ranges, a − b > 5 mm, and inertias consistent with the masses.
    pub fn validate(&self) -> Result<(), ParamError> {
        open_closed("a_m", self.a_m, 0.01, 2.0)?;
        open_closed("b_m", self.b_m, 0.0, 2.0)?;
        if !(self.a_m - self.b_m > 0.005) {
            return invalid(
                "b_m",
                "a − b (= e) must be > 5 mm: e = 0 adds a rotation freedom",
            );
        }
        closed("theta0_deg", self.theta0_deg, -360.0, 360.0)?;
        open_closed("base_height_m", self.base_height_m, 0.05, 5.0)?;
        stroke("stroke_m", self.stroke_m, 0.01, 3.0)?;
        open_closed("platform_mass_kg", self.platform_mass_kg, 0.0, 200.0)?;
        closed("limb_tube_mass_kg", self.limb_tube_mass_kg, 0.0, 100.0)?;
        closed("limb_tube_com_m", self.limb_tube_com_m, 0.0, 2.0)?;
        closed(
            "limb_tube_inertia_kg_m2",
            self.limb_tube_inertia_kg_m2,
            0.0,
            100.0,
        )?;
        if self.limb_tube_inertia_kg_m2 < self.limb_tube_mass_kg * self.limb_tube_com_m.powi(2) {
            return invalid(
                "limb_tube_inertia_kg_m2",
                "must be ≥ mass · com² (inertia about the R joint)",
            );
        }
        closed("limb_rod_mass_kg", self.limb_rod_mass_kg, 0.0, 100.0)?;
        closed(
            "limb_rod_com_from_end_m",
            self.limb_rod_com_from_end_m,
            0.0,
            self.stroke_m[0],
        )?;
        closed(
            "limb_rod_inertia_kg_m2",
            self.limb_rod_inertia_kg_m2,
            0.0,
            100.0,
        )
    }
}

impl CpuParams {
    /// Ranges, the home position inside the stroke, and a physical inertia.
    pub fn validate(&self) -> Result<(), ParamError> {
        open_closed("c_m", self.c_m, 0.01, 2.0)?;
        open_closed("d_m", self.d_m, 0.01, 2.0)?;
        stroke("stroke_m", self.stroke_m, -2.0, 4.0)?;
        if !(self.stroke_m[0] < self.c_m && self.c_m < self.stroke_m[1]) {
            return invalid(
                "stroke_m",
                "the home position c_m must lie inside the stroke",
            );
        }
        open_closed("platform_mass_kg", self.platform_mass_kg, 0.0, 200.0)?;
        for (k, v) in self.platform_com_m.iter().enumerate() {
            closed(&format!("platform_com_m[{k}]"), *v, -0.5, 0.5)?;
        }
        let i = self.platform_inertia_kg_m2;
        for (k, v) in i.iter().enumerate() {
            open_closed(&format!("platform_inertia_kg_m2[{k}]"), *v, 0.0, 100.0)?;
        }
        if i[0] + i[1] < i[2] || i[1] + i[2] < i[0] || i[0] + i[2] < i[1] {
            return invalid("platform_inertia_kg_m2", "violates the triangle inequality");
        }
        closed("leg_mass_kg", self.leg_mass_kg, 0.0, 100.0)?;
        closed("leg_inertia_kg_m2", self.leg_inertia_kg_m2, 0.0, 100.0)
    }
}

impl PlacementParams {
    /// Offsets within 5 cm, tilts within 10°, mass and friction errors within reason.
    pub fn validate(&self) -> Result<(), ParamError> {
        vec_closed("rcc_base_offset_m", &self.rcc_base_offset_m, 0.05)?;
        vec_closed("rcc_base_tilt_deg", &self.rcc_base_tilt_deg, 10.0)?;
        vec_closed("cpu_base_offset_m", &self.cpu_base_offset_m, 0.05)?;
        vec_closed("cpu_base_tilt_deg", &self.cpu_base_tilt_deg, 10.0)?;
        vec_closed("peg_grasp_offset_m", &self.peg_grasp_offset_m, 0.05)?;
        vec_closed("peg_grasp_tilt_deg", &self.peg_grasp_tilt_deg, 10.0)?;
        vec_closed("hole_grasp_offset_m", &self.hole_grasp_offset_m, 0.05)?;
        vec_closed("hole_grasp_tilt_deg", &self.hole_grasp_tilt_deg, 10.0)?;
        closed(
            "payload_mass_error_frac",
            self.payload_mass_error_frac,
            -0.5,
            1.0,
        )?;
        closed(
            "drive_friction_error_frac",
            self.drive_friction_error_frac,
            -0.9,
            5.0,
        )
    }
}

impl PartsParams {
    /// Ranges, a clearance fit, a bore shorter than the peg, chamfers smaller than a quarter of
    /// the diameter that leave the peg a tip face and the hole a bore wall.
    pub fn validate(&self) -> Result<(), ParamError> {
        open_closed("peg_diameter_m", self.peg_diameter_m, 0.001, 0.2)?;
        open_closed("hole_diameter_m", self.hole_diameter_m, 0.001, 0.2)?;
        if !(self.hole_diameter_m > self.peg_diameter_m) {
            return invalid(
                "hole_diameter_m",
                "must be larger than parts.peg_diameter_m (clearance fit)",
            );
        }
        open_closed("peg_length_m", self.peg_length_m, 0.005, 1.0)?;
        open_closed("hole_depth_m", self.hole_depth_m, 0.001, 0.5)?;
        if !(self.hole_depth_m < self.peg_length_m) {
            return invalid("hole_depth_m", "must be shorter than parts.peg_length_m");
        }
        closed("hole_mouth_offset_m", self.hole_mouth_offset_m, -0.2, 0.2)?;
        self.peg_chamfer
            .validate(self.peg_diameter_m * 0.25)
            .map_err(|e| e.within("peg_chamfer"))?;
        self.hole_chamfer
            .validate(self.hole_diameter_m * 0.25)
            .map_err(|e| e.within("hole_chamfer"))?;
        self.chamfers_fit()
    }

    /// The peg chamfer leaves a tip face (narrower than the peg radius), the hole chamfer a bore
    /// wall (shallower than the bore). (A peg chamfer's length, at most a quarter of the
    /// diameter, is always shorter than the peg.)
    fn chamfers_fit(&self) -> Result<(), ParamError> {
        let mm = |x: f64| x * 1e3;
        let rp = 0.5 * self.peg_diameter_m;
        let (w, _) = self.peg_chamfer.width_height();
        if !(w < rp) {
            return invalid(
                "peg_chamfer",
                &format!(
                    "{:.2} mm wide (size_m · tan angle_deg), not narrower than the peg radius {:.2} mm",
                    mm(w),
                    mm(rp)
                ),
            );
        }
        let (_, h) = self.hole_chamfer.width_height();
        if !(h < self.hole_depth_m) {
            return invalid("hole_chamfer", "must be shallower than parts.hole_depth_m");
        }
        Ok(())
    }
}

impl Chamfer {
    /// Size in (0, `max_size`], a linear chamfer's angle in (5°, 75°]; the fields a kind does not
    /// use (a sharp edge's size and angle, a fillet's angle) finite.
    pub fn validate(&self, max_size: f64) -> Result<(), ParamError> {
        match self.kind {
            ChamferKind::None => {
                finite("size_m", self.size_m)?;
                finite("angle_deg", self.angle_deg)
            }
            ChamferKind::Linear => {
                open_closed("size_m", self.size_m, 0.0, max_size)?;
                open_closed("angle_deg", self.angle_deg, 5.0, 75.0)
            }
            ChamferKind::Rounded => {
                open_closed("size_m", self.size_m, 0.0, max_size)?;
                finite("angle_deg", self.angle_deg)
            }
        }
    }
}

impl ContactParams {
    /// Stiffnesses of solids, a damping ratio up to 2, a damping ramp up to 1 mm.
    pub fn validate(&self) -> Result<(), ParamError> {
        open_closed("stiffness_n_per_m", self.stiffness_n_per_m, 1e5, 1e10)?;
        closed("damping_ratio", self.damping_ratio, 0.0, 2.0)?;
        open_closed("damping_ramp_m", self.damping_ramp_m, 0.0, 1e-3)?;
        open_closed(
            "tangential_stiffness_n_per_m",
            self.tangential_stiffness_n_per_m,
            1e4,
            1e10,
        )
    }
}

impl FrictionParams {
    /// μ ∈ [0, 2].
    pub fn validate(&self) -> Result<(), ParamError> {
        closed("mu", self.mu, 0.0, 2.0)
    }
}

impl DriveParams {
    /// Ranges of a servo drive with a ball screw.
    pub fn validate(&self) -> Result<(), ParamError> {
        open_closed("lead_m", self.lead_m, 1e-4, 0.1)?;
        open_closed("efficiency", self.efficiency, 0.1, 1.0)?;
        open_closed(
            "torque_constant_n_m_per_a",
            self.torque_constant_n_m_per_a,
            0.0,
            100.0,
        )?;
        open_closed("peak_torque_n_m", self.peak_torque_n_m, 0.0, 1000.0)?;
        open_closed("max_speed_rpm", self.max_speed_rpm, 0.0, 1e5)?;
        open_closed("rotor_inertia_kg_m2", self.rotor_inertia_kg_m2, 0.0, 1.0)?;
        closed("screw_inertia_kg_m2", self.screw_inertia_kg_m2, 0.0, 1.0)?;
        open_closed(
            "current_loop_time_constant_s",
            self.current_loop_time_constant_s,
            1e-6,
            0.1,
        )?;
        closed("coulomb_torque_n_m", self.coulomb_torque_n_m, 0.0, 100.0)?;
        closed(
            "viscous_n_m_s_per_rad",
            self.viscous_n_m_s_per_rad,
            0.0,
            1.0,
        )?;
        open_closed(
            "friction_stiffness_n_per_m",
            self.friction_stiffness_n_per_m,
            1e3,
            1e10,
        )?;
        open_closed(
            "end_stop_stiffness_n_per_m",
            self.end_stop_stiffness_n_per_m,
            1e3,
            1e10,
        )?;
        closed(
            "end_stop_damping_ratio",
            self.end_stop_damping_ratio,
            0.0,
            2.0,
        )
    }
}

impl EncoderParams {
    /// 16 … 2²⁴ counts per revolution, zeros within the machines' reach.
    pub fn validate(&self) -> Result<(), ParamError> {
        integer(
            "counts_per_rev",
            u64::from(self.counts_per_rev),
            16,
            1 << 24,
            "[16, 16777216]",
        )?;
        closed("rcc_zero_m", self.rcc_zero_m, 0.0, 3.0)?;
        closed("cpu_zero_m", self.cpu_zero_m, -2.0, 4.0)
    }
}

impl InitialState {
    /// The 3-RCC platform in its working mode (p_z > 0, |p_xy| < a − b of `rcc`), the wrist
    /// within 30° of home.
    pub fn validate(&self, rcc: &RccParams) -> Result<(), ParamError> {
        for (k, v) in self.rcc_platform_m.iter().enumerate() {
            closed(&format!("rcc_platform_m[{k}]"), *v, -2.0, 3.0)?;
        }
        let ee = rcc.a_m - rcc.b_m;
        let rho = libm::hypot(self.rcc_platform_m[0], self.rcc_platform_m[1]);
        if !(self.rcc_platform_m[2] > 0.0 && rho < ee) {
            return invalid(
                "rcc_platform_m",
                "must be in the working mode (p_z > 0, |p_xy| < a − b)",
            );
        }
        vec_closed("cpu_euler_deg", &self.cpu_euler_deg, 30.0)
    }
}

impl IntegratorParams {
    /// 1 … 1000 free sub-steps, up to 10 000 contact sub-steps (0 = automatic), ω·dt in (0, 1].
    pub fn validate(&self) -> Result<(), ParamError> {
        integer(
            "free_substeps",
            u64::from(self.free_substeps),
            1,
            1000,
            "[1, 1000]",
        )?;
        integer(
            "contact_substeps",
            u64::from(self.contact_substeps),
            0,
            10_000,
            "[0, 10000] (0 = automatic)",
        )?;
        open_closed("omega_dt", self.omega_dt, 0.0, 1.0)?;
        closed("proximity_margin_m", self.proximity_margin_m, 0.0, 0.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_cell_is_valid() {
        assert_eq!(PlantParams::reference().validate(), Ok(()));
    }

    #[test]
    fn errors_name_the_field_by_its_path() {
        let mut p = PlantParams::reference();
        p.parts.hole_chamfer.size_m = 0.0;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.starts_with("parts.hole_chamfer.size_m = 0"), "{e}");

        let mut p = PlantParams::reference();
        p.initial.rcc_platform_m = [0.3, 0.0, 0.25];
        let e = p.validate().unwrap_err().to_string();
        assert!(e.starts_with("initial.rcc_platform_m:"), "{e}");

        let mut p = PlantParams::reference();
        p.period_us = 10;
        let e = p.validate().unwrap_err().to_string();
        assert_eq!(e, "period_us = 10: must be in [100, 100000]");
    }

    /// `peg_length_m = 0.14` put the reference peg's tip 10 mm below the hole mouth: the run
    /// started with the peg in the bore at 6.2 kN. The start must be above the hole part.
    #[test]
    fn an_initial_pose_inside_the_part_is_rejected() {
        let mut p = PlantParams::reference();
        p.parts.peg_length_m = 0.14;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.starts_with("initial.rcc_platform_m:"), "{e}");
        assert!(e.contains("10.0 mm below"), "{e}");
        // 0.1 mm above the mouth (the 0.2° hole tilt lowers the rim by 35 µm): a valid start.
        p.parts.peg_length_m = 0.1299;
        assert_eq!(p.validate(), Ok(()));
        p.parts.peg_length_m = 0.1301;
        assert!(p.validate().is_err());
        // Below the top face beside the bore is inside the part too.
        let mut p = PlantParams::reference();
        p.parts.peg_length_m = 0.14;
        p.initial.rcc_platform_m = [0.05, 0.0, 0.25];
        assert!(p.validate().is_err());
    }

    /// A linear peg chamfer 4 mm long at 75° is 14.9 mm wide on a 10 mm peg radius: the tip face
    /// has a negative radius, yet the run went ahead.
    #[test]
    fn a_peg_chamfer_wider_than_the_peg_radius_is_rejected() {
        let mut p = PlantParams::reference();
        p.parts.peg_chamfer = Chamfer {
            kind: ChamferKind::Linear,
            size_m: 0.004,
            angle_deg: 75.0,
        };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.starts_with("parts.peg_chamfer:"), "{e}");
        assert!(e.contains("peg radius"), "{e}");
        // The same size at 45° is 4 mm wide: fine.
        p.parts.peg_chamfer.angle_deg = 45.0;
        assert_eq!(p.validate(), Ok(()));
    }

    #[test]
    fn a_hole_chamfer_deeper_than_the_bore_is_rejected() {
        let mut p = PlantParams::reference();
        p.parts.hole_depth_m = 0.004;
        p.parts.hole_chamfer.size_m = 0.005;
        let e = p.validate().unwrap_err().to_string();
        assert!(e.starts_with("parts.hole_chamfer:"), "{e}");
        p.parts.hole_chamfer.size_m = 0.0039;
        assert_eq!(p.validate(), Ok(()));
    }

    /// `kind = "none"` with `size_m = nan` passed: the kind ignores the size, validation did too.
    #[test]
    fn nan_in_a_field_the_chamfer_kind_does_not_use_is_rejected() {
        for (kind, size, angle, key) in [
            (
                ChamferKind::None,
                f64::NAN,
                45.0,
                "parts.peg_chamfer.size_m",
            ),
            (
                ChamferKind::None,
                0.0,
                f64::NAN,
                "parts.peg_chamfer.angle_deg",
            ),
            (
                ChamferKind::None,
                f64::INFINITY,
                45.0,
                "parts.peg_chamfer.size_m",
            ),
            (
                ChamferKind::Rounded,
                0.001,
                f64::NAN,
                "parts.peg_chamfer.angle_deg",
            ),
        ] {
            let mut p = PlantParams::reference();
            p.parts.peg_chamfer = Chamfer {
                kind,
                size_m: size,
                angle_deg: angle,
            };
            let e = p.validate().unwrap_err().to_string();
            assert!(e.starts_with(key), "{kind:?} {size} {angle}: {e}");
        }
    }

    #[test]
    fn a_nan_anywhere_is_rejected() {
        let mut p = PlantParams::reference();
        p.contact.damping_ratio = f64::NAN;
        assert!(p.validate().is_err());
        let mut p = PlantParams::reference();
        p.cpu.platform_com_m[1] = f64::NAN;
        assert!(p.validate().is_err());
    }
}
