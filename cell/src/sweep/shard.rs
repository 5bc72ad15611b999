//! `--shard K/N`: the K-th (from 0) of N disjoint, contiguous slices of a sweep's trials, for
//! running one sweep on many machines under a cluster scheduler (the index from
//! `SLURM_ARRAY_TASK_ID` or `JOB_COMPLETION_INDEX`); `cell sweep merge` puts them back together.

use serde::{Deserialize, Serialize};
use std::ops::Range;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// This slice of trials `0..trials`: `[K·T/N, (K+1)·T/N)`, so the slices tile the range
    /// and differ in size by at most one trial.
    pub fn range(&self, trials: u64) -> Range<u64> {
        let at = |k: u64| (u128::from(k) * u128::from(trials) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {s:?}: expected K/N with 0 ≤ K < N, e.g. 0/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            k.trim().parse::<u64>().map_err(|_| bad())?,
            n.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_trials_disjointly() {
        for trials in [0u64, 1, 7, 100, 1001] {
            for count in [1u64, 2, 3, 8, 13] {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(trials);
                    assert_eq!(r.start, next, "{trials} trials, shard {index}/{count}");
                    assert!(r.end - r.start <= trials / count + 1);
                    next = r.end;
                }
                assert_eq!(next, trials);
            }
        }
    }

    #[test]
    fn parse_rejects_what_is_not_a_shard() {
        assert_eq!("2/4".parse::<Shard>(), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "1", "a/2", "-1/2", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
