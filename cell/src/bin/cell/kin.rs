//! `cell kin ...`: query the kinematic models of both machines (the firmware's f32 code) and print
//! one JSON object: inputs, outputs in SI (angles also in degrees), Jacobian rows, determinant and
//! condition number, and whether the pose is in the safe workspace. An input the machine cannot
//! reach, or a geometry that is no machine, prints a JSON error object and exits with status 1;
//! a geometry flag outside its range is a usage error (exit 1).
use crate::args;
use crate::error::CliError;
use crate::stdio;
use clap::{Args, Subcommand};
use firmware_cpu::kinematics::{self as cpu, CpuGeometry};
use firmware_rcc::kinematics::{self as rcc, RccGeometry};
use nalgebra::{Matrix3, Vector3};
use serde_json::{Value, json};
use std::process::ExitCode;

#[derive(Subcommand)]
pub enum KinCmd {
    /// The 3-RCC translational platform (carries the peg); base frame, metres.
    #[command(subcommand)]
    Rcc(RccCmd),
    /// The 3-CPU spherical wrist (carries the hole part); R = Rx(α) Ry(β) Rz(γ).
    #[command(subcommand)]
    Cpu(CpuCmd),
}

#[derive(Subcommand)]
pub enum RccCmd {
    /// Inverse kinematics of the platform position X Y Z (m, base frame).
    Ik {
        #[arg(allow_hyphen_values = true)]
        x: f32,
        #[arg(allow_hyphen_values = true)]
        y: f32,
        #[arg(allow_hyphen_values = true)]
        z: f32,
        #[command(flatten)]
        geo: RccGeo,
    },
    /// Direct kinematics of the limb lengths D1 D2 D3 (m).
    Dk {
        #[arg(allow_hyphen_values = true)]
        d1: f32,
        #[arg(allow_hyphen_values = true)]
        d2: f32,
        #[arg(allow_hyphen_values = true)]
        d3: f32,
        #[command(flatten)]
        geo: RccGeo,
    },
}

#[derive(Subcommand)]
pub enum CpuCmd {
    /// Inverse kinematics of the Euler angles ALPHA BETA GAMMA (degrees).
    Ik {
        #[arg(allow_hyphen_values = true)]
        alpha: f32,
        #[arg(allow_hyphen_values = true)]
        beta: f32,
        #[arg(allow_hyphen_values = true)]
        gamma: f32,
        #[command(flatten)]
        geo: CpuGeo,
    },
    /// Direct kinematics of the slides A1 A2 A3 (m).
    Dk {
        #[arg(allow_hyphen_values = true)]
        a1: f32,
        #[arg(allow_hyphen_values = true)]
        a2: f32,
        #[arg(allow_hyphen_values = true)]
        a3: f32,
        #[command(flatten)]
        geo: CpuGeo,
    },
}

/// Geometry overrides of the 3-RCC (the limits stay the reference cell's).
#[derive(Args, Clone, Copy)]
pub struct RccGeo {
    /// Base triangle centre-to-side distance (m), in (0.01, 2]; a − b must exceed 5 mm.
    #[arg(long, default_value_t = RccGeometry::REFERENCE.a, allow_hyphen_values = true,
          value_parser = args::open_closed_f32(0.01, 2.0))]
    pub a: f32,
    /// Platform triangle centre-to-side distance (m), in (0, 2].
    #[arg(long, default_value_t = RccGeometry::REFERENCE.b, allow_hyphen_values = true,
          value_parser = args::open_closed_f32(0.0, 2.0))]
    pub b: f32,
}

