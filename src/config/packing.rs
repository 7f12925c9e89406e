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

use crate::config::particle_file::SphereRow;
use crate::engine::particles::BlockedDofs;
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
    /// Mean radius \[m\].
    pub mean_radius: f64,
    /// Relative standard deviation of the radii.
    pub polydispersity: f64,
    /// Smallest allowed surface gap \[m\].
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
    let mut spheres: Vec<SphereRow> = (0..spec.n)
        .map(|k| SphereRow {
            pos: pos[k],
            radius: radii[k],
            vel: Vec3::zeros(),
            ang_vel: Vec3::zeros(),
            blocked: BlockedDofs::FREE,
            material: None,
        })
        .collect();
    sort_spatially(side, &mut spheres);
    Ok((Mat3::identity() * side, spheres))
}

/// A dense random packing at `spec.phi` (up to about 0.63 with 10 % polydispersity): uniformly
/// random centres at the full radii, then FIRE minimisation (Bitzek et al. 2006) of the harmonic
/// overlap energy ½ Σ max(0, rᵢ + rⱼ + margin − d)² until every surface gap is at least
/// `spec.min_gap`. Neighbours come from [`crate::engine::neighbors::cell_list_candidates`], so the cost per iteration is
/// O(N). Deterministic for a given seed (the minimisation runs in one thread order).
pub fn dense_packing(spec: &CloudSpec) -> Result<(Mat3, Vec<SphereRow>), ConfigError> {
    use crate::engine::neighbors::cell_list_candidates;
    if !(spec.phi > 0. && spec.phi <= 0.64) {
        return Err(ConfigError::new(
            "phi",
            spec.phi.to_string(),
            "must be in (0, 0.64] for a dense packing",
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let radii: Vec<f64> = (0..spec.n)
        .map(|_| {
            spec.mean_radius * (1.0 + spec.polydispersity * gaussian(&mut rng).clamp(-3.0, 3.0))
        })
        .collect();
    let solid: f64 = radii
        .iter()
        .map(|r| 4. / 3. * PI * (r * (1. + spec.eps)).powi(3))
        .sum();
    let side = (solid / spec.phi).cbrt();
    let h = Mat3::identity() * side;
    let margin = 2.0 * spec.min_gap;
    let tol = 0.5 * (margin - spec.min_gap);
    let wrap = |x: f64| x - side * (x / side).floor();
    let mut x: Vec<Vec3> = (0..spec.n)
        .map(|_| {
            Vec3::new(
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
                rng.random::<f64>() * side,
            )
        })
        .collect();
    let mut v = vec![Vec3::zeros(); spec.n];
    let grown: Vec<f64> = radii.iter().map(|r| r + margin / 2.).collect();
    let skin = 0.3 * spec.mean_radius;
    let (mut dt, dt_max, mut alpha, mut n_pos) = (0.1, 0.5, 0.1, 0usize);
    let mut pairs = cell_list_candidates(&h, &x, &grown, 1.0, skin);
    let mut since_build = vec![Vec3::zeros(); spec.n];
    for _iter in 0..200_000 {
        // Forces from overlaps of the grown radii.
        let mut f = vec![Vec3::zeros(); spec.n];
        let mut worst: f64 = 0.0;
        for c in &pairs {
            let (i, j) = (c.i as usize, c.j as usize);
            let mut d = x[j] - x[i];
            for a in 0..3 {
                d[a] -= side * (d[a] / side).round();
            }
            let dist = d.norm();
            let overlap = grown[i] + grown[j] - dist;
            if overlap > 0.0 && dist > 0.0 {
                worst = worst.max(overlap);
                let push = d * (overlap / dist);
                f[i] -= push;
                f[j] += push;
            }
        }
        if worst < tol {
            let mut spheres: Vec<SphereRow> = (0..spec.n)
                .map(|k| SphereRow {
                    pos: Vec3::new(wrap(x[k].x), wrap(x[k].y), wrap(x[k].z)),
                    radius: radii[k],
                    vel: Vec3::zeros(),
                    ang_vel: Vec3::zeros(),
                    blocked: BlockedDofs::FREE,
                    material: None,
                })
                .collect();
            sort_spatially(side, &mut spheres);
            return Ok((h, spheres));
        }
        // FIRE.
        let p: f64 = f.iter().zip(&v).map(|(a, b)| a.dot(b)).sum();
        let fnorm = f.iter().map(|a| a.norm_squared()).sum::<f64>().sqrt();
        let vnorm = v.iter().map(|a| a.norm_squared()).sum::<f64>().sqrt();
        if p > 0.0 {
            let mix = if fnorm > 0.0 { vnorm / fnorm } else { 0.0 };
            for (vk, fk) in v.iter_mut().zip(&f) {
                *vk = *vk * (1.0 - alpha) + fk * (alpha * mix);
            }
            n_pos += 1;
            if n_pos > 5 {
                dt = (dt * 1.1f64).min(dt_max);
                alpha *= 0.99;
            }
        } else {
            v.iter_mut().for_each(|vk| *vk = Vec3::zeros());
            dt *= 0.5;
            alpha = 0.1;
            n_pos = 0;
        }
        let mut max_move: f64 = 0.0;
        for k in 0..spec.n {
            v[k] += f[k] * dt;
            let dx = v[k] * dt;
            x[k] += dx;
            since_build[k] += dx;
            max_move = max_move.max(since_build[k].norm());
        }
        if 2.0 * max_move > skin {
            for xk in x.iter_mut() {
                *xk = Vec3::new(wrap(xk.x), wrap(xk.y), wrap(xk.z));
            }
            pairs = cell_list_candidates(&h, &x, &grown, 1.0, skin);
            since_build.iter_mut().for_each(|s| *s = Vec3::zeros());
        }
    }
    Err(ConfigError::new(
        "phi",
        spec.phi.to_string(),
        "the dense packing did not converge; lower phi",
    ))
}

/// Interleave the low 10 bits of three integers (a Morton code).
fn morton(x: u32, y: u32, z: u32) -> u64 {
    let spread = |v: u32| {
        let mut r = 0u64;
        for b in 0..10 {
            r |= (((v >> b) & 1) as u64) << (3 * b);
        }
        r
    };
    spread(x) | (spread(y) << 1) | (spread(z) << 2)
}

/// Number the spheres along a Morton curve over a grid of about one diameter, so that bodies
/// close in space are close in memory (much better caching for large N; the physics is the
/// same whatever the numbering).
pub fn sort_spatially(side: f64, spheres: &mut [SphereRow]) {
    let d = 2. * spheres.iter().map(|s| s.radius).sum::<f64>() / spheres.len().max(1) as f64;
    let n = ((side / d).ceil() as u32).clamp(1, 1023);
    let q = |x: f64| ((x.rem_euclid(side) / side) * n as f64).min(n as f64 - 1.0) as u32;
    spheres.sort_by_key(|s| morton(q(s.pos.x), q(s.pos.y), q(s.pos.z)));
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
    fn dense_packing_reaches_phi_062_without_overlap() {
        let spec = CloudSpec {
            n: 256,
            phi: 0.62,
            min_gap: 1e-3,
            ..spec(5)
        };
        let (h, s) = dense_packing(&spec).unwrap();
        let side = h[(0, 0)];
        let solid: f64 = s
            .iter()
            .map(|x| 4. / 3. * PI * (x.radius * 1.001).powi(3))
            .sum();
        assert!((solid / side.powi(3) - 0.62).abs() < 1e-12);
        let mut min_gap = f64::INFINITY;
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                let mut d = s[j].pos - s[i].pos;
                for a in 0..3 {
                    d[a] -= side * (d[a] / side).round();
                }
                min_gap = min_gap.min(d.norm() - s[i].radius - s[j].radius);
            }
        }
        assert!(min_gap >= 1e-3 - 1e-12, "min gap {min_gap}");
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

/// The paper's units and parameters for a scene file written by `rheodem pack`: a = 1, E = 1,
/// η₀ = 1, so γ̇ = γ̇* and ρ = St/γ̇*.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperScene {
    /// Dimensionless shear rate γ̇* = η₀γ̇/E.
    pub gdot_star: f64,
    /// Stokes number St = ρa²γ̇/η₀.
    pub stokes: f64,
    /// Roughness ε.
    pub eps: f64,
    /// Asperity stiffness factor.
    pub keps: f64,
    /// Detection factor = collider enlargement.
    pub detection_factor: f64,
    /// MaxDist \[a\].
    pub max_dist: f64,
    /// Steps to run.
    pub steps: u64,
    /// Timeseries row every N steps.
    pub record_every: u64,
}

/// The rotational viscous time of the smallest sphere, t_rot = I / (3/2 π η r³ ln(1/(2ε))),
/// which with roll lubrication at small gaps limits the explicit time step
/// (measured in YADE 2023.02a on the paper's scene: 0.15 t_rot was stable everywhere).
pub fn t_rot(r_min: f64, density: f64, eta: f64, eps: f64) -> f64 {
    let m = 4. / 3. * PI * r_min.powi(3) * density;
    let inertia = 0.4 * m * r_min * r_min;
    crate::law::formulas::rotational_time(inertia, r_min, eta, eps)
}

/// Scene TOML text for spheres in the cubic cell of side `side` under simple shear.
pub fn paper_scene_toml(side: f64, r_min: f64, p: &PaperScene) -> String {
    let density = p.stokes / p.gdot_star;
    let dt = 0.15 * t_rot(r_min, density, 1.0, p.eps);
    format!(
        "# Written by `rheodem pack`: the paper's units (a = 1, E = 1, eta0 = 1), simple shear at\n\
         # gdot* = {g:e}, St = {st:e} (density = St/gdot*), dt = 0.15 t_rot of the smallest sphere.\n\
         [cell]\nh = [[{side:?}, 0.0, 0.0], [0.0, {side:?}, 0.0], [0.0, 0.0, {side:?}]]\n\
         vel_grad = [[0.0, {g:?}, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n\
         [material]\nyoung = 1.0\npoisson = 0.3\ndensity = {density:?}\nfriction_angle = 0.0\n\
         [law]\ndetection_factor = {df:?}\neta = 1.0\neps = {eps:?}\nkeps = {keps:?}\nresolution = 0\nmax_dist = {md:?}\n\
         [particles]\nfile = \"initial.csv\"\n\
         [run]\ndt = {dt:?}\nsteps = {steps}\nrecord_every = {re}\n",
        g = p.gdot_star,
        st = p.stokes,
        df = p.detection_factor,
        eps = p.eps,
        keps = p.keps,
        md = p.max_dist,
        steps = p.steps,
        re = p.record_every,
    )
}
