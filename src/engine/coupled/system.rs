//! The linear system of one Newton iteration of the coupled step: (M + dt K) δ = −R, with K the
//! pairs' resistance to the bodies' motion over the step, and its solution by a preconditioned
//! conjugate gradient (faer's matrix-free `conjugate_gradient`, with the operator and a
//! block-Jacobi preconditioner written here on the interaction list).
//!
//! Unknowns: per body b, six numbers `[v_x, v_y, v_z, ω_x, ω_y, ω_z]` (translation, rotation).
//!
//! One pair (bodies 1 = i, 2 = j, unit normal n from 1 to 2, arms r₁, r₂) sees over the step
//! the relative velocity of its contact point and the relative spin
//!
//! ```text
//!   w = v₂ − v₁ + r₁ n × ω₁ + r₂ n × ω₂,        Ω = ω₂ − ω₁,
//! ```
//!
//! and resists them with the force f = c_n (n·w) n + c_s P w (P = I − nnᵀ) on body 1 (−f on
//! body 2) and the torque τ = c_roll P Ω + c_twist nnᵀ Ω on body 1 (−τ on body 2), c being the
//! derivatives of the law's forces at the end of the step with respect to these velocities
//! ([`PairJacobian`]). With B the map from the twelve velocities to (w, Ω), the pair adds
//! Bᵀ C B to K, positive semi-definite when every c ≥ 0; M + dt K is then symmetric positive
//! definite and conjugate gradients apply. The generalised force of the pair on each body is
//!
//! ```text
//!   body 1: (−f, r₁ f × n − τ),      body 2: (f, r₂ f × n + τ).
//! ```

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::conjugate_gradient::{
    conjugate_gradient, conjugate_gradient_scratch, CgError, CgParams,
};
use faer::matrix_free::{InitialGuessStatus, LinOp, Precond};
use faer::{Mat, MatMut, MatRef, Par};
use nalgebra::{Matrix3, Matrix6, Vector6};
use rayon::prelude::*;

use crate::vec3::Vec3;

/// Bodies per task of the operator's parallel loop (fixed: the bits do not depend on the number
/// of threads, each body's sum being made in its own row's order).
const BODY_CHUNK: usize = 64;

/// One pair's linearised response over the step: what it adds to K.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairJacobian {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Unit normal from `i` to `j`.
    pub normal: Vec3,
    /// Lever arms: the radii of `i` and `j` \[m\].
    pub arms: (f64, f64),
    /// Normal: d(normal force)/d(relative normal velocity) over the step [N·s/m].
    pub c_normal: f64,
    /// Tangential: d(shear force)/d(relative tangential velocity) over the step [N·s/m].
    pub c_shear: f64,
    /// Roll lubrication [N·m·s].
    pub c_roll: f64,
    /// Twist lubrication [N·m·s].
    pub c_twist: f64,
}

impl PairJacobian {
    /// (f, τ) for the relative motion of `x1`, `x2` (each `[v, ω]`).
    #[inline]
    fn resistance(&self, x1: &[f64], x2: &[f64]) -> (Vec3, Vec3) {
        let n = self.normal;
        let (v1, w1) = (
            Vec3::new(x1[0], x1[1], x1[2]),
            Vec3::new(x1[3], x1[4], x1[5]),
        );
        let (v2, w2) = (
            Vec3::new(x2[0], x2[1], x2[2]),
            Vec3::new(x2[3], x2[4], x2[5]),
        );
        let w = v2 - v1 + n.cross(&w1) * self.arms.0 + n.cross(&w2) * self.arms.1;
        let wn = n.dot(&w);
        let f = n * (self.c_normal * wn) + (w - n * wn) * self.c_shear;
        let spin = w2 - w1;
        let sn = n.dot(&spin);
        let tau = (spin - n * sn) * self.c_roll + n * (self.c_twist * sn);
        (f, tau)
    }

