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
    rows_by_name(path, text)
}

/// The rows of CSV text, each field taken by its header's name.
fn rows_by_name<T: DeserializeOwned>(path: &Path, text: &str) -> Result<Vec<T>, FormatError> {
    let mut r = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
    let mut rows = vec![];
    for (k, rec) in r.deserialize::<T>().enumerate() {
        rows.push(rec.map_err(|e| corrupt(path, format!("line {}: {e}", k + 2)))?);
    }
    Ok(rows)
}

/// Reads `path` as [`read`] does, also when it was written before the row type's last columns
/// were added (its header a leading part of the type's, cut at a column): those columns read as
/// their `#[serde(default)]`; a missing column without one makes the header unexpected.
pub fn read_with_later_columns_defaulted<T: DeserializeOwned + Serialize + Default>(
    path: &Path,
) -> Result<Vec<T>, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|e| FormatError::Io { path: path.to_path_buf(), error: e })?;
    from_text_with_later_columns_defaulted(path, &text)
}

/// [`read_with_later_columns_defaulted`] of CSV text read from `path` (named in errors).
pub fn from_text_with_later_columns_defaulted<T: DeserializeOwned + Serialize + Default>(
    path: &Path,
    text: &str,
) -> Result<Vec<T>, FormatError> {
    let want = header::<T>();
    let got = text.lines().next().unwrap_or_default().trim_end();
    if got == want || got.is_empty() || !want.strip_prefix(got).is_some_and(|rest| rest.starts_with(',')) {
        return from_text(path, text);
    }
    rows_by_name(path, text).map_err(|e| match e {
        // A dropped column that has no default: not a table of this type from before.
        FormatError::Corrupt { what, .. } if what.contains("missing field") => {
            corrupt(path, format!("unexpected header (not the table granclust writes here, {what}): expected {want}"))
        }
        e => e,
    })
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

    #[derive(Debug, Default, PartialEq, Serialize, serde::Deserialize)]
    struct Later {
        time: f64,
        #[serde(default)]
        added: bool,
    }

    #[test]
    fn a_table_from_before_a_column_was_added_reads_it_as_its_default_and_nothing_else_passes() {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path().join("t.csv");
        std::fs::write(&p, "time\n0.5\n").unwrap();
        assert_eq!(read_with_later_columns_defaulted::<Later>(&p).unwrap(), [Later { time: 0.5, added: false }]);
        assert!(read::<Later>(&p).unwrap_err().to_string().contains("unexpected header"));
        // Not a leading part at a column (a renamed or truncated name), or another table: refused.
        for head in ["tim", "added", "time,other"] {
            std::fs::write(&p, format!("{head}\n0.5\n")).unwrap();
            let e = read_with_later_columns_defaulted::<Later>(&p).unwrap_err().to_string();
            assert!(e.contains("unexpected header"), "{head}: {e}");
        }
        // A missing column without a default makes the header unexpected, naming the column.
        let p2 = tmp.path().join("r.csv");
        std::fs::write(&p2, "time\n0.5\n").unwrap();
        let e = read_with_later_columns_defaulted::<Row>(&p2).unwrap_err().to_string();
        assert!(e.contains("unexpected header") && e.contains("note"), "{e}");
        // A bad row of a table from before is refused with its line.
        std::fs::write(&p, "time\nfast\n").unwrap();
        let e = read_with_later_columns_defaulted::<Later>(&p).unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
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
