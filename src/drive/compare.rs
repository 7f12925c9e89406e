//! Column-by-column comparison of a result CSV against a reference CSV.
//!
//! Every numeric column of the reference gets three measures of disagreement:
//! * **bits** — how many rows are not the same `f64` bit for bit (NaN equals NaN; `0` and `-0`
//!   differ), the first such row with both values, and the largest distance in ulps. A tolerance
//!   of 0 means exactly this: every row bit for bit.
//! * **column error** — the largest |ref − ours| over the rows divided by the largest finite
//!   magnitude of that column in the reference (a column that is zero throughout is compared
//!   absolutely). It says how large a difference is against the column's scale, but a row far
//!   below that scale (a force 4000× smaller than the column's peak) can be wrong in every digit
//!   and still pass.
//! * **row error** — the largest |ref − ours| / max(|ref|, floor) over the rows: each row against
//!   its own magnitude, down to the absolute `floor` (so that a reference value of 0 against a
//!   tiny difference gives a finite number).
//!
//! NaN against a number is an infinite error in both. Flag columns (`contact`, `slip`) and `step`
//! must agree exactly, row by row, whatever the tolerance.

use std::path::Path;

pub use crate::config::table::{read_table, Table};
use crate::error::Error;

/// Columns compared exactly.
pub const EXACT_COLUMNS: [&str; 3] = ["step", "contact", "slip"];

/// The default absolute floor of the row error: below it a reference value counts as this
/// small (the smallest normal `f64`, so that only a true zero is floored).
pub const DEFAULT_FLOOR: f64 = f64::MIN_POSITIVE;

/// What a comparison allows. A tolerance of 0 means bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest allowed column error (relative to the column's largest magnitude); 0: exact.
    pub rtol: f64,
    /// Largest allowed row error (relative to each row's own magnitude), if any; 0: exact.
    pub row_rtol: Option<f64>,
}

impl Tolerance {
    /// Bit for bit: every row of every column the same `f64`.
    pub const EXACT: Tolerance = Tolerance {
        rtol: 0.,
        row_rtol: None,
    };

    /// Column errors up to `rtol` (0: bit for bit), no row criterion.
    pub fn column(rtol: f64) -> Self {
        Tolerance {
            rtol,
            row_rtol: None,
        }
    }

    /// Whether this asks for bit-for-bit equality.
    pub fn is_exact(&self) -> bool {
        self.rtol == 0. || self.row_rtol == Some(0.)
    }
}

impl std::fmt::Display for Tolerance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_exact() {
            return write!(f, "bit for bit");
        }
        write!(f, "rtol {:e}", self.rtol)?;
        if let Some(r) = self.row_rtol {
            write!(f, ", row rtol {r:e}")?;
        }
        Ok(())
    }
}

/// The comparison of one column.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnReport {
    /// Column name.
    pub name: String,
    /// Largest |ref − ours| / max |ref| (or absolute when the column is zero).
    pub error: f64,
    /// Row (0-based) of the largest column error.
    pub worst_row: usize,
    /// Largest |ref − ours| / max(|ref|, floor), row by row.
    pub row_error: f64,
    /// Row (0-based) of the largest row error.
    pub worst_row_of_row_error: usize,
    /// How many rows are not the same `f64` bit for bit.
    pub mismatches: usize,
    /// The first such row: (row, reference value, our value).
    pub first_mismatch: Option<(usize, f64, f64)>,
    /// The largest distance in ulps over the rows (`u64::MAX` for NaN against a number or
    /// values of opposite sign beyond the range).
    pub max_ulps: u64,
    /// Whether the column is compared exactly whatever the tolerance (`step` and the flags).
    pub exact: bool,
}

/// Distance in ulps between two doubles: how many representable values lie between them
/// (0 for identical bits; +0 and −0 are 1 apart; NaN against a number is `u64::MAX`).
pub fn ulps_apart(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() {
            0
        } else {
            u64::MAX
        };
    }
    // Map the doubles onto a monotone integer line: negative values below the positive ones.
    let key = |x: f64| -> i128 {
        let bits = x.to_bits() as i128;
        if x.is_sign_negative() {
            -(bits & 0x7fff_ffff_ffff_ffff) - 1
        } else {
            bits
        }
    };
    u64::try_from((key(a) - key(b)).unsigned_abs()).unwrap_or(u64::MAX)
}