    /// The 6×6 block this pair adds to K on the diagonal of body 1 (`first`) or body 2, written
    /// out as matrices: the tests' reference for [`BlockSums`].
    #[cfg(test)]
    fn diagonal_block(&self, first: bool) -> Matrix6<f64> {
        let n = self.normal;
        let nn = n * n.transpose();
        let p = Matrix3::identity() - nn;
        let (sign, arm) = if first {
            (-1.0, self.arms.0)
        } else {
            (1.0, self.arms.1)
        };
        let cross = n.cross_matrix() * (sign * arm * self.c_shear);
        let mut d = Matrix6::<f64>::zeros();
        d.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(nn * self.c_normal + p * self.c_shear));
        d.fixed_view_mut::<3, 3>(0, 3).copy_from(&cross);
        d.fixed_view_mut::<3, 3>(3, 0).copy_from(&cross.transpose());
        d.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(p * (arm * arm * self.c_shear + self.c_roll) + nn * self.c_twist));
        d
    }
}

/// What a body's pairs add to its diagonal block of K, as the few sums the block is made of.
/// A pair's block on its body 1 (s = −1, r = r₁) or 2 (s = 1, r = r₂) is Bₛᵀ C Bₛ, Bₛ the
/// columns of B for that body, (w, Ω) = (s v + r \[n\]× ω, s ω); since \[n\]× n = 0,
/// \[n\]× C_t = c_s \[n\]× and \[n\]×ᵀ C_t \[n\]× = c_s P (P = I − nnᵀ, C_t = c_n nnᵀ + c_s P), its
/// blocks are
///
/// ```text
///   vv = c_s I + (c_n − c_s) nnᵀ,           vω = [s r c_s n]×,      ωv = vωᵀ,
///   ωω = (r² c_s + c_roll) I + (c_twist − r² c_s − c_roll) nnᵀ,
/// ```
///
/// so that a body's sum over its pairs needs per pair two scalars, a vector and two multiples
/// of one outer product nnᵀ (shared by the pair's two bodies) instead of two 6×6 blocks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockSums {
    /// Σ c_s [N·s/m].
    shear: f64,
    /// Σ (c_n − c_s) nnᵀ [N·s/m].
    normal: Matrix3<f64>,
    /// Σ s r c_s n [N·s].
    lever: Vec3,
    /// Σ (r² c_s + c_roll) [N·m·s].
    spin: f64,
    /// Σ (c_twist − r² c_s − c_roll) nnᵀ [N·m·s].
    axial: Matrix3<f64>,
}

impl Default for BlockSums {
    fn default() -> Self {
        Self {
            shear: 0.0,
            normal: Matrix3::zeros(),
            lever: Vec3::zeros(),
            spin: 0.0,
            axial: Matrix3::zeros(),
        }
    }
}

impl BlockSums {
    /// Add `weight` times the pair `p`'s diagonal blocks to the sums of its two bodies.
    #[inline]
    fn add_pair(sums: &mut [BlockSums], p: &PairJacobian, weight: f64) {
        let nn = p.normal * p.normal.transpose();
        sums[p.i as usize].add_side(p, &nn, true, weight);
        sums[p.j as usize].add_side(p, &nn, false, weight);
    }

    /// Add `weight` times the diagonal block of the pair `p` on its body `i` (`first`) or `j`,
    /// `nn` its normal's outer product.
    #[inline]
    fn add_side(&mut self, p: &PairJacobian, nn: &Matrix3<f64>, first: bool, weight: f64) {
        let (sign, arm) = if first {
            (-1.0, p.arms.0)
        } else {
            (1.0, p.arms.1)
        };
        let cs = weight * p.c_shear;
        let spin = arm * arm * cs + weight * p.c_roll;
        self.shear += cs;
        self.normal += nn * (weight * p.c_normal - cs);
        self.lever += p.normal * (sign * arm * cs);
        self.spin += spin;
        self.axial += nn * (weight * p.c_twist - spin);
    }

