//! summary.json: success rates with Wilson 95 % intervals, overall, per hole chamfer and per
//! bin of each drawn factor; the outcomes; the medians the mission's targets are stated in.
//! A pure function of the sweep's description and its rows (in index order), so a merge of
//! shards writes the same bytes as the unsharded run.

use super::dist::BinDef;
use super::judge::{JUDGE, TrialOutcome};
use super::output::SweepMeta;
use super::row::TrialRow;
use serde_json::{Value, json};

/// z of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval for `k` successes in `n` trials at normal quantile `z`;
/// `None` for no trials.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    // the bounds are exactly 0 at k = 0 and 1 at k = n (centre ∓ half cancel in exact arithmetic)
    let lo = if k == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    Some((lo, hi))
}

/// `{ n, inserted, rate, wilson95 }` of some rows.
fn rate<'r>(rows: impl Iterator<Item = &'r TrialRow>) -> Value {
    let (mut n, mut k) = (0u64, 0u64);
    for r in rows {
        n += 1;
        k += u64::from(r.inserted());
    }
    json!({
        "n": n,
        "inserted": k,
        "rate": (n > 0).then(|| k as f64 / n as f64),
        "wilson95": wilson(k, n, Z95).map(|(lo, hi)| [lo, hi]),
    })
}

/// Linear-interpolation quantile (q in [0, 1]) of sorted values.
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let x = q * last as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    Some(match sorted.get(i + 1) {
        Some(next) => sorted[i] + f * (next - sorted[i]),
        None => sorted[i],
    })
}

/// `{ n, median, p90, max }` of some values.
fn spread(values: impl Iterator<Item = f64>) -> Value {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    json!({
        "n": v.len(),
        "median": quantile(&v, 0.5),
        "p90": quantile(&v, 0.9),
        "max": v.last(),
    })
}

/// The distinct hole chamfer widths of the rows, in increasing order.
pub fn chamfer_widths(rows: &[TrialRow]) -> Vec<f64> {
    let mut w: Vec<f64> = rows.iter().map(|r| r.inputs.hole_chamfer_width_m).collect();
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

/// The summary of `rows` (in index order) of the sweep `meta`.
pub fn summary(meta: &SweepMeta, rows: &[TrialRow]) -> Value {
    let inserted = || rows.iter().filter(|r| r.inserted());
    let outcomes: serde_json::Map<String, Value> = TrialOutcome::LABELS
        .iter()
        .map(|l| {
            (
                l.to_string(),
                json!(rows.iter().filter(|r| r.outcome == *l).count()),
            )
        })
        .collect();
    let by_chamfer: Vec<Value> = chamfer_widths(rows)
        .into_iter()
        .map(|w| {
            let of = |r: &&TrialRow| r.inputs.hole_chamfer_width_m == w;
            let mut v = rate(rows.iter().filter(of));
            v["hole_chamfer_width_m"] = json!(w);
            v["contact_to_inserted_s"] = spread(
                inserted()
                    .filter(of)
                    .filter_map(|r| r.contact_to_inserted_s),
            );
            v
        })
        .collect();
    let col = |name: &str| meta.columns.iter().position(|c| c.name == name);
    let factors: Vec<Value> = meta
        .factors
        .iter()
        .map(|f| {
            let at = col(&f.column);
            let bins: Vec<Value> = f
                .bins
                .iter()
                .enumerate()
                .map(|(b, def)| {
                    let mut v = rate(rows.iter().filter(|r| {
                        at.and_then(|i| r.draws.get(i)).and_then(|c| f.bin_of(c)) == Some(b)
                    }));
                    match def {
                        BinDef::Range { lo, hi } => {
                            v["lo"] = json!(lo);
                            v["hi"] = json!(hi);
                        }
                        BinDef::Label { label } => v["label"] = json!(label),
                    }
                    v
                })
                .collect();
            json!({ "column": f.column, "kind": f.kind, "bins": bins })
        })
        .collect();
    json!({
        "spec": meta.spec,
        "description": meta.description,
        "base": meta.base,
        "seed": meta.seed,
        "trials": meta.trials,
        "shard": meta.shard.map(|s| s.to_string()),
        "rows": rows.len(),
        "judge": JUDGE,
        "overall": rate(rows.iter()),
        "outcomes": outcomes,
        "by_hole_chamfer": by_chamfer,
        "contact_to_inserted_s": spread(inserted().filter_map(|r| r.contact_to_inserted_s)),
        "peak_force_n": spread(rows.iter().map(|r| r.peak_force_n)),
        "factors": factors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed forms: k = 0 → [0, z²/(n + z²)], k = n → [n/(n + z²), 1]; published values for
    /// 5/10 (0.2366, 0.7634) and 8/10 (0.4902, 0.9433).
    #[test]
    fn wilson_matches_closed_forms_and_published_values() {
        let z2 = Z95 * Z95;
        let (lo, hi) = wilson(0, 10, Z95).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - z2 / (10.0 + z2)).abs() < 1e-12);
        let (lo, hi) = wilson(10, 10, Z95).unwrap();
        assert!((lo - 10.0 / (10.0 + z2)).abs() < 1e-12);
        assert_eq!(hi, 1.0);
        let (lo, hi) = wilson(5, 10, Z95).unwrap();
        assert!(
            (lo - 0.2366).abs() < 1e-4 && (hi - 0.7634).abs() < 1e-4,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(8, 10, Z95).unwrap();
        assert!(
            (lo - 0.4902).abs() < 1e-4 && (hi - 0.9433).abs() < 1e-4,
            "{lo} {hi}"
        );
        // the mission target: 990 of 1000 has a lower bound of 0.9817
        let (lo, _) = wilson(990, 1000, Z95).unwrap();
        assert!((lo - 0.98169).abs() < 1e-4, "{lo}");
        assert_eq!(wilson(0, 0, Z95), None);
        assert_eq!(wilson(3, 2, Z95), None);
    }

    #[test]
    fn quantiles_interpolate_between_ranks() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert_eq!(quantile(&v, 0.0), Some(1.0));
        assert_eq!(quantile(&v, 1.0), Some(4.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
