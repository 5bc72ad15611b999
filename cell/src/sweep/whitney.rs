//! Whitney's quasi-static peg-in-hole boundaries (`shared/spec/mechanics.md` §3, §6), drawn on
//! the sweep's success map: hole diameter D, peg diameter d, friction μ, tilt θ between the
//! axes.

/// The nominal part geometry the boundaries are computed from.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fit {
    pub hole_diameter_m: f64,
    pub peg_diameter_m: f64,
    pub mu: f64,
}

impl Fit {
    /// Clearance ratio c = (D − d)/D.
    pub fn clearance_ratio(&self) -> f64 {
        (self.hole_diameter_m - self.peg_diameter_m) / self.hole_diameter_m
    }

    /// Radial clearance c_R = (D − d)/2.
    pub fn radial_clearance_m(&self) -> f64 {
        0.5 * (self.hole_diameter_m - self.peg_diameter_m)
    }

    /// The largest tilt at which the peg fits at all, θ_max = arccos(d/D).
    pub fn max_tilt_rad(&self) -> f64 {
        (self.peg_diameter_m / self.hole_diameter_m).acos()
    }

    /// Axial depth of the leading corner at two-point onset, h₂(θ) = (D cos θ − d)/sin θ.
    pub fn two_point_depth_m(&self, tilt_rad: f64) -> f64 {
        (self.hole_diameter_m * tilt_rad.cos() - self.peg_diameter_m) / tilt_rad.sin()
    }

    /// The tilt at which two-point contact starts at depth `depth_m` (h₂(θ) = depth; h₂ falls
    /// from +∞ at θ → 0 to 0 at θ_max): a larger tilt meets two-point contact before that
    /// depth. `None` for a depth ≤ 0 or a fit with no clearance.
    pub fn tilt_for_two_point_depth_rad(&self, depth_m: f64) -> Option<f64> {
        let max = self.max_tilt_rad();
        if !(depth_m > 0.0 && max > 0.0) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, max);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.two_point_depth_m(mid) > depth_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(0.5 * (lo + hi))
    }

    /// The wedging threshold: two-point contact at h₂ ≤ μD wedges (λ < 1), i.e. tilts above
    /// θ_w with h₂(θ_w) = μD (≈ c/μ for small angles).
    pub fn wedging_tilt_rad(&self) -> Option<f64> {
        self.tilt_for_two_point_depth_rad(self.mu * self.hole_diameter_m)
    }

    /// The small-angle wedging threshold c/μ.
    pub fn wedging_tilt_small_angle_rad(&self) -> f64 {
        self.clearance_ratio() / self.mu
    }

    /// The largest lateral error a chamfer of radial width `chamfer_width_m` captures:
    /// width + c_R (without a chamfer, the radial clearance alone).
    pub fn capture_lateral_m(&self, chamfer_width_m: f64) -> f64 {
        chamfer_width_m + self.radial_clearance_m()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// mechanics.md §3 test vectors: Ø20 H7/g6 at mean tolerance.
    fn fit(mu: f64) -> Fit {
        Fit {
            hole_diameter_m: 0.0200105,
            peg_diameter_m: 0.0199865,
            mu,
        }
    }

    #[test]
    fn two_point_onset_depths_match_the_spec_table() {
        for (deg, mm) in [(0.10, 13.734), (0.25, 5.457), (0.50, 2.663), (1.00, 1.201)] {
            let h = fit(0.2).two_point_depth_m(f64::to_radians(deg)) * 1e3;
            assert!(
                (h - mm).abs() < 0.5e-3,
                "θ = {deg}°: h₂ = {h} mm, spec {mm}"
            );
            // the inverse: the tilt whose onset is at that depth
            let back = fit(0.2).tilt_for_two_point_depth_rad(h * 1e-3).unwrap();
            assert!(
                (back.to_degrees() - deg).abs() < 1e-9,
                "{}",
                back.to_degrees()
            );
        }
    }

    #[test]
    fn wedging_thresholds_match_the_spec_table() {
        for (mu, deg) in [(0.1, 0.6503), (0.2, 0.3386), (0.3, 0.2276)] {
            let t = fit(mu).wedging_tilt_rad().unwrap().to_degrees();
            assert!((t - deg).abs() < 0.5e-4, "μ = {mu}: {t}°, spec {deg}°");
            let small = fit(mu).wedging_tilt_small_angle_rad().to_degrees();
            assert!((small - t).abs() / t < 0.06, "c/μ = {small}° vs {t}°");
        }
    }

    #[test]
    fn max_tilt_and_radial_clearance_match_the_spec() {
        assert!((fit(0.2).max_tilt_rad().to_degrees() - 2.806).abs() < 1e-3);
        assert!((fit(0.2).radial_clearance_m() - 12e-6).abs() < 1e-12);
        assert!((fit(0.2).capture_lateral_m(5e-4) - 5.12e-4).abs() < 1e-12);
        assert_eq!(fit(0.2).tilt_for_two_point_depth_rad(0.0), None);
    }
}
