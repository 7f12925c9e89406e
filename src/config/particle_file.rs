//! The particle file of a scene: one sphere a row, `id,x,y,z,radius[,vx,vy,vz,wx,wy,wz]`,
//! optionally with a `blocked` and a `material` column (docs/scene-format.md).

use std::path::Path;

use crate::engine::particles::BlockedDofs;
use crate::error::{ConfigError, Error};
use crate::vec3::Vec3;

/// One sphere of the particle file.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereRow {
    /// Position \[m\].
    pub pos: Vec3,
    /// Radius \[m\].
    pub radius: f64,
    /// Initial velocity [m/s].
    pub vel: Vec3,
    /// Initial angular velocity [rad/s].
    pub ang_vel: Vec3,
    /// Blocked degrees of freedom (YADE `state.blockedDOFs`; none by default).
    pub blocked: BlockedDofs,
    /// The id of its material among the scene's `[[materials]]` (YADE `b.material.id`);
    /// `None` without a `material` column.
    pub material: Option<i64>,
}

/// Read `id,x,y,z,radius[,vx,vy,vz,wx,wy,wz][,blocked][,material]`; ids must be 0, 1, 2, … in
/// order; `blocked` holds YADE's spelling of blocked degrees of freedom (`xyzXYZ`, `xz`,
/// empty); `material` an integer, the id of one of the scene's `[[materials]]` (checked
/// against them by the scene).
pub fn read_particles(path: &Path) -> Result<Vec<SphereRow>, Error> {
    let (table, texts) = super::table::read_table_with_text(path, &["blocked", "material"])?;
    let (blocked, material) = (&texts[0], &texts[1]);
    let p = path.display().to_string();
    let col = |name: &str| table.header.iter().position(|h| h == name);
    let bad = |message: String| Error::Config {
        path: p.clone(),
        source: ConfigError::new("particles.file", p.clone(), message),
    };
    let need = ["id", "x", "y", "z", "radius"];
    let idx: Vec<usize> = need
        .iter()
        .map(|n| col(n).ok_or_else(|| bad(format!("has no column `{n}` (needs id,x,y,z,radius)"))))
        .collect::<Result<_, _>>()?;
    let vel_cols: Option<Vec<usize>> = ["vx", "vy", "vz", "wx", "wy", "wz"]
        .iter()
        .map(|n| col(n))
        .collect();
    for h in &table.header {
        if ![
            "id", "x", "y", "z", "radius", "vx", "vy", "vz", "wx", "wy", "wz", "blocked",
            "material",
        ]
        .contains(&h.as_str())
        {
            return Err(bad(format!("unknown column `{h}`")));
        }
    }
    let mut out = Vec::with_capacity(table.rows.len());
    for (k, row) in table.rows.iter().enumerate() {
        let line = k + 2;
        let id = row[idx[0]];
        if id != k as f64 {
            return Err(bad(format!(
                "line {line}: id = {id}, expected {k} (ids are 0, 1, 2, … in order)"
            )));
        }
        let radius = row[idx[4]];
        if !(radius > 0. && radius.is_finite()) {
            return Err(bad(format!("line {line}: radius = {radius} must be > 0")));
        }
        let pos = Vec3::new(row[idx[1]], row[idx[2]], row[idx[3]]);
        let (vel, ang_vel) = match &vel_cols {
            Some(v) => (
                Vec3::new(row[v[0]], row[v[1]], row[v[2]]),
                Vec3::new(row[v[3]], row[v[4]], row[v[5]]),
            ),
            None => (Vec3::zeros(), Vec3::zeros()),
        };
        let values = [pos, vel, ang_vel];
        let names = ["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"];
        for (n, x) in names.iter().zip(values.iter().flat_map(|v| v.iter())) {
            if !x.is_finite() {
                return Err(bad(format!("line {line}: {n} = {x} must be finite")));
            }
        }
        let blocked = match blocked.get(k) {
            Some(s) => BlockedDofs::parse(s)
                .map_err(|e| bad(format!("line {line}: blocked = {s:?}: {e}")))?,
            None => BlockedDofs::FREE,
        };
        let material = match material.get(k) {
            Some(s) => Some(s.parse::<i64>().map_err(|_| {
                bad(format!(
                    "line {line}: material = {s:?} is not an integer (a [[materials]] id)"
                ))
            })?),
            None => None,
        };
        out.push(SphereRow {
            pos,
            radius,
            vel,
            ang_vel,
            blocked,
            material,
        });
    }
    Ok(out)
}

/// Write spheres as a particle file (`id,x,y,z,radius`).
pub fn write_particles(path: &std::path::Path, spheres: &[SphereRow]) -> std::io::Result<()> {
    use std::io::Write;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "id,x,y,z,radius")?;
    for (k, s) in spheres.iter().enumerate() {
        writeln!(
            w,
            "{k},{:?},{:?},{:?},{:?}",
            s.pos.x, s.pos.y, s.pos.z, s.radius
        )?;
    }
    w.flush()
}
