//! The 3-RCC agent's configuration: every gain and limit with its unit and a documented default
//! for the reference cell (shared/spec/mechanics.md §4–6). The HIL overrides fields from the
//! scenario: `RccAgentConfig { moving_mass_kg: .., ..RccAgentConfig::default() }`.
//!
//! Why the defaults are what they are:
//! - Reflected masses. Each ball-screw actuator reflects ≈ 33 kg onto its limb axis (rotor and
//!   screw inertia through the 5 mm lead). In task space M = J_tᵀ diag(33 kg) J_t + m_platform;
//!   at the working pose p = (0, 0, 0.30) m that is ≈ 18 kg laterally and ≈ 72 kg along z (the
//!   limbs lean 56° so z sees most of it). Damping is sized on these, D = 2ζ√(K m_eq), ζ = 1.
//! - Stiffness 5e4 N/m on every axis, in gross and in fine motion (ω_n ≈ 53 rad/s laterally,
//!   26 rad/s along z, far below the 1 kHz loop). In contact the planners do not lower the
//!   stiffness, they move the set-point: along the hole axis it is held push/K_z beyond the tip
//!   (a programmed force, whatever K_z is), laterally on the chamfer it follows the tip (an
//!   admittance), in the bore it sits at the mouth's centre (stiff: the wall decides).
//! - Integral 5e5 N/(m·s): a corner ≈ K_I/K_P = 10 rad/s, 5× inside the Routh bound
//!   K_I < K_P K_D / m; clamped to 20 N laterally and 50 N in z (gravity-model error) and frozen
//!   in contact (it would only wind up against the part). z has none in fine motion: what gross
//!   motion learned stays as a bias.
//! - Speeds near the part are impact limits: a stiff contact met at normal speed v by the
//!   reflected mass m peaks at F ≈ v·√(k·m) within ≈ 3 ms, whatever the controller does
//!   (mechanics.md §6: 72 kg on z and 1e8 N/m steel give 85 N per mm/s on a flat face, ≈ 40 N per
//!   mm/s of axial speed on a 45° chamfer; 18 kg laterally give 42 N per mm/s against the wall).

use crate::kinematics::{self, RccGeometry};
use agent_core::config::{ActuatorEncoders, LoopConfig, MotionLimits, TaskGains};
use agent_core::friction::FrictionComp;
use agent_core::law::LawGains;
use nalgebra::Vector3;

