//! JSON and text reports of the fits, and reading fit results back from their JSON.
//!
//! Scaling JSON: `phi_c, y_over_znu, one_over_znu, omega_over_z, y, alpha, chi2_dof`, each with
//! `<key>_err` (jackknife), then `dof`, `n_points`, `gdot_max`, `jackknife_blocks`, `fixed`,
//! `params` and `params_err` (all coefficients of Eq. (5)) and, when asked, `scan`.
//! SGR JSON: `a_phi, b_phi, c_phi, d_phi, mu_c0, a_mu, b_mu, c_mu, d_mu` with `_err`, `phi_c0`,
//! the derived `y, znu, alpha, y_over_znu` with `_err`, `phi_rms`, `mu_chi2_dof`, `n_points`,
//! `jackknife_blocks`, `fixed`. Errors that do not exist (no jackknife) are `null`.

use std::path::Path;

use serde_json::{json, Map, Value};

use super::error::{AnalysisError, Result};
use super::exponents::{ExponentPoint, Regime};
use super::scaling::{param_names, ScalingFit, ScalingParams, ScanRow, N_PARAMS, REPORTED};
use super::sgr::{Prediction, SgrFit, SgrParams, DERIVED, FITTED};

fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The JSON object of a scaling fit (and its scan, if given).
pub fn scaling_json(f: &ScalingFit, scan: Option<&[ScanRow]>) -> Value {
    let mut m = Map::new();
    for (k, name) in REPORTED.iter().enumerate() {
        m.insert(name.to_string(), num(f.values[k]));
        m.insert(format!("{name}_err"), num(f.errors[k]));
    }
    m.insert("chi2".into(), num(f.chi2));
    m.insert("dof".into(), json!(f.dof));
    m.insert("n_points".into(), json!(f.n_points));
    m.insert("gdot_max".into(), num(f.gdot_max));
    m.insert("jackknife_blocks".into(), json!(f.blocks));
    m.insert("fixed".into(), json!(f.fixed));
    m.insert("x_min".into(), num(f.x_range.0));
    m.insert("x_max".into(), num(f.x_range.1));
    let names = param_names();
    let v = f.params.to_vec();
    let params: Map<String, Value> = names
        .iter()
        .zip(&v)
        .map(|(n, x)| (n.clone(), num(*x)))
        .collect();
    let errs: Map<String, Value> = names
        .iter()
        .zip(&f.param_errors)
        .map(|(n, x)| (n.clone(), num(*x)))
        .collect();
    let curv: Map<String, Value> = names
        .iter()
        .zip(&f.curvature_errors)
        .map(|(n, x)| (n.clone(), num(*x)))
        .collect();
    m.insert("params".into(), Value::Object(params));
    m.insert("params_err".into(), Value::Object(errs));
    m.insert("params_curvature_err".into(), Value::Object(curv));
    if let Some(rows) = scan {
        let arr: Vec<Value> = rows
            .iter()
            .map(|r| {
                let mut o = Map::new();
                o.insert("gdot_max".into(), num(r.gdot_max));
                o.insert("n_points".into(), json!(r.n_points));
                for (k, name) in REPORTED.iter().enumerate() {
                    o.insert(name.to_string(), num(r.values[k]));
                }
                Value::Object(o)
            })
            .collect();
        m.insert("scan".into(), Value::Array(arr));
    }
    Value::Object(m)
}

fn fmt_err(v: f64, e: f64) -> String {
    if e.is_nan() {
        format!("{v:.6}")
    } else if e == 0.0 {
        format!("{v:.6} (fixed)")
    } else {
        format!("{v:.6} ± {e:.6}")
    }
}

