//! The distributions a spec draws from, as written in its TOML, and their samples.
//!
//! Each distribution is a table with one key naming it:
//!
//! | TOML | draws |
//! |---|---|
//! | `{ uniform = [lo, hi] }` | uniform in \[lo, hi\] |
//! | `{ log_uniform = [lo, hi] }` | log-uniform in \[lo, hi\], 0 < lo |
//! | `{ normal = { mean = m, sd = s, min = a, max = b } }` | normal; `min`/`max` optional, truncated by redrawing |
//! | `{ choice = [v₀, v₁, …], labels = […], weights = […] }` | one of the values (any TOML value, e.g. a whole chamfer table); `labels` and `weights` optional |
//! | `{ planar = { magnitude = <one of the first three>, direction_deg = <…> } }` | a horizontal vector `[m cos φ, m sin φ, 0]`: a lateral offset in a random direction, or a tilt (rotation vector) about a random horizontal axis; `direction_deg` defaults to `{ uniform = [0, 360] }` |

use super::error::SweepError;
use super::rng::TrialRng;
use serde::{Deserialize, Serialize};
use toml::{Table, Value};

/// The keys that name a distribution: a table holding one of them is a distribution, not a
/// section of the scenario (no scenario key has these names).
pub const NAMES: [&str; 5] = ["uniform", "log_uniform", "normal", "choice", "planar"];

/// Whether table `t` is a distribution (holds a key of [`NAMES`]) rather than a section.
pub fn is_distribution(t: &Table) -> bool {
    t.keys().any(|k| NAMES.contains(&k.as_str()))
}

/// Redraws allowed for a truncated normal before the trial is an error.
const MAX_REDRAWS: u32 = 10_000;

/// A distribution of one number.
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    Uniform {
        lo: f64,
        hi: f64,
    },
    LogUniform {
        lo: f64,
        hi: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
        min: Option<f64>,
        max: Option<f64>,
    },
}

/// A distribution of a scenario value.
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    Scalar(Scalar),
    Planar {
        magnitude: Scalar,
        direction_deg: Scalar,
    },
    Choice {
        values: Vec<Value>,
        labels: Vec<String>,
        weights: Vec<f64>,
    },
}

/// One draw of a [`Dist`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drawn {
    Number(f64),
    Planar {
        magnitude: f64,
        direction_deg: f64,
    },
    /// The index of the value chosen.
    Choice(usize),
}

/// One cell of a trial's row for a draw: a number, or a choice's label.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Number(f64),
    Label(String),
}

/// A quantity whose success rates `summary.json` reports per bin: the bins are fixed by the
/// distribution's support, not by the data, so shards and their merge bin alike.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// The trials.csv column.
    pub column: String,
    /// The distribution's name (uniform, log_uniform, normal, choice).
    pub kind: String,
    pub bins: Vec<BinDef>,
}

/// One bin of a factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum BinDef {
    /// \[lo, hi) (the last bin closed; values outside go to the nearest end bin).
    Range { lo: f64, hi: f64 },
    /// A choice's value.
    Label { label: String },
}

impl Factor {
    /// The bin of a cell, if it belongs to one.
    pub fn bin_of(&self, cell: &Cell) -> Option<usize> {
        match cell {
            Cell::Label(l) => self
                .bins
                .iter()
                .position(|b| matches!(b, BinDef::Label { label } if label == l)),
            Cell::Number(v) => {
                if !v.is_finite() || !matches!(self.bins.first()?, BinDef::Range { .. }) {
                    return None;
                }
                // the first bin whose upper edge is above v: below the support → bin 0, above
                // it (or at the closed top) → the last bin
                Some(
                    self.bins
                        .iter()
                        .position(|b| matches!(b, BinDef::Range { hi, .. } if *v < *hi))
                        .unwrap_or(self.bins.len() - 1),
                )
            }
        }
    }
}

fn number(key: &str, v: &Value) -> Result<f64, SweepError> {
    let x = match v {
        Value::Float(f) => *f,
        Value::Integer(i) => *i as f64,
        other => {
            return Err(SweepError::key(
                key,
                format!("expected a number, found {}", other.type_str()),
            ));
        }
    };
    if !x.is_finite() {
        return Err(SweepError::key(key, "must be finite"));
    }
    Ok(x)
}

