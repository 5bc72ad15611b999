//! Progress while a run goes: a bar with the current phase on a terminal, plain lines otherwise
//! (CI logs). Phase entries are always printed as lines, so the timeline stays in the log.

use crate::lockstep::Event;
use crate::verdict::node_name;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write as _};

pub struct Progress {
    bar: Option<ProgressBar>,
    period_us: u32,
    quiet: bool,
}

impl Progress {
    /// `quiet`: print nothing (tests, child processes).
    pub fn new(max_ticks: u32, period_us: u32, quiet: bool) -> Self {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(u64::from(max_ticks));
            if let Ok(style) =
                ProgressStyle::with_template("{bar:40.cyan/blue} {pos:>6}/{len} ticks  {msg}")
            {
                b.set_style(style);
            }
            b
        });
        Self {
            bar,
            period_us,
            quiet,
        }
    }

    fn say(&self, line: String) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(b) => b.println(line),
            // Best effort: a full or closed stderr must not stop (or panic) the run.
            None => {
                let _ = writeln!(std::io::stderr(), "{line}");
            }
        }
    }

    pub fn event(&mut self, e: Event) {
        let t = |tick: u32| f64::from(tick) * f64::from(self.period_us) * 1e-6;
        match e {
            Event::Phase { tick, phase } => {
                self.say(format!("[{:8.3} s] {}", t(tick), phase.label()));
                if let Some(b) = &self.bar {
                    b.set_message(phase.label());
                }
            }
            Event::Tick { tick, .. } => {
                if let Some(b) = &self.bar {
                    b.set_position(u64::from(tick));
                }
            }
            Event::Silent { tick, node } => self.say(format!(
                "[{:8.3} s] agent {} went silent (no actuator command)",
                t(tick),
                node_name(node)
            )),
        }
    }

    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