/// The guarded approach: fast to the band above the expected contact, slow inside it, contact
/// detected from the agent's own signals (no force sensor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig {
    /// The band: contact is expected from this far above the nominal mouth down to the bottom of
    /// its chamfer (the height calibration's uncertainty plus the stopping distance) \[m\].
    pub band_m: f32,
    /// The guarded speed the contact criteria and the bore's slow moves are sized on \[m/s\]
    /// (0.65 mm/s meets a flat face at ≈ 55–75 N); in the band the set-point's speed is by
    /// where the tip is, below.
    pub speed_m_s: f32,
    /// ... below the face's height, on a chamfer (45°: 0.8 mm/s meets it at ≈ 0.57 mm/s
    /// normal, ≈ 45 N) \[m/s\] ...
    pub chamfer_speed_m_s: f32,
    /// ... on a hole without a chamfer, within `flat_zone_m` of the face's believed height,
    /// where the flat face is met: the calibration tilt's rise across the peg, ≤ 10 mm × 0.5° +
    /// 0.5 mm × 0.5° ≈ 91 µm \[m\]; the impact is v·√(k·m), 82–117 N per mm/s measured,
    /// more where the whole face lands at once (0.3 mm/s: ≈ 25–45 N) \[m/s\] ...
    pub flat_speed_m_s: f32,
    pub flat_zone_m: f32,
    /// ... and in the rest of the band above the chamfer, or without one, where the face is only
    /// if the calibration is off by more than that tilt (0.9 mm/s meets it at ≈ 75–105 N)
    /// \[m/s\] ...
    pub outer_speed_m_s: f32,
    /// ... and below the lowest first contact, where only the bore's wall can be met (at the
    /// tilt's angle: 0.5° turns 3 mm/s into 0.03 mm/s against it) \[m/s\].
    pub below_speed_m_s: f32,
    /// Deceleration from the approach speed down to the band \[m/s²\].
    pub decel_m_s2: f32,
    /// Contact: the tip lags the descending set-point by more than this \[m\] ...
    pub lag_m: f32,
    /// ... or it lags by more than `slow_lag_m` and moves slower than `slow_frac` × the
    /// set-point's speed for `slow_s` \[m, –, s\] ...
    pub slow_lag_m: f32,
    pub slow_frac: f32,
    pub slow_s: f32,
    /// ... once the tip has followed the set-point this far down behind it (before, a tip at
    /// rest overshot the deceleration into the band and waits for its drives to break away:
    /// ≈ 0.3 s at the flat face's speed, with the lag growing past `slow_lag_m`) \[m\] ...
    pub follow_m: f32,
    /// ... or, laterally soft, it moves sideways faster than this (nothing but a contact moves a
    /// soft tip sideways) \[m/s\].
    pub sideways_m_s: f32,
    /// A fast move (gross motion, the approach above the band) whose tip lags by more than this has
    /// hit something: `Collision` \[m\] (at 5e4 N/m, 1 mm is 50 N beyond the tracking lag).
    pub collision_lag_m: f32,
    /// A fast move stopped by an impact: the set-point descends faster than `stop_speed_m_s`
    /// while the tip, which kept up with it before, descends at less than half of that with the
    /// set-point gaining more than `stop_lag_m` on it, for `stop_s` — `Collision` before the spring has taken up the collision's margin (an
    /// impact lasts ≈ 3 ms; a chamfer may then throw the peg on into the bore without any lag)
    /// \[m/s, m, s\].
    pub stop_speed_m_s: f32,
    pub stop_lag_m: f32,
    pub stop_s: f32,
    /// The tip has slid on a chamfer once it is this far sideways from where it entered the band
    /// \[m\] (well above the lateral loop's relaxation as it turns soft).
    pub slid_m: f32,
}

/// On the chamfer or the face: pushing with the programmed force, laterally soft.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactConfig {
    /// The push rises from what the impedance already pushes to the programmed force in this
    /// time \[s\].
    pub force_ramp_s: f32,
    /// Speed governor along the axis before the bore \[m/s\] (a peg that slips off the chamfer's
    /// edge must not hit the bore's wall fast).
    pub speed_m_s: f32,
    /// ... and within this of the chamfer's bottom \[m\] (the tilt moves where the peg's edge
    /// meets it: 10 mm × 0.5° ≈ 87 µm; measured within 20 µm) this speed \[m/s\]: at 0.6 mm/s
    /// that edge's impact peaked at 45–70 N.
    pub ridge_zone_m: f32,
    pub ridge_speed_m_s: f32,
    /// Lateral stiffness toward the nominal axis \[N/m\] ...
    pub soft_xy_n_per_m: f32,
    /// ... with the x-y set-point following the tip no faster than this \[m/s\] (a chamfer slides the
    /// peg inward, it does not throw it against the far wall).
    pub lateral_speed_m_s: f32,
    /// Dropped into the bore: the tip is this far below where it touched \[m\], going down and
    /// sideways slower than `settled_sideways` \[m/s\] for `dropped_s` \[s\]; at the latest it is
    /// in the bore `entry_below_contact_m` below the lowest place the chamfer's corner can be
    /// (band + chamfer depth) \[m\].
    pub entry_drop_m: f32,
    pub settled_sideways_m_s: f32,
    pub dropped_s: f32,
    pub entry_below_contact_m: f32,
    /// Stuck: the tip gets less than this deeper ... \[m\] (a distance, not a rate: the rate is
    /// noisy and a chattering contact makes it more so)
    pub stuck_progress_m: f32,
    /// ... in this long: the search starts, or "hole not found" \[s\].
    pub stuck_s: f32,
}

