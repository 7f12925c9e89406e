//! `flowcurves.csv`: one steady state (φ, γ̇*) per row, as a simulation campaign reports it.
//!
//! Columns, in any order (more may follow and are ignored):
//! `phi,gdot_star,eta_tau,eta_tau_sem,eta_p,eta_p_sem,mu,mu_sem,z,p_star,j`, where
//! γ̇* = η₀γ̇/E, η_τ = τ/(η₀γ̇), η_p = p/(η₀γ̇), μ = η_τ/η_p, p* = p/E = η_p γ̇* and
//! J = η₀γ̇/p = 1/η_p (paper, Sec. IV and Sec. VII). `*_sem` are standard errors of the mean.
//! Lines starting with `#` are comments.
//!
//! Values are checked only where a command uses them: each analysis calls [`FlowCurves::require`] with the
//! columns it reads, so a NaN coordination number `z` does not stop a critical-scaling fit.

use std::fmt;
use std::path::Path;

use super::error::{AnalysisError, Result};

/// The required header, in the order rheodem writes it.
pub const HEADER: [&str; 11] = [
    "phi",
    "gdot_star",
    "eta_tau",
    "eta_tau_sem",
    "eta_p",
    "eta_p_sem",
    "mu",
    "mu_sem",
    "z",
    "p_star",
    "j",
];

/// One steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowPoint {
    /// Packing fraction φ (roughness layer included).
    pub phi: f64,
    /// Normalised shear rate γ̇* = η₀γ̇/E.
    pub gdot_star: f64,
    /// Shear viscosity η_τ = τ/(η₀γ̇).
    pub eta_tau: f64,
    /// SEM of η_τ.
    pub eta_tau_sem: f64,
    /// Normal viscosity η_p = p/(η₀γ̇).
    pub eta_p: f64,
    /// SEM of η_p.
    pub eta_p_sem: f64,
    /// Friction coefficient μ = τ/p.
    pub mu: f64,
    /// SEM of μ.
    pub mu_sem: f64,
    /// Mean coordination number.
    pub z: f64,
    /// p* = p/E.
    pub p_star: f64,
    /// Viscous number J = η₀γ̇/p.
    pub j: f64,
}

/// A column of [`FlowPoint`], for validation messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// φ
    Phi,
    /// γ̇*
    GdotStar,
    /// η_τ
    EtaTau,
    /// SEM of η_τ
    EtaTauSem,
    /// η_p
    EtaP,
    /// SEM of η_p
    EtaPSem,
    /// μ
    Mu,
    /// SEM of μ
    MuSem,
    /// p*
    PStar,
    /// J
    J,
}

impl Column {
    /// The CSV header name.
    pub fn name(self) -> &'static str {
        match self {
            Column::Phi => "phi",
            Column::GdotStar => "gdot_star",
            Column::EtaTau => "eta_tau",
            Column::EtaTauSem => "eta_tau_sem",
            Column::EtaP => "eta_p",
            Column::EtaPSem => "eta_p_sem",
            Column::Mu => "mu",
            Column::MuSem => "mu_sem",
            Column::PStar => "p_star",
            Column::J => "j",
        }
    }

    /// The value of this column in `p`.
    pub fn get(self, p: &FlowPoint) -> f64 {
        match self {
            Column::Phi => p.phi,
            Column::GdotStar => p.gdot_star,
            Column::EtaTau => p.eta_tau,
            Column::EtaTauSem => p.eta_tau_sem,
            Column::EtaP => p.eta_p,
            Column::EtaPSem => p.eta_p_sem,
            Column::Mu => p.mu,
            Column::MuSem => p.mu_sem,
            Column::PStar => p.p_star,
            Column::J => p.j,
        }
    }
}

impl fmt::Display for Column {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of flow curves and where it came from (for messages).
#[derive(Debug, Clone, PartialEq)]
pub struct FlowCurves {
    /// The file name, or a description for generated data.
    pub source: String,
    /// The rows, in file order.
    pub points: Vec<FlowPoint>,
    /// The 1-based line number of each row in the file (0 for generated data).
    pub lines: Vec<usize>,
}

impl FlowCurves {
    /// Generated data (no file lines).
    pub fn from_points(source: impl Into<String>, points: Vec<FlowPoint>) -> Self {
        let lines = vec![0; points.len()];
        Self {
            source: source.into(),
            points,
            lines,
        }
    }

