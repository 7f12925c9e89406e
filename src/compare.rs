//! Column-by-column comparison of a result CSV against a reference CSV.
//!
//! For every numeric column of the reference, the error is the largest absolute difference over
//! all rows divided by the largest magnitude of that column in the reference (a column that is
//! zero throughout is compared absolutely). NaN equals NaN; NaN against a number is an infinite
//! error. Flag columns (`contact`, `slip`) and `step` must agree exactly, row by row.

use std::path::Path;

use crate::error::Error;

/// Columns compared exactly.
pub const EXACT_COLUMNS: [&str; 3] = ["step", "contact", "slip"];

/// The comparison of one column.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnReport {
    /// Column name.
    pub name: String,
    /// Largest |ref − ours| / max |ref| (or absolute when the column is zero).
    pub error: f64,
    /// Row (0-based) of the largest error.
    pub worst_row: usize,
    /// For exact columns: how many rows differ.
    pub mismatches: usize,
    /// Whether the column is compared exactly.
    pub exact: bool,
}

impl ColumnReport {
    /// Whether this column is within `rtol`.
    pub fn passes(&self, rtol: f64) -> bool {
        if self.exact {
            self.mismatches == 0
        } else {
            self.error <= rtol
        }
    }
}

/// The comparison of two files.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareReport {
    /// Per column, in the reference's order.
    pub columns: Vec<ColumnReport>,
    /// Rows in the reference.
    pub rows: usize,
}

impl CompareReport {
    /// Whether every column is within `rtol`.
    pub fn passes(&self, rtol: f64) -> bool {
        self.columns.iter().all(|c| c.passes(rtol))
    }

    /// The worst relative error over the inexact columns.
    pub fn worst(&self) -> Option<&ColumnReport> {
        self.columns.iter().filter(|c| !c.exact).max_by(|a, b| {
            a.error
                .partial_cmp(&b.error)
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    }

    /// A printable table, failing columns marked.
    pub fn table(&self, rtol: f64) -> String {
        let mut s = format!(
            "{:<30} {:>12} {:>8}  status\n",
            "column", "rel.error", "row"
        );
        for c in &self.columns {
            let status = if c.passes(rtol) { "ok" } else { "FAIL" };
            if c.exact {
                s += &format!(
                    "{:<30} {:>12} {:>8}  {status}\n",
                    c.name,
                    format!("{} differ", c.mismatches),
                    c.worst_row
                );
            } else {
                s += &format!(
                    "{:<30} {:>12.3e} {:>8}  {status}\n",
                    c.name, c.error, c.worst_row
                );
            }
        }
        s
    }
}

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

/// Compare `ours` against `reference`, column by column.
pub fn compare_tables(
    reference: &Table,
    ours: &Table,
    ref_name: &str,
    ours_name: &str,
) -> Result<CompareReport, Error> {
    if reference.rows.len() != ours.rows.len() {
        return Err(Error::Csv {
            path: ours_name.to_string(),
            message: format!(
                "{} rows, but {ref_name} has {}",
                ours.rows.len(),
                reference.rows.len()
            ),
        });
    }
    let mut columns = Vec::new();
    for name in &reference.header {
        let r = reference.column(name).expect("own header");
        let o = ours.column(name).ok_or_else(|| Error::Csv {
            path: ours_name.to_string(),
            message: format!("has no column `{name}` (present in {ref_name})"),
        })?;
        let exact = EXACT_COLUMNS.contains(&name.as_str());
        let mut report = ColumnReport {
            name: name.clone(),
            error: 0.0,
            worst_row: 0,
            mismatches: 0,
            exact,
        };
        if exact {
            for (i, (a, b)) in r.iter().zip(&o).enumerate() {
                if a != b && !(a.is_nan() && b.is_nan()) {
                    if report.mismatches == 0 {
                        report.worst_row = i;
                    }
                    report.mismatches += 1;
                }
            }
        } else {
            let scale = r
                .iter()
                .filter(|x| x.is_finite())
                .fold(0.0f64, |m, x| m.max(x.abs()));
            let scale = if scale > 0.0 { scale } else { 1.0 };
            for (i, (a, b)) in r.iter().zip(&o).enumerate() {
                let e = if a.is_nan() && b.is_nan() || a == b {
                    0.0
                } else if a.is_nan() || b.is_nan() {
                    f64::INFINITY
                } else {
                    (a - b).abs() / scale
                };
                if e > report.error || (e.is_nan() && !report.error.is_nan()) {
                    report.error = e;
                    report.worst_row = i;
                }
            }
        }
        columns.push(report);
    }
    Ok(CompareReport {
        columns,
        rows: reference.rows.len(),
    })
}

/// Compare two CSV files.
pub fn compare_files(reference: &Path, ours: &Path) -> Result<CompareReport, Error> {
    let r = read_table(reference)?;
    let o = read_table(ours)?;
    compare_tables(
        &r,
        &o,
        &reference.display().to_string(),
        &ours.display().to_string(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(header: &[&str], rows: Vec<Vec<f64>>) -> Table {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows,
        }
    }

    #[test]
    fn relative_to_column_scale() {
        let r = t(&["step", "f"], vec![vec![0., 10.], vec![1., -20.]]);
        let o = t(&["step", "f"], vec![vec![0., 10.], vec![1., -20.002]]);
        let rep = compare_tables(&r, &o, "r", "o").unwrap();
        assert!((rep.columns[1].error - 1e-4).abs() < 1e-12);
        assert_eq!(rep.columns[1].worst_row, 1);
        assert!(!rep.passes(1e-5));
        assert!(rep.passes(1e-3));
    }

    #[test]
    fn nan_against_number_fails_and_flags_are_exact() {
        let r = t(&["contact", "u"], vec![vec![0., f64::NAN], vec![1., 1.]]);
        let o = t(&["contact", "u"], vec![vec![1., 0.5], vec![1., 1.]]);
        let rep = compare_tables(&r, &o, "r", "o").unwrap();
        assert_eq!(rep.columns[0].mismatches, 1);
        assert!(rep.columns[1].error.is_infinite());
        assert!(!rep.passes(1.0));
    }

    #[test]
    fn nan_equals_nan() {
        let r = t(&["u"], vec![vec![f64::NAN]]);
        let rep = compare_tables(&r, &t(&["u"], vec![vec![f64::NAN]]), "r", "o").unwrap();
        assert!(rep.passes(0.0));
    }
}
