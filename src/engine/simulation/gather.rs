//! Stages 4 and 5, the gather and the integration (YADE's `NewtonIntegrator`): one pass over
//! the bodies, each summing its pairs' forces and torques in interaction order, then moving.

use rayon::prelude::*;

use crate::engine::integrator::Integrator;
use crate::engine::interactions::{Adjacency, Entry, Interaction, PairForces};
use crate::engine::particles::Particles;
use crate::engine::self_coupling::{PairCoupling, SelfBlock};
use crate::law::{PairObservables, SharedParams};
use crate::vec3::Vec3;

use super::{Simulation, BODY_BLOCK};

/// One block of [`BODY_BLOCK`] bodies, the part of each per-body array the gather writes
/// (with the implicit integrator, their self-coupling blocks too).
struct BodyBlock<'a> {
    pos: &'a mut [Vec3],
    vel: &'a mut [Vec3],
    ang_vel: &'a mut [Vec3],
    force: &'a mut [Vec3],
    torque: &'a mut [Vec3],
    self_blocks: Option<&'a mut [SelfBlock]>,
}

impl Simulation {
    /// Stages 4 and 5, one pass over the bodies: each body sums its pairs' forces and torques
    /// over its adjacency rows, in `(i, j)` order — the sorted storage's row and the fresh
    /// interactions' merged, so that the bits do not depend on when the storage was last
    /// compacted — or takes the sums the pair loop made in that order (one thread, leapfrog),
    /// then the integrator moves it
    /// ([`crate::engine::integrator::BodyUpdate::advance`], or `advance_blocked` for a body with
    /// blocked degrees of freedom; a pending velocity gradient takes effect first). For the implicit integrator the body's self-coupling block
    /// ([`crate::engine::self_coupling`]) is summed in the same pass and order. A body's sums read only
    /// the pairs' forces, never another body's motion, so the two stages can share the pass.
    pub(super) fn gather_and_integrate(&mut self, dt: f64) {
        if !self.sums_made {
            self.store.refresh_adjacency(self.particles.len());
        }
        let torques = self.kernel.terms().is_none_or(|t| t.any_torque());
        let update = self.newton.begin(&mut self.cell, dt, torques);
        // With YADE's container order tracked, each body's row in that order instead.
        let ordered = self.yade_order.as_deref().map(|order| {
            let (items, _) = self.store.in_container_order(order);
            Adjacency::build_in_order(self.particles.len(), &items)
        });
        let ordered = ordered.as_ref();
        let (adj, fresh_adj) = (&self.store.adjacency, &self.store.fresh_adjacency);
        let (forces, fresh_forces) = (&self.store.forces[..], &self.store.fresh_forces[..]);
        let sums = self.sums_made.then_some(&self.sums);
        let Particles {
            radius,
            mass,
            inertia,
            pos,
            vel,
            ang_vel,
            force,
            torque,
            blocked,
        } = &mut self.particles;
        let blocked = &*blocked;
        // For the implicit integrator, each pair's viscous coefficients first, in storage
        // order; they are summed per body in the same pass and order as the forces.
        let implicit = self.integrator == Integrator::Implicit;
        if implicit {
            let (law, radius) = (&self.law, &*radius);
            let shared = SharedParams::new(&self.material, &self.fluid);
            let coupling = |(it, obs): (&Interaction, &PairObservables)| {
                if it.ended {
                    (PairCoupling::default(), Vec3::zeros())
                } else {
                    let radii = (radius[it.i as usize], radius[it.j as usize]);
                    let c = PairCoupling::of(law, &shared, it, obs, radii, dt);
                    (c, it.normal.unwrap_or_else(Vec3::zeros))
                }
            };
            let (main, fresh) = &mut self.couplings;
            self.store
                .interactions
                .par_iter()
                .zip(&self.store.observed)
                .map(coupling)
                .collect_into_vec(main);
            self.store
                .fresh
                .par_iter()
                .zip(&self.store.fresh_observed)
                .map(coupling)
                .collect_into_vec(fresh);
            self.self_blocks.resize(radius.len(), SelfBlock::default());
        }
        let (main, fresh) = (&self.couplings.0, &self.couplings.1);
        // Blocks of bodies in the same sections as the pair loop's chunks: a thread sums mostly
        // the forces it has just computed.
        let n = pos.len();
        let mut self_blocks = self.self_blocks.chunks_mut(BODY_BLOCK);
        let blocks: Vec<BodyBlock<'_>> = pos
            .chunks_mut(BODY_BLOCK)
            .zip(vel.chunks_mut(BODY_BLOCK))
            .zip(ang_vel.chunks_mut(BODY_BLOCK))
            .zip(force.chunks_mut(BODY_BLOCK))
            .zip(torque.chunks_mut(BODY_BLOCK))
            .map(|((((pos, vel), ang_vel), force), torque)| BodyBlock {
                pos,
                vel,
                ang_vel,
                force,
                torque,
                self_blocks: if implicit { self_blocks.next() } else { None },
            })
            .collect();
        let bounds: Vec<usize> = crate::engine::par::sections(n, BODY_BLOCK)
            .iter()
            .map(|b| b.div_ceil(BODY_BLOCK))
            .collect();
        crate::engine::par::map_in_sections(&bounds, blocks, |k, block| {
            let BodyBlock {
                pos,
                vel,
                ang_vel,
                force,
                torque,
                mut self_blocks,
            } = block;
            let bodies = pos
                .iter_mut()
                .zip(vel)
                .zip(ang_vel)
                .zip(force.iter_mut().zip(torque));
            for (o, (((x, v), w), (f, t))) in bodies.enumerate() {
                let b = k * BODY_BLOCK + o;
                let (mut fs, mut ts) = (Vec3::zeros(), Vec3::zeros());
                let rows = match ordered {
                    None => (b as u32, adj.row(b), fresh_adj.row(b)),
                    // One row in the given order, visited as the merge's fresh row (each entry
                    // says which storage it indexes).
                    Some(o) => (b as u32, &[][..], o.row(b)),
                };
                let self_block = match (self_blocks.as_deref_mut(), sums) {
                    (None, Some(sums)) => {
                        (fs, ts) = (sums.0[b], sums.1[b]);
                        None
                    }
                    (None, None) => {
                        for_each_pair_of_body(rows, forces, fresh_forces, |e, pf| {
                            add_pair_force(&mut fs, &mut ts, pf, e.first());
                        });
                        None
                    }
                    (Some(sb), _) => {
                        let (mut blk, arm) = (SelfBlock::default(), radius[b]);
                        for_each_pair_of_body(rows, forces, fresh_forces, |e, pf| {
                            add_pair_force(&mut fs, &mut ts, pf, e.first());
                            let k = e.index();
                            let (c, n) = if e.fresh() { &fresh[k] } else { &main[k] };
                            blk.add(c, n, arm, e.first());
                        });
                        sb[o] = blk;
                        Some(&sb[o])
                    }
                };
                (*f, *t) = (fs, ts);
                let body = (mass[b], inertia[b]);
                // `blocked` is empty unless some body has a blocked degree of freedom.
                match blocked.get(b) {
                    Some(&dofs) if !dofs.is_free() => {
                        debug_assert!(self_block.is_none(), "blocked DOFs are leapfrog only");
                        update.advance_blocked(dofs, body, (fs, ts), x, v, w);
                    }
                    _ => update.advance(body, (fs, ts), self_block, x, v, w),
                }
            }
        });
        self.newton.finish(&self.cell);
    }
}