fn pair(key: &str, v: &Value) -> Result<(f64, f64), SweepError> {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => {
            let (lo, hi) = (number(key, a)?, number(key, b)?);
            if lo > hi {
                return Err(SweepError::key(
                    key,
                    format!("[{lo}, {hi}]: the lower bound exceeds the upper"),
                ));
            }
            Ok((lo, hi))
        }
        _ => Err(SweepError::key(key, "expected [lo, hi]")),
    }
}

/// The one distribution name of table `t` at `key`, rejecting any key besides it and
/// `allowed` (e.g. a choice's `labels`).
fn single<'t>(
    key: &str,
    t: &'t Table,
    allowed: &[&str],
) -> Result<(&'t str, &'t Value), SweepError> {
    let named: Vec<&String> = t.keys().filter(|k| NAMES.contains(&k.as_str())).collect();
    let [name] = named.as_slice() else {
        return Err(SweepError::key(
            key,
            format!(
                "expected one distribution ({}), found {}",
                NAMES.join(", "),
                if named.is_empty() {
                    "none".to_owned()
                } else {
                    named
                        .iter()
                        .map(|s| s.as_str())
                        .collect::<Vec<_>>()
                        .join(" and ")
                }
            ),
        ));
    };
    for k in t.keys() {
        if k != *name && !allowed.contains(&k.as_str()) {
            return Err(SweepError::key(format!("{key}.{k}"), "unknown key"));
        }
    }
    Ok((name.as_str(), &t[name.as_str()]))
}

impl Scalar {
    /// Parses `{ uniform = … }`, `{ log_uniform = … }` or `{ normal = { … } }` at `key`.
    pub fn parse(key: &str, v: &Value) -> Result<Scalar, SweepError> {
        let t = v.as_table().ok_or_else(|| {
            SweepError::key(
                key,
                "expected a distribution of one number ({ uniform = [lo, hi] }, { log_uniform = [lo, hi] }, { normal = { mean, sd } })",
            )
        })?;
        let (name, body) = single(key, t, &[])?;
        let at = format!("{key}.{name}");
        match name {
            "uniform" => {
                let (lo, hi) = pair(&at, body)?;
                Ok(Scalar::Uniform { lo, hi })
            }
            "log_uniform" => {
                let (lo, hi) = pair(&at, body)?;
                if lo <= 0.0 {
                    return Err(SweepError::key(at, "the lower bound must be > 0"));
                }
                Ok(Scalar::LogUniform { lo, hi })
            }
            "normal" => Self::parse_normal(&at, body),
            other => Err(SweepError::key(
                at,
                format!("{other} is not a distribution of one number"),
            )),
        }
    }

    fn parse_normal(at: &str, body: &Value) -> Result<Scalar, SweepError> {
        let t = body
            .as_table()
            .ok_or_else(|| SweepError::key(at, "expected { mean = …, sd = … }"))?;
        for k in t.keys() {
            if !["mean", "sd", "min", "max"].contains(&k.as_str()) {
                return Err(SweepError::key(format!("{at}.{k}"), "unknown key"));
            }
        }
        let get = |k: &str| {
            t.get(k)
                .map(|v| number(&format!("{at}.{k}"), v))
                .transpose()
        };
        let mean = get("mean")?.ok_or_else(|| SweepError::key(format!("{at}.mean"), "missing"))?;
        let sd = get("sd")?.ok_or_else(|| SweepError::key(format!("{at}.sd"), "missing"))?;
        if sd <= 0.0 {
            return Err(SweepError::key(format!("{at}.sd"), "must be > 0"));
        }
        let (min, max) = (get("min")?, get("max")?);
        if let (Some(a), Some(b)) = (min, max)
            && a >= b
        {
            return Err(SweepError::key(format!("{at}.min"), "must be below max"));
        }
        Ok(Scalar::Normal { mean, sd, min, max })
    }