    /// The 6×6 block these sums make.
    fn block(&self) -> Matrix6<f64> {
        let cross = self.lever.cross_matrix();
        let mut d = Matrix6::<f64>::zeros();
        d.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(self.normal + Matrix3::identity() * self.shear));
        d.fixed_view_mut::<3, 3>(0, 3).copy_from(&cross);
        d.fixed_view_mut::<3, 3>(3, 0).copy_from(&cross.transpose());
        d.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.axial + Matrix3::identity() * self.spin));
        d
    }

    /// Each body's sums plus `other`'s.
    fn plus(mut self, other: &BlockSums) -> Self {
        self.shear += other.shear;
        self.normal += other.normal;
        self.lever += other.lever;
        self.spin += other.spin;
        self.axial += other.axial;
        self
    }
}

/// Per body of `n`, the sums of the diagonal blocks of `pairs`, each `weight` times.
pub fn block_sums(n: usize, pairs: &[PairJacobian], weight: f64) -> Vec<BlockSums> {
    let mut sums = vec![BlockSums::default(); n];
    for p in pairs {
        BlockSums::add_pair(&mut sums, p, weight);
    }
    sums
}

/// The weak pairs of one step ([`System::assemble`]): kept on the block diagonal only, twice
/// their own diagonal blocks. Since (x₁ + x₂)ᵀ C (x₁ + x₂) ≤ 2 (x₁ᵀ C x₁ + x₂ᵀ C x₂), their K
/// is at most that as a quadratic form, so the operator bounds the true Jacobian from above
/// and Newton's iteration still contracts (more slowly in the modes those pairs alone carry),
/// while the conjugate gradient works on the strong pairs only. Several systems of one
/// iteration share them.
#[derive(Debug, Clone)]
pub struct WeakPairs {
    /// Per body, the sums of the weak pairs' doubled diagonal blocks.
    sums: Vec<BlockSums>,
    /// Per body, dt times the block those sums make (the operator's part of them).
    blocks: Vec<Matrix6<f64>>,
}

impl WeakPairs {
    /// The `weak` pairs between `n` bodies, for a step `dt`.
    pub fn new(n: usize, weak: &[PairJacobian], dt: f64) -> Self {
        let sums = block_sums(n, weak, 2.0);
        let blocks = sums.iter().map(|s| s.block() * dt).collect();
        Self { sums, blocks }
    }

    /// No weak pair between `n` bodies.
    pub fn none(n: usize) -> Self {
        Self {
            sums: vec![BlockSums::default(); n],
            blocks: vec![Matrix6::zeros(); n],
        }
    }
}

/// M + dt K on the pairs of one step, with each body's rows of pairs.
#[derive(Debug)]
pub struct System<'a> {
    /// Per body: mass \[kg\] and rotational inertia [kg·m²].
    masses: &'a [(f64, f64)],
    /// Time step \[s\].
    dt: f64,
    /// The pairs of the operator (the strong ones).
    pairs: &'a [PairJacobian],
    /// Per body, its pairs (index, body is the pair's `i`), in pair order.
    rows: Vec<Vec<(u32, bool)>>,
    /// The weak pairs, on the block diagonal only.
    weak: &'a WeakPairs,
    /// Per body, the Cholesky factor of its diagonal block of M + dt K (the preconditioner);
    /// `None` where the block is not positive definite (then the mass alone is used).
    blocks: Vec<Option<nalgebra::Cholesky<f64, nalgebra::U6>>>,
    /// Per unknown, whether it is free; empty when every one is. A blocked unknown's
    /// correction is zero: the system is P A P + (I − P), P the projection on the free ones
    /// ([`System::with_blocked`]).
    free: Vec<bool>,
}

/// What a linear solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// Conjugate-gradient iterations.
    pub iterations: usize,
    /// Whether it reached the tolerance.
    pub converged: bool,
}