/// In the bore: the mouth's centre, the tilt estimate, the insertion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoreConfig {
    /// Insertion speed (the governor of the push) \[m/s\].
    pub speed_m_s: f32,
    /// Deceleration to the programmed depth \[m/s²\].
    pub decel_m_s2: f32,
    /// Near the mouth the insertion speed is at most this × the depth \[1/s\]: the tilt servo
    /// (gain `tilt_gain_per_s`) keeps the relative tilt times the depth — what decides two-point
    /// contact — shrinking only while the depth grows slower than that gain × the depth.
    pub entry_rate_per_s: f32,
    /// Probe across the mouth after sliding in off the chamfer: only after a slide longer than
    /// this \[m\] ...
    pub probe_min_slide_m: f32,
    /// ... at this set-point speed \[m/s\] (≈ 13 N against the far wall at 18 kg) ...
    pub probe_speed_m_s: f32,
    /// ... the far wall when the tip falls behind by this beyond the servo's own lag \[m\] ...
    pub probe_block_m: f32,
    /// ... or after this far \[m\].
    pub probe_max_m: f32,
    /// The push while probing (the tip held at its depth) \[N\].
    pub probe_push_n: f32,
    /// The wrist is asked to turn at gain × the estimated relative tilt \[1/s\] ...
    pub tilt_gain_per_s: f32,
    /// ... once the tip is at least this far below the wrist's centre (the estimate is the
    /// lateral offset over the lever: a 0.3 µm count over 0.5 mm is 6e-4 rad of noise, a tenth
    /// of the tilts that reach two-point contact by 1 mm at the smallest clearances, 7 µm) \[m\].
    pub tilt_min_lever_m: f32,
    /// Jammed: less than `progress_m` of depth in `jam_s` at the programmed force \[m, s\].
    pub progress_m: f32,
    pub jam_s: f32,
    /// Wedged: after `relief_after_s` without progress the push is taken off for `relief_s`
    /// (repeatedly, every `relief_after_s + relief_s`), so the wrist can turn the hole the
    /// wedge holds — the wrist's drives cannot beat the friction of a pushed two-point contact.
    pub relief_after_s: f32,
    pub relief_s: f32,
}

/// The cone sweep for a peg stuck on the chamfer's lower ridge: the wrist sweeps the hole's axis
/// around cones of these half-angles while the peg is pushed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConeConfig {
    pub enabled: bool,
    /// Half-angles of the cones, in order \[rad\] (each covers the tilts within the chamfer's
    /// tolerance, ≈ 0.1°, of it).
    pub half_angles_rad: [f32; 2],
    /// One turn around a cone takes this long \[s\] (the peg must slide r·θ while the sweep
    /// passes the right direction).
    pub period_s: f32,
    /// The rate the wrist is asked to tilt at onto a cone \[rad/s\].
    pub radial_rate_rad_s: f32,
}

/// The tilt-and-slide search (mechanics.md §6): for a peg that rests on the face (no chamfer, a
/// lateral error beyond the clearance) or is stuck on the chamfer's lower ridge (a tilted peg the
/// chamfer centred off the axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchConfig {
    /// Off: a peg stuck on the face ends "hole not found" at once (after the retract).
    pub enabled: bool,
    /// Back off this far along the axis before tilting (the rim rises r·β when the hole tilts) \[m\].
    pub lift_m: f32,
    /// The hole's tilt β \[rad\] and the rate the wrist is asked to tilt and right it at \[rad/s\].
    pub tilt_rad: f32,
    pub tilt_rate_rad_s: f32,
    pub right_rate_rad_s: f32,
    /// The peg is moved this far away from the leading corner before it goes down: from the face
    /// (the hole may be anywhere within the lateral uncertainty) and from the chamfer's ridge
    /// (the mouth is within r·θ of it) \[m\].
    pub offset_face_m: f32,
    pub offset_ridge_m: f32,
    /// Set-point limits of the moves between steps.
    pub move_limits: MotionLimits,
    /// The descent to the face: at the flat face's guarded speed up to this above the stuck
    /// point's height (the calibration tilt's rise across the peg, 10 mm × 0.5° ≈ 87 µm) \[m\],
    /// above it that speed plus this × the height above \[1/s\].
    pub descend_band_m: f32,
    pub descend_grade_per_s: f32,
    /// Touch: the tip lags the descending set-point by this \[m\] (5 N: the descent starts from
    /// rest, and the drives' breakaway lags by a few N's worth before the feed-forward carries
    /// their friction).
    pub touch_m: f32,
    /// The push while sliding and righting \[N\] (what the slide pushed when the z bias carried
    /// ≈ 6 N of drive friction on top of 8 N).
    pub push_n: f32,
    /// The slide's speed \[m/s\], and the most the lateral set-point may push ahead of the tip
    /// \[N\] (above the contact's and the drives' friction, far below a throw at the wall).
    pub slide_speed_m_s: f32,
    pub slide_force_n: f32,
    /// The axial push's speed governor while sliding \[m/s\]: the edge riding over the rim
    /// lets the peg down, and what stops it next is an impact (0.4 mm/s: ≈ 55 N).
    pub slide_descent_m_s: f32,
    /// While sliding, the axial set-point stays above this below the touch point \[m\] (more
    /// than `drop_m`: the drop is seen; less than the leaning bore's wall below the rim).
    pub slide_floor_m: f32,
    /// The corner has dropped into the mouth when the tip is this far below where it touched \[m\]
    /// (at the slide's governed descent a corner can reach the far wall 55 µm down).
    pub drop_m: f32,
    /// The far wall: the tip falls behind the slide by this beyond the servo's lag \[m\] while its
    /// sideways speed is below `slide_block_frac` × the slide speed for `slide_block_s` \[s\].
    pub slide_block_m: f32,
    pub slide_block_frac: f32,
    pub slide_block_s: f32,
    /// Pressed toward the far wall while the hole is righted \[N\].
    pub press_n: f32,
    /// The slide gives up this far past the offset: the hole is not within reach \[m\].
    pub reach_m: f32,
    /// Giving up, the wrist is asked level and given this long to settle onto it before the
    /// safe stop holds the pose \[s\].
    pub level_settle_s: f32,
}