/// Add one pair's force and torque to the sums of its body 1 (`first`) or body 2.
#[inline]
pub(super) fn add_pair_force(fs: &mut Vec3, ts: &mut Vec3, pf: &PairForces, first: bool) {
    if first {
        *fs += pf.force1;
        *ts += pf.torque1;
    } else {
        *fs -= pf.force1;
        *ts += pf.torque2;
    }
}

/// Visit the interactions of one body's adjacency rows, `(body, sorted row, fresh row)`, in
/// key order (the two rows merged), with their forces: `visit(entry, forces)`. An interaction
/// the law has ended gives zeros, which leave a sum that starts at +0 unchanged bit for bit
/// (such a sum is never −0), as skipping it would.
#[inline]
pub(super) fn for_each_pair_of_body(
    (body, sorted, fresh): (u32, &[Entry], &[Entry]),
    forces: &[PairForces],
    fresh_forces: &[PairForces],
    mut visit: impl FnMut(Entry, &PairForces),
) {
    let mut a = 0;
    for &f in fresh {
        let next = f.key(body);
        while a < sorted.len() && sorted[a].key(body) < next {
            visit(sorted[a], &forces[sorted[a].index()]);
            a += 1;
        }
        // (A row in YADE's order comes as this row, its entries from both storages.)
        let pf = if f.fresh() {
            &fresh_forces[f.index()]
        } else {
            &forces[f.index()]
        };
        visit(f, pf);
    }
    for &e in &sorted[a..] {
        visit(e, &forces[e.index()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::interactions::Adjacency;
    use crate::law::{FluidParams, Material, StoredParams};

    /// A body's two rows, the sorted storage's and the fresh interactions', merged by key,
    /// visit its interactions in the order of one row built from both storages: the order the
    /// sums are made in does not depend on which storage an interaction is in.
    #[test]
    fn merged_rows_visit_in_key_order() {
        let params = StoredParams::of(&Material::default(), 1.0, 1.0, &FluidParams::default());
        let make = |keys: &[(u32, u32)]| -> Vec<Interaction> {
            keys.iter()
                .map(|&(i, j)| Interaction::new(i, j, [0, 0, 0], params))
                .collect()
        };
        let sorted = make(&[(0, 2), (0, 5), (1, 2), (2, 3), (2, 6), (3, 5)]);
        let fresh = make(&[(0, 3), (1, 5), (2, 4), (2, 7), (4, 5)]);
        let n = 8;
        let both = Adjacency::build(n, &sorted, &fresh);
        let (a, f) = (
            Adjacency::build(n, &sorted, &[]),
            Adjacency::build(n, &[], &fresh),
        );
        // Each pair's force tells which interaction it is.
        let tag = |k: usize, fresh: bool| PairForces {
            force1: Vec3::new(k as f64, fresh as u8 as f64, 0.),
            torque1: Vec3::zeros(),
            torque2: Vec3::zeros(),
        };
        let forces: Vec<_> = (0..sorted.len()).map(|k| tag(k, false)).collect();
        let fresh_forces: Vec<_> = (0..fresh.len()).map(|k| tag(k, true)).collect();
        for b in 0..n {
            let mut visited = Vec::new();
            let rows = (b as u32, a.row(b), f.row(b));
            for_each_pair_of_body(rows, &forces, &fresh_forces, |e, pf| {
                visited.push((e, pf.force1));
            });
            let expected: Vec<_> = both
                .row(b)
                .iter()
                .map(|&e| (e, tag(e.index(), e.fresh()).force1))
                .collect();
            assert_eq!(visited, expected, "body {b}");
            let keys: Vec<_> = visited.iter().map(|(e, _)| e.key(b as u32)).collect();
            assert!(keys.windows(2).all(|w| w[0] < w[1]), "body {b}: {keys:?}");
        }
    }
}
