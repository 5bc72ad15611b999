//! `cell trace`'s recording: the recorded run is the plain one (same digest, checked inside
//! `record`), each agent has one record per tick, the header carries the configuration the
//! agents were built from, and the encoded traces read back with the image's reader.
use agent_trace::{TraceNode, TraceReader};
use pkm_cell::agent_trace::record;
use pkm_cell::lockstep::RunOptions;
use pkm_cell::{Scenario, scenario_bridge};

#[test]
fn a_recorded_run_has_one_record_per_tick_and_reads_back() {
    let sc = Scenario::reference();
    let opts = RunOptions {
        max_ticks: Some(300),
        ..RunOptions::default()
    };
    let run = record(&sc, &opts).expect("recorded run");
    assert_eq!(run.result.ticks_run, 300);
    let config = scenario_bridge::cell_config(&sc, &scenario_bridge::scenario_params(&sc).unwrap());
    for (trace, node) in [(&run.rcc, TraceNode::Rcc), (&run.cpu, TraceNode::Cpu)] {
        assert_eq!(trace.node, node);
        assert_eq!(trace.config, config);
        assert_eq!(trace.records.len(), 300);
        for (k, r) in trace.records.iter().enumerate() {
            assert_eq!(r.tick, k as u32);
            assert_eq!(r.now_us, k as u64 * u64::from(sc.run.period_us));
        }
        // the agents move in gross motion: some duty is not zero
        assert!(
            trace
                .records
                .iter()
                .any(|r| r.enable && r.duty_bits != [0; 3])
        );
        let bytes = trace.encode().expect("encodes");
        let (h, mut reader) = TraceReader::new(&bytes).expect("header");
        assert_eq!((h.node, h.ticks), (node, 300));
        let mut n = 0;
        while let Some(r) = reader.next_record().expect("record") {
            assert_eq!(r, trace.records[n]);
            n += 1;
        }
        assert_eq!(n, 300);
    }
}

#[test]
fn traces_are_written_into_the_directory() {
    let sc = Scenario::reference();
    let opts = RunOptions {
        max_ticks: Some(20),
        ..RunOptions::default()
    };
    let run = record(&sc, &opts).expect("recorded run");
    let dir = std::env::temp_dir().join(format!("pkm-cell-trace-test-{}", std::process::id()));
    let paths = run.write(&dir).expect("written");
    for (path, trace) in paths.iter().zip([&run.rcc, &run.cpu]) {
        assert_eq!(std::fs::read(path).unwrap(), trace.encode().unwrap());
    }
    assert_eq!(paths[0].file_name().unwrap(), "rcc.trace");
    assert_eq!(paths[1].file_name().unwrap(), "cpu.trace");
    let _ = std::fs::remove_dir_all(&dir);
}