/// When the insertion is complete.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndDetection {
    /// Depth counts as reached within this of the target \[m\].
    pub depth_tolerance_m: f32,
    /// Settled: speed along the axis below this \[m/s\] ...
    pub settle_speed_m_s: f32,
    /// ... for this long \[s\].
    pub settle_s: f32,
    /// A safe stop backs off this far along the hole axis, out of the part \[m\], at these limits.
    pub retract_m: f32,
    pub retract_limits: MotionLimits,
}

/// Everything the 3-RCC agent needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RccAgentConfig {
    /// Nominal geometry (the true calibration errors are unknown to the agent).
    pub geometry: RccGeometry,
    /// The loop's parameters. Encoders: `zero_m` is the limb length at count 0 (the stroke
    /// start, 0.25 m); gains in the task frame (x, y lateral, z hole axis); the velocity limit
    /// is on the tip speed \[m/s\].
    pub control: LoopConfig,
    /// Set-point limits in gross motion \[m/s, m/s²\].
    pub gross_limits: MotionLimits,
    /// Set-point limits of the descent along the hole axis, down to the guard band.
    pub approach_limits: MotionLimits,
    /// Set-point limits of the controlled stop at the programmed depth.
    pub stop_limits: MotionLimits,
    /// Pre-mate point: this far above the hole mouth along its axis \[m\] (at least the switch
    /// distance + 2 mm is used: the descent's accelerations are fed forward, it needs no run-up).
    pub approach_height_m: f32,
    /// Descend once the tip is within this of the pre-mate point \[m\] ...
    pub premate_tolerance_m: f32,
    /// ... and slower than this \[m/s\].
    pub premate_speed_m_s: f32,
    /// World-frame height of the base origin \[m\] (0.38).
    pub base_height_m: f32,
    /// Peg length from the platform centre to the tip face \[m\] (0.08).
    pub peg_length_m: f32,
    /// Nominal peg radius \[m\] and radial clearance of the fit \[m\] (Ø20 H7/g6 at mean
    /// tolerance); the hole's chamfer depth along the axis (0 without one) \[m\].
    pub peg_radius_m: f32,
    pub radial_clearance_m: f32,
    pub chamfer_depth_m: f32,
    /// Moving mass carried against gravity (platform + peg) \[kg\].
    pub moving_mass_kg: f32,
    /// Inertia each actuator reflects onto its limb axis \[kg\].
    pub reflected_mass_kg: f32,
    /// The task-space mass at the working pose (x, y, z) \[kg\] of the rotor's and the ball
    /// screw's reflected mass (`DRIVE_INERTIA_MASS_KG`; the gains are sized on the rotor's
    /// `reflected_mass_kg`): the set-point's acceleration is fed forward with it where the
    /// set-point is a smooth move (gross motion, the approach),
    /// so the tip does not lag by m·a/K (0.7 mm at 0.5 m/s² along z) and the integral, learning
    /// only while cruising, need not make up for it.
    pub task_mass_kg: [f32; 3],
    /// The set-point cruises (see `LawGains::learn_rate`) above this speed \[m/s\] (where the
    /// friction feed-forward carries the drives' Coulomb friction whole: a guarded descent is not
    /// cruising, the part may be under it) and below this acceleration \[m/s²\].
    pub cruise_min_speed_m_s: f32,
    pub cruise_max_accel_m_s2: f32,
    pub guard: GuardConfig,
    pub contact: ContactConfig,
    pub bore: BoreConfig,
    pub cone: ConeConfig,
    pub search: SearchConfig,
    pub end: EndDetection,
    /// Gross motion longer than this is a `Timeout` \[s\].
    pub gross_timeout_s: f32,
    /// Fine motion longer than this is a `Timeout` \[s\].
    pub fine_timeout_s: f32,
}

