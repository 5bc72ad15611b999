//! The files a run leaves: the paper's figures, the candump log, the trajectory CSV, the whole
//! run as MCAP (Foxglove) and a JSON summary; and the summary printed at the end.

pub mod can_json;
pub mod candump;
pub mod csv;
pub mod fig10;
pub mod fonts;
pub mod foxglove;
pub mod mcap_out;
pub mod palette;
pub mod parts;
pub mod plots;
pub mod scene3d;

use crate::lockstep::RunResult;
use crate::verdict::node_name;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The end-of-run report (what `cell run` prints).
pub fn summary_text(r: &RunResult) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "verdict:            {}", r.verdict);
    let t = &r.truth;
    let _ = writeln!(
        s,
        "plant's truth:      depth {:.3} mm (programmed {:.3} mm), {:.1} µm off the hole axis, {:?}, {:.1} N, at {:.3} s",
        t.depth_m * 1e3,
        r.criteria.programmed_depth_m * 1e3,
        t.lateral_m * 1e6,
        t.contact,
        t.contact_force_n,
        f64::from(t.tick + 1) * f64::from(r.period_us) * 1e-6
    );
    let b = &r.belief;
    let _ = writeln!(
        s,
        "agents' belief:     depth {}, rcc {:?} ({:?}), cpu {:?} ({:?})",
        b.depth_m
            .map_or("?".to_owned(), |d| format!("{:.3} mm", d * 1e3)),
        b.rcc.state,
        b.rcc.fault,
        b.cpu.state,
        b.cpu.fault
    );
    match r.insertion_time_s() {
        Some(t) => {
            let _ = writeln!(s, "insertion time:     {t:.3} s (start → inserted)");
        }
        None => {
            let _ = writeln!(s, "insertion time:     —");
        }
    }
    let _ = writeln!(s, "peak contact force: {:.1} N", r.peak_force_n);
    if let Some(p) = r.final_sample() {
        let _ = writeln!(
            s,
            "final mutual error: x {:+.1} µm, y {:+.1} µm, z {:+.3} mm, tilt {:.3}°, depth {:.3} mm",
            p.tip_task[0] * 1e6,
            p.tip_task[1] * 1e6,
            p.tip_task[2] * 1e3,
            p.tilt_rad.to_degrees(),
            p.depth_m * 1e3
        );
    }
    let _ = writeln!(
        s,
        "missed commands:    rcc {}, cpu {} (late: rcc {}, cpu {})",
        r.missed[0], r.missed[1], r.late[0], r.late[1]
    );
    if let Some((node, tick)) = r.silent {
        let _ = writeln!(
            s,
            "agent {} went silent at {:.3} s",
            node_name(node),
            f64::from(tick) * f64::from(r.period_us) * 1e-6
        );
    }
    if let Some((node, how)) = &r.exited {
        let _ = writeln!(s, "agent {} process exited: {how}", node_name(*node));
    }
    let _ = writeln!(
        s,
        "bus load:           {:.1} % mean ({:.1} % with worst-case stuffing), {:.1} % busiest tick, {:.1} frames/tick (CAN FD 1/5 Mbit/s)",
        r.bus.mean * 100.0,
        r.bus.mean_worst_case * 100.0,
        r.bus.peak_tick * 100.0,
        r.bus.frames_per_tick
    );
    let _ = writeln!(
        s,
        "simulated:          {} ticks ({:.3} s)",
        r.ticks_run,
        f64::from(r.ticks_run) * f64::from(r.period_us) * 1e-6
    );
    let _ = writeln!(s, "digest:             {:016x}", r.digest);
    s
}