/// Geometry overrides of the 3-CPU (the stroke follows c ± 0.6 d).
#[derive(Args, Clone, Copy)]
pub struct CpuGeo {
    /// Slide position at home (m), in (0.01, 2].
    #[arg(long, default_value_t = CpuGeometry::REFERENCE.c, allow_hyphen_values = true,
          value_parser = args::open_closed_f32(0.01, 2.0))]
    pub c: f32,
    /// Distance from the centre of rotation to each U joint (m), in (0.01, 2].
    #[arg(long, default_value_t = CpuGeometry::REFERENCE.d, allow_hyphen_values = true,
          value_parser = args::open_closed_f32(0.01, 2.0))]
    pub d: f32,
}

/// A geometry whose flags are each in range but which is no machine.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// e = a − b too small: at e = 0 the platform gains a rotation freedom.
    #[error("--a {a} − --b {b} = {e} m: must exceed {min} m (at a = b the platform can rotate)")]
    Eccentricity { a: f32, b: f32, e: f32, min: f32 },
}

impl GeometryError {
    /// As JSON, in the shape of the kinematic errors.
    pub fn json(&self) -> Value {
        json!({ "kind": "BadGeometry", "message": self.to_string() })
    }
}

/// Smallest e = a − b of a 3-RCC (as the plant's parameters require).
const E_MIN_M: f32 = 0.005;

impl RccGeo {
    pub fn geometry(self) -> Result<RccGeometry, GeometryError> {
        let g = RccGeometry::with_sides(self.a, self.b);
        if g.e() > E_MIN_M {
            Ok(g)
        } else {
            Err(GeometryError::Eccentricity {
                a: self.a,
                b: self.b,
                e: g.e(),
                min: E_MIN_M,
            })
        }
    }
}

impl CpuGeo {
    pub fn geometry(self) -> CpuGeometry {
        if self.c == CpuGeometry::REFERENCE.c && self.d == CpuGeometry::REFERENCE.d {
            CpuGeometry::REFERENCE
        } else {
            CpuGeometry::with_offsets(self.c, self.d)
        }
    }
}

pub fn run(cmd: KinCmd) -> Result<ExitCode, CliError> {
    let out = match cmd {
        KinCmd::Rcc(RccCmd::Ik { x, y, z, geo }) => {
            rcc_geometry(geo, "ik").and_then(|g| rcc_ik(&g, Vector3::new(x, y, z)))
        }
        KinCmd::Rcc(RccCmd::Dk { d1, d2, d3, geo }) => {
            rcc_geometry(geo, "dk").and_then(|g| rcc_dk(&g, [d1, d2, d3]))
        }
        KinCmd::Cpu(CpuCmd::Ik {
            alpha,
            beta,
            gamma,
            geo,
        }) => cpu_ik(&geo.geometry(), Vector3::new(alpha, beta, gamma)),
        KinCmd::Cpu(CpuCmd::Dk { a1, a2, a3, geo }) => cpu_dk(&geo.geometry(), [a1, a2, a3]),
    };
    let (value, code) = match out {
        Ok(v) => (v, ExitCode::SUCCESS),
        Err(v) => (v, ExitCode::FAILURE),
    };
    let text = serde_json::to_string_pretty(&tidy(value)).unwrap_or_else(|_| "{}".into());
    stdio::print(&format!("{text}\n"))?;
    Ok(code)
}

/// The 3-RCC of the flags, or the JSON error of query `query`.
fn rcc_geometry(geo: RccGeo, query: &str) -> Result<RccGeometry, Value> {
    geo.geometry().map_err(|e| {
        let input = json!({ "a_m": geo.a, "b_m": geo.b });
        error("rcc", query, input, e.json())
    })
}

/// Every number here is an f32 of the firmware model: print its shortest decimal form
/// (0.3, not 0.30000001192092896).
fn tidy(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => n
            .as_f64()
            .and_then(|x| (x as f32).to_string().parse::<f64>().ok())
            .map_or(Value::Null, |x| json!(x)),
        Value::Array(a) => Value::Array(a.into_iter().map(tidy).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, tidy(v))).collect()),
        other => other,
    }
}