/// Gravity \[m/s²\].
pub const G: f32 = 9.81;

/// The working pose the default gains are sized at (base frame) \[m\].
pub const WORKING_POSE: [f32; 3] = [0.0, 0.0, 0.30];

/// Task-space reflected mass diag(J_tᵀ diag(m_a) J_t) + m_p at `p` (base axes; the task axes
/// of the reference cell are the same up to sign) \[kg\]. Falls back to m_a + m_p if the pose is
/// outside the workspace.
pub fn task_mass(g: &RccGeometry, p: &Vector3<f32>, m_act: f32, m_platform: f32) -> [f32; 3] {
    match kinematics::jacobian(g, p) {
        Ok(j) => {
            let mut m = [m_platform; 3];
            for (k, mk) in m.iter_mut().enumerate() {
                let col = j.column(k);
                *mk += m_act * col.norm_squared();
            }
            m
        }
        Err(_) => [m_act + m_platform; 3],
    }
}

/// The leg-axis mass the drive's rotor and ball screw reflect, (2.09e-5 + 1.5e-5) kg·m² ×
/// (2π / 5 mm)² \[kg\]: the acceleration feed-forward's (the gains are sized on the rotor's
/// 33 kg alone).
pub const DRIVE_INERTIA_MASS_KG: f32 = 56.7;

/// The rate the z integral learns the gravity model's error at, while cruising \[N/(m·s)\]: the
/// gross-motion PID's K_I (a corner at K_I/K_P = 10 rad/s, learned within the pre-mate move's
/// and the approach's cruises).
pub const WEIGHT_LEARN_N_PER_M_S: f32 = 5.0e5;

const fn limits(v_max: f32, a_max: f32) -> MotionLimits {
    MotionLimits { v_max, a_max }
}

