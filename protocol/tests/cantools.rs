//! Optional third-party check: python cantools (what CAN engineers use) loads the checked-in DBC,
//! sees CAN FD frames, and decodes sample frames to the values postcard decodes. Skipped (passes
//! with a note) when `python3 -c 'import cantools'` fails; `pip install cantools` enables it.

mod common;

use common::{Value, message, samples, signal_values};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;
use protocol::*;
use std::io::Write;
use std::process::{Command, Stdio};

const SCRIPT: &str = r###"
import sys, cantools
db = cantools.database.load_file(sys.argv[1])
assert all(m.is_fd for m in db.messages), "every message must be CAN FD"
for n, line in enumerate(sys.stdin):
    i, d = line.strip().split("##0")
    m = db.get_message_by_frame_id(int(i, 16))
    for k, v in m.decode(bytes.fromhex(d), decode_choices=True, scaling=True).items():
        print(n, k, repr(float(v)) if isinstance(v, (int, float)) else "=" + str(v))
"###;

fn have_cantools() -> bool {
    Command::new("python3")
        .args(["-c", "import cantools"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn cantools_decodes_like_postcard() {
    if !have_cantools() {
        eprintln!("cantools not installed: skipped (pip install cantools)");
        return;
    }
    let mut msgs: Vec<Message> = samples().into_iter().map(|(_, m)| m).collect();
    let mut runner = TestRunner::deterministic();
    let strat = message();
    for _ in 0..500 {
        msgs.push(strat.new_tree(&mut runner).unwrap().current());
    }
    let frames: Vec<Frame> = msgs.iter().map(|m| m.encode().unwrap()).collect();
    let mut input = String::new();
    for f in &frames {
        input.push_str(&format!("{:03X}##0", f.id()));
        for b in f.data() {
            input.push_str(&format!("{b:02X}"));
        }
        input.push('\n');
    }
    let dbc = concat!(env!("CARGO_MANIFEST_DIR"), "/pkm-cell.dbc");
    let mut child = Command::new("python3")
        .args(["-c", SCRIPT, dbc])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "cantools script failed");
    let text = String::from_utf8(out.stdout).unwrap();
    let mut got: Vec<Vec<(String, String)>> = vec![Vec::new(); frames.len()];
    for line in text.lines() {
        let mut it = line.splitn(3, ' ');
        let (n, k, v) = (it.next().unwrap(), it.next().unwrap(), it.next().unwrap());
        got[n.parse::<usize>().unwrap()].push((k.to_string(), v.to_string()));
    }
    for ((f, m), got) in frames.iter().zip(&msgs).zip(&got) {
        let decoded = Message::decode(f).unwrap();
        let want = signal_values(&decoded);
        assert_eq!(got.len(), want.len(), "{m:?}");
        for (name, value) in want {
            let (_, g) = got
                .iter()
                .find(|(k, _)| *k == name)
                .unwrap_or_else(|| panic!("{name} missing"));
            match value {
                Value::Num(w) => {
                    let g: f64 = g.parse().unwrap();
                    let tol = if name == "activation" { 1e-7 } else { 0.0 };
                    assert!(
                        (g - w).abs() <= tol || g == w,
                        "{f:?} {name}: cantools {g} vs postcard {w}"
                    );
                }
                Value::Named(_, w) => assert_eq!(g, &format!("={w}"), "{f:?} {name}"),
            }
        }
    }
}