fn deg(v: &[f32]) -> Vec<f32> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn rows(m: &Matrix3<f32>) -> Vec<[f32; 3]> {
    (0..3).map(|i| [m[(i, 0)], m[(i, 1)], m[(i, 2)]]).collect()
}

/// 1/inverse condition as a JSON number, `null` where singular.
fn cond(ic: f32) -> Value {
    if ic > 0.0 {
        json!(1.0 / ic)
    } else {
        Value::Null
    }
}

/// A kinematic error as JSON: the variant name, the message, and the leg (1-based) if any.
fn kin_error(kind: String, message: String, leg: Option<u8>) -> Value {
    let kind: String = kind.chars().take_while(|c| c.is_alphanumeric()).collect();
    match leg {
        Some(l) => json!({ "kind": kind, "message": message, "leg": l + 1 }),
        None => json!({ "kind": kind, "message": message }),
    }
}

fn rcc_err(e: rcc::KinError) -> Value {
    let leg = match e {
        rcc::KinError::StrokeLimit { leg } | rcc::KinError::JointLimit { leg } => Some(leg),
        _ => None,
    };
    kin_error(format!("{e:?}"), e.to_string(), leg)
}

fn cpu_err(e: cpu::KinError) -> Value {
    let leg = match e {
        cpu::KinError::StrokeLimit { leg } => Some(leg),
        _ => None,
    };
    kin_error(format!("{e:?}"), e.to_string(), leg)
}

fn error(machine: &str, query: &str, input: Value, e: Value) -> Value {
    json!({ "machine": machine, "query": query, "input": input, "error": e })
}

/// (safe, violation) from a safe-set check.
fn safety(r: Result<(), Value>) -> (bool, Value) {
    match r {
        Ok(()) => (true, Value::Null),
        Err(v) => (false, v),
    }
}

fn rcc_geometry_json(g: &RccGeometry) -> Value {
    json!({
        "a_m": g.a, "b_m": g.b, "e_m": g.e(), "theta0_deg": g.theta0.to_degrees(),
        "stroke_m": [g.stroke.0, g.stroke.1], "rho_max_m": g.rho_ratio * g.e(),
        "phi_limits_deg": [g.phi_limits.0.to_degrees(), g.phi_limits.1.to_degrees()],
        "q_max_m": g.q_max, "inv_cond_min": g.inv_cond_min,
    })
}

/// Everything about a pose p in the working mode: joints, Jacobian, conditioning, safety.
fn rcc_pose(g: &RccGeometry, p: &Vector3<f32>) -> Result<Value, rcc::KinError> {
    let j = rcc::inverse_any(g, p)?;
    let jt = rcc::jacobian(g, p)?;
    let sv = rcc::singular_values_3x3(&jt);
    let ic = rcc::inverse_condition(&jt);
    let (safe, violation) = safety(rcc::check_workspace(g, p).map_err(rcc_err));
    Ok(json!({
        "p_m": [p.x, p.y, p.z],
        "rho_m": (p.x * p.x + p.y * p.y).sqrt(),
        "d_m": j.d, "phi_rad": j.phi, "phi_deg": deg(&j.phi), "q_m": j.q,
        "jacobian": {
            "rows": rows(&jt), "det": jt.determinant(), "singular_values": sv,
            "cond": cond(ic), "inv_cond": ic,
        },
        "safe": safe, "violation": violation,
    }))
}

fn rcc_ik(g: &RccGeometry, p: Vector3<f32>) -> Result<Value, Value> {
    let input = json!({ "p_m": [p.x, p.y, p.z] });
    let pose = rcc_pose(g, &p).map_err(|e| error("rcc", "ik", input.clone(), rcc_err(e)))?;
    Ok(
        json!({ "machine": "rcc", "query": "ik", "geometry": rcc_geometry_json(g), "input": input, "output": pose }),
    )
}