    /// Read a `flowcurves.csv`.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| AnalysisError::Input(format!("{}: {e}", path.display())))?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Parse the text of a `flowcurves.csv`; `source` names it in messages.
    pub fn parse(source: &str, text: &str) -> Result<Self> {
        let bad = |msg: String| AnalysisError::Input(format!("{source}: {msg}"));
        let mut rows = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
        let (_, header) = rows.next().ok_or_else(|| bad("no header line".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut index = [0usize; 11];
        for (k, want) in HEADER.iter().enumerate() {
            index[k] = names
                .iter()
                .position(|n| n == want)
                .ok_or_else(|| bad(format!("missing column `{want}` in header")))?;
        }
        let mut points = Vec::new();
        let mut lines = Vec::new();
        for (lineno, line) in rows {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(bad(format!(
                    "line {}: {} fields, header has {}",
                    lineno + 1,
                    fields.len(),
                    names.len()
                )));
            }
            let mut v = [0.0f64; 11];
            for (k, want) in HEADER.iter().enumerate() {
                let s = fields[index[k]];
                v[k] = s.parse::<f64>().map_err(|_| {
                    bad(format!(
                        "line {}: column `{want}` = `{s}` is not a number",
                        lineno + 1
                    ))
                })?;
            }
            points.push(FlowPoint {
                phi: v[0],
                gdot_star: v[1],
                eta_tau: v[2],
                eta_tau_sem: v[3],
                eta_p: v[4],
                eta_p_sem: v[5],
                mu: v[6],
                mu_sem: v[7],
                z: v[8],
                p_star: v[9],
                j: v[10],
            });
            lines.push(lineno + 1);
        }
        if points.is_empty() {
            return Err(bad("no data rows".into()));
        }
        Ok(Self {
            source: source.to_string(),
            points,
            lines,
        })
    }

    /// Write as CSV with the standard header, after `comments` (each written as `# line`).
    pub fn write(&self, path: &Path, comments: &[String]) -> Result<()> {
        let mut s = String::new();
        for c in comments {
            s += &format!("# {c}\n");
        }
        s += &HEADER.join(",");
        s.push('\n');
        for p in &self.points {
            let v = [
                p.phi,
                p.gdot_star,
                p.eta_tau,
                p.eta_tau_sem,
                p.eta_p,
                p.eta_p_sem,
                p.mu,
                p.mu_sem,
                p.z,
                p.p_star,
                p.j,
            ];
            let fields: Vec<String> = v.iter().map(|x| fmt_num(*x)).collect();
            s += &fields.join(",");
            s.push('\n');
        }
        std::fs::write(path, s)
            .map_err(|e| AnalysisError::Input(format!("{}: {e}", path.display())))
    }

    /// Check that every row has finite values in `cols`, positive where `positive` lists the
    /// column, and return `Err` naming the first offending row, column and value.
    pub fn require(&self, cols: &[Column], positive: &[Column]) -> Result<()> {
        for (i, p) in self.points.iter().enumerate() {
            for &c in cols {
                let v = c.get(p);
                let what = if !v.is_finite() {
                    Some("is not finite")
                } else if positive.contains(&c) && v <= 0.0 {
                    Some("must be > 0")
                } else {
                    None
                };
                if let Some(what) = what {
                    return Err(AnalysisError::Input(format!(
                        "{}: {} {c} = {v} {what}",
                        self.source,
                        self.row_name(i)
                    )));
                }
            }
        }
        Ok(())
    }

    /// "line N" for a file row, "row N" for generated data.
    pub fn row_name(&self, i: usize) -> String {
        match self.lines.get(i) {
            Some(&l) if l > 0 => format!("line {l}:"),
            _ => format!("row {}:", i + 1),
        }
    }

    /// The rows with φ in [phi_min, phi_max] and γ̇* ≤ gdot_max (bounds optional).
    pub fn select(&self, range: &Selection) -> Self {
        let mut points = Vec::new();
        let mut lines = Vec::new();
        for (p, &l) in self.points.iter().zip(&self.lines) {
            if range.contains(p) {
                points.push(*p);
                lines.push(l);
            }
        }
        Self {
            source: self.source.clone(),
            points,
            lines,
        }
    }

    /// The distinct values of `col`, sorted ascending (values equal to 1e-12 relative merge).
    pub fn distinct(&self, col: Column) -> Vec<f64> {
        distinct(self.points.iter().map(|p| col.get(p)))
    }
}

/// Sorted distinct values (merging those equal to 1e-12 relative).
pub fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * a.abs().max(b.abs()));
    v
}