    /// One draw.
    pub fn sample(&self, rng: &mut TrialRng) -> Result<f64, String> {
        match *self {
            Scalar::Uniform { lo, hi } => Ok((lo + rng.unit() * (hi - lo)).min(hi)),
            Scalar::LogUniform { lo, hi } => Ok((lo.ln() + rng.unit() * (hi.ln() - lo.ln()))
                .exp()
                .clamp(lo, hi)),
            Scalar::Normal { mean, sd, min, max } => {
                for _ in 0..MAX_REDRAWS {
                    let x = mean + sd * rng.standard_normal();
                    if min.is_none_or(|a| x >= a) && max.is_none_or(|b| x <= b) {
                        return Ok(x);
                    }
                }
                Err(format!(
                    "no normal draw within [{min:?}, {max:?}] in {MAX_REDRAWS} tries"
                ))
            }
        }
    }

    /// The ends of the support where it has them (a normal's without min/max: mean ± 4 sd),
    /// for checking a spec's scenarios before running any.
    pub fn extremes(&self) -> [f64; 2] {
        match *self {
            Scalar::Uniform { lo, hi } | Scalar::LogUniform { lo, hi } => [lo, hi],
            Scalar::Normal { mean, sd, min, max } => [
                min.unwrap_or(mean - 4.0 * sd),
                max.unwrap_or(mean + 4.0 * sd),
            ],
        }
    }

    /// `n` bins over the support (log-spaced for a log-uniform; a normal's without min/max
    /// over mean ± 3 sd).
    pub fn bins(&self, n: usize) -> Vec<BinDef> {
        let n = n.max(1);
        let edge = |i: usize| -> f64 {
            let f = i as f64 / n as f64;
            match *self {
                Scalar::Uniform { lo, hi } => lo + f * (hi - lo),
                Scalar::LogUniform { lo, hi } => (lo.ln() + f * (hi.ln() - lo.ln())).exp(),
                Scalar::Normal { mean, sd, min, max } => {
                    let (a, b) = (
                        min.unwrap_or(mean - 3.0 * sd),
                        max.unwrap_or(mean + 3.0 * sd),
                    );
                    a + f * (b - a)
                }
            }
        };
        (0..n)
            .map(|i| BinDef::Range {
                lo: edge(i),
                hi: edge(i + 1),
            })
            .collect()
    }

    fn name(&self) -> &'static str {
        match self {
            Scalar::Uniform { .. } => "uniform",
            Scalar::LogUniform { .. } => "log_uniform",
            Scalar::Normal { .. } => "normal",
        }
    }
}

impl Dist {
    /// Parses the distribution table `t` at `key` (`vary.friction.mu`, `vars.clearance_m`).
    pub fn parse(key: &str, t: &Table) -> Result<Dist, SweepError> {
        let (name, body) = single(key, t, &["labels", "weights"])?;
        if name != "choice"
            && let Some(k) = ["labels", "weights"].iter().find(|k| t.contains_key(**k))
        {
            return Err(SweepError::key(
                format!("{key}.{k}"),
                "only a choice has labels and weights",
            ));
        }
        match name {
            "choice" => Self::parse_choice(key, body, t),
            "planar" => Self::parse_planar(&format!("{key}.planar"), body),
            _ => Ok(Dist::Scalar(Scalar::parse(key, &Value::Table(t.clone()))?)),
        }
    }

    fn parse_choice(key: &str, body: &Value, t: &Table) -> Result<Dist, SweepError> {
        let at = format!("{key}.choice");
        let values = body
            .as_array()
            .filter(|a| !a.is_empty())
            .ok_or_else(|| SweepError::key(&at, "expected a non-empty array of values"))?
            .clone();
        let labels = match t.get("labels") {
            None => values
                .iter()
                .enumerate()
                .map(|(i, v)| default_label(i, v))
                .collect(),
            Some(l) => {
                let at = format!("{key}.labels");
                let l = l
                    .as_array()
                    .filter(|a| a.len() == values.len())
                    .ok_or_else(|| SweepError::key(&at, "expected one label per value"))?;
                l.iter()
                    .map(|s| {
                        s.as_str()
                            .map(str::to_owned)
                            .ok_or_else(|| SweepError::key(&at, "labels are strings"))
                    })
                    .collect::<Result<Vec<_>, _>>()?
            }
        };
        for (i, l) in labels.iter().enumerate() {
            if labels[..i].contains(l) {
                return Err(SweepError::key(
                    format!("{key}.labels"),
                    format!("label {l:?} given twice"),
                ));
            }
        }
        let weights = match t.get("weights") {
            None => vec![1.0; values.len()],
            Some(w) => {
                let at = format!("{key}.weights");
                let w = w
                    .as_array()
                    .filter(|a| a.len() == values.len())
                    .ok_or_else(|| SweepError::key(&at, "expected one weight per value"))?;
                let w = w
                    .iter()
                    .map(|x| number(&at, x))
                    .collect::<Result<Vec<_>, _>>()?;
                if w.iter().any(|x| *x < 0.0) || w.iter().sum::<f64>() <= 0.0 {
                    return Err(SweepError::key(at, "weights are ≥ 0 with a positive sum"));
                }
                w
            }
        };
        Ok(Dist::Choice {
            values,
            labels,
            weights,
        })
    }

