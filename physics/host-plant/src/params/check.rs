//! Range checks that name the value they reject. Every check fails on a NaN.

// Guards are written `!(x > lo && …)` on purpose: a NaN fails them and is rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

/// A parameter is out of its range or inconsistent with another one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A value is outside its range.
    #[error("{key} = {value}: must be in {range}")]
    Range {
        /// dotted path, e.g. `contact.stiffness_n_per_m`
        key: String,
        /// the offending value
        value: f64,
        /// the allowed range in interval notation
        range: String,
    },
    /// A value is inconsistent with another one.
    #[error("{key}: {reason}")]
    Invalid {
        /// dotted path
        key: String,
        /// why
        reason: String,
    },
}

impl ParamError {
    /// The same error with its key inside `section` (`a_m` → `rcc.a_m`).
    pub fn within(self, section: &str) -> ParamError {
        match self {
            ParamError::Range { key, value, range } => ParamError::Range {
                key: format!("{section}.{key}"),
                value,
                range,
            },
            ParamError::Invalid { key, reason } => ParamError::Invalid {
                key: format!("{section}.{key}"),
                reason,
            },
        }
    }
}

/// The limits as the code writes them: 1e10 and 1e-6, not 10000000000 and 0.000001.
fn fmt_num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn range_err(key: &str, value: f64, range: String) -> Result<(), ParamError> {
    Err(ParamError::Range {
        key: key.to_string(),
        value,
        range,
    })
}

/// `value` ∈ (lo, hi].
pub fn open_closed(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if value > lo && value <= hi {
        Ok(())
    } else {
        range_err(key, value, format!("({}, {}]", fmt_num(lo), fmt_num(hi)))
    }
}

/// `value` ∈ [lo, hi].
pub fn closed(key: &str, value: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if value >= lo && value <= hi {
        Ok(())
    } else {
        range_err(key, value, format!("[{}, {}]", fmt_num(lo), fmt_num(hi)))
    }
}

/// Every component of `v` ∈ [−lim, lim]; the error names the component (`key[1]`).
pub fn vec_closed(key: &str, v: &[f64; 3], lim: f64) -> Result<(), ParamError> {
    for (k, x) in v.iter().enumerate() {
        closed(&format!("{key}[{k}]"), *x, -lim, lim)?;
    }
    Ok(())
}

/// A stroke [min, max]: both ends in [lo, hi], min below max.
pub fn stroke(key: &str, s: [f64; 2], lo: f64, hi: f64) -> Result<(), ParamError> {
    closed(&format!("{key}[0]"), s[0], lo, hi)?;
    closed(&format!("{key}[1]"), s[1], lo, hi)?;
    if !(s[0] < s[1]) {
        return invalid(key, "min must be below max");
    }
    Ok(())
}

/// An integer `value` ∈ [lo, hi]; `range` is how the error writes the range.
pub fn integer(key: &str, value: u64, lo: u64, hi: u64, range: &str) -> Result<(), ParamError> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        range_err(key, value as f64, range.to_string())
    }
}

/// `value` is a finite number (for a field the chosen kind does not use: it must still be a
/// number, so that a typo such as `nan` cannot hide in it).
pub fn finite(key: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() {
        Ok(())
    } else {
        range_err(key, value, "(−∞, ∞) (a finite number)".to_string())
    }
}

/// An inconsistency, named.
pub fn invalid(key: &str, reason: &str) -> Result<(), ParamError> {
    Err(ParamError::Invalid {
        key: key.to_string(),
        reason: reason.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_fails_every_range() {
        assert!(open_closed("x", f64::NAN, 0.0, 1.0).is_err());
        assert!(closed("x", f64::NAN, 0.0, 1.0).is_err());
        assert!(stroke("x", [0.1, f64::NAN], 0.0, 1.0).is_err());
        assert!(finite("x", f64::NAN).is_err());
        assert!(finite("x", f64::NEG_INFINITY).is_err());
        assert!(finite("x", -1e300).is_ok());
    }

    #[test]
    fn within_prefixes_the_key_and_keeps_the_message() {
        let e = open_closed("stiffness_n_per_m", -1.0, 1e5, 1e10)
            .unwrap_err()
            .within("contact");
        assert_eq!(
            e.to_string(),
            "contact.stiffness_n_per_m = -1: must be in (1e5, 1e10]"
        );
    }
}
