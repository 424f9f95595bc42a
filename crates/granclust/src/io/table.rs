//! CSV tables through the `csv` crate with serde-typed rows: named columns (the struct's
//! field names), quoting, and errors that name the file and the line. Whole tables are
//! written atomically.

use crate::error::FormatError;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

fn corrupt(path: &Path, what: impl Into<String>) -> FormatError {
    FormatError::Corrupt { path: path.to_path_buf(), what: what.into() }
}

/// The header line a row type produces (its serialized field names).
pub fn header<T: Serialize + Default>() -> String {
    let mut w = csv::Writer::from_writer(vec![]);
    // Serializing into memory cannot fail for the flat rows this crate defines.
    let _ = w.serialize(T::default());
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8_lossy(&bytes).lines().next().unwrap_or_default().to_string()
}

/// The whole table as CSV text: the header (also for no rows), then one line per row.
pub fn to_text<T: Serialize + Default>(rows: &[T]) -> String {
    if rows.is_empty() {
        return format!("{}\n", header::<T>());
    }
    let mut w = csv::Writer::from_writer(vec![]);
    for r in rows {
        // In-memory serialization of flat rows cannot fail.
        let _ = w.serialize(r);
    }
    String::from_utf8_lossy(&w.into_inner().unwrap_or_default()).into_owned()
}

/// Writes rows as `path` atomically.
pub fn write<T: Serialize + Default>(path: &Path, rows: &[T]) -> Result<(), FormatError> {
    crate::io::atomic::write(path, to_text(rows).as_bytes())
}

/// Reads every row of `path`; the header must name the row type's columns in order.
pub fn read<T: DeserializeOwned + Serialize + Default>(path: &Path) -> Result<Vec<T>, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|e| FormatError::Io { path: path.to_path_buf(), error: e })?;
    from_text(path, &text)
}

/// Parses CSV text read from `path` (named in errors).
pub fn from_text<T: DeserializeOwned + Serialize + Default>(path: &Path, text: &str) -> Result<Vec<T>, FormatError> {
    let want = header::<T>();
    let got = text.lines().next().unwrap_or_default();
    if got.trim_end() != want {
        return Err(corrupt(path, format!("unexpected header (not the table granclust writes here): expected {want}")));
    }
    let mut r = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
    let mut rows = vec![];
    for (k, rec) in r.deserialize::<T>().enumerate() {
        rows.push(rec.map_err(|e| corrupt(path, format!("line {}: {e}", k + 2)))?);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Default, PartialEq, Serialize, serde::Deserialize)]
    struct Row {
        time: f64,
        #[serde(rename = "sigma_over_R")]
        sigma_over_r: Option<f64>,
        note: String,
    }

    #[test]
    fn rows_round_trip_with_quoting_and_missing_values() {
        let rows = vec![
            Row { time: 0.5, sigma_over_r: Some(0.0747), note: "a, quoted \"note\"".into() },
            Row { time: 1e-7, sigma_over_r: None, note: String::new() },
        ];
        let text = to_text(&rows);
        assert!(text.starts_with("time,sigma_over_R,note\n"), "{text}");
        let back: Vec<Row> = from_text(Path::new("t.csv"), &text).unwrap();
        assert_eq!(back, rows);
        assert_eq!(to_text::<Row>(&[]), "time,sigma_over_R,note\n");
        let bad = from_text::<Row>(Path::new("t.csv"), "time,sigma_over_R,note\n1,x,\n").unwrap_err().to_string();
        assert!(bad.starts_with("t.csv: line 2:"), "{bad}");
        let foreign = from_text::<Row>(Path::new("t.csv"), "a,b\n").unwrap_err().to_string();
        assert!(foreign.contains("unexpected header"), "{foreign}");
    }
}