    fn parse_planar(at: &str, body: &Value) -> Result<Dist, SweepError> {
        let t = body.as_table().ok_or_else(|| {
            SweepError::key(
                at,
                "expected { magnitude = <distribution>, direction_deg = … }",
            )
        })?;
        for k in t.keys() {
            if k != "magnitude" && k != "direction_deg" {
                return Err(SweepError::key(format!("{at}.{k}"), "unknown key"));
            }
        }
        let mkey = format!("{at}.magnitude");
        let magnitude = Scalar::parse(
            &mkey,
            t.get("magnitude")
                .ok_or_else(|| SweepError::key(&mkey, "missing"))?,
        )?;
        if magnitude.extremes()[0] < 0.0 {
            return Err(SweepError::key(
                mkey,
                "a magnitude is ≥ 0 (give min = 0 to a normal)",
            ));
        }
        let direction_deg = match t.get("direction_deg") {
            None => Scalar::Uniform { lo: 0.0, hi: 360.0 },
            Some(d) => Scalar::parse(&format!("{at}.direction_deg"), d)?,
        };
        Ok(Dist::Planar {
            magnitude,
            direction_deg,
        })
    }

    /// One draw.
    pub fn sample(&self, rng: &mut TrialRng) -> Result<Drawn, String> {
        match self {
            Dist::Scalar(s) => s.sample(rng).map(Drawn::Number),
            Dist::Planar {
                magnitude,
                direction_deg,
            } => Ok(Drawn::Planar {
                magnitude: magnitude.sample(rng)?,
                direction_deg: direction_deg.sample(rng)?,
            }),
            Dist::Choice { weights, .. } => {
                let total: f64 = weights.iter().sum();
                let mut u = rng.unit() * total;
                for (i, w) in weights.iter().enumerate() {
                    if u < *w {
                        return Ok(Drawn::Choice(i));
                    }
                    u -= w;
                }
                // rounding left u at the top: the last value with a weight
                Ok(Drawn::Choice(
                    weights.iter().rposition(|w| *w > 0.0).unwrap_or(0),
                ))
            }
        }
    }

    /// The value a draw puts into the scenario.
    pub fn value(&self, d: &Drawn) -> Value {
        match (self, d) {
            (Dist::Choice { values, .. }, Drawn::Choice(i)) => values[*i].clone(),
            (
                _,
                Drawn::Planar {
                    magnitude,
                    direction_deg,
                },
            ) => {
                let phi = direction_deg.to_radians();
                Value::Array(vec![
                    Value::Float(magnitude * phi.cos()),
                    Value::Float(magnitude * phi.sin()),
                    Value::Float(0.0),
                ])
            }
            (_, Drawn::Number(x)) => Value::Float(*x),
            (_, Drawn::Choice(i)) => Value::Integer(*i as i64),
        }
    }

    /// A draw as a number, for expressions (`[derive]`): a choice of numbers gives the number.
    pub fn number(&self, d: &Drawn) -> Option<f64> {
        match self.value(d) {
            Value::Float(f) => Some(f),
            Value::Integer(i) => Some(i as f64),
            _ => None,
        }
    }

    /// Draws at the ends of the support: each choice, each corner of a planar magnitude and
    /// direction range; for checking a spec's scenarios before running any.
    pub fn extremes(&self) -> Vec<Drawn> {
        match self {
            Dist::Scalar(s) => s.extremes().map(Drawn::Number).to_vec(),
            Dist::Planar {
                magnitude,
                direction_deg,
            } => {
                let mut v = Vec::new();
                for m in magnitude.extremes() {
                    for d in direction_deg.extremes().into_iter().chain([90.0]) {
                        v.push(Drawn::Planar {
                            magnitude: m,
                            direction_deg: d,
                        });
                    }
                }
                v
            }
            Dist::Choice { values, .. } => (0..values.len()).map(Drawn::Choice).collect(),
        }
    }

