//! Bad input that still got through the `cell` command (issue 11), each test named after what
//! an outside tester found; the built binary, run as a user would. A closed stdout ends quietly
//! with the command's own exit code; a full disk (or stdout) is exit 1 naming the file; bad flag
//! values are usage errors (exit 1), never a panic (101) or a verdict's code.
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The exit code of a panic in a Rust program.
const PANIC: i32 = 101;

fn cell(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cell"));
    c.args(args);
    c
}

struct Ran {
    code: i32,
    stdout: String,
    stderr: String,
}

fn ran(out: Output) -> Ran {
    Ran {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn run(args: &[&str]) -> Ran {
    ran(cell(args).output().expect("run cell"))
}

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cell-bad-input-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A stdout whose reader is gone: every write fails with EPIPE.
#[cfg(unix)]
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    writer.into()
}

/// /dev/full: every write fails with ENOSPC.
#[cfg(unix)]
fn full() -> Stdio {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full")
        .into()
}

fn summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("summary JSON")
}

/// A short run (the timeout verdict) into `dir`, with `stdout` and `stderr` as given.
fn short_run(dir: &Path, stdout: Stdio, stderr: Stdio) -> Ran {
    ran(cell(&["run", "--max-ticks", "30", "--out", s(dir)])
        .stdout(stdout)
        .stderr(stderr)
        .output()
        .expect("run cell"))
}

