//! Columns of result tables for the YADE comparisons (`tests/small_references.rs`,
//! `tests/common/yade_examples.rs`), included by `#[path]` so that each test binary gets the
//! same two helpers.

use rheodem::drive::compare::Table;

/// Column `name` of `t`, or an error naming the table (`what`) and the column.
pub fn column(t: &Table, name: &str, what: &str) -> Result<Vec<f64>, String> {
    t.column(name)
        .ok_or_else(|| format!("{what} has no column `{name}`"))
}

/// The running maximum of a series (NaN propagates, and a NaN divergence then allows only the
/// floor).
pub fn running_max(v: &[f64]) -> Vec<f64> {
    let mut m = 0.0f64;
    v.iter()
        .map(|&x| {
            m = if x.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(x)
            };
            m
        })
        .collect()
}