    /// The trials.csv columns of a draw named `name`.
    pub fn columns(&self, name: &str) -> Vec<String> {
        match self {
            Dist::Planar { .. } => {
                vec![format!("{name}.magnitude"), format!("{name}.direction_deg")]
            }
            _ => vec![name.to_owned()],
        }
    }

    /// The row cells of a draw (as [`Dist::columns`]).
    pub fn cells(&self, d: &Drawn) -> Vec<Cell> {
        match (self, d) {
            (Dist::Choice { labels, .. }, Drawn::Choice(i)) => {
                vec![Cell::Label(labels[*i].clone())]
            }
            (
                _,
                Drawn::Planar {
                    magnitude,
                    direction_deg,
                },
            ) => vec![Cell::Number(*magnitude), Cell::Number(*direction_deg)],
            (_, Drawn::Number(x)) => vec![Cell::Number(*x)],
            (_, Drawn::Choice(i)) => vec![Cell::Number(*i as f64)],
        }
    }

    /// The factor `summary.json` bins for a draw named `name`: the number, a planar vector's
    /// magnitude, a choice's values.
    pub fn factor(&self, name: &str, bins: usize) -> Factor {
        match self {
            Dist::Scalar(s) => Factor {
                column: name.to_owned(),
                kind: s.name().to_owned(),
                bins: s.bins(bins),
            },
            Dist::Planar { magnitude, .. } => Factor {
                column: format!("{name}.magnitude"),
                kind: magnitude.name().to_owned(),
                bins: magnitude.bins(bins),
            },
            Dist::Choice { labels, .. } => Factor {
                column: name.to_owned(),
                kind: "choice".to_owned(),
                bins: labels
                    .iter()
                    .map(|l| BinDef::Label { label: l.clone() })
                    .collect(),
            },
        }
    }
}