#[cfg(unix)]
#[test]
fn kin_and_map_end_quietly_when_stdout_is_closed() {
    let dir = scratch("closed-kin-map");
    for args in [
        vec!["kin", "rcc", "ik", "0", "0", "0.3"],
        vec!["kin", "cpu", "ik", "0", "0", "0"],
        vec!["map", "cpu", "--res", "10", "--out", s(&dir)],
    ] {
        let r = ran(cell(&args).stdout(closed_pipe()).output().expect("run"));
        assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr, "", "{args:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn kin_and_map_fail_naming_stdout_when_it_is_full() {
    let dir = scratch("full-kin-map");
    for args in [
        vec!["kin", "rcc", "ik", "0", "0", "0.3"],
        vec!["map", "rcc", "--res", "10", "--out", s(&dir)],
    ] {
        let r = ran(cell(&args).stdout(full()).output().expect("run"));
        assert_eq!(r.code, 1, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains("stdout"), "{args:?}: {}", r.stderr);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The phase lines go to stderr; a full stderr must not turn the run into a panic: the run
/// ends with its verdict's code.
#[cfg(unix)]
#[test]
fn progress_on_a_full_stderr_does_not_panic() {
    let dir = scratch("full-stderr");
    let r = short_run(&dir, Stdio::piped(), full());
    assert_ne!(r.code, PANIC);
    let sum = summary(&dir);
    assert_eq!(sum["verdict"], "timeout");
    assert_eq!(Some(i64::from(r.code)), sum["exit_code"].as_i64());
    assert!(r.stdout.contains("verdict:"), "{}", r.stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A closed stdout (`cell run | head -1`) still writes the files and keeps the verdict's code.
#[cfg(unix)]
#[test]
fn a_closed_stdout_keeps_the_runs_files_and_exit_code() {
    let dir = scratch("closed-run");
    let r = short_run(&dir, closed_pipe(), Stdio::piped());
    assert_eq!(Some(i64::from(r.code)), summary(&dir)["exit_code"].as_i64());
    assert!(dir.join("trajectory.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn map_rcc_with_a_nan_geometry_is_a_usage_error_not_a_panic() {
    let dir = scratch("map-nan");
    let r = run(&["map", "rcc", "--a", "NaN", "--res", "10", "--out", s(&dir)]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("--a"), "{}", r.stderr);
    assert!(!dir.join("rcc_map.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn kin_cpu_with_a_zero_geometry_is_rejected_not_safe() {
    let r = run(&["kin", "cpu", "ik", "0", "0", "0", "--c", "0", "--d", "0"]);
    assert_eq!(r.code, 1, "{}{}", r.stdout, r.stderr);
    assert!(!r.stdout.contains("\"safe\": true"), "{}", r.stdout);
    assert!(r.stderr.contains("--c"), "{}", r.stderr);
}

#[test]
fn map_with_nan_inf_or_degenerate_geometry_fails() {
    let dir = scratch("map-degenerate");
    for args in [
        vec!["rcc", "--pz", "inf"],
        vec!["rcc", "--pz", "NaN"],
        vec!["rcc", "--pz", "0"],
        vec!["rcc", "--b", "inf"],
        // a = b: e = 0, no working mode at all
        vec!["rcc", "--a", "0.1", "--b", "0.1"],
        vec!["cpu", "--gamma", "inf"],
        vec!["cpu", "--d", "0"],
        vec!["cpu", "--c", "NaN"],
    ] {
        let mut full_args = vec!["map"];
        full_args.extend(&args);
        full_args.extend(["--res", "10", "--out", s(&dir)]);
        let r = run(&full_args);
        assert_eq!(r.code, 1, "{args:?}: {}{}", r.stdout, r.stderr);
        let stem = format!("{}_map.png", args[0]);
        assert!(!dir.join(&stem).exists(), "{args:?} drew a map");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn negative_values_are_taken_as_values_not_flags() {
    // A position of −∞ is a kinematic error (non-finite input), not an unknown flag.
    let r = run(&["kin", "rcc", "ik", "-inf", "0", "0.3"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).expect("JSON");
    assert_eq!(v["error"]["kind"], "NonFinite");
    // A negative slice height and a negative loss are out of their ranges, and say so.
    let dir = scratch("negative");
    for (args, range) in [
        (
            vec![
                "map",
                "rcc",
                "--pz",
                "-0.3",
                "--res",
                "10",
                "--out",
                s(&dir),
            ],
            "(0, 2]",
        ),
        (vec!["run", "--loss", "-0.1", "--out", s(&dir)], "[0, 1]"),
    ] {
        let r = run(&args);
        assert_eq!(r.code, 1, "{args:?}: {}", r.stderr);
        assert!(
            !r.stderr.contains("unexpected argument"),
            "{args:?}: {}",
            r.stderr
        );
        assert!(r.stderr.contains(range), "{args:?}: {}", r.stderr);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--out` below a regular file: the error comes before the run, not after it.
#[test]
fn out_is_checked_before_the_run() {
    let dir = scratch("out-before");
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let out = file.join("out");
    for args in [
        vec!["run", "--out", s(&out)],
        vec!["trace", "--out", s(&out)],
    ] {
        let r = run(&args);
        assert_eq!(r.code, 1, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(s(&out)), "{args:?}: {}", r.stderr);
        assert_eq!(r.stdout, "", "{args:?}: ran before failing");
        assert!(!r.stderr.contains("gross motion"), "{args:?}: {}", r.stderr);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An output file that cannot be written (here: a link to /dev/full, a full disk) is exit 1
/// naming the file, for the figures as for the data files.
#[cfg(unix)]
#[test]
fn a_full_disk_is_an_error_naming_the_file() {
    for name in [
        "trajectory.csv",
        "bus.log",
        "trajectory.mcap",
        "summary.json",
        "fig12_peg_height.png",
        "fig13_contact_forces.svg",
    ] {
        let dir = scratch(&format!("full-{name}"));
        std::os::unix::fs::symlink("/dev/full", dir.join(name)).unwrap();
        let r = short_run(&dir, Stdio::piped(), Stdio::piped());
        assert_eq!(r.code, 1, "{name}: {}", r.stderr);
        assert!(r.stderr.contains(name), "{name}: {}", r.stderr);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[cfg(unix)]
#[test]
fn a_figure_that_fails_to_write_exits_non_zero() {
    let dir = scratch("figure");
    // A directory where the figure's file should be.
    std::fs::create_dir_all(dir.join("fig11_mutual_position_errors.png")).unwrap();
    let r = short_run(&dir, Stdio::piped(), Stdio::piped());
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("fig11_mutual_position_errors.png"),
        "{}",
        r.stderr
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[cfg(unix)]
#[test]
fn print_scenario_to_a_full_stdout_fails() {
    let r = ran(cell(&["run", "--print-scenario"])
        .stdout(full())
        .output()
        .expect("run"));
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("stdout"), "{}", r.stderr);
}

#[cfg(unix)]
#[test]
fn print_scenario_to_a_closed_stdout_ends_quietly() {
    let r = ran(cell(&["run", "--print-scenario"])
        .stdout(closed_pipe())
        .output()
        .expect("run"));
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stderr, "");
}

#[test]
fn max_ticks_zero_is_rejected() {
    let dir = scratch("max-ticks-0");
    let out = dir.join("out");
    let r = run(&["run", "--max-ticks", "0", "--out", s(&out)]);
    assert_eq!(r.code, 1, "{}", r.stderr);
    assert!(r.stderr.contains("--max-ticks"), "{}", r.stderr);
    assert!(!out.exists(), "zero-tick files written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn out_with_a_trailing_dot_component_is_created() {
    let dir = scratch("dot");
    let out = format!("{}/new/./", s(&dir));
    let r = run(&["run", "--max-ticks", "20", "-q", "--out", &out]);
    assert_ne!(r.code, 1, "{}", r.stderr);
    assert!(dir.join("new").join("trajectory.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `cell run --help` lists every exit code with what it means; a usage error is not a
/// verdict's code (clap's default, 2, is "hole not found").
#[test]
fn run_help_lists_the_exit_codes_and_usage_errors_exit_1() {
    let r = run(&["run", "--help"]);
    assert_eq!(r.code, 0);
    for (code, what) in [
        (0, "inserted"),
        (1, "error"),
        (2, "hole not found"),
        (3, "fault"),
        (4, "silent"),
        (5, "timeout"),
    ] {
        let row = format!("  {code}  ");
        assert!(
            r.stdout
                .lines()
                .any(|l| l.starts_with(&row) && l.contains(what)),
            "no row `{row}… {what}` in\n{}",
            r.stdout
        );
    }
    let r = run(&["run", "--no-such-flag"]);
    assert_eq!(r.code, 1, "{}", r.stderr);
}

/// The README's exit-code table is the code's.
#[test]
fn the_readme_lists_the_exit_codes_of_the_code() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    for row in pkm_cell::verdict::EXIT_CODES {
        let line = format!("| {} | {} |", row.code, row.meaning);
        assert!(readme.contains(&line), "README lacks `{line}`");
    }
}