impl Default for RccAgentConfig {
    fn default() -> Self {
        let geometry = RccGeometry::REFERENCE;
        let moving_mass_kg = 3.0;
        let reflected_mass_kg = 33.0;
        let p = Vector3::new(WORKING_POSE[0], WORKING_POSE[1], WORKING_POSE[2]);
        let m_eq = task_mass(&geometry, &p, reflected_mass_kg, moving_mass_kg);
        let zeta = 1.0;
        let pid = TaskGains::with_damping_ratio([5.0e4; 3], [5.0e5; 3], m_eq, zeta);
        let impedance = TaskGains::with_damping_ratio([5.0e4; 3], [5.0e5, 5.0e5, 0.0], m_eq, zeta);
        let mut control = LoopConfig::reference(
            ActuatorEncoders::reference(0.25),
            LawGains {
                pid,
                impedance,
                integral_limit: [20.0, 20.0, 50.0],
                learn_rate: [0.0, 0.0, WEIGHT_LEARN_N_PER_M_S],
            },
            0.25,
        );
        // The feed-forward acts on the set-point's (noise-free) velocity, so its Coulomb term
        // may saturate early: at the flat face's 0.3 mm/s it carries 90 % of the drive friction
        // and the slow descent does not stick and lurch (at a 0.5 mm/s scale, 54 %: the tip
        // stopped where the set-point slowed to it, and the P term needed a contact's lag).
        control.friction = FrictionComp {
            velocity_scale_m_s: 2.0e-4,
            ..FrictionComp::default()
        };
        Self {
            geometry,
            control,
            gross_limits: limits(0.1, 1.0),
            approach_limits: limits(0.02, 0.2),
            stop_limits: limits(0.005, 0.2),
            approach_height_m: 0.012,
            premate_tolerance_m: 5.0e-4,
            premate_speed_m_s: 5.0e-3,
            base_height_m: 0.38,
            peg_length_m: 0.08,
            peg_radius_m: 9.99325e-3,
            radial_clearance_m: 1.2e-5,
            chamfer_depth_m: 5.0e-4,
            moving_mass_kg,
            reflected_mass_kg,
            task_mass_kg: task_mass(&geometry, &p, DRIVE_INERTIA_MASS_KG, moving_mass_kg),
            cruise_min_speed_m_s: 2.0e-3,
            cruise_max_accel_m_s2: 0.02,
            guard: GuardConfig {
                band_m: 5.0e-4,
                speed_m_s: 6.5e-4,
                chamfer_speed_m_s: 8.0e-4,
                flat_speed_m_s: 3.0e-4,
                flat_zone_m: 1.0e-4,
                outer_speed_m_s: 9.0e-4,
                below_speed_m_s: 3.0e-3,
                decel_m_s2: 0.1,
                lag_m: 3.0e-4,
                slow_lag_m: 5.0e-5,
                slow_frac: 0.6,
                slow_s: 0.005,
                follow_m: 1.0e-5,
                sideways_m_s: 3.0e-4,
                collision_lag_m: 1.0e-3,
                stop_speed_m_s: 3.0e-3,
                stop_lag_m: 1.0e-4,
                stop_s: 0.003,
                slid_m: 1.2e-5,
            },
            contact: ContactConfig {
                force_ramp_s: 0.03,
                speed_m_s: 5.0e-4,
                ridge_zone_m: 6.0e-5,
                ridge_speed_m_s: 3.0e-4,
                soft_xy_n_per_m: 2.0e3,
                lateral_speed_m_s: 4.0e-4,
                entry_drop_m: 5.0e-5,
                settled_sideways_m_s: 3.0e-4,
                dropped_s: 0.02,
                entry_below_contact_m: 2.0e-4,
                stuck_progress_m: 2.0e-5,
                stuck_s: 0.15,
            },
            bore: BoreConfig {
                speed_m_s: 0.025,
                decel_m_s2: 0.2,
                entry_rate_per_s: 5.0,
                probe_min_slide_m: 5.0e-6,
                probe_speed_m_s: 3.0e-4,
                probe_block_m: 6.0e-6,
                probe_max_m: 8.0e-5,
                probe_push_n: 5.0,
                tilt_gain_per_s: 20.0,
                tilt_min_lever_m: 0.5e-3,
                progress_m: 1.0e-4,
                jam_s: 1.2,
                relief_after_s: 0.1,
                relief_s: 0.15,
            },
            cone: ConeConfig {
                enabled: true,
                half_angles_rad: [0.25_f32.to_radians(), 0.45_f32.to_radians()],
                period_s: 3.0,
                radial_rate_rad_s: 0.05,
            },
            search: SearchConfig {
                enabled: true,
                lift_m: 6.0e-4,
                tilt_rad: 0.026,
                tilt_rate_rad_s: 0.15,
                right_rate_rad_s: 0.05,
                offset_face_m: 1.2e-3,
                offset_ridge_m: 3.0e-4,
                move_limits: limits(5.0e-3, 0.1),
                descend_band_m: 1.0e-4,
                descend_grade_per_s: 2.0,
                touch_m: 1.0e-4,
                push_n: 14.0,
                slide_speed_m_s: 1.5e-3,
                slide_force_n: 10.0,
                slide_descent_m_s: 2.5e-4,
                slide_floor_m: 2.5e-4,
                drop_m: 4.0e-5,
                slide_block_m: 1.5e-5,
                slide_block_frac: 0.3,
                slide_block_s: 0.02,
                press_n: 2.0,
                reach_m: 1.2e-3,
                level_settle_s: 0.2,
            },
            end: EndDetection {
                depth_tolerance_m: 5.0e-4,
                settle_speed_m_s: 1.0e-3,
                settle_s: 0.03,
                retract_m: 1.0e-3,
                retract_limits: limits(2.0e-3, 0.05),
            },
            gross_timeout_s: 30.0,
            fine_timeout_s: 30.0,
        }
    }
}

