//! 3-CPU: every error path of the kinematics (typed errors, never NaN).
mod kin_support;
use firmware_cpu::kinematics::{self as k, CpuGeometry, KinError};
use kin_support as r;
use nalgebra::{Matrix3, Vector3};

const G: CpuGeometry = CpuGeometry::REFERENCE;

fn rot(axis: [f64; 3], deg: f64) -> Matrix3<f32> {
    r::to32(&r::expm(
        &(Vector3::from(axis).normalize() * deg.to_radians()),
    ))
}

#[test]
fn non_finite_inputs() {
    for bad in [f32::NAN, f32::INFINITY] {
        let mut m = Matrix3::identity();
        m.m12 = bad;
        assert_eq!(k::inverse(&G, &m), Err(KinError::NonFinite));
        assert_eq!(k::inverse_any(&G, &m), Err(KinError::NonFinite));
        assert_eq!(k::check_workspace(&G, &m), Err(KinError::NonFinite));
        assert_eq!(
            k::actuator_forces(&G, &m, &Vector3::zeros()),
            Err(KinError::NonFinite)
        );
        let i = Matrix3::identity();
        assert_eq!(
            k::actuator_forces(&G, &i, &Vector3::new(0.0, bad, 0.0)),
            Err(KinError::NonFinite)
        );
        assert_eq!(k::forward(&G, &[0.15, bad, 0.15]), Err(KinError::NonFinite));
        assert_eq!(
            k::forward_warm(&G, &[0.15; 3], &m),
            Err(KinError::NonFinite)
        );
        assert_eq!(
            k::forward_warm(&G, &[bad, 0.15, 0.15], &i),
            Err(KinError::NonFinite)
        );
    }
}

#[test]
fn not_a_rotation() {
    let scaled = Matrix3::identity() * 1.01;
    let reflect = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    let sheared = Matrix3::new(1.0, 0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    for m in [scaled, reflect, sheared, Matrix3::zeros()] {
        assert_eq!(k::inverse(&G, &m), Err(KinError::NotARotation), "{m:?}");
        assert_eq!(k::check_workspace(&G, &m), Err(KinError::NotARotation));
    }
}

#[test]
fn outside_the_ball() {
    for (axis, deg) in [
        ([1.0, 0.0, 0.0], 31.0),
        ([0.0, 1.0, -1.0], 45.0),
        ([1.0, 2.0, 3.0], 179.0),
    ] {
        assert_eq!(
            k::inverse(&G, &rot(axis, deg)),
            Err(KinError::OutsideWorkspace)
        );
    }
    // The slides of a 35° pose have a working-mode DK, but it is outside the ball.
    let a = k::inverse_any(&G, &rot([0.0, 0.0, 1.0], 35.0)).unwrap();
    assert_eq!(k::forward(&G, &a), Err(KinError::OutsideWorkspace));
}

#[test]
fn singular_near_the_60_degree_orientation() {
    // With a 60° ball, 55° about (1,1,1)/√3 is inside the ball but below the det floor.
    let g = CpuGeometry {
        ball_max: 60f32.to_radians(),
        stroke: (0.0, 1.0),
        ..G
    };
    let m = rot([1.0, 1.0, 1.0], 55.0);
    assert_eq!(k::check_workspace(&g, &m), Err(KinError::Singular));
    assert_eq!(k::inverse(&g, &m), Err(KinError::Singular));
    assert_eq!(
        k::actuator_forces(&g, &m, &Vector3::new(1.0, 0.0, 0.0)),
        Err(KinError::Singular)
    );
    // Exactly singular: the Newton matrix cannot be inverted.
    let s = rot([1.0, 1.0, 1.0], 60.0);
    let a = k::inverse_any(&g, &s).unwrap();
    assert!(k::forward_warm(&g, &a, &s).is_err());
}

#[test]
fn stroke_limits() {
    let g = CpuGeometry {
        stroke: (0.14, 0.16),
        ..G
    };
    // 10° about z moves a₁ = c + d sin γ·cos β to 0.167.
    assert_eq!(
        k::inverse(&g, &rot([0.0, 0.0, 1.0], 10.0)),
        Err(KinError::StrokeLimit { leg: 0 })
    );
    assert_eq!(
        k::forward(&G, &[0.15, 0.22, 0.15]),
        Err(KinError::StrokeLimit { leg: 1 })
    );
    assert_eq!(
        k::forward_warm(&G, &[0.15, 0.15, 0.05], &Matrix3::identity()),
        Err(KinError::StrokeLimit { leg: 2 })
    );
}

#[test]
fn no_dk_solution() {
    // k = (0.55, 0.55, −0.55): the quadratic in cos²β has no real root.
    let a = [0.095, 0.095, 0.205];
    assert_eq!(k::forward(&G, &a), Err(KinError::NoSolution));
    // |k| > 1 with a loose stroke.
    let g = CpuGeometry {
        stroke: (0.0, 1.0),
        ..G
    };
    assert_eq!(
        k::forward(&g, &[0.3, 0.15, 0.15]),
        Err(KinError::NoSolution)
    );
}

#[test]
fn newton_from_bad_guesses() {
    let a = k::inverse(&G, &rot([1.0, -1.0, 0.5], 20.0)).unwrap();
    // A guess in another assembly mode (170° away) ends outside the ball or not converged: a typed
    // error either way.
    let far = rot([0.3, 1.0, 0.0], 170.0);
    let res = k::forward_warm(&G, &a, &far);
    assert!(
        matches!(
            res,
            Err(KinError::OutsideWorkspace | KinError::NotConverged | KinError::Singular)
        ),
        "{res:?}"
    );
    // A guess at gimbal lock (β = 90°): J_s·T is singular there.
    let lock = r::to32(&r::ry(std::f64::consts::FRAC_PI_2));
    assert_eq!(k::forward_warm(&G, &a, &lock), Err(KinError::Singular));
}

#[test]
fn newton_not_converged() {
    // Slides near the edge of solvability from a far guess: six iterations are not enough.
    let g = CpuGeometry {
        stroke: (0.0, 1.0),
        ball_max: 3.0,
        det_min: -1.0,
        ..G
    };
    let a = k::inverse_any(&g, &rot([1.0, 1.0, 1.0], 59.0)).unwrap();
    let res = k::forward_warm(&g, &a, &Matrix3::identity());
    assert_eq!(res, Err(KinError::NotConverged));
}

#[test]
fn errors_display() {
    assert!(format!("{}", KinError::StrokeLimit { leg: 0 }).contains('1'));
}