impl<'a> System<'a> {
    /// The system of `pairs` between bodies of `masses` (mass, inertia) for a step `dt`, with
    /// the `weak` pairs on the block diagonal ([`WeakPairs::none`]: every pair in the operator,
    /// the exact Jacobian of the linearised pairs).
    pub fn assemble(
        masses: &'a [(f64, f64)],
        dt: f64,
        pairs: &'a [PairJacobian],
        weak: &'a WeakPairs,
    ) -> Self {
        let n = masses.len();
        let mut rows = vec![Vec::new(); n];
        for (k, p) in pairs.iter().enumerate() {
            rows[p.i as usize].push((k as u32, true));
            rows[p.j as usize].push((k as u32, false));
        }
        let blocks = (0..n)
            .into_par_iter()
            .with_min_len(BODY_CHUNK)
            .map(|b| {
                let mut sums = BlockSums::default();
                for &(k, first) in &rows[b] {
                    let p = &pairs[k as usize];
                    sums.add_side(p, &(p.normal * p.normal.transpose()), first, 1.0);
                }
                let (m, inertia) = masses[b];
                let mut a = sums.plus(&weak.sums[b]).block() * dt;
                for d in 0..3 {
                    a[(d, d)] += m;
                    a[(3 + d, 3 + d)] += inertia;
                }
                a.cholesky()
            })
            .collect();
        Self {
            masses,
            dt,
            pairs,
            rows,
            weak,
            blocks,
            free: Vec::new(),
        }
    }

    /// The same system with the unknowns of `blocked` (per body, per component
    /// `[v_x, v_y, v_z, ω_x, ω_y, ω_z]`, true where blocked; empty for none) held at zero
    /// correction: P A P + (I − P), P the projection on the free unknowns, still symmetric
    /// positive definite, so that a right-hand side zero on the blocked unknowns gives a
    /// solution zero on them (YADE's blocked DOFs take no acceleration from the forces).
    pub fn with_blocked(mut self, blocked: &[[bool; 6]]) -> Self {
        if blocked.iter().any(|b| b.iter().any(|&x| x)) {
            self.free = blocked.iter().flat_map(|b| b.map(|x| !x)).collect();
        }
        self
    }

    /// Number of unknowns (6 per body).
    pub fn dim(&self) -> usize {
        6 * self.masses.len()
    }

    /// y = (M + dt K) x: each pair's resistance (f, τ) once (in parallel over the pairs),
    /// then each body's sum over its row, in row order; with blocked unknowns
    /// P (M + dt K) P x + (I − P) x.
    pub fn apply_to(&self, x: &[f64], y: &mut [f64]) {
        self.projected(x, y, Self::apply_free);
    }

    /// `map` of x on the free unknowns, P map(P x) + (I − P) x (just `map` without blocked
    /// unknowns).
    fn projected(&self, x: &[f64], y: &mut [f64], map: fn(&Self, &[f64], &mut [f64])) {
        if self.free.is_empty() {
            return map(self, x, y);
        }
        let masked: Vec<f64> = x
            .iter()
            .zip(&self.free)
            .map(|(&v, &f)| if f { v } else { 0.0 })
            .collect();
        map(self, &masked, y);
        for ((yk, &xk), &f) in y.iter_mut().zip(x).zip(&self.free) {
            if !f {
                *yk = xk;
            }
        }
    }

    /// y = (M + dt K) x over every unknown.
    fn apply_free(&self, x: &[f64], y: &mut [f64]) {
        let mut resistance = Vec::with_capacity(self.pairs.len());
        self.pairs
            .par_iter()
            .with_min_len(256)
            .map(|p| {
                let (i, j) = (p.i as usize, p.j as usize);
                p.resistance(&x[6 * i..6 * i + 6], &x[6 * j..6 * j + 6])
            })
            .collect_into_vec(&mut resistance);
        y.par_chunks_mut(6 * BODY_CHUNK)
            .enumerate()
            .for_each(|(c, ys)| {
                for (o, yb) in ys.chunks_mut(6).enumerate() {
                    let b = c * BODY_CHUNK + o;
                    let (m, inertia) = self.masses[b];
                    let xb = &x[6 * b..6 * b + 6];
                    let mut force = Vec3::zeros();
                    let mut torque = Vec3::zeros();
                    for &(k, first) in &self.rows[b] {
                        let p = &self.pairs[k as usize];
                        let (f, tau) = &resistance[k as usize];
                        if first {
                            force -= f;
                            torque += f.cross(&p.normal) * p.arms.0 - tau;
                        } else {
                            force += f;
                            torque += f.cross(&p.normal) * p.arms.1 + tau;
                        }
                    }
                    let weak = self.weak.blocks[b] * Vector6::from_column_slice(xb);
                    for d in 0..3 {
                        yb[d] = m * xb[d] + self.dt * force[d] + weak[d];
                        yb[3 + d] = inertia * xb[3 + d] + self.dt * torque[d] + weak[3 + d];
                    }
                }
            });
    }

