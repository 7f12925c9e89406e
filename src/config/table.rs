//! CSV files of numbers read as named columns: particle files, and the outputs that
//! [`crate::drive::compare`] holds against references.

use std::path::Path;

use crate::error::Error;

/// A CSV read as named numeric columns.
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of values.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }
}

/// Read a CSV of numbers (`nan`, `inf` accepted).
pub fn read_table(path: &Path) -> Result<Table, Error> {
    read_table_with_text(path, &[]).map(|(t, _)| t)
}

/// Read a CSV of numbers in which the columns named in `text` (when present) hold text: their
/// cells come back as strings, one `Vec` per name of `text` (empty when the file has no such
/// column), and as NaN in the numeric rows.
pub fn read_table_with_text(
    path: &Path,
    text: &[&str],
) -> Result<(Table, Vec<Vec<String>>), Error> {
    let p = path.display().to_string();
    let csv_err = |message: String| Error::Csv {
        path: p.clone(),
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .from_path(path)
        .map_err(|e| match e.into_kind() {
            csv::ErrorKind::Io(source) => Error::Io {
                path: p.clone(),
                source,
            },
            other => csv_err(format!("{other:?}")),
        })?;
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| csv_err(e.to_string()))?
        .iter()
        .map(|s| s.trim().to_string())
        .collect();
    // For each column, which of `text` it is (if any).
    let text_slot: Vec<Option<usize>> = header
        .iter()
        .map(|h| text.iter().position(|t| t == h))
        .collect();
    let mut texts = vec![Vec::new(); text.len()];
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| csv_err(e.to_string()))?;
        let vals = rec
            .iter()
            .enumerate()
            .map(|(j, f)| {
                if let Some(&Some(slot)) = text_slot.get(j) {
                    texts[slot].push(f.trim().to_string());
                    return Ok(f64::NAN);
                }
                f.trim().parse::<f64>().map_err(|_| {
                    csv_err(format!(
                        "row {} column {}: {:?} is not a number",
                        i + 1,
                        header.get(j).map(String::as_str).unwrap_or("?"),
                        f
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        rows.push(vals);
    }
    Ok((Table { header, rows }, texts))
}
