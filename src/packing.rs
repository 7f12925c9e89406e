//! Seeded random clouds of non-overlapping polydisperse spheres in a cubic periodic cell: the
//! starting state of the paper's protocol (φ_init = 0.1).
//!
//! Radii are Gaussian with mean `mean_radius` and relative standard deviation `polydispersity`,
//! truncated at ±3 standard deviations. The cube's side follows from the target volume fraction
//! counting the roughness layer, φ = 4π/(3V) Σ (rᵢ(1+ε))³. Centres are placed by random
//! sequential addition with a uniform grid, rejecting any position whose surface gap to a
//! neighbour (through the periodic images) would be below `min_gap`. The same seed gives the
//! same cloud on every machine (ChaCha8).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::scene::SphereRow;
use crate::error::ConfigError;
use crate::vec3::{Mat3, Vec3};
use std::f64::consts::PI;

/// What cloud to make.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudSpec {
    /// Number of spheres.
    pub n: usize,
    /// Volume fraction, counting the roughness layer.
    pub phi: f64,
    /// Roughness ε (for φ).
    pub eps: f64,
    /// Mean radius [m].
    pub mean_radius: f64,
    /// Relative standard deviation of the radii.
    pub polydispersity: f64,
    /// Smallest allowed surface gap [m].
    pub min_gap: f64,
    /// RNG seed.
    pub seed: u64,
}

/// A standard normal deviate (Box–Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Make the cloud: the cubic cell (columns are the cell vectors) and the spheres.
pub fn random_cloud(spec: &CloudSpec) -> Result<(Mat3, Vec<SphereRow>), ConfigError> {
    if spec.n == 0 {
        return Err(ConfigError::new("n", "0", "must be >= 1"));
    }
    if !(spec.phi > 0. && spec.phi <= 0.45) {
        return Err(ConfigError::new(
            "phi_init",
            spec.phi.to_string(),
            "must be in (0, 0.45] for random sequential addition",
        ));
    }
    if !(0.0..0.3).contains(&spec.polydispersity) {
        return Err(ConfigError::new(
            "polydispersity",
            spec.polydispersity.to_string(),
            "must be in [0, 0.3)",
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let radii: Vec<f64> = (0..spec.n)
        .map(|_| {
            let z = gaussian(&mut rng).clamp(-3.0, 3.0);
            spec.mean_radius * (1.0 + spec.polydispersity * z)
        })
        .collect();
    let solid: f64 = radii
        .iter()
        .map(|r| 4. / 3. * PI * (r * (1. + spec.eps)).powi(3))
        .sum();
    let side = (solid / spec.phi).cbrt();
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let reach = 2. * rmax + spec.min_gap;
    let nb = ((side / reach).floor() as usize).max(1);
    let bin_of = |x: f64| (((x / side) * nb as f64) as usize).min(nb - 1);
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); nb * nb * nb];
    // Largest spheres first: they are the hardest to fit.
    let mut order: Vec<usize> = (0..spec.n).collect();
    order.sort_by(|&a, &b| radii[b].partial_cmp(&radii[a]).expect("finite radii"));
    let mut pos = vec![Vec3::zeros(); spec.n];
    for &k in &order {
        let r = radii[k];
        let mut tries = 0usize;
        loop {
            tries += 1;
            if tries > 100_000 {
                return Err(ConfigError::new(
                    "phi_init",
                    spec.phi.to_string(),
                    "random sequential addition found no room; lower phi_init",
                ));
            }
            let c = Vec3::new(
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
            );
            let b = [bin_of(c.x), bin_of(c.y), bin_of(c.z)];
            let mut free = true;
            'search: for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let idx = [dx, dy, dz]
                            .iter()
                            .zip(b.iter())
                            .map(|(d, &bb)| (bb as i64 + d).rem_euclid(nb as i64) as usize)
                            .collect::<Vec<_>>();
                        for &other in &grid[(idx[0] * nb + idx[1]) * nb + idx[2]] {
                            let mut d = pos[other] - c;
                            for a in 0..3 {
                                d[a] -= side * (d[a] / side).round();
                            }
                            if d.norm() < r + radii[other] + spec.min_gap {
                                free = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if free {
                pos[k] = c;
                grid[(b[0] * nb + b[1]) * nb + b[2]].push(k);
                break;
            }
        }
    }
    let spheres = (0..spec.n)
        .map(|k| SphereRow {
            pos: pos[k],
            radius: radii[k],
            vel: Vec3::zeros(),
            ang_vel: Vec3::zeros(),
        })
        .collect();
    Ok((Mat3::identity() * side, spheres))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(seed: u64) -> CloudSpec {
        CloudSpec {
            n: 300,
            phi: 0.1,
            eps: 1e-3,
            mean_radius: 1.0,
            polydispersity: 0.1,
            min_gap: 0.01,
            seed,
        }
    }

    #[test]
    fn cloud_has_the_volume_fraction_and_no_overlap() {
        let (h, s) = random_cloud(&spec(7)).unwrap();
        let side = h[(0, 0)];
        let solid: f64 = s
            .iter()
            .map(|x| 4. / 3. * PI * (x.radius * 1.001).powi(3))
            .sum();
        assert!((solid / side.powi(3) - 0.1).abs() < 1e-12);
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                let mut d = s[j].pos - s[i].pos;
                for a in 0..3 {
                    d[a] -= side * (d[a] / side).round();
                }
                assert!(d.norm() >= s[i].radius + s[j].radius + 0.01 - 1e-12);
            }
        }
        let mean = s.iter().map(|x| x.radius).sum::<f64>() / s.len() as f64;
        assert!((mean - 1.0).abs() < 0.02, "mean radius {mean}");
    }

    #[test]
    fn same_seed_same_cloud() {
        assert_eq!(
            random_cloud(&spec(3)).unwrap(),
            random_cloud(&spec(3)).unwrap()
        );
        assert_ne!(
            random_cloud(&spec(3)).unwrap().1,
            random_cloud(&spec(4)).unwrap().1
        );
    }
}