fn rcc_dk(g: &RccGeometry, d: [f32; 3]) -> Result<Value, Value> {
    let input = json!({ "d_m": d });
    let p = rcc::forward_any(g, &d).map_err(|e| error("rcc", "dk", input.clone(), rcc_err(e)))?;
    let mut pose = rcc_pose(g, &p).map_err(|e| error("rcc", "dk", input.clone(), rcc_err(e)))?;
    // The limb lengths themselves may be outside the stroke even where the pose is fine.
    if let Some(leg) = d
        .iter()
        .position(|x| !(*x >= g.stroke.0 && *x <= g.stroke.1))
    {
        pose["safe"] = json!(false);
        pose["violation"] = rcc_err(rcc::KinError::StrokeLimit { leg: leg as u8 });
    }
    Ok(
        json!({ "machine": "rcc", "query": "dk", "geometry": rcc_geometry_json(g), "input": input, "output": pose }),
    )
}

fn cpu_geometry_json(g: &CpuGeometry) -> Value {
    json!({
        "c_m": g.c, "d_m": g.d, "ball_max_deg": g.ball_max.to_degrees(), "det_min": g.det_min,
        "stroke_m": [g.stroke.0, g.stroke.1],
    })
}

fn cpu_pose(g: &CpuGeometry, r: &Matrix3<f32>) -> Result<Value, cpu::KinError> {
    let a = cpu::inverse_any(g, r)?;
    let e = cpu::euler_from_rotation(r);
    let js = cpu::jacobian(g, r);
    let jst = cpu::jacobian_euler(g, &e);
    let ic = cpu::inverse_condition(&js);
    let axis_angle = cpu::orientation_error(r, &Matrix3::identity());
    let (safe, violation) = safety(cpu::check_workspace(g, r).map_err(cpu_err));
    Ok(json!({
        "euler_rad": [e.x, e.y, e.z], "euler_deg": deg(e.as_slice()),
        "rotation": rows(r),
        "rotation_angle_deg": axis_angle.norm().to_degrees(),
        "axis_angle_rad": [axis_angle.x, axis_angle.y, axis_angle.z],
        "a_m": a,
        "jacobian": {
            "rows": rows(&js), "det": js.determinant(), "det_over_d3": cpu::jacobian_det_ratio(r),
            "singular_values": cpu::singular_values_3x3(&js), "cond": cond(ic), "inv_cond": ic,
        },
        "jacobian_euler_rates": { "rows": rows(&jst), "det": jst.determinant() },
        "safe": safe, "violation": violation,
    }))
}

fn cpu_ik(g: &CpuGeometry, e_deg: Vector3<f32>) -> Result<Value, Value> {
    let input = json!({ "euler_deg": [e_deg.x, e_deg.y, e_deg.z] });
    let r = cpu::rotation_from_euler(&e_deg.map(f32::to_radians));
    let pose = cpu_pose(g, &r).map_err(|e| error("cpu", "ik", input.clone(), cpu_err(e)))?;
    Ok(
        json!({ "machine": "cpu", "query": "ik", "geometry": cpu_geometry_json(g), "input": input, "output": pose }),
    )
}

fn cpu_dk(g: &CpuGeometry, a: [f32; 3]) -> Result<Value, Value> {
    let input = json!({ "a_m": a });
    let r = cpu::forward_any(g, &a).map_err(|e| error("cpu", "dk", input.clone(), cpu_err(e)))?;
    let mut pose = cpu_pose(g, &r).map_err(|e| error("cpu", "dk", input.clone(), cpu_err(e)))?;
    if let Some(leg) = a
        .iter()
        .position(|x| !(*x >= g.stroke.0 && *x <= g.stroke.1))
    {
        pose["safe"] = json!(false);
        pose["violation"] = cpu_err(cpu::KinError::StrokeLimit { leg: leg as u8 });
    }
    Ok(
        json!({ "machine": "cpu", "query": "dk", "geometry": cpu_geometry_json(g), "input": input, "output": pose }),
    )
}
