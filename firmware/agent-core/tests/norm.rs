//! agent-core's norm helpers give nalgebra's bits (the FPU root changes the speed, not the result).
use agent_core::{norm, try_normalize};
use nalgebra::Vector3;
use proptest::prelude::*;

fn vector() -> impl Strategy<Value = Vector3<f32>> {
    prop::array::uniform3(-1.0e3f32..1.0e3).prop_map(Vector3::from)
}

proptest! {
    #[test]
    fn norm_is_nalgebras(v in vector()) {
        prop_assert_eq!(norm(&v).to_bits(), v.norm().to_bits());
    }

    #[test]
    fn try_normalize_is_nalgebras(v in vector(), min in 0.0f32..10.0) {
        let ours = try_normalize(&v, min).map(|u| u.map(f32::to_bits));
        let theirs = v.try_normalize(min).map(|u| u.map(f32::to_bits));
        prop_assert_eq!(ours, theirs);
    }
}

#[test]
fn degenerate_vectors_behave_as_nalgebras() {
    assert!(try_normalize(&Vector3::zeros(), 1.0e-6).is_none());
    let nan = Vector3::new(f32::NAN, 0.0, 0.0);
    assert_eq!(
        try_normalize(&nan, 1.0e-6).is_some(),
        nan.try_normalize(1.0e-6).is_some()
    );
}