/// A text report of a scaling fit.
pub fn scaling_text(f: &ScalingFit, scan: Option<&[ScanRow]>) -> String {
    let mut s = format!(
        "critical scaling, Eq. (5): {} state points, gdot_star <= {:e}, {} dof, jackknife blocks {}\n",
        f.n_points, f.gdot_max, f.dof, f.blocks
    );
    for (k, name) in REPORTED.iter().enumerate() {
        s += &format!("  {name:<14} {}\n", fmt_err(f.values[k], f.errors[k]));
    }
    if let Some(rows) = scan {
        s += "scan of chi2/dof against gdot_star_max:\n";
        s += &format!(
            "  {:>12} {:>6} {:>10} {:>9} {:>9} {:>9} {:>9}\n",
            "gdot_max", "n", "chi2/dof", "phi_c", "y/znu", "1/znu", "omega/z"
        );
        for r in rows {
            s += &format!(
                "  {:>12.4e} {:>6} {:>10.4} {:>9.5} {:>9.4} {:>9.4} {:>9.4}\n",
                r.gdot_max,
                r.n_points,
                r.chi2_dof,
                r.values[0],
                r.values[1],
                r.values[2],
                r.values[3]
            );
        }
    }
    s
}

/// The JSON object of an SGR fit.
pub fn sgr_json(f: &SgrFit) -> Value {
    let mut m = Map::new();
    let v = f.params.fitted();
    for (k, name) in FITTED.iter().enumerate() {
        m.insert(name.to_string(), num(v[k]));
        m.insert(format!("{name}_err"), num(f.errors[k]));
    }
    m.insert("phi_c0".into(), num(f.params.phi_c0));
    for (k, name) in DERIVED.iter().enumerate() {
        m.insert(name.to_string(), num(f.derived[k]));
        m.insert(format!("{name}_err"), num(f.derived_errors[k]));
    }
    m.insert("phi_rms".into(), num(f.phi_rms));
    m.insert("mu_chi2_dof".into(), num(f.mu_chi2_dof));
    m.insert("n_points".into(), json!(f.n_points));
    m.insert("jackknife_blocks".into(), json!(f.blocks));
    m.insert("fixed".into(), json!(f.fixed));
    Value::Object(m)
}

/// A text report of an SGR fit.
pub fn sgr_text(f: &SgrFit) -> String {
    let mut s = format!(
        "soft granular rheology, Eqs. (6)-(9): {} state points, phi_c(0) = {} (fixed), jackknife blocks {}\n",
        f.n_points, f.params.phi_c0, f.blocks
    );
    let v = f.params.fitted();
    for (k, name) in FITTED.iter().enumerate() {
        s += &format!("  {name:<10} {}\n", fmt_err(v[k], f.errors[k]));
    }
    s += &format!(
        "  phi law rms residual {:.3e}; mu law chi2/dof {:.3}\n",
        f.phi_rms, f.mu_chi2_dof
    );
    s += "derived exponents (Sec. VII):\n";
    let labels = [
        "y ~ 1/d_phi",
        "znu ~ 1/d_phi + 1/b_phi",
        "alpha ~ 1/b_phi",
        "y/znu ~ b_phi/(b_phi + d_phi)",
    ];
    for k in 0..4 {
        s += &format!(
            "  {:<30} {}\n",
            labels[k],
            fmt_err(f.derived[k], f.derived_errors[k])
        );
    }
    s
}

/// Predictions as CSV text.
pub fn predictions_csv(preds: &[Prediction]) -> String {
    let mut s = String::from("phi,gdot_star,eta_p,eta_tau,mu,j,p_star\n");
    for p in preds {
        s += &format!(
            "{},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.phi, p.gdot_star, p.eta_p, p.eta_tau, p.mu, p.j, p.p_star
        );
    }
    s
}

/// Rate exponents as CSV text.
pub fn exponents_csv(pts: &[ExponentPoint]) -> String {
    let mut s = String::from("phi,gdot_star,r_tau,r_p,regime_tau,regime_p\n");
    for p in pts {
        s += &format!(
            "{},{:e},{:.6},{:.6},{},{}\n",
            p.phi,
            p.gdot_star,
            p.r_tau,
            p.r_p,
            Regime::of(p.r_tau).name(),
            Regime::of(p.r_p).name()
        );
    }
    s
}

