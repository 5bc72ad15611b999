//! The `cell kin` and `cell map` commands, run as a user would (the built binary), checked against
//! independent f64 formulas of mechanics.md §1–2 and the spec's test vector.
use serde_json::Value;
use std::process::Command;

fn cell(args: &[&str]) -> (i32, Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_cell"))
        .args(args)
        .output()
        .expect("run cell");
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let v: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"));
    (out.status.code().unwrap_or(-1), v)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}
fn vec3(v: &Value) -> [f64; 3] {
    [f(&v[0]), f(&v[1]), f(&v[2])]
}

/// 3-RCC limb lengths, f64, legs at 90°, 210°, 330°.
fn rcc_d(e: f64, p: [f64; 3]) -> [f64; 3] {
    let mut d = [0.0; 3];
    for (i, di) in d.iter_mut().enumerate() {
        let th = (90.0 + 120.0 * i as f64).to_radians();
        let s = p[0] * th.cos() + p[1] * th.sin();
        *di = ((s - e).powi(2) + p[2] * p[2]).sqrt();
    }
    d
}

/// 3-CPU slides and det J_s/d³, f64, from the Euler angles in degrees.
fn cpu_a(c: f64, d: f64, deg: [f64; 3]) -> ([f64; 3], f64) {
    let [a, b, g] = deg.map(f64::to_radians);
    let (sa, ca, sb, cb, sg, cg) = (a.sin(), a.cos(), b.sin(), b.cos(), g.sin(), g.cos());
    let r = [
        [cb * cg, -cb * sg, sb],
        [ca * sg + sa * sb * cg, ca * cg - sa * sb * sg, -sa * cb],
        [sa * sg - ca * sb * cg, sa * cg + ca * sb * sg, ca * cb],
    ];
    let det = r[0][0] * r[1][1] * r[2][2] - r[0][2] * r[1][0] * r[2][1];
    ([c - d * r[0][1], c - d * r[1][2], c - d * r[2][0]], det)
}

#[test]
fn rcc_ik_spec_vector() {
    let (code, v) = cell(&["kin", "rcc", "ik", "0", "0", "0.30"]);
    assert_eq!(code, 0, "{v}");
    let o = &v["output"];
    for i in 0..3 {
        assert!((f(&o["d_m"][i]) - 0.360555).abs() < 1e-6);
        assert!((f(&o["phi_deg"][i]) - 56.3099).abs() < 1e-3);
    }
    let rows = [
        [0.0, -0.5547, 0.83205],
        [0.480384, 0.27735, 0.83205],
        [-0.480384, 0.27735, 0.83205],
    ];
    for (i, row) in rows.iter().enumerate() {
        let got = vec3(&o["jacobian"]["rows"][i]);
        for c in 0..3 {
            assert!((got[c] - row[c]).abs() < 1e-5);
        }
    }
    assert!((f(&o["jacobian"]["cond"]) - 2.1213).abs() < 1e-3);
    assert_eq!(o["safe"], Value::Bool(true));
    assert_eq!(v["machine"], "rcc");
}