/// Whether two values are the same `f64` bit for bit (any NaN equals any NaN).
pub fn same_bits(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

impl ColumnReport {
    /// Whether this column is within `tol`.
    pub fn passes(&self, tol: &Tolerance) -> bool {
        if self.exact || tol.is_exact() {
            return self.mismatches == 0;
        }
        self.error <= tol.rtol && tol.row_rtol.is_none_or(|r| self.row_error <= r)
    }

    /// Why the column fails `tol`, in one line (`None` when it passes).
    pub fn reason(&self, tol: &Tolerance) -> Option<String> {
        if self.passes(tol) {
            return None;
        }
        let first = self
            .first_mismatch
            .map(|(k, r, o)| format!("first at row {k}: reference {r:e}, ours {o:e}"))
            .unwrap_or_default();
        Some(if self.exact || tol.is_exact() {
            format!(
                "{}: {} of the rows differ in their bits ({first}; largest {} ulps, row error {:.3e}, column error {:.3e})",
                self.name,
                self.mismatches,
                fmt_ulps(self.max_ulps),
                self.row_error,
                self.error
            )
        } else {
            format!(
                "{}: column error {:.3e} at row {} (allowed {:e}), row error {:.3e} at row {}{} ({} rows differ in their bits, {first})",
                self.name,
                self.error,
                self.worst_row,
                tol.rtol,
                self.row_error,
                self.worst_row_of_row_error,
                tol.row_rtol.map(|r| format!(" (allowed {r:e})")).unwrap_or_default(),
                self.mismatches
            )
        })
    }
}

fn fmt_ulps(u: u64) -> String {
    if u == u64::MAX {
        "NaN/inf".into()
    } else {
        u.to_string()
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
    /// Whether every column is within `tol`.
    pub fn passes(&self, tol: &Tolerance) -> bool {
        self.columns.iter().all(|c| c.passes(tol))
    }

    /// One line per failing column saying why (empty when everything passes).
    pub fn reasons(&self, tol: &Tolerance) -> Vec<String> {
        self.columns.iter().filter_map(|c| c.reason(tol)).collect()
    }

    /// A printable table, failing columns marked.
    pub fn table(&self, tol: &Tolerance) -> String {
        let mut s = format!(
            "{:<30} {:>12} {:>8} {:>12} {:>8} {:>10} {:>8}  status\n",
            "column", "col.error", "row", "row.error", "row", "bits.diff", "ulps"
        );
        for c in &self.columns {
            let status = if c.passes(tol) { "ok" } else { "FAIL" };
            s += &format!(
                "{:<30} {:>12.3e} {:>8} {:>12.3e} {:>8} {:>10} {:>8}  {status}\n",
                c.name,
                c.error,
                c.worst_row,
                c.row_error,
                c.worst_row_of_row_error,
                c.mismatches,
                fmt_ulps(c.max_ulps)
            );
        }
        s
    }
}

/// The three measures of one column (see the module doc); `floor` is the row error's absolute
/// floor.
pub fn compare_column(name: &str, r: &[f64], o: &[f64], floor: f64) -> ColumnReport {
    let mut c = ColumnReport {
        name: name.to_string(),
        error: 0.0,
        worst_row: 0,
        row_error: 0.0,
        worst_row_of_row_error: 0,
        mismatches: 0,
        first_mismatch: None,
        max_ulps: 0,
        exact: EXACT_COLUMNS.contains(&name),
    };
    let scale = r
        .iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    for (i, (&a, &b)) in r.iter().zip(o).enumerate() {
        if same_bits(a, b) {
            continue;
        }
        c.mismatches += 1;
        c.first_mismatch.get_or_insert((i, a, b));
        c.max_ulps = c.max_ulps.max(ulps_apart(a, b));
        let (e, re) = if a.is_nan() || b.is_nan() || a.is_infinite() || b.is_infinite() {
            (f64::INFINITY, f64::INFINITY)
        } else {
            let d = (a - b).abs();
            (d / scale, d / a.abs().max(floor))
        };
        if e > c.error {
            c.error = e;
            c.worst_row = i;
        }
        if re > c.row_error {
            c.row_error = re;
            c.worst_row_of_row_error = i;
        }
    }
    c
}

/// Compare `ours` against `reference`, column by column, with the row error floored at `floor`.
pub fn compare_tables_with_floor(
    reference: &Table,
    ours: &Table,
    ref_name: &str,
    ours_name: &str,
    floor: f64,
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
        columns.push(compare_column(name, &r, &o, floor));
    }
    Ok(CompareReport {
        columns,
        rows: reference.rows.len(),
    })
}

/// Compare `ours` against `reference`, column by column ([`DEFAULT_FLOOR`]).
pub fn compare_tables(
    reference: &Table,
    ours: &Table,
    ref_name: &str,
    ours_name: &str,
) -> Result<CompareReport, Error> {
    compare_tables_with_floor(reference, ours, ref_name, ours_name, DEFAULT_FLOOR)
}

/// Compare two CSV files, the row error floored at `floor`.
pub fn compare_files(reference: &Path, ours: &Path, floor: f64) -> Result<CompareReport, Error> {
    let r = read_table(reference)?;
    let o = read_table(ours)?;
    compare_tables_with_floor(
        &r,
        &o,
        &reference.display().to_string(),
        &ours.display().to_string(),
        floor,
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
        assert!(!rep.passes(&Tolerance::column(1e-5)));
        assert!(rep.passes(&Tolerance::column(1e-3)));
    }

    #[test]
    fn a_small_row_wrong_in_every_digit_passes_the_column_error_but_not_the_row_error() {
        // The column peaks at 4000; the small row is off by 50 %.
        let r = t(&["f"], vec![vec![4000.], vec![1e-3]]);
        let o = t(&["f"], vec![vec![4000.], vec![1.5e-3]]);
        let rep = compare_tables(&r, &o, "r", "o").unwrap();
        let c = &rep.columns[0];
        assert!(c.error < 2e-7, "{c:?}");
        assert!((c.row_error - 0.5).abs() < 1e-12, "{c:?}");
        assert_eq!(c.worst_row_of_row_error, 1);
        assert!(rep.passes(&Tolerance::column(1e-6)));
        let per_row = Tolerance {
            rtol: 1e-6,
            row_rtol: Some(1e-6),
        };
        assert!(!rep.passes(&per_row));
        assert!(rep.reasons(&per_row)[0].contains("row error 5.000e-1"));
    }

    #[test]
    fn the_floor_bounds_the_row_error_of_a_zero_reference() {
        let r = t(&["f"], vec![vec![0.]]);
        let o = t(&["f"], vec![vec![1e-20]]);
        let c = &compare_tables_with_floor(&r, &o, "r", "o", 1e-15)
            .unwrap()
            .columns[0];
        assert!((c.row_error - 1e-5).abs() < 1e-18, "{c:?}");
    }

    #[test]
    fn tolerance_zero_is_bit_for_bit() {
        let x = 0.1f64;
        let r = t(&["f"], vec![vec![x], vec![0.0]]);
        let one_ulp = t(&["f"], vec![vec![x.next_up()], vec![0.0]]);
        let signed_zero = t(&["f"], vec![vec![x], vec![-0.0]]);
        for (o, what) in [(&one_ulp, "one ulp"), (&signed_zero, "-0 for 0")] {
            let rep = compare_tables(&r, o, "r", "o").unwrap();
            assert!(!rep.passes(&Tolerance::EXACT), "{what} passed exact");
            assert_eq!(rep.columns[0].mismatches, 1, "{what}");
            assert_eq!(rep.columns[0].max_ulps, 1, "{what}");
            assert!(rep.reasons(&Tolerance::EXACT)[0].contains("1 of the rows differ"));
        }
        assert!(compare_tables(&r, &r, "r", "o")
            .unwrap()
            .passes(&Tolerance::EXACT));
    }

    #[test]
    fn ulps_are_counted_across_zero() {
        assert_eq!(ulps_apart(1.0, 1.0), 0);
        assert_eq!(ulps_apart(1.0, 1.0f64.next_up().next_up()), 2);
        assert_eq!(ulps_apart(f64::from_bits(1), -f64::from_bits(1)), 3);
        assert_eq!(ulps_apart(1.0, f64::NAN), u64::MAX);
        assert_eq!(ulps_apart(f64::NAN, f64::NAN), 0);
    }

    #[test]
    fn nan_against_number_fails_and_flags_are_exact() {
        let r = t(&["contact", "u"], vec![vec![0., f64::NAN], vec![1., 1.]]);
        let o = t(&["contact", "u"], vec![vec![1., 0.5], vec![1., 1.]]);
        let rep = compare_tables(&r, &o, "r", "o").unwrap();
        assert_eq!(rep.columns[0].mismatches, 1);
        assert!(rep.columns[1].error.is_infinite());
        assert!(rep.columns[1].row_error.is_infinite());
        assert!(!rep.passes(&Tolerance::column(1.0)));
        // A NaN where the reference has a number fails too, at any tolerance.
        let rep = compare_tables(&o, &r, "o", "r").unwrap();
        assert!(!rep.passes(&Tolerance::column(f64::MAX)));
    }

    #[test]
    fn nan_equals_nan() {
        let r = t(&["u"], vec![vec![f64::NAN]]);
        let rep = compare_tables(&r, &t(&["u"], vec![vec![f64::NAN]]), "r", "o").unwrap();
        assert!(rep.passes(&Tolerance::EXACT));
    }
}