/// A range of packing fractions and rates to keep.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Selection {
    /// Smallest φ kept.
    pub phi_min: Option<f64>,
    /// Largest φ kept.
    pub phi_max: Option<f64>,
    /// Smallest γ̇* kept.
    pub gdot_min: Option<f64>,
    /// Largest γ̇* kept (the paper's γ̇*_max, Sec. V).
    pub gdot_max: Option<f64>,
}

impl Selection {
    /// Whether `p` is inside (bounds inclusive, with 1e-9 relative slack for printed values).
    pub fn contains(&self, p: &FlowPoint) -> bool {
        let slack = |x: f64| 1e-9 * x.abs();
        self.phi_min.is_none_or(|m| p.phi >= m - slack(m))
            && self.phi_max.is_none_or(|m| p.phi <= m + slack(m))
            && self.gdot_min.is_none_or(|m| p.gdot_star >= m - slack(m))
            && self.gdot_max.is_none_or(|m| p.gdot_star <= m + slack(m))
    }
}

/// A number as rheodem writes it: the shortest form that reads back exactly.
pub fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x == 0.0 || (1e-3..1e4).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# a comment\nphi,gdot_star,eta_tau,eta_tau_sem,eta_p,eta_p_sem,mu,mu_sem,z,p_star,j,extra\n\
        0.6,1e-6,10,0.1,100,1,0.1,0.001,nan,1e-4,0.01,7\n\
        0.62,1e-5,20,0.2,200,2,0.1,0.001,5.5,2e-3,0.005,8\n";

    #[test]
    fn parses_named_columns_extra_columns_and_comments() {
        let fc = FlowCurves::parse("t.csv", GOOD).unwrap();
        assert_eq!(fc.points.len(), 2);
        assert_eq!(fc.points[1].phi, 0.62);
        assert_eq!(fc.points[1].p_star, 2e-3);
        assert_eq!(fc.lines, vec![3, 4]);
        assert!(fc.points[0].z.is_nan());
        // z is NaN but not required by a scaling fit
        fc.require(&[Column::Phi, Column::EtaP], &[Column::EtaP])
            .unwrap();
    }

    #[test]
    fn missing_column_and_nan_are_named() {
        let e = FlowCurves::parse("t.csv", "phi,gdot_star\n0.6,1e-6\n").unwrap_err();
        assert_eq!(e.to_string(), "t.csv: missing column `eta_tau` in header");
        let text = GOOD.replace("0.62,1e-5,20", "0.62,1e-5,nan");
        let fc = FlowCurves::parse("t.csv", &text).unwrap();
        let e = fc.require(&[Column::EtaTau], &[]).unwrap_err();
        assert_eq!(e.to_string(), "t.csv: line 4: eta_tau = NaN is not finite");
        assert_eq!(e.exit_code(), 2);
        let text = GOOD.replace("0.62,1e-5", "0.62,x");
        let e = FlowCurves::parse("t.csv", &text).unwrap_err();
        assert!(e
            .to_string()
            .contains("column `gdot_star` = `x` is not a number"));
    }

    #[test]
    fn round_trip_and_selection() {
        let fc = FlowCurves::parse("t.csv", GOOD).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        fc.write(&path, &["synthetic".into()]).unwrap();
        let back = FlowCurves::read(&path).unwrap();
        assert_eq!(back.points.len(), 2);
        assert_eq!(back.points[0].eta_p, 100.0);
        assert!(back.points[0].z.is_nan());
        let sel = fc.select(&Selection {
            gdot_max: Some(1e-6),
            ..Default::default()
        });
        assert_eq!(sel.points.len(), 1);
        assert_eq!(fc.distinct(Column::Phi), vec![0.6, 0.62]);
    }
}