    /// z = D⁻¹ r, D the block diagonal of M + dt K; with blocked unknowns
    /// P D⁻¹ P r + (I − P) r.
    fn precondition(&self, r: &[f64], z: &mut [f64]) {
        self.projected(r, z, Self::precondition_free);
    }

    /// z = D⁻¹ r over every unknown.
    fn precondition_free(&self, r: &[f64], z: &mut [f64]) {
        z.par_chunks_mut(6 * BODY_CHUNK)
            .enumerate()
            .for_each(|(c, zs)| {
                for (o, zb) in zs.chunks_mut(6).enumerate() {
                    let b = c * BODY_CHUNK + o;
                    let rb = Vector6::from_column_slice(&r[6 * b..6 * b + 6]);
                    match &self.blocks[b] {
                        Some(ch) => zb.copy_from_slice(ch.solve(&rb).as_slice()),
                        None => {
                            let (m, inertia) = self.masses[b];
                            for d in 0..3 {
                                zb[d] = rb[d] / m;
                                zb[3 + d] = rb[3 + d] / inertia;
                            }
                        }
                    }
                }
            });
    }

    /// Solve (M + dt K) δ = rhs to the relative residual `tol` in at most `max_iters`
    /// iterations, starting from the preconditioner's guess D⁻¹ rhs. Returns δ (the last
    /// iterate when the tolerance was not reached) and what the solve did.
    pub fn solve(&self, rhs: &[f64], tol: f64, max_iters: usize) -> (Vec<f64>, SolveInfo) {
        let n = self.dim();
        let b = Mat::<f64>::from_fn(n, 1, |r, _| rhs[r]);
        let mut guess = vec![0.0; n];
        self.precondition(rhs, &mut guess);
        let mut x = Mat::<f64>::from_fn(n, 1, |r, _| guess[r]);
        let op = Operator(self);
        let pre = Preconditioner(self);
        let mut buf = MemBuffer::new(conjugate_gradient_scratch(&pre, &op, 1, Par::Seq));
        let stack = MemStack::new(&mut buf);
        // faer 0.23 leaves the residual unset with `InitialGuessStatus::Zero`: always give a
        // guess.
        let params = CgParams::<f64> {
            initial_guess: InitialGuessStatus::MaybeNonZero,
            rel_tolerance: tol,
            max_iters,
            ..Default::default()
        };
        let result = conjugate_gradient(
            x.as_mut(),
            &pre,
            &op,
            b.as_ref(),
            params,
            |_| {},
            Par::Seq,
            stack,
        );
        let info = match result {
            Ok(info) => SolveInfo {
                iterations: info.iter_count,
                converged: true,
            },
            Err(CgError::NoConvergence { .. }) => SolveInfo {
                iterations: max_iters,
                converged: false,
            },
            Err(_) => SolveInfo {
                iterations: 0,
                converged: false,
            },
        };
        let delta = (0..n).map(|r| x[(r, 0)]).collect();
        (delta, info)
    }
}

/// The operator M + dt K as faer's `LinOp`.
#[derive(Debug)]
struct Operator<'a>(&'a System<'a>);

/// The block-Jacobi preconditioner as faer's `Precond`.
#[derive(Debug)]
struct Preconditioner<'a>(&'a System<'a>);

/// The first column of `m` as a slice (faer's temporaries are column-major).
fn column(m: MatRef<'_, f64>) -> &[f64] {
    m.col(0)
        .try_as_col_major()
        .expect("a column-major vector")
        .as_slice()
}

/// The first column of `m` as a mutable slice.
fn column_mut(m: MatMut<'_, f64>) -> &mut [f64] {
    m.col_mut(0)
        .try_as_col_major_mut()
        .expect("a column-major vector")
        .as_slice_mut()
}

