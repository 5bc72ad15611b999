//! Sweep specs: a base scenario and the distributions of some of its keys (TOML, like the
//! scenario files; every error names the key).
//!
//! ```toml
//! name = "mission"                  # short name (output folder, trial names)
//! description = "…"                 # optional
//! base = "reference"                # a bundled scenario (reference, paper-hardest,
//!                                   # hole-not-found) or a path, relative to this file
//! trials = 1000                     # default of --trials (100 when absent)
//! seed = 1                          # default of --seed (1)
//! bins = 5                          # bins per numeric factor in summary.json (5)
//!
//! [set]                             # fixed values applied to the base first
//! run.max_ticks = 20000
//!
//! [vars]                            # drawn numbers that are not scenario keys, for [derive]
//! clearance_m = { uniform = [7.0e-6, 41.0e-6] }
//!
//! [vary]                            # scenario keys drawn per trial (dotted paths)
//! friction.mu = { uniform = [0.1, 0.3] }
//! placement.rcc_base_offset_m = { planar = { magnitude = { uniform = [0.0, 5.0e-4] } } }
//!
//! [derive]                          # scenario keys computed per trial
//! parts.peg_diameter_m = "parts.hole_diameter_m - clearance_m"
//! ```
//!
//! The distributions are those of [`super::dist`]. A trial's scenario is the base with `[set]`,
//! then its `[vary]` draws, then `[derive]` (whose expressions read the scenario after
//! `[vary]` and the `[vars]`, not each other) applied to the TOML tree, then parsed and
//! validated as any scenario file. Loading a spec checks each `[vary]` key at the ends of its
//! distribution and each `[derive]` key with the `[vars]` at their ends, so a bad key or range
//! fails before any trial runs, named.

use super::dist::{Dist, Factor, is_distribution};
use super::error::SweepError;
use super::expr::Expr;
use super::tree;
use super::whitney::Fit;
use crate::digest::Fnv64;
use crate::scenario::Scenario;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The bundled scenarios a spec's `base` can name.
pub const BUNDLED_SCENARIOS: [(&str, &str); 4] = [
    (
        "reference",
        include_str!("../../../scenarios/reference.toml"),
    ),
    (
        "paper-hardest",
        include_str!("../../../scenarios/paper-hardest.toml"),
    ),
    (
        "hole-not-found",
        include_str!("../../../scenarios/hole-not-found.toml"),
    ),
    (
        "no-chamfer-offset",
        include_str!("../../../scenarios/no-chamfer-offset.toml"),
    ),
];

/// The bundled sweep specs (`scenarios/sweeps/`), which `cell sweep NAME` runs by name.
pub const BUNDLED_SPECS: [(&str, &str); 6] = [
    (
        "mission",
        include_str!("../../../scenarios/sweeps/mission.toml"),
    ),
    (
        "clearance",
        include_str!("../../../scenarios/sweeps/clearance.toml"),
    ),
    (
        "lateral",
        include_str!("../../../scenarios/sweeps/lateral.toml"),
    ),
    ("tilt", include_str!("../../../scenarios/sweeps/tilt.toml")),
    (
        "friction",
        include_str!("../../../scenarios/sweeps/friction.toml"),
    ),
    (
        "chamfer",
        include_str!("../../../scenarios/sweeps/chamfer.toml"),
    ),
];

const TOP_KEYS: [&str; 10] = [
    "name",
    "description",
    "base",
    "trials",
    "seed",
    "bins",
    "set",
    "vars",
    "vary",
    "derive",
];

/// Where a drawn quantity goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    /// `[vars]`: a number for `[derive]`.
    Vars,
    /// `[vary]`: a scenario key.
    Vary,
}

/// One drawn quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawSpec {
    pub section: Section,
    /// The variable's name or the scenario key's dotted path.
    pub name: String,
    pub dist: Dist,
}

impl DrawSpec {
    /// Its name with its section, `vars.<name>` or `vary.<path>`, as in the spec: the name its
    /// random stream is derived from ([`super::rng`]) and its trials.csv column.
    pub fn qualified_name(&self) -> String {
        match self.section {
            Section::Vars => format!("vars.{}", self.name),
            Section::Vary => format!("vary.{}", self.name),
        }
    }
}

/// A key computed per trial.
#[derive(Debug, Clone, PartialEq)]
pub struct DeriveSpec {
    pub path: String,
    pub expr: Expr,
}

