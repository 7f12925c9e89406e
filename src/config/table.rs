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
    let mut rows = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| csv_err(e.to_string()))?;
        let vals = rec
            .iter()
            .enumerate()
            .map(|(j, f)| {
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
    Ok(Table { header, rows })
}