macro_rules! symmetric_lin_op {
    ($t:ty, $method:ident) => {
        impl LinOp<f64> for $t {
            fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> StackReq {
                StackReq::EMPTY
            }
            fn nrows(&self) -> usize {
                self.0.dim()
            }
            fn ncols(&self) -> usize {
                self.0.dim()
            }
            fn apply(
                &self,
                out: MatMut<'_, f64>,
                rhs: MatRef<'_, f64>,
                _par: Par,
                _stack: &mut MemStack,
            ) {
                assert_eq!(rhs.ncols(), 1, "one right-hand side");
                self.0.$method(column(rhs), column_mut(out));
            }
            fn conj_apply(
                &self,
                out: MatMut<'_, f64>,
                rhs: MatRef<'_, f64>,
                par: Par,
                stack: &mut MemStack,
            ) {
                // Real and symmetric.
                self.apply(out, rhs, par, stack);
            }
        }
    };
}

symmetric_lin_op!(Operator<'_>, apply_to);
symmetric_lin_op!(Preconditioner<'_>, precondition);

impl Precond<f64> for Preconditioner<'_> {}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(i: u32, j: u32) -> PairJacobian {
        PairJacobian {
            i,
            j,
            normal: Vec3::new(0.48, -0.6, 0.64),
            arms: (1.1, 0.9),
            c_normal: 40.0,
            c_shear: 0.7,
            c_roll: 3.0,
            c_twist: 0.2,
        }
    }

    /// The operator is M + dt Bᵀ C B: symmetric, and its diagonal blocks are the
    /// preconditioner's.
    #[test]
    fn operator_is_symmetric_with_the_preconditioner_blocks_on_its_diagonal() {
        let masses = [(2.0, 0.5), (1.5, 0.3), (1.0, 0.2)];
        let pairs = [
            pair(0, 1),
            PairJacobian {
                normal: Vec3::new(0.0, 0.6, 0.8),
                ..pair(1, 2)
            },
        ];
        let none = WeakPairs::none(3);
        let sys = System::assemble(&masses, 0.1, &pairs, &none);
        let a = matrix(&sys);
        assert!((&a - a.transpose()).amax() < 1e-12);
        assert!(a.clone().symmetric_eigenvalues().min() > 0.0);
        for b in 0..3 {
            let (m, inertia) = sys.masses[b];
            let mut d = Matrix6::<f64>::zeros();
            for &(k, first) in &sys.rows[b] {
                d += sys.pairs[k as usize].diagonal_block(first) * sys.dt;
            }
            for q in 0..3 {
                d[(q, q)] += m;
                d[(3 + q, 3 + q)] += inertia;
            }
            for r in 0..6 {
                for c in 0..6 {
                    assert!((d[(r, c)] - a[(6 * b + r, 6 * b + c)]).abs() < 1e-12);
                }
            }
            let l = sys.blocks[b].as_ref().expect("positive definite").l();
            assert!((l * l.transpose() - d).amax() < 1e-12);
        }
    }

    /// The operator's matrix, column by column.
    fn matrix(sys: &System) -> nalgebra::DMatrix<f64> {
        let n = sys.dim();
        let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
        let mut y = vec![0.0; n];
        for c in 0..n {
            let mut e = vec![0.0; n];
            e[c] = 1.0;
            sys.apply_to(&e, &mut y);
            a.column_mut(c).copy_from_slice(&y);
        }
        a
    }

    /// Weak pairs enter the operator and the preconditioner on the block diagonal only, twice
    /// their own blocks: the operator is the strong pairs' plus those blocks, and bounds the
    /// operator with every pair in it from above.
    #[test]
    fn weak_pairs_are_twice_their_diagonal_blocks() {
        let masses = [(2.0, 0.5), (1.5, 0.3), (1.0, 0.2)];
        let strong = [pair(0, 1)];
        let weak = [
            PairJacobian {
                normal: Vec3::new(0.0, 0.6, 0.8),
                c_normal: 3.0,
                ..pair(1, 2)
            },
            PairJacobian {
                normal: Vec3::new(0.6, 0.0, -0.8),
                arms: (1.1, 0.8),
                c_shear: 0.3,
                ..pair(0, 2)
            },
        ];
        let dt = 0.7;
        let none = WeakPairs::none(3);
        let weak_pairs = WeakPairs::new(3, &weak, dt);
        let with_weak = matrix(&System::assemble(&masses, dt, &strong, &weak_pairs));
        let mut expected = matrix(&System::assemble(&masses, dt, &strong, &none));
        for w in &weak {
            for (body, first) in [(w.i as usize, true), (w.j as usize, false)] {
                let d = w.diagonal_block(first) * (2.0 * dt);
                let mut view = expected.view_mut((6 * body, 6 * body), (6, 6));
                view += d;
            }
        }
        assert!((&with_weak - &expected).amax() < 1e-12);
        let sys = System::assemble(&masses, dt, &strong, &weak_pairs);
        for b in 0..3 {
            let l = sys.blocks[b].as_ref().expect("positive definite").l();
            let d = with_weak.view((6 * b, 6 * b), (6, 6));
            assert!((l * l.transpose() - d).amax() < 1e-12);
        }
        let all: Vec<PairJacobian> = strong.iter().chain(&weak).copied().collect();
        let exact = matrix(&System::assemble(&masses, dt, &all, &none));
        assert!((&with_weak - &exact).symmetric_eigenvalues().min() > -1e-12);
    }

    /// The solve gives x with (M + dt K) x = b.
    #[test]
    fn solve_inverts_the_operator() {
        let masses = [(2.0, 0.5), (1.5, 0.3), (1.0, 0.2)];
        let pairs = [pair(0, 1), pair(1, 2), pair(0, 2)];
        let none = WeakPairs::none(3);
        let sys = System::assemble(&masses, 10.0, &pairs, &none);
        let rhs: Vec<f64> = (0..sys.dim()).map(|k| (k as f64 * 0.7).sin()).collect();
        let (x, info) = sys.solve(&rhs, 1e-12, 200);
        assert!(info.converged, "{info:?}");
        let mut y = vec![0.0; sys.dim()];
        sys.apply_to(&x, &mut y);
        for (a, b) in y.iter().zip(&rhs) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    /// With blocked unknowns and a right-hand side zero on them, the solution is zero on them
    /// and solves the free rows of the full system with those unknowns at zero.
    #[test]
    fn blocked_unknowns_get_no_correction() {
        let masses = [(2.0, 0.5), (1.5, 0.3), (1.0, 0.2)];
        let pairs = [pair(0, 1), pair(1, 2), pair(0, 2)];
        let none = WeakPairs::none(3);
        let mut blocked = [[false; 6]; 3];
        blocked[0] = [true; 6];
        blocked[2] = [false, true, false, false, false, true];
        let sys = System::assemble(&masses, 10.0, &pairs, &none).with_blocked(&blocked);
        let is_blocked = |k: usize| blocked[k / 6][k % 6];
        let rhs: Vec<f64> = (0..sys.dim())
            .map(|k| {
                if is_blocked(k) {
                    0.0
                } else {
                    (k as f64 * 0.7).sin()
                }
            })
            .collect();
        let (x, info) = sys.solve(&rhs, 1e-12, 200);
        assert!(info.converged, "{info:?}");
        let full = System::assemble(&masses, 10.0, &pairs, &none);
        let mut y = vec![0.0; full.dim()];
        full.apply_to(&x, &mut y);
        for k in 0..full.dim() {
            if is_blocked(k) {
                assert_eq!(x[k], 0.0, "unknown {k}");
            } else {
                assert!(
                    (y[k] - rhs[k]).abs() < 1e-9,
                    "row {k}: {} vs {}",
                    y[k],
                    rhs[k]
                );
            }
        }
        // No blocked unknown: the same system.
        let one = WeakPairs::none(1);
        let free = System::assemble(&[(1.0, 1.0)], 1.0, &[], &one).with_blocked(&[[false; 6]]);
        assert!(free.free.is_empty());
    }
}
