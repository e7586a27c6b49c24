//! Counting collisions over a range of samples, in parallel and
//! deterministically: sample `k` is always drawn by
//! `CounterSampler::new(seed).sample_into(k, …)`, and the workers' results
//! are integer counts, so their sum does not depend on how rayon splits the
//! range or on the number of threads.

use std::ops::Range;

use rayon::prelude::*;

use super::collision::{CompiledTrajectory, Workspace};
use super::grid::TimeGrid;
use crate::uncertainty::CounterSampler;

/// Samples per unit of parallel work.
const CHUNK: u64 = 256;

/// Collision counts over some samples.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Counts {
    /// Samples processed.
    pub(crate) n: u64,
    /// Samples in which the trajectory meets at least one obstacle.
    pub(crate) any: u64,
    /// Per obstacle: samples in which the trajectory meets it at some time.
    pub(crate) per_obstacle: Vec<u64>,
    /// `pointwise[j · G + g]`: samples with `x(t_g)` inside obstacle `j`.
    pub(crate) pointwise: Vec<u64>,
}

impl Counts {
    pub(crate) fn zero(obstacles: usize, grid: usize) -> Self {
        Self {
            n: 0,
            any: 0,
            per_obstacle: vec![0; obstacles],
            pointwise: vec![0; obstacles * grid],
        }
    }

    /// Adds the counts of other samples.
    pub(crate) fn merge(&mut self, o: &Counts) {
        self.n += o.n;
        self.any += o.any;
        for (a, b) in self.per_obstacle.iter_mut().zip(&o.per_obstacle) {
            *a += b;
        }
        for (a, b) in self.pointwise.iter_mut().zip(&o.pointwise) {
            *a += b;
        }
    }
}

/// One worker's state: its scratch space and its counts so far.
struct Worker<'a> {
    traj: &'a CompiledTrajectory,
    grid: &'a TimeGrid,
    sampler: CounterSampler,
    ws: Workspace,
    counts: Counts,
}

impl<'a> Worker<'a> {
    fn new(traj: &'a CompiledTrajectory, grid: &'a TimeGrid, seed: u64) -> Self {
        Self {
            traj,
            grid,
            sampler: CounterSampler::new(seed),
            ws: traj.workspace(),
            counts: Counts::zero(traj.obstacles(), grid.len()),
        }
    }

    /// Draws sample `k` and counts its collisions: for every obstacle, the
    /// exact test on every piece; on the pieces that meet it, the grid times
    /// of that piece inside it.
    #[inline]
    fn sample(&mut self, k: u64) {
        let (traj, grid) = (self.traj, self.grid);
        self.sampler.sample_into(k, traj.dists(), &mut self.ws.eta);
        traj.eval_monomials(&mut self.ws);
        let n_grid = grid.len();
        let mut any = false;
        for j in 0..traj.obstacles() {
            let Some(f) = traj.single(j) else {
                // An intersection of polynomials: exact, piece by piece.
                traj.load_group(j, &mut self.ws);
                let mut hit = false;
                for i in 0..traj.pieces() {
                    if traj.group_first(j, i, &mut self.ws).is_none() {
                        continue;
                    }
                    hit = true;
                    let counts = &mut self.counts.pointwise[j * n_grid..(j + 1) * n_grid];
                    for g in grid.range(i) {
                        counts[g] += u64::from(traj.group_contains(j, i, grid.tau[g], &self.ws));
                    }
                }
                if hit {
                    self.counts.per_obstacle[j] += 1;
                    any = true;
                }
                continue;
            };
            let degree = traj.eval_coeffs(f, &mut self.ws);
            if !traj.any_piece_meets(degree, &mut self.ws) {
                continue;
            }
            let mut hit = false;
            for i in 0..traj.pieces() {
                if !traj.piece_meets(i, degree, &mut self.ws) {
                    continue;
                }
                hit = true;
                let counts = &mut self.counts.pointwise[j * n_grid..(j + 1) * n_grid];
                for g in grid.range(i) {
                    let v = traj.piece_value(i, degree, grid.tau[g], &self.ws);
                    counts[g] += u64::from(v >= 0.0);
                }
            }
            if hit {
                self.counts.per_obstacle[j] += 1;
                any = true;
            }
        }
        self.counts.any += u64::from(any);
        self.counts.n += 1;
    }
}

/// The collision counts of samples `range` with seed `seed`.
pub(crate) fn count_samples(
    traj: &CompiledTrajectory,
    grid: &TimeGrid,
    seed: u64,
    range: Range<u64>,
) -> Counts {
    let (start, end) = (range.start, range.end.max(range.start));
    let chunks = (end - start).div_ceil(CHUNK);
    (0..chunks)
        .into_par_iter()
        .fold(
            || Worker::new(traj, grid, seed),
            |mut w, c| {
                let lo = start + c * CHUNK;
                let hi = (lo + CHUNK).min(end);
                for k in lo..hi {
                    w.sample(k);
                }
                w
            },
        )
        .map(|w| w.counts)
        .reduce(
            || Counts::zero(traj.obstacles(), grid.len()),
            |mut a, b| {
                a.merge(&b);
                a
            },
        )
}