#[test]
fn rcc_ik_with_negative_arguments_and_dk_round_trip() {
    let (code, v) = cell(&["kin", "rcc", "ik", "0.01", "-0.02", "0.31"]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(vec3(&v["input"]["p_m"]), [0.01, -0.02, 0.31]);
    let want = rcc_d(0.2, [0.01, -0.02, 0.31]);
    let d = vec3(&v["output"]["d_m"]);
    for i in 0..3 {
        assert!((d[i] - want[i]).abs() < 1e-6);
    }
    let args: Vec<String> = want.iter().map(|x| format!("{x}")).collect();
    let (code, v) = cell(&["kin", "rcc", "dk", &args[0], &args[1], &args[2]]);
    assert_eq!(code, 0, "{v}");
    let p = vec3(&v["output"]["p_m"]);
    for (got, want) in p.iter().zip([0.01, -0.02, 0.31]) {
        assert!((got - want).abs() < 1e-6, "{p:?}");
    }
}

#[test]
fn rcc_geometry_override() {
    let (code, v) = cell(&[
        "kin", "rcc", "ik", "0", "0", "0.3", "--a", "0.35", "--b", "0.1",
    ]);
    assert_eq!(code, 0, "{v}");
    assert!((f(&v["geometry"]["e_m"]) - 0.25).abs() < 1e-6);
    assert!((f(&v["output"]["d_m"][0]) - (0.25f64.powi(2) + 0.09).sqrt()).abs() < 1e-6);
}

#[test]
fn rcc_unreachable_and_unsafe() {
    // Limb 1 would lean outward: unreachable in the working mode.
    let (code, v) = cell(&["kin", "rcc", "ik", "0.3", "0", "0.3"]);
    assert_ne!(code, 0);
    assert_eq!(v["error"]["kind"], "OutsideWorkspace");
    // Lengths with no pose.
    let (code, v) = cell(&["kin", "rcc", "dk", "0.25", "0.5", "0.5"]);
    assert_ne!(code, 0);
    assert_eq!(v["error"]["kind"], "NoSolution");
    let (code, v) = cell(&["kin", "rcc", "ik", "NaN", "0", "0.3"]);
    assert_ne!(code, 0);
    assert_eq!(v["error"]["kind"], "NonFinite");
    // Reachable but beyond the stroke: a result, flagged unsafe.
    let (code, v) = cell(&["kin", "rcc", "ik", "0", "0", "0.6"]);
    assert_eq!(code, 0);
    assert_eq!(v["output"]["safe"], Value::Bool(false));
    assert_eq!(v["output"]["violation"]["kind"], "StrokeLimit");
    assert_eq!(v["output"]["violation"]["leg"], 1);
}

#[test]
fn cpu_ik_and_dk_round_trip() {
    let (code, v) = cell(&["kin", "cpu", "ik", "10", "-20", "5"]);
    assert_eq!(code, 0, "{v}");
    let (want, det) = cpu_a(0.15, 0.10, [10.0, -20.0, 5.0]);
    let o = &v["output"];
    let a = vec3(&o["a_m"]);
    for i in 0..3 {
        assert!((a[i] - want[i]).abs() < 1e-7);
    }
    assert!((f(&o["jacobian"]["det_over_d3"]) - det).abs() < 1e-6);
    assert!((f(&o["jacobian"]["det"]) - det * 1e-3).abs() < 1e-8);
    assert!((f(&o["euler_rad"][1]) - (-20f64).to_radians()).abs() < 1e-6);
    assert_eq!(o["safe"], Value::Bool(true));
    let args: Vec<String> = want.iter().map(|x| format!("{x}")).collect();
    let (code, v) = cell(&["kin", "cpu", "dk", &args[0], &args[1], &args[2]]);
    assert_eq!(code, 0, "{v}");
    let e = vec3(&v["output"]["euler_deg"]);
    for (got, want) in e.iter().zip([10.0, -20.0, 5.0]) {
        assert!((got - want).abs() < 1e-3, "{e:?}");
    }
}

#[test]
fn cpu_home_override_and_errors() {
    let (code, v) = cell(&[
        "kin", "cpu", "ik", "0", "0", "0", "--c", "0.2", "--d", "0.05",
    ]);
    assert_eq!(code, 0, "{v}");
    assert_eq!(vec3(&v["output"]["a_m"]), [0.2, 0.2, 0.2]);
    assert!((f(&v["output"]["jacobian"]["det"]) - 0.05f64.powi(3)).abs() < 1e-9);
    // Outside the 30° ball: a result, flagged unsafe.
    let (code, v) = cell(&["kin", "cpu", "ik", "-40", "0", "0"]);
    assert_eq!(code, 0);
    assert_eq!(v["output"]["safe"], Value::Bool(false));
    assert_eq!(v["output"]["violation"]["kind"], "OutsideWorkspace");
    // Slides with no orientation.
    let (code, v) = cell(&["kin", "cpu", "dk", "0.095", "0.095", "0.205"]);
    assert_ne!(code, 0);
    assert_eq!(v["error"]["kind"], "NoSolution");
    let (code, v) = cell(&["kin", "cpu", "ik", "inf", "0", "0"]);
    assert_ne!(code, 0);
    assert_eq!(v["error"]["kind"], "NonFinite");
}

#[test]
fn maps_are_written() {
    let dir = std::env::temp_dir().join(format!("cell-map-test-{}", std::process::id()));
    for (machine, stem) in [("rcc", "rcc_map"), ("cpu", "cpu_map")] {
        let (code, v) = cell(&[
            "map",
            machine,
            "--out",
            dir.to_str().unwrap(),
            "--res",
            "40",
        ]);
        assert_eq!(code, 0, "{v}");
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("safe-set boundary"));
        assert!(v["stats"]["safe_cells"].as_u64().unwrap() > 100);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