/// JSON summary.
pub fn summary_json(r: &RunResult) -> serde_json::Value {
    let p = r.final_sample().copied().unwrap_or_default();
    serde_json::json!({
        "verdict": r.verdict.label(),
        "verdict_detail": r.verdict.to_string(),
        "exit_code": r.verdict.exit_code(),
        "truth": {
            "tick": r.truth.tick,
            "depth_m": r.truth.depth_m,
            "programmed_depth_m": r.criteria.programmed_depth_m,
            "lateral_m": r.truth.lateral_m,
            "tilt_rad": r.truth.tilt_rad,
            "contact": format!("{:?}", r.truth.contact),
            "contact_force_n": r.truth.contact_force_n,
            "peak_force_n": r.truth.peak_force_n,
        },
        "belief": {
            "depth_m": r.belief.depth_m,
            "rcc": { "state": format!("{:?}", r.belief.rcc.state), "fault": format!("{:?}", r.belief.rcc.fault) },
            "cpu": { "state": format!("{:?}", r.belief.cpu.state), "fault": format!("{:?}", r.belief.cpu.fault) },
        },
        "insertion_time_s": r.insertion_time_s(),
        "peak_contact_force_n": r.peak_force_n,
        "final_error_x_m": p.tip_task[0],
        "final_error_y_m": p.tip_task[1],
        "final_distance_z_m": p.tip_task[2],
        "final_tilt_rad": p.tilt_rad,
        "final_depth_m": p.depth_m,
        "missed_commands": { "rcc": r.missed[0], "cpu": r.missed[1] },
        "late_commands": { "rcc": r.late[0], "cpu": r.late[1] },
        "silent_agent": r.silent.map(|(n, t)| serde_json::json!({"agent": node_name(n), "tick": t})),
        "bus_load_mean": r.bus.mean,
        "bus_load_mean_worst_case_stuffing": r.bus.mean_worst_case,
        "bus_load_peak_tick": r.bus.peak_tick,
        "frames": r.bus.frames,
        "ticks": r.ticks_run,
        "period_us": r.period_us,
        "digest": format!("{:016x}", r.digest),
        "timeline": r.timeline.first_entries().iter().map(|(t, p)| serde_json::json!({
            "tick": t, "time_s": (f64::from(*t) * f64::from(r.period_us)) / 1e6, "phase": p.label()
        })).collect::<Vec<_>>(),
    })
}

/// What [`write_all`] writes besides the always-written files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputOptions {
    /// Fig. 10: the animation and its stills, and the MCAP file's 3-D scene (the slow part of
    /// the outputs; a sweep skips it).
    pub scene: bool,
}

impl Default for OutputOptions {
    fn default() -> Self {
        OutputOptions { scene: true }
    }
}

/// An output file could not be written: which one, and why.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Mcap {
        path: PathBuf,
        #[source]
        source: mcap_out::McapOutError,
    },
    /// A figure could not be drawn or written (plotters' message).
    #[error("{}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    /// Fig. 10 could not be drawn or written into the directory `dir`.
    #[error("{}: Fig. 10: {source}", dir.display())]
    Fig10 {
        dir: PathBuf,
        #[source]
        source: fig10::Fig10Error,
    },
}

impl OutputError {
    fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
        move |source| OutputError::Io {
            path: path.to_owned(),
            source,
        }
    }
}

/// The output directory `dir`, created if missing, as a path without `.` components
/// (`create_dir_all` fails on `NEW/./` when it has to create `NEW`). Call it before a run, so
/// that an unusable `--out` is an error before the run, not after it.
pub fn prepare_dir(dir: &Path) -> Result<PathBuf, OutputError> {
    let dir: PathBuf = dir.components().collect();
    std::fs::create_dir_all(&dir).map_err(OutputError::io(&dir))?;
    Ok(dir)
}

/// Writes everything into `dir` (created if needed). Returns the file names written; any file
/// that cannot be written, a figure included, is an error naming it.
pub fn write_all(
    dir: &Path,
    r: &RunResult,
    iface: &str,
    opts: &OutputOptions,
) -> Result<Vec<String>, OutputError> {
    let dir = prepare_dir(dir)?;
    let mut written = Vec::new();
    let put = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(OutputError::io(&path))
    };
    put(
        "trajectory.csv",
        &csv::trajectory(&r.recorder.ticks, r.period_us),
    )?;
    written.push("trajectory.csv".to_owned());
    put(
        "bus.log",
        &candump::log(&r.recorder.canonical_frames(), r.period_us, iface),
    )?;
    written.push("bus.log".to_owned());
    let name = "trajectory.mcap";
    let path = dir.join(name);
    mcap_out::write_file(&path, r, opts.scene)
        .map_err(|source| OutputError::Mcap { path, source })?;
    written.push(name.to_owned());
    let json = serde_json::to_string_pretty(&summary_json(r)).unwrap_or_default();
    put("summary.json", &json)?;
    written.push("summary.json".to_owned());
    written.append(&mut plots::paper_figures(
        &dir,
        &r.recorder.ticks,
        r.period_us,
        &r.timeline,
    )?);
    if opts.scene {
        written.append(
            &mut fig10::write(&dir, r).map_err(|source| OutputError::Fig10 {
                dir: dir.clone(),
                source,
            })?,
        );
    }
    Ok(written)
}