/// A choice's label when the spec gives none: a number or string as written, else its index.
fn default_label(i: usize, v: &Value) -> String {
    match v {
        Value::Float(_) | Value::Integer(_) | Value::Boolean(_) => v.to_string(),
        Value::String(s) => s.clone(),
        _ => format!("choice {i}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn dist(text: &str) -> Result<Dist, SweepError> {
        let t: Table = toml::from_str(&format!("d = {text}")).unwrap();
        Dist::parse("vary.x", t["d"].as_table().unwrap())
    }

    fn err(text: &str) -> String {
        dist(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_distributions_name_their_key() {
        assert!(err("{ unifrom = [0, 1] }").starts_with("vary.x: expected one distribution"));
        assert!(err("{ uniform = [1, 0] }").starts_with("vary.x.uniform: [1, 0]"));
        assert!(err("{ uniform = [0] }").starts_with("vary.x.uniform: expected [lo, hi]"));
        assert!(
            err("{ uniform = [0, 1], normal = { mean = 0, sd = 1 } }")
                .contains("normal and uniform")
        );
        assert!(err("{ log_uniform = [0, 1] }").starts_with("vary.x.log_uniform: the lower bound"));
        assert!(err("{ normal = { mean = 0, sd = 0 } }").starts_with("vary.x.normal.sd:"));
        assert!(err("{ normal = { mean = 0 } }").starts_with("vary.x.normal.sd: missing"));
        assert!(
            err("{ normal = { mean = 0, sd = 1, mn = 0 } }")
                .starts_with("vary.x.normal.mn: unknown key")
        );
        assert!(err("{ uniform = [0, 1], labels = [\"a\"] }").starts_with("vary.x.labels:"));
        assert!(err("{ choice = [] }").starts_with("vary.x.choice:"));
        assert!(err("{ choice = [1, 2], labels = [\"a\"] }").starts_with("vary.x.labels:"));
        assert!(
            err("{ choice = [1, 2], labels = [\"a\", \"a\"] }")
                .starts_with("vary.x.labels: label \"a\" given twice")
        );
        assert!(err("{ choice = [1, 2], weights = [0, 0] }").starts_with("vary.x.weights:"));
        assert!(
            err("{ planar = { magnitude = { uniform = [-1, 1] } } }")
                .starts_with("vary.x.planar.magnitude:")
        );
        assert!(err("{ planar = { size = 1 } }").starts_with("vary.x.planar.size: unknown key"));
        assert!(
            err("{ planar = { direction_deg = { uniform = [0, 1] } } }")
                .starts_with("vary.x.planar.magnitude: missing")
        );
        assert!(err("{ uniform = [0, nan] }").starts_with("vary.x.uniform: must be finite"));
    }

    #[test]
    fn choice_without_labels_labels_numbers_by_value_and_tables_by_index() {
        let Dist::Choice { labels, .. } = dist("{ choice = [0.1, { a = 1 }] }").unwrap() else {
            panic!("not a choice");
        };
        assert_eq!(labels, ["0.1", "choice 1"]);
    }

    #[test]
    fn a_zero_weight_value_is_never_chosen() {
        let d = dist("{ choice = [1, 2, 3], weights = [1, 0, 1] }").unwrap();
        for i in 0..500 {
            let mut r = TrialRng::new(0, i, "c");
            assert_ne!(d.sample(&mut r).unwrap(), Drawn::Choice(1));
        }
    }

    #[test]
    fn numbers_bin_by_range_with_outliers_in_the_end_bins_and_labels_by_name() {
        let f = dist("{ uniform = [0, 10] }").unwrap().factor("x", 5);
        let bin = |v: f64| f.bin_of(&Cell::Number(v));
        assert_eq!(bin(0.0), Some(0));
        assert_eq!(bin(1.999), Some(0));
        assert_eq!(bin(2.0), Some(1));
        assert_eq!(bin(10.0), Some(4));
        assert_eq!(bin(-1.0), Some(0));
        assert_eq!(bin(11.0), Some(4));
        assert_eq!(bin(f64::NAN), None);
        let c = dist("{ choice = [1, 2], labels = [\"a\", \"b\"] }")
            .unwrap()
            .factor("c", 5);
        assert_eq!(c.bin_of(&Cell::Label("b".into())), Some(1));
        assert_eq!(c.bin_of(&Cell::Label("z".into())), None);
    }

    #[test]
    fn log_uniform_bins_are_geometric() {
        let f = dist("{ log_uniform = [1, 1000] }").unwrap().factor("x", 3);
        let BinDef::Range { lo, hi } = f.bins[1] else {
            panic!()
        };
        assert!(
            (lo - 10.0).abs() < 1e-9 && (hi - 100.0).abs() < 1e-9,
            "{lo} {hi}"
        );
    }

    proptest! {
        #[test]
        fn samples_stay_in_their_support(seed in any::<u64>(), index in 0u64..1_000_000,
                                         lo in -1e3f64..1e3, width in 0f64..1e3) {
            let hi = lo + width;
            let mut r = TrialRng::new(seed, index, "p");
            let u = Scalar::Uniform { lo, hi }.sample(&mut r).unwrap();
            prop_assert!(u >= lo && u <= hi);
            let (a, b) = (lo.abs() + 1e-6, lo.abs() + 1e-6 + width);
            let l = Scalar::LogUniform { lo: a, hi: b }.sample(&mut r).unwrap();
            prop_assert!(l >= a && l <= b);
            let n = Scalar::Normal { mean: lo, sd: width + 1e-3, min: Some(lo - 1e-3), max: Some(hi + 1e-3) }
                .sample(&mut r).unwrap();
            prop_assert!(n >= lo - 1e-3 && n <= hi + 1e-3);
            let planar = Dist::Planar {
                magnitude: Scalar::Uniform { lo: 0.0, hi: width },
                direction_deg: Scalar::Uniform { lo: 0.0, hi: 360.0 },
            };
            let d = planar.sample(&mut r).unwrap();
            let Drawn::Planar { magnitude, direction_deg } = d else { panic!() };
            prop_assert!((0.0..=width).contains(&magnitude));
            prop_assert!((0.0..=360.0).contains(&direction_deg));
            let Value::Array(v) = planar.value(&d) else { panic!() };
            let [x, y, z] = [0, 1, 2].map(|i| v[i].as_float().unwrap());
            prop_assert_eq!(z, 0.0);
            prop_assert!((x.hypot(y) - magnitude).abs() <= 1e-12 * (1.0 + magnitude));
        }
    }
}
