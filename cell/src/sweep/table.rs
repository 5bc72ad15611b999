//! trials.csv: one row per trial, written by a sweep and read back by `cell sweep merge`.
//! Numbers in the shortest form that reads back to the same bits (`{:e}`), so a merge
//! rewrites every byte as the unsharded run would; an empty cell is a quantity the trial did
//! not reach (no contact, never at depth).

use super::dist::Cell;
use super::error::SweepError;
use super::row::{Inputs, TrialRow};
use serde::{Deserialize, Serialize};

/// A draw column: its name, and whether it holds a choice's labels (else numbers).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    pub name: String,
    pub label: bool,
}

/// The columns after the draws.
pub const FIXED: [&str; 18] = [
    "clearance_m",
    "lateral_error_m",
    "tilt_error_deg",
    "mu",
    "hole_chamfer_width_m",
    "outcome",
    "verdict",
    "first_contact_s",
    "inserted_s",
    "contact_to_inserted_s",
    "agents_inserted_s",
    "peak_force_n",
    "final_x_m",
    "final_y_m",
    "final_tilt_deg",
    "final_depth_m",
    "ticks",
    "digest",
];

fn header(columns: &[Column]) -> Vec<String> {
    std::iter::once("index".to_owned())
        .chain(columns.iter().map(|c| c.name.clone()))
        .chain(FIXED.iter().map(|s| (*s).to_owned()))
        .collect()
}

fn num(x: f64) -> String {
    format!("{x:e}")
}

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// The CSV text of `rows` (in the order given) with draw columns `columns`.
pub fn write(columns: &[Column], rows: &[TrialRow]) -> Result<String, SweepError> {
    let err = |e: csv::Error| SweepError::Output {
        path: "trials.csv".to_owned(),
        message: e.to_string(),
    };
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.write_record(header(columns)).map_err(err)?;
    for r in rows {
        let i = &r.inputs;
        let mut rec: Vec<String> = vec![r.index.to_string()];
        rec.extend(r.draws.iter().map(|c| match c {
            Cell::Number(x) => num(*x),
            Cell::Label(l) => l.clone(),
        }));
        rec.extend([
            num(i.clearance_m),
            num(i.lateral_error_m),
            num(i.tilt_error_deg),
            num(i.mu),
            num(i.hole_chamfer_width_m),
            r.outcome.clone(),
            r.verdict.clone(),
            opt(r.first_contact_s),
            opt(r.inserted_s),
            opt(r.contact_to_inserted_s),
            opt(r.agents_inserted_s),
            num(r.peak_force_n),
            num(r.final_x_m),
            num(r.final_y_m),
            num(r.final_tilt_deg),
            num(r.final_depth_m),
            r.ticks.to_string(),
            format!("{:016x}", r.digest),
        ]);
        w.write_record(&rec).map_err(err)?;
    }
    let bytes = w.into_inner().map_err(|e| SweepError::Output {
        path: "trials.csv".to_owned(),
        message: e.to_string(),
    })?;
    String::from_utf8(bytes).map_err(|e| SweepError::Output {
        path: "trials.csv".to_owned(),
        message: e.to_string(),
    })
}

/// Reads trials.csv text written by [`write()`] with the same draw columns; `origin` names it in
/// errors.
pub fn read(text: &str, columns: &[Column], origin: &str) -> Result<Vec<TrialRow>, SweepError> {
    let bad = |line: u64, m: String| SweepError::Merge(format!("{origin}:{line}: {m}"));
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(text.as_bytes());
    let mut records = r.records();
    let head = records
        .next()
        .ok_or_else(|| bad(1, "empty".to_owned()))?
        .map_err(|e| bad(1, e.to_string()))?;
    let want = header(columns);
    if head.iter().ne(want.iter().map(String::as_str)) {
        return Err(bad(
            1,
            format!("header is not this sweep's: expected {}", want.join(",")),
        ));
    }
    let mut rows = Vec::new();
    for (n, rec) in records.enumerate() {
        let line = n as u64 + 2;
        let rec = rec.map_err(|e| bad(line, e.to_string()))?;
        rows.push(parse_row(&rec, columns).map_err(|m| bad(line, m))?);
    }
    Ok(rows)
}

/// The fields of one record, in order.
struct Fields<'r>(csv::StringRecordIter<'r>);

