//! A flow-curve point: a suspension file in the paper's terms becomes a derived scene and an
//! initial cloud (`rheodem prepare`), is run through the protocol (`rheodem run`), and ends as
//! `summary.json` with every input, every derived parameter and the steady-state rheology.

use std::path::Path;

use crate::config::scene::Scene;
use crate::config::suspension::Suspension;
use crate::drive::run::{run_scene_with, write_json, RunOptions, RunReport};
use crate::engine::integrator::Integrator;
use crate::error::Error;

/// Whether a TOML file is a suspension file (it has a `[suspension]` table).
pub fn is_suspension_file(path: &Path) -> Result<bool, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(text
        .parse::<toml::Table>()
        .map(|t| t.contains_key("suspension"))
        .unwrap_or(false))
}

/// Write `derived.toml` and `initial.csv` for a suspension file into `out`; returns the
/// suspension and the derived scene as read back from `derived.toml`.
pub fn prepare(path: &Path, out: &Path) -> Result<(Suspension, Scene), Error> {
    let susp = Suspension::from_file(path)?;
    let derived = susp.derive().map_err(|source| Error::Config {
        path: path.display().to_string(),
        source,
    })?;
    derived.write(out, &path.display().to_string())?;
    let scene = Scene::from_file(&out.join("derived.toml"))?;
    Ok((susp, scene))
}

/// Run a suspension point: prepare (unless resuming), run the protocol, write `summary.json`.
pub fn run_point(path: &Path, out: &Path, opts: &RunOptions) -> Result<RunReport, Error> {
    let (susp, scene) = if opts.resume {
        (
            Suspension::from_file(path)?,
            Scene::from_file(&out.join("derived.toml"))?,
        )
    } else {
        prepare(path, out)?
    };
    let started = std::time::Instant::now();
    let report = run_scene_with(&scene, out, opts)?;
    if report.interrupted {
        return Ok(report);
    }
    let steady: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("steady.json")).map_err(|source| Error::Io {
            path: out.join("steady.json").display().to_string(),
            source,
        })?,
    )
    .expect("own json");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).expect("own run.json"))
            .expect("own json");
    let r_min = scene
        .spheres
        .iter()
        .map(|s| s.radius)
        .fold(f64::INFINITY, f64::min);
    let scales = susp.time_scales(r_min);
    // What set dt: the integrator's own limit (the leapfrog's is the smallest time scale).
    let binding = match susp.integrator {
        Integrator::Leapfrog => scales.binding().1,
        Integrator::Implicit => "contact stiffness sqrt(m/kn)",
        Integrator::Coupled => "adaptive (coupled): strain_per_step and gap_change",
    };
    let g = |k: &str, f: &str| steady[k][f].clone();
    let p = steady["p"]["mean"].as_f64().unwrap_or(f64::NAN);
    let reliable = ["eta_tau", "eta_p", "mu", "z"]
        .iter()
        .all(|k| steady[k]["reliable"].as_bool().unwrap_or(false));
    let summary = serde_json::json!({
        "phi": susp.spec.phi,
        "gdot_star": susp.spec.gdot_star,
        "eta_tau": g("eta_tau", "mean"), "eta_tau_sem": g("eta_tau", "sem"), "eta_tau_n_eff": g("eta_tau", "n_eff"),
        "eta_p": g("eta_p", "mean"), "eta_p_sem": g("eta_p", "sem"), "eta_p_n_eff": g("eta_p", "n_eff"),
        "mu": g("mu", "mean"), "mu_sem": g("mu", "sem"), "mu_n_eff": g("mu", "n_eff"),
        "z": g("z", "mean"), "z_sem": g("z", "sem"),
        "p_star": p,
        "j": susp.spec.gdot_star / p,
        "phi_measured": g("phi", "mean"),
        "reliable": reliable,
        "steady_state": steady,
        "inputs": {
            "suspension": susp.spec,
            "protocol": susp.protocol,
            "dt_factor": susp.dt_factor,
            "samples_per_strain": susp.samples_per_strain,
            "detection_factor": susp.detection_factor,
            "law": {
                "resolution": susp.law.resolution as i32, "theta": susp.law.theta,
                "max_sub_steps": susp.law.max_sub_steps, "max_dist": susp.law.max_dist,
                "tangential": susp.law.tangential, "twist": susp.law.twist, "roll": susp.law.roll,
            },
        },
        "derived": {
            "density": susp.density(),
            "dt": run["dt"],
            "time_scales": scales,
            "dt_binding": binding,
            "cell_side_initial": scene.cell.h[(0, 0)],
            "record_every": scene.run.record_every,
            "switch_step": run["switch_step"],
            "steps": run["steps"],
            "integrator": run["integrator"],
            "coupled": run["coupled"],
        },
        "engine": format!("rheodem {}", crate::VERSION),
        "wall_seconds_this_run": started.elapsed().as_secs_f64(),
        "warnings": run["warnings"],
    });
    write_json(&out.join("summary.json"), &summary)?;
    Ok(report)
}
