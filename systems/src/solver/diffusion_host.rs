//! The flux divergence and Jacobian rows of an `ImplicitDiffusion` solve evaluated elsewhere:
//! a distributed run's ranks (`docs/MPI.md`, "Implicit and quasi-static solvers").
//!
//! As for the mechanical solvers (`super::model_host`), every process runs the solver
//! (`super::implicit_diffusion`) unchanged on a world of all the points, with the temperature
//! vector and the conjugate-gradient vectors whole on every process, so every process takes the
//! same Newton and CG steps. What scales with the points is split: each process evaluates the
//! flux divergence q and assembles the Jacobian rows of its own points, and every product of
//! the Jacobian is computed by each process for its rows and joined ([`Rows`]), each row summed
//! in column order as the matrix of all rows sums it, so every process sees the serial bits.
use bevy_ecs::prelude::*;

/// Evaluates an `ImplicitDiffusion` solve's flux divergence and Jacobian rows elsewhere.
pub trait DiffusionHost {
    /// Per process, the points whose flux divergence and Jacobian rows it evaluates
    /// (ascending; every point in exactly one).
    fn points_of(&self) -> &[Vec<u32>];
    /// This process's index in [`DiffusionHost::points_of`].
    fn process(&self) -> usize;
    /// q_i of every point at `world`'s temperatures into `q` (each process evaluating its own
    /// points, the values joined), as `crate::material::diffusion::flux_divergence` gives it.
    fn flux_divergence(&mut self, world: &mut World, q: &mut [f64]);
    /// `crate::material::diffusion::jacobian_row` of point `i` (one of this process's) of
    /// `world`, its columns as points of the world, in that function's order.
    fn jacobian_row(&self, world: &World, i: usize, row: &mut Vec<(usize, f64)>);
    /// Every process's `mine` (`counts[p]` values from process p) joined in process order, on
    /// every process.
    fn all_gather(&self, mine: &[f64], counts: &[usize]) -> Vec<f64>;
}

/// The free rows (the unknowns of the solve) each process holds.
pub(crate) struct Rows<'a> {
    pub(crate) host: &'a dyn DiffusionHost,
    /// Per process, the free numbers of its free points (ascending).
    pub(crate) of: &'a [Vec<usize>],
}

impl Rows<'_> {
    /// Per process, the free numbers (`index[i]`, `usize::MAX` for a prescribed point) of its
    /// free points.
    pub(crate) fn free_of(host: &dyn DiffusionHost, index: &[usize]) -> Vec<Vec<usize>> {
        host.points_of()
            .iter()
            .map(|points| {
                points
                    .iter()
                    .map(|&i| index[i as usize])
                    .filter(|&k| k != usize::MAX)
                    .collect()
            })
            .collect()
    }

    /// This process's rows (free numbers, ascending).
    pub(crate) fn mine(&self) -> &[usize] {
        &self.of[self.host.process()]
    }

    /// Every process's values of its rows (`mine`, one per row) into `full`, by free number.
    pub(crate) fn join(&self, mine: &[f64], full: &mut [f64]) {
        let counts: Vec<usize> = self.of.iter().map(Vec::len).collect();
        let all = self.host.all_gather(mine, &counts);
        for (&k, &v) in self.of.iter().flatten().zip(&all) {
            full[k] = v;
        }
    }
}