impl<'r> Fields<'r> {
    fn text(&mut self, what: &str) -> Result<&'r str, String> {
        self.0.next().ok_or_else(|| format!("no {what} column"))
    }

    fn number(&mut self, what: &str) -> Result<f64, String> {
        let s = self.text(what)?;
        s.parse()
            .map_err(|_| format!("{what}: {s:?} is not a number"))
    }

    fn optional(&mut self, what: &str) -> Result<Option<f64>, String> {
        let s = self.text(what)?;
        if s.is_empty() {
            return Ok(None);
        }
        s.parse()
            .map(Some)
            .map_err(|_| format!("{what}: {s:?} is not a number"))
    }

    fn integer<T: TryFrom<u64>>(&mut self, what: &str, radix16: bool) -> Result<T, String> {
        let s = self.text(what)?;
        let v = if radix16 {
            u64::from_str_radix(s, 16).ok()
        } else {
            s.parse::<u64>().ok()
        };
        v.and_then(|v| T::try_from(v).ok())
            .ok_or_else(|| format!("{what}: {s:?} is not an integer"))
    }
}

fn parse_row(rec: &csv::StringRecord, columns: &[Column]) -> Result<TrialRow, String> {
    if rec.len() != 1 + columns.len() + FIXED.len() {
        return Err(format!(
            "{} fields, the header has {}",
            rec.len(),
            1 + columns.len() + FIXED.len()
        ));
    }
    let mut f = Fields(rec.iter());
    let index = f.integer("index", false)?;
    let mut draws = Vec::with_capacity(columns.len());
    for c in columns {
        draws.push(if c.label {
            Cell::Label(f.text(&c.name)?.to_owned())
        } else {
            Cell::Number(f.number(&c.name)?)
        });
    }
    Ok(TrialRow {
        index,
        draws,
        inputs: Inputs {
            clearance_m: f.number("clearance_m")?,
            lateral_error_m: f.number("lateral_error_m")?,
            tilt_error_deg: f.number("tilt_error_deg")?,
            mu: f.number("mu")?,
            hole_chamfer_width_m: f.number("hole_chamfer_width_m")?,
        },
        outcome: f.text("outcome")?.to_owned(),
        verdict: f.text("verdict")?.to_owned(),
        first_contact_s: f.optional("first_contact_s")?,
        inserted_s: f.optional("inserted_s")?,
        contact_to_inserted_s: f.optional("contact_to_inserted_s")?,
        agents_inserted_s: f.optional("agents_inserted_s")?,
        peak_force_n: f.number("peak_force_n")?,
        final_x_m: f.number("final_x_m")?,
        final_y_m: f.number("final_y_m")?,
        final_tilt_deg: f.number("final_tilt_deg")?,
        final_depth_m: f.number("final_depth_m")?,
        ticks: f.integer("ticks", false)?,
        digest: f.integer("digest", true)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: u64, label: &str, reached: Option<f64>) -> TrialRow {
        TrialRow {
            index,
            draws: vec![
                Cell::Number(0.1 + index as f64 / 3.0),
                Cell::Label(label.to_owned()),
            ],
            inputs: Inputs {
                clearance_m: 2.4e-5,
                lateral_error_m: 1.0 / 3.0 * 1e-4,
                tilt_error_deg: 0.2,
                mu: 0.2,
                hole_chamfer_width_m: 4.999999999999999e-4,
            },
            outcome: "inserted".to_owned(),
            verdict: "inserted".to_owned(),
            first_contact_s: Some(4.023),
            inserted_s: reached,
            contact_to_inserted_s: reached.map(|r| r - 4.023),
            agents_inserted_s: None,
            peak_force_n: 197.123456789,
            final_x_m: -8.1e-6,
            final_y_m: f64::MIN_POSITIVE,
            final_tilt_deg: 0.0,
            final_depth_m: -0.0,
            ticks: 10326,
            digest: 0x502c_a4cc_29a1_7f0e,
        }
    }

    #[test]
    fn rows_read_back_bit_for_bit_labels_with_commas_and_quotes_included() {
        let columns = [
            Column {
                name: "vary.friction.mu".into(),
                label: false,
            },
            Column {
                name: "vary.parts.hole_chamfer".into(),
                label: true,
            },
        ];
        let rows = vec![row(0, "45°, \"0.5\" mm", Some(9.1)), row(1, "none", None)];
        let text = write(&columns, &rows).unwrap();
        let back = read(&text, &columns, "t").unwrap();
        assert_eq!(back, rows);
        assert_eq!(write(&columns, &back).unwrap(), text);
    }

    #[test]
    fn a_foreign_header_or_a_short_row_is_an_error_naming_the_line() {
        let columns = [Column {
            name: "vary.friction.mu".into(),
            label: false,
        }];
        let text = write(&columns, &[]).unwrap();
        let other = [Column {
            name: "vary.x".into(),
            label: false,
        }];
        assert!(
            read(&text, &other, "t")
                .unwrap_err()
                .to_string()
                .starts_with("merge: t:1: header")
        );
        let short = format!("{text}0,1\n");
        let err = read(&short, &columns, "t").unwrap_err().to_string();
        assert!(err.starts_with("merge: t:2:"), "{err}");
    }
}