/// Rate exponents as a JSON object.
pub fn exponents_json(pts: &[ExponentPoint], window: Option<usize>) -> Value {
    let arr: Vec<Value> = pts
        .iter()
        .map(|p| {
            json!({
                "phi": num(p.phi),
                "gdot_star": num(p.gdot_star),
                "r_tau": num(p.r_tau),
                "r_p": num(p.r_p),
                "regime_tau": Regime::of(p.r_tau).name(),
                "regime_p": Regime::of(p.r_p).name(),
            })
        })
        .collect();
    json!({ "order": super::exponents::ORDER, "window": window, "points": arr })
}

fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| AnalysisError::Input(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| AnalysisError::Input(format!("{}: not JSON: {e}", path.display())))
}

fn get(v: &Value, path: &Path, key: &str) -> Result<f64> {
    v.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| AnalysisError::Input(format!("{}: missing number `{key}`", path.display())))
}

/// φc from a scaling-fit JSON (`rheodem fit scaling --json`).
pub fn read_phi_c(path: &Path) -> Result<f64> {
    let v = read_json(path)?;
    get(&v, path, "phi_c")
}

/// All parameters of Eq. (5) from a scaling-fit JSON, with the fitted x range when recorded.
pub fn read_scaling(path: &Path) -> Result<(ScalingParams, Option<(f64, f64)>)> {
    let v = read_json(path)?;
    let params = v.get("params").ok_or_else(|| {
        AnalysisError::Input(format!("{}: missing object `params`", path.display()))
    })?;
    let names = param_names();
    let mut t = vec![0.0; N_PARAMS];
    for (k, n) in names.iter().enumerate() {
        t[k] = get(params, path, n)?;
    }
    let range = match (get(&v, path, "x_min"), get(&v, path, "x_max")) {
        (Ok(a), Ok(b)) => Some((a, b)),
        _ => None,
    };
    Ok((ScalingParams::from_slice(&t), range))
}

/// SGR parameters from an SGR-fit JSON (`rheodem fit sgr --json`).
pub fn read_sgr(path: &Path) -> Result<SgrParams> {
    let v = read_json(path)?;
    let phi_c0 = get(&v, path, "phi_c0")?;
    let mut f = [0.0; 9];
    for (k, n) in FITTED.iter().enumerate() {
        f[k] = get(&v, path, n)?;
    }
    Ok(SgrParams::from_fitted(phi_c0, &f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synthetic::paper_scaling_params;

    #[test]
    fn scaling_json_round_trips_through_read_scaling() {
        let p = paper_scaling_params();
        let f = ScalingFit {
            values: [
                p.phi_c,
                p.y_over_znu,
                p.one_over_znu,
                p.omega_over_z,
                p.y(),
                p.alpha(),
                1.0,
            ],
            errors: [f64::NAN; 7],
            param_errors: vec![f64::NAN; N_PARAMS],
            curvature_errors: vec![0.0; N_PARAMS],
            params: p.clone(),
            chi2: 10.0,
            dof: 10,
            n_points: 16,
            blocks: 0,
            gdot_max: 1e-6,
            fixed: vec![],
            start: p.to_vec(),
            iterations: 1,
            x_range: (-0.5, 0.5),
        };
        let v = scaling_json(&f, None);
        assert!(v["phi_c_err"].is_null());
        assert_eq!(v["phi_c"].as_f64(), Some(0.6404));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.json");
        std::fs::write(&path, v.to_string()).unwrap();
        assert_eq!(read_scaling(&path).unwrap(), (p, Some((-0.5, 0.5))));
        assert_eq!(read_phi_c(&path).unwrap(), 0.6404);
        std::fs::write(&path, "{\"phi\": 1}").unwrap();
        let e = read_phi_c(&path).unwrap_err();
        assert!(e.to_string().ends_with("missing number `phi_c`"));
    }
}
