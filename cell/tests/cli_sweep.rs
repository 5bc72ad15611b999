//! `cell sweep` as a user runs it (the built binary): a sweep on two threads, the same sweep as
//! two shards merged (the same bytes), a trial's `--show` scenario through `cell run` (the same
//! run: its digest), and a bad spec (exit 1, the key named).
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SPEC: &str = r#"
name = "cli"
base = "reference"
trials = 3
seed = 11

[set]
run.max_ticks = 4500

[vary]
friction.mu = { uniform = [0.1, 0.3] }
placement.cpu_base_tilt_deg = { planar = { magnitude = { uniform = [0.0, 0.5] } } }
"#;

fn cell(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_cell"))
        .args(args)
        .output()
        .expect("run cell");
    assert!(
        out.status.success(),
        "cell {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn sweep_shards_merge_and_show_from_the_command_line() {
    let dir: PathBuf = std::env::temp_dir().join(format!("pkm-cli-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("cli.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let (whole, a, b, merged) = (
        dir.join("whole"),
        dir.join("a"),
        dir.join("b"),
        dir.join("merged"),
    );
    let out = cell(&["sweep", s(&spec), "--jobs", "2", "--out", s(&whole), "-q"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("sweep cli: 3 trials (seed 11)"), "{text}");
    assert!(
        text.contains("s per trial (mean"),
        "wall time per trial printed: {text}"
    );
    cell(&[
        "sweep",
        s(&spec),
        "--shard",
        "1/2",
        "--jobs",
        "1",
        "--out",
        s(&b),
        "-q",
    ]);
    cell(&["sweep", s(&spec), "--shard", "0/2", "--out", s(&a), "-q"]);
    cell(&["sweep", "merge", s(&b), s(&a), "--out", s(&merged)]);
    for f in ["trials.csv", "summary.json"] {
        let want = std::fs::read(whole.join(f)).unwrap();
        assert_eq!(want, std::fs::read(merged.join(f)).unwrap(), "{f}");
    }
    for f in [
        "sweep_map.png",
        "sweep_map.svg",
        "sweep_clearance_mu.png",
        "sweep_distributions.svg",
    ] {
        assert!(whole.join(f).is_file(), "{f}");
    }

    // trial 1's scenario through `cell run`: the run of the sweep's row 1, to the digest
    let shown = cell(&["sweep", s(&spec), "--show", "1"]).stdout;
    let scenario = dir.join("trial1.toml");
    std::fs::write(&scenario, shown).unwrap();
    let run_dir = dir.join("run1");
    let run = Command::new(env!("CARGO_BIN_EXE_cell"))
        .args(["run", s(&scenario), "--out", s(&run_dir), "-q"])
        .output()
        .unwrap();
    assert!(run.status.code().is_some_and(|c| c != 1), "{run:?}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    let csv = std::fs::read_to_string(whole.join("trials.csv")).unwrap();
    let row1 = csv.lines().nth(2).unwrap();
    assert!(row1.starts_with("1,"), "{row1}");
    assert!(
        row1.ends_with(&format!(",{}", summary["digest"].as_str().unwrap())),
        "{row1} vs {}",
        summary["digest"]
    );

    // a bad spec: exit 1, the key named
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, SPEC.replace("[0.1, 0.3]", "[0.1, 3.0]")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cell"))
        .args(["sweep", s(&bad)])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("vary.friction.mu"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
