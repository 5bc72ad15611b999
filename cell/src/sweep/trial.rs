//! One trial: its draws (from its own random streams, [`super::rng`]) and the scenario they
//! make, a pure function of (spec, seed, index).

use super::dist::{Cell, Drawn};
use super::error::SweepError;
use super::rng::TrialRng;
use super::spec::{Section, SweepSpec, parse_scenario};
use super::tree;
use crate::scenario::Scenario;
use toml::Value;

/// A trial, ready to run.
#[derive(Debug, Clone)]
pub struct Trial {
    pub index: u64,
    /// One per [`SweepSpec::draws`].
    pub drawn: Vec<Drawn>,
    pub scenario: Scenario,
}

impl Trial {
    /// The trials.csv cells of its draws (as [`SweepSpec::columns`]).
    pub fn cells(&self, spec: &SweepSpec) -> Vec<Cell> {
        spec.draws
            .iter()
            .zip(&self.drawn)
            .flat_map(|(d, x)| d.dist.cells(x))
            .collect()
    }
}

impl SweepSpec {
    /// Trial `index` of the sweep with seed `seed`: the base with `[set]`, the draws of
    /// `[vary]`, the keys of `[derive]`; named `<spec>-<index>`, its description says which
    /// sweep and what was drawn (so `cell sweep SPEC --show IDX` prints a self-explaining
    /// scenario file).
    pub fn trial(&self, seed: u64, index: u64) -> Result<Trial, SweepError> {
        let fail = |message: String| SweepError::Trial { index, message };
        let mut t = self.base.clone();
        let mut drawn = Vec::with_capacity(self.draws.len());
        let mut vars = Vec::new();
        for d in &self.draws {
            let mut rng = TrialRng::new(seed, index, &d.qualified_name());
            let x = d
                .dist
                .sample(&mut rng)
                .map_err(|e| fail(format!("{}: {e}", d.qualified_name())))?;
            match d.section {
                Section::Vars => vars.push((d.name.clone(), d.dist.number(&x).unwrap_or(f64::NAN))),
                Section::Vary => tree::set(&mut t, &d.name, d.dist.value(&x))
                    .map_err(|e| fail(format!("vary.{}: {e}", d.name)))?,
            }
            drawn.push(x);
        }
        let after_vary = t.clone();
        for d in &self.derive {
            let x = self
                .derive_one(d, &after_vary, &vars)
                .map_err(|e| fail(format!("derive.{}: {e}", d.path)))?;
            tree::set(&mut t, &d.path, Value::Float(x))
                .map_err(|e| fail(format!("derive.{}: {e}", d.path)))?;
        }
        let trial_name = format!("{}-{index}", self.name);
        t.insert("name".to_owned(), Value::String(trial_name));
        t.insert(
            "description".to_owned(),
            Value::String(self.describe(seed, index, &drawn)),
        );
        let scenario = parse_scenario(&t).map_err(fail)?;
        Ok(Trial {
            index,
            drawn,
            scenario,
        })
    }

    fn describe(&self, seed: u64, index: u64, drawn: &[Drawn]) -> String {
        let cells: Vec<String> = self
            .columns()
            .iter()
            .zip(
                self.draws
                    .iter()
                    .zip(drawn)
                    .flat_map(|(d, x)| d.dist.cells(x)),
            )
            .map(|(c, v)| match v {
                Cell::Number(x) => format!("{c} = {x:.4e}"),
                Cell::Label(l) => format!("{c} = {l}"),
            })
            .collect();
        format!(
            "trial {index} of sweep {} (seed {seed}, base {}): {}",
            self.name,
            self.base_name,
            cells.join(", ")
        )
    }
}
