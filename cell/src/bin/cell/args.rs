//! Value parsers for the numeric flags: a finite number inside the flag's range, which its
//! `--help` states. An out-of-range value is a usage error naming the flag and the range.

/// Parses a finite number in [`lo`, `hi`].
pub fn closed(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |s| within(s, |x| x >= lo && x <= hi, format!("[{lo}, {hi}]"))
}

/// Parses a finite number in (`lo`, `hi`].
pub fn open_closed(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |s| within(s, |x| x > lo && x <= hi, format!("({lo}, {hi}]"))
}

/// As [`closed`], as the f32 the firmware models take.
pub fn closed_f32(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f32, String> + Clone + Send + Sync {
    let p = closed(lo, hi);
    move |s| p(s).map(|x| x as f32)
}

/// As [`open_closed`], as the f32 the firmware models take.
pub fn open_closed_f32(
    lo: f64,
    hi: f64,
) -> impl Fn(&str) -> Result<f32, String> + Clone + Send + Sync {
    let p = open_closed(lo, hi);
    move |s| p(s).map(|x| x as f32)
}

fn within(s: &str, ok: impl Fn(f64) -> bool, range: String) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && ok(x) {
        Ok(x)
    } else {
        Err(format!("{s} is not in {range}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_take_their_ends_as_written_and_nothing_else() {
        let p = open_closed(0.0, 2.0);
        assert_eq!(p("2"), Ok(2.0));
        assert_eq!(p("1e-3"), Ok(1e-3));
        for bad in ["0", "-0.3", "2.0001", "NaN", "inf", "-inf", "x", ""] {
            assert!(p(bad).is_err(), "{bad}");
        }
        let p = closed(0.0, 1.0);
        assert_eq!(p("0"), Ok(0.0));
        assert_eq!(p("1"), Ok(1.0));
        assert_eq!(p("-0.1"), Err("-0.1 is not in [0, 1]".to_owned()));
    }
}
