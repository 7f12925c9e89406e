//! The `[coupled]` table of a scene or suspension file: the coupled integrator's settings
//! ([`crate::engine::coupled::CoupledSettings`]), each optional, validated when the run's first
//! dt is known.
//!
//! ```toml
//! [coupled]
//! strain_per_step = 5e-4   # largest |L′| dt (L′: the traceless velocity gradient)
//! gap_change = 0.5         # largest |Δu| / (u + 2εa) per step
//! newton_tol = 0.1         # last Newton correction, in asperity heights 2εa
//! force_tol = 0.01         # largest net force on a sphere, in mean pair loads a sphere
//! max_newton = 12          # Newton iterations before the step is redone with dt/2
//! cg_tol = 0.1             # relative residual of each linear solve (tightened to at most
//!                           # 1e-2 as the force test nears)
//! max_cg = 2000            # conjugate-gradient iterations per solve
//! dt_min = 1e-3            # default: 1e-3 × the first dt
//! dt_max = 1e9             # default: none (|L| dt ≤ strain_per_step bounds dt)
//! ```

use crate::config::reader::TableReader;
use crate::engine::coupled::CoupledSettings;
use crate::error::ConfigError;

/// The keys of `[coupled]`.
pub const COUPLED_KEYS: [&str; 9] = [
    "strain_per_step",
    "gap_change",
    "newton_tol",
    "force_tol",
    "max_newton",
    "cg_tol",
    "max_cg",
    "dt_min",
    "dt_max",
];

/// What a `[coupled]` table gave, before the first dt is known.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoupledKeys {
    strain_per_step: Option<f64>,
    gap_change: Option<f64>,
    newton_tol: Option<f64>,
    force_tol: Option<f64>,
    max_newton: Option<i64>,
    cg_tol: Option<f64>,
    max_cg: Option<i64>,
    dt_min: Option<f64>,
    dt_max: Option<f64>,
    /// The table's path, for messages.
    given: bool,
}

impl CoupledKeys {
    /// Read a `[coupled]` table (every key optional; unknown keys refused).
    pub fn read(t: TableReader<'_>) -> Result<Self, ConfigError> {
        let mut t = t.allow_only(&COUPLED_KEYS)?;
        let keys = Self {
            strain_per_step: t.f64_opt("strain_per_step")?,
            gap_change: t.f64_opt("gap_change")?,
            newton_tol: t.f64_opt("newton_tol")?,
            force_tol: t.f64_opt("force_tol")?,
            max_newton: t.i64_opt("max_newton")?,
            cg_tol: t.f64_opt("cg_tol")?,
            max_cg: t.i64_opt("max_cg")?,
            dt_min: t.f64_opt("dt_min")?,
            dt_max: t.f64_opt("dt_max")?,
            given: true,
        };
        t.finish()?;
        Ok(keys)
    }

    /// Whether the file had a `[coupled]` table.
    pub fn given(&self) -> bool {
        self.given
    }

    /// The settings for a run whose first dt is `dt`: the defaults
    /// ([`CoupledSettings::defaults`]) overridden by the table, each value checked against the
    /// method's range (messages name `coupled.KEY` and the value).
    pub fn resolve(&self, dt: f64) -> Result<CoupledSettings, ConfigError> {
        let d = CoupledSettings::defaults(dt);
        let field = |k: &str| format!("coupled.{k}");
        let in_range = |k: &str, v: f64, lo: f64, hi: f64, what: &str| {
            if v > lo && v <= hi {
                Ok(v)
            } else {
                Err(ConfigError::new(field(k), v.to_string(), what.to_string()))
            }
        };
        let count = |k: &str, v: i64, hi: i64| {
            if (1..=hi).contains(&v) {
                Ok(v as u32)
            } else {
                Err(ConfigError::new(
                    field(k),
                    v.to_string(),
                    format!("must be in 1..={hi}"),
                ))
            }
        };
        let s = CoupledSettings {
            strain_per_step: in_range(
                "strain_per_step",
                self.strain_per_step.unwrap_or(d.strain_per_step),
                0.,
                0.1,
                "must be in (0, 0.1]: a larger strain per step is no longer a resolved flow",
            )?,
            gap_change: in_range(
                "gap_change",
                self.gap_change.unwrap_or(d.gap_change),
                0.,
                10.,
                "must be in (0, 10]",
            )?,
            newton_tol: in_range(
                "newton_tol",
                self.newton_tol.unwrap_or(d.newton_tol),
                0.,
                1.,
                "must be in (0, 1] asperity heights",
            )?,
            force_tol: in_range(
                "force_tol",
                self.force_tol.unwrap_or(d.force_tol),
                0.,
                1.,
                "must be in (0, 1] mean pair loads of a sphere",
            )?,
            max_newton: count(
                "max_newton",
                self.max_newton.unwrap_or(d.max_newton as i64),
                100,
            )?,
            cg_tol: in_range(
                "cg_tol",
                self.cg_tol.unwrap_or(d.cg_tol),
                0.,
                0.5,
                "must be in (0, 0.5]",
            )?,
            max_cg: count("max_cg", self.max_cg.unwrap_or(d.max_cg as i64), 1_000_000)?,
            dt_min: in_range(
                "dt_min",
                self.dt_min.unwrap_or(d.dt_min),
                0.,
                dt,
                &format!("must be in (0, {dt:e}], the first dt"),
            )?,
            dt_max: {
                let v = self.dt_max.unwrap_or(d.dt_max);
                if v >= dt {
                    v
                } else {
                    return Err(ConfigError::new(
                        field("dt_max"),
                        v.to_string(),
                        format!("must be >= the first dt, {dt:e}"),
                    ));
                }
            },
        };
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(text: &str) -> Result<CoupledKeys, ConfigError> {
        let root = crate::config::reader::parse_toml(text)?;
        let mut r = TableReader::new("", &root);
        CoupledKeys::read(r.table_req("coupled")?)
    }

    #[test]
    fn defaults_and_overrides() {
        let s = keys("[coupled]\ngap_change = 0.25\n")
            .unwrap()
            .resolve(2.0)
            .unwrap();
        assert_eq!(s.gap_change, 0.25);
        assert_eq!(s.dt_min, 2e-3);
        assert_eq!(s.strain_per_step, 5e-4);
    }

    /// Each value outside the method's range is refused, naming the field and the value.
    #[test]
    fn out_of_range_values_name_the_field() {
        for (text, field) in [
            ("strain_per_step = 0.5", "coupled.strain_per_step"),
            ("gap_change = 0", "coupled.gap_change"),
            ("newton_tol = -1", "coupled.newton_tol"),
            ("force_tol = 2", "coupled.force_tol"),
            ("max_newton = 0", "coupled.max_newton"),
            ("cg_tol = 1", "coupled.cg_tol"),
            ("max_cg = 0", "coupled.max_cg"),
            ("dt_min = 5", "coupled.dt_min"),
            ("dt_max = 0.5", "coupled.dt_max"),
        ] {
            let e = keys(&format!("[coupled]\n{text}\n"))
                .unwrap()
                .resolve(1.0)
                .unwrap_err();
            assert_eq!(e.field, field, "{text}");
            let value = text.split(" = ").nth(1).unwrap();
            assert_eq!(
                e.value.parse::<f64>().unwrap(),
                value.parse::<f64>().unwrap()
            );
        }
        assert_eq!(
            keys("[coupled]\ntol = 1\n").unwrap_err().field,
            "coupled.tol"
        );
    }
}