/// A loaded, checked spec.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    pub name: String,
    pub description: String,
    /// `base` as written.
    pub base_name: String,
    /// The base scenario's tree with `[set]` applied.
    pub base: Table,
    /// The same, parsed.
    pub base_scenario: Scenario,
    pub trials: u64,
    pub seed: u64,
    pub bins: usize,
    /// `[vars]` then `[vary]`, each in key order: the order of the trials.csv columns.
    pub draws: Vec<DrawSpec>,
    pub derive: Vec<DeriveSpec>,
    /// FNV-1a of the spec's text and the base's tree: shards of one sweep share it.
    pub fingerprint: u64,
}

impl SweepSpec {
    /// A bundled spec's name, or a spec file's path.
    pub fn load(name_or_path: &str) -> Result<SweepSpec, SweepError> {
        if let Some((_, text)) = BUNDLED_SPECS.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml_str(text, name_or_path, Path::new("scenarios/sweeps"));
        }
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: name_or_path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, name_or_path, dir)
    }

    /// Parses and checks a spec; `origin` names it in errors, `dir` is where a relative base
    /// path starts.
    pub fn from_toml_str(text: &str, origin: &str, dir: &Path) -> Result<SweepSpec, SweepError> {
        let t: Table = toml::from_str(text).map_err(|e| SweepError::Toml {
            path: origin.to_owned(),
            message: e.to_string(),
        })?;
        if let Some(k) = t.keys().find(|k| !TOP_KEYS.contains(&k.as_str())) {
            return Err(SweepError::key(
                k.as_str(),
                format!("unknown key (expected one of {})", TOP_KEYS.join(", ")),
            ));
        }
        let name = string(&t, "name")?.ok_or_else(|| SweepError::key("name", "missing"))?;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c))
        {
            return Err(SweepError::key(
                "name",
                "letters, digits, - and _ only (it names files)",
            ));
        }
        let base_name = string(&t, "base")?.ok_or_else(|| SweepError::key("base", "missing"))?;
        let mut base = base_tree(&base_name, dir)?;
        for (path, v) in section_leaves(&t, "set", &|_| false)? {
            tree::set(&mut base, &path, v.clone())
                .map_err(|e| SweepError::key(format!("set.{path}"), e))?;
        }
        let base_scenario = parse_scenario(&base).map_err(|e| SweepError::key("set", e))?;
        let mut h = Fnv64::default();
        h.write(text.as_bytes());
        h.write(toml::to_string(&base).unwrap_or_default().as_bytes());
        let mut spec = SweepSpec {
            description: string(&t, "description")?.unwrap_or_default(),
            trials: integer(&t, "trials", 100, 1, 1 << 40)?,
            seed: integer(&t, "seed", 1, 0, u64::MAX)?,
            bins: integer(&t, "bins", 5, 1, 100)? as usize,
            draws: Vec::new(),
            derive: Vec::new(),
            fingerprint: h.finish(),
            name,
            base_name,
            base,
            base_scenario,
        };
        spec.draws = draws(&t)?;
        spec.derive = derives(&t, &spec)?;
        spec.check()?;
        Ok(spec)
    }

    /// The trials.csv columns of the draws, in order.
    pub fn columns(&self) -> Vec<String> {
        self.draws
            .iter()
            .flat_map(|d| d.dist.columns(&d.qualified_name()))
            .collect()
    }

    /// The factors `summary.json` bins success over: each draw.
    pub fn factors(&self) -> Vec<Factor> {
        self.draws
            .iter()
            .map(|d| d.dist.factor(&d.qualified_name(), self.bins))
            .collect()
    }

    /// The nominal fit the Whitney boundaries are drawn for: the base's parts and friction.
    pub fn nominal_fit(&self) -> Fit {
        Fit {
            hole_diameter_m: self.base_scenario.parts.hole_diameter_m,
            peg_diameter_m: self.base_scenario.parts.peg_diameter_m,
            mu: self.base_scenario.friction.mu,
        }
    }

    /// Each `[vary]` key at the ends of its distribution (the others at the base) and every
    /// `[derive]` key with all `[vars]` at their lower, then their upper ends, must make a
    /// valid scenario.
    fn check(&self) -> Result<(), SweepError> {
        for d in self.draws.iter().filter(|d| d.section == Section::Vary) {
            for x in d.dist.extremes() {
                let mut t = self.base.clone();
                let v = d.dist.value(&x);
                let shown = v.to_string();
                tree::set(&mut t, &d.name, v)
                    .map_err(|e| SweepError::key(format!("vary.{}", d.name), e))?;
                parse_scenario(&t).map_err(|e| {
                    SweepError::key(
                        format!("vary.{}", d.name),
                        format!("{shown} makes an invalid scenario: {e}"),
                    )
                })?;
            }
        }
        for (end, which) in [(0, "lower"), (1, "upper")] {
            let vars = self.vars_at_end(end);
            for d in &self.derive {
                let key = format!("derive.{}", d.path);
                let mut t = self.base.clone();
                let x = self
                    .derive_one(d, &self.base, &vars)
                    .map_err(|e| SweepError::key(&key, e))?;
                tree::set(&mut t, &d.path, Value::Float(x))
                    .map_err(|e| SweepError::key(&key, e))?;
                parse_scenario(&t).map_err(|e| {
                    SweepError::key(
                        &key,
                        format!(
                            "{x} (with [vars] at their {which} ends) makes an invalid scenario: {e}"
                        ),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// The `[vars]` at the lower (`end` 0) or upper (1) ends of their distributions.
    fn vars_at_end(&self, end: usize) -> Vec<(String, f64)> {
        self.draws
            .iter()
            .filter(|d| d.section == Section::Vars)
            .map(|d| {
                let ends = d.dist.extremes();
                let x = ends[if end == 0 { 0 } else { ends.len() - 1 }];
                (d.name.clone(), d.dist.number(&x).unwrap_or(f64::NAN))
            })
            .collect()
    }

    /// The value of derived key `d`, reading scenario keys from `t` and the `[vars]` values.
    pub fn derive_one(
        &self,
        d: &DeriveSpec,
        t: &Table,
        vars: &[(String, f64)],
    ) -> Result<f64, String> {
        let value_of = |n: &str| {
            vars.iter()
                .find(|v| v.0 == n)
                .map(|v| v.1)
                .or_else(|| tree::number(t, n))
                .unwrap_or(f64::NAN)
        };
        let x = d.expr.eval(&value_of);
        if !x.is_finite() {
            return Err(format!("{x} is not a finite number"));
        }
        Ok(x)
    }
}

/// Parses and validates a scenario tree as a scenario file.
pub fn parse_scenario(t: &Table) -> Result<Scenario, String> {
    let text = toml::to_string(t).map_err(|e| e.to_string())?;
    Scenario::from_toml_str(&text).map_err(|e| e.to_string())
}

fn string(t: &Table, key: &str) -> Result<Option<String>, SweepError> {
    match t.get(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(v) => Err(SweepError::key(
            key,
            format!("expected a string, found {}", v.type_str()),
        )),
    }
}

fn integer(t: &Table, key: &str, default: u64, lo: u64, hi: u64) -> Result<u64, SweepError> {
    match t.get(key) {
        None => Ok(default),
        Some(Value::Integer(i)) => u64::try_from(*i)
            .ok()
            .filter(|v| (lo..=hi).contains(v))
            .ok_or_else(|| SweepError::key(key, format!("{i}: must be in [{lo}, {hi}]"))),
        Some(v) => Err(SweepError::key(
            key,
            format!("expected an integer, found {}", v.type_str()),
        )),
    }
}

/// The base scenario's tree: a bundled scenario by name, else a file (relative to `dir`).
fn base_tree(base: &str, dir: &Path) -> Result<Table, SweepError> {
    let text = match BUNDLED_SCENARIOS.iter().find(|(n, _)| *n == base) {
        Some((_, text)) => (*text).to_owned(),
        None if !base.ends_with(".toml") => {
            let names: Vec<&str> = BUNDLED_SCENARIOS.iter().map(|b| b.0).collect();
            return Err(SweepError::key(
                "base",
                format!(
                    "{base:?} is neither a bundled scenario ({}) nor a .toml path",
                    names.join(", ")
                ),
            ));
        }
        None => {
            let p: PathBuf = dir.join(base);
            std::fs::read_to_string(&p).map_err(|source| SweepError::Io {
                path: p.display().to_string(),
                source,
            })?
        }
    };
    Scenario::from_toml_str(&text).map_err(|e| SweepError::key("base", format!("{base}: {e}")))?;
    toml::from_str(&text).map_err(|e| SweepError::key("base", e))
}

/// The leaves of section `name` (absent: none), flattened to dotted paths below it.
fn section_leaves<'t>(
    t: &'t Table,
    name: &str,
    stop: &dyn Fn(&Table) -> bool,
) -> Result<Vec<(String, &'t Value)>, SweepError> {
    match t.get(name) {
        None => Ok(Vec::new()),
        Some(Value::Table(s)) => Ok(tree::leaves(s, "", stop)),
        Some(_) => Err(SweepError::key(name, "expected a table")),
    }
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// `[vars]` then `[vary]`.
fn draws(t: &Table) -> Result<Vec<DrawSpec>, SweepError> {
    let mut out = vars(t)?;
    out.extend(varied(t)?);
    Ok(out)
}

/// `[vars]`: numbers, by identifier.
fn vars(t: &Table) -> Result<Vec<DrawSpec>, SweepError> {
    let mut out = Vec::new();
    let vars = match t.get("vars") {
        None => Table::new(),
        Some(Value::Table(v)) => v.clone(),
        Some(_) => return Err(SweepError::key("vars", "expected a table")),
    };
    for (name, v) in &vars {
        let key = format!("vars.{name}");
        if !is_identifier(name) {
            return Err(SweepError::key(
                key,
                "a variable's name is letters, digits and _ (no dots: those are scenario keys)",
            ));
        }
        let dist = match v.as_table() {
            Some(d) if is_distribution(d) => Dist::parse(&key, d)?,
            _ => {
                return Err(SweepError::key(
                    key,
                    "expected a distribution, e.g. { uniform = [lo, hi] }",
                ));
            }
        };
        if matches!(dist, Dist::Planar { .. }) {
            return Err(SweepError::key(
                key,
                "a variable is one number (planar is for scenario vectors)",
            ));
        }
        if let Dist::Choice { values, .. } = &dist
            && values
                .iter()
                .any(|v| v.as_float().or(v.as_integer().map(|i| i as f64)).is_none())
        {
            return Err(SweepError::key(
                format!("{key}.choice"),
                "a variable's choices are numbers",
            ));
        }
        out.push(DrawSpec {
            section: Section::Vars,
            name: name.clone(),
            dist,
        });
    }
    Ok(out)
}

/// `[vary]`: scenario keys, by dotted path.
fn varied(t: &Table) -> Result<Vec<DrawSpec>, SweepError> {
    let mut out = Vec::new();
    let set: Vec<String> = section_leaves(t, "set", &|_| false)?
        .into_iter()
        .map(|l| l.0)
        .collect();
    for (path, v) in section_leaves(t, "vary", &is_distribution)? {
        let key = format!("vary.{path}");
        let dist = match v.as_table() {
            Some(d) => Dist::parse(&key, d)?,
            None => {
                return Err(SweepError::key(
                    key,
                    format!(
                        "expected a distribution ({}), found {}; fixed values go in [set]",
                        super::dist::NAMES.join(", "),
                        v.type_str()
                    ),
                ));
            }
        };
        if set
            .iter()
            .any(|s| s == &path || s.starts_with(&format!("{path}.")))
        {
            return Err(SweepError::key(key, "also in [set]"));
        }
        out.push(DrawSpec {
            section: Section::Vary,
            name: path,
            dist,
        });
    }
    Ok(out)
}

/// `[derive]`: each a string expression over `[vars]` and numeric scenario keys.
fn derives(t: &Table, spec: &SweepSpec) -> Result<Vec<DeriveSpec>, SweepError> {
    let mut out = Vec::new();
    let set: Vec<String> = section_leaves(t, "set", &|_| false)?
        .into_iter()
        .map(|l| l.0)
        .collect();
    for (path, v) in section_leaves(t, "derive", &|_| false)? {
        let key = format!("derive.{path}");
        let src = v.as_str().ok_or_else(|| {
            SweepError::key(
                &key,
                "expected an expression string, e.g. \"parts.hole_diameter_m - clearance_m\"",
            )
        })?;
        let expr = Expr::parse(src).map_err(|e| SweepError::key(&key, e))?;
        for n in expr.names() {
            let is_var = spec
                .draws
                .iter()
                .any(|d| d.section == Section::Vars && d.name == n);
            if !n.contains('.') && !is_var {
                return Err(SweepError::key(
                    &key,
                    format!("{n}: not a variable of [vars]"),
                ));
            }
            if n.contains('.') && tree::number(&spec.base, n).is_none() {
                return Err(SweepError::key(
                    &key,
                    format!("{n}: not a numeric key of the base scenario"),
                ));
            }
        }
        if spec
            .draws
            .iter()
            .any(|d| d.section == Section::Vary && d.name == path)
        {
            return Err(SweepError::key(&key, "also in [vary]"));
        }
        if set.contains(&path) {
            return Err(SweepError::key(&key, "also in [set]"));
        }
        out.push(DeriveSpec { path, expr });
    }
    Ok(out)
}