impl RccAgentConfig {
    /// True if every parameter is usable (finite, positive where it must be).
    pub fn is_valid(&self) -> bool {
        let pos = |v: f32| v.is_finite() && v > 0.0;
        let nonneg = |v: f32| v.is_finite() && v >= 0.0;
        let frac = |v: f32| v.is_finite() && v > 0.0 && v < 1.0;
        let (g, c, b, s, e) = (
            &self.guard,
            &self.contact,
            &self.bore,
            &self.search,
            &self.end,
        );
        self.control.is_valid()
            && self.gross_limits.is_valid()
            && self.approach_limits.is_valid()
            && self.stop_limits.is_valid()
            && [
                self.approach_height_m,
                self.premate_tolerance_m,
                self.premate_speed_m_s,
                self.base_height_m,
                self.peg_radius_m,
                self.radial_clearance_m,
                self.gross_timeout_s,
                self.fine_timeout_s,
            ]
            .into_iter()
            .all(pos)
            && self.peg_length_m.is_finite()
            && nonneg(self.chamfer_depth_m)
            && nonneg(self.moving_mass_kg)
            && self.task_mass_kg.into_iter().all(nonneg)
            && pos(self.cruise_min_speed_m_s)
            && pos(self.cruise_max_accel_m_s2)
            && [
                g.speed_m_s,
                g.chamfer_speed_m_s,
                g.flat_speed_m_s,
                g.flat_zone_m,
                g.outer_speed_m_s,
                g.below_speed_m_s,
                g.decel_m_s2,
                g.lag_m,
                g.slow_lag_m,
                g.slow_s,
                g.follow_m,
                g.sideways_m_s,
                g.collision_lag_m,
                g.stop_speed_m_s,
                g.stop_lag_m,
                g.stop_s,
            ]
            .into_iter()
            .all(pos)
            && nonneg(g.band_m)
            && frac(g.slow_frac)
            && [
                c.force_ramp_s,
                c.speed_m_s,
                c.ridge_zone_m,
                c.ridge_speed_m_s,
                c.lateral_speed_m_s,
                c.entry_drop_m,
                c.settled_sideways_m_s,
                c.dropped_s,
                c.entry_below_contact_m,
                c.stuck_progress_m,
                c.stuck_s,
            ]
            .into_iter()
            .all(pos)
            && nonneg(c.soft_xy_n_per_m)
            && [
                b.speed_m_s,
                b.decel_m_s2,
                b.entry_rate_per_s,
                b.probe_speed_m_s,
                b.probe_block_m,
                b.probe_max_m,
                b.tilt_min_lever_m,
                b.progress_m,
                b.jam_s,
                b.relief_after_s,
                b.relief_s,
            ]
            .into_iter()
            .all(pos)
            && nonneg(b.probe_min_slide_m)
            && nonneg(b.probe_push_n)
            && nonneg(b.tilt_gain_per_s)
            && s.move_limits.is_valid()
            && [
                s.lift_m,
                s.tilt_rad,
                s.tilt_rate_rad_s,
                s.right_rate_rad_s,
                s.offset_face_m,
                s.offset_ridge_m,
                s.descend_band_m,
                s.descend_grade_per_s,
                s.slide_descent_m_s,
                s.touch_m,
                s.slide_speed_m_s,
                s.drop_m,
                s.slide_block_m,
                s.slide_block_s,
                s.reach_m,
                s.level_settle_s,
                s.slide_force_n,
                s.slide_floor_m,
            ]
            .into_iter()
            .all(pos)
            && self.cone.half_angles_rad.into_iter().all(nonneg)
            && pos(self.cone.period_s)
            && pos(self.cone.radial_rate_rad_s)
            && nonneg(s.push_n)
            && nonneg(s.press_n)
            && frac(s.slide_block_frac)
            && [
                e.depth_tolerance_m,
                e.settle_speed_m_s,
                e.settle_s,
                e.retract_m,
            ]
            .into_iter()
            .all(pos)
            && e.retract_limits.is_valid()
    }
}
