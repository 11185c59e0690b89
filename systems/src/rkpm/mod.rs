//! RKPM kernels: Peridigm's reproducing-kernel smoothing of the current positions before the
//! internal force (upstream `src/rkpm/`, `Peridigm_ModelEvaluator.cpp::evalModel`).
//!
//! A block with an `RKPM Kernel` has shape functions ψ from its reference positions
//! ([`shapefunction::compute`], once at initialisation: `RKPMKernel::initialize`). Every model
//! evaluation, after damage, upstream's `applyRKPMShapeFunction` smooths the block's copy of
//! the current positions in place, point by point in the block's order; the block's material
//! then computes its force from that copy. Peridigm keeps one copy of the positions per block
//! (its `DataManager` overlap vector): a block sees its own points smoothed and every other
//! block's point (a ghost there) as the solver left it. So [`rkpm_internal_force`] evaluates
//! the force once per block on that block's view, keeps the bond force states of that block's
//! points only, assembles, and adds the force densities block by block as Peridigm's
//! `force->Update(1.0, scratch, 1.0)` does. The solver's positions, the output `Displacement`
//! and the contact search keep the unsmoothed values (upstream smooths only the block copy;
//! `applyFinalRKPM` before output smooths it again, but `synchDataManagers` overwrites that
//! copy before anything is written).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondFamily, BondForces};
use components::point::{Kinematics, PointData};

use crate::material::elastic::LpsState;

pub mod cubic_spline;
pub mod gaussian;
pub mod shapefunction;
pub mod user_defined;

/// The function φ(ζ) of a kernel (`RKPM Kernel`).
#[derive(Debug, Clone)]
pub enum KernelFunction {
    /// `Cubic Spline`.
    CubicSpline,
    /// `Gaussian`.
    Gaussian,
    /// `User Defined` with its `User Defined Kernel`.
    UserDefined(user_defined::UserKernel),
}

impl KernelFunction {
    /// φ(ζ).
    pub fn phi(&self, zeta: f64) -> f64 {
        match self {
            KernelFunction::CubicSpline => cubic_spline::phi(zeta),
            KernelFunction::Gaussian => gaussian::phi(zeta),
            KernelFunction::UserDefined(k) => k.phi(zeta),
        }
    }
}

/// One entry of `RKPM Kernels`.
#[derive(Debug, Clone)]
pub struct Kernel {
    /// φ.
    pub function: KernelFunction,
    /// `RKPM Support` a (ζ = |ξ|/a).
    pub support: f64,
    /// `RKPM Basis Order` p.
    pub order: usize,
}

/// The kernels of a run: the kernel of every block (`None`: no smoothing), the shape
/// functions (`Own_RKPM_Shape_Function` per point, `Bond_RKPM_Shape_Function` per bond; 0 on
/// blocks without a kernel), and the scratch of [`rkpm_internal_force`].
#[derive(Resource, Debug, Clone)]
pub struct RkpmSetup {
    /// Kernel per block.
    pub block_kernel: Vec<Option<Kernel>>,
    /// ψ_i per point.
    pub own: Vec<f64>,
    /// ψ_ij per bond.
    pub bond: Vec<f64>,
    /// The block whose view is being evaluated (read by [`keep_block_bonds`]).
    pub view: u32,
}

impl RkpmSetup {
    /// The setup with the shape functions of every kernel block computed from the reference
    /// positions and bond damage `damage` (upstream `RKPMKernel::initialize`).
    ///
    /// # Errors
    /// A point whose shape functions break 0th-order
    /// consistency (Peridigm stops there too).
    pub fn new(
        block_kernel: Vec<Option<Kernel>>,
        points: &PointData,
        bonds: &BondFamily,
        damage: &[f64],
    ) -> Result<RkpmSetup, shapefunction::ShapeFunctionError> {
        let mut own = vec![0.0; points.len()];
        let mut bond = vec![0.0; bonds.n_bonds()];
        for (b, kernel) in block_kernel.iter().enumerate() {
            let Some(k) = kernel else { continue };
            let list = block_points(points, b as u32);
            shapefunction::compute(
                bonds,
                &points.reference,
                damage,
                &list,
                k.support,
                k.order,
                &|z| k.function.phi(z),
                &mut own,
                &mut bond,
            )?;
        }
        Ok(RkpmSetup {
            block_kernel,
            own,
            bond,
            view: 0,
        })
    }
}

/// The points of block `b` in point order (the block's local order in serial Peridigm).
fn block_points(points: &PointData, b: u32) -> Vec<u32> {
    (0..points.len() as u32)
        .filter(|&i| points.block[i as usize] == b)
        .collect()
}

/// Run condition: the run has RKPM kernels.
pub fn rkpm_on(setup: Option<Res<RkpmSetup>>) -> bool {
    setup.is_some()
}

/// Run condition: the run has no RKPM kernels.
pub fn rkpm_off(setup: Option<Res<RkpmSetup>>) -> bool {
    setup.is_none()
}

/// The force of one block's view (see the schedule `RkpmBlockForce`).
#[derive(bevy_ecs::schedule::ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct RkpmBlockForce;

/// Zeroes the force states of the bonds of points outside the block being viewed, so the
/// assembly adds exactly that block's contribution (its points' bonds and their reactions).
pub fn keep_block_bonds(
    setup: Res<RkpmSetup>,
    points: Res<PointData>,
    bonds: Res<BondFamily>,
    mut forces: ResMut<BondForces>,
) {
    for (i, &b) in points.block.iter().enumerate() {
        if b != setup.view {
            forces.t[bonds.range(i)].fill(0.0);
        }
    }
}

/// Internal force with RKPM smoothing, block by block (the module docs say why).
pub fn rkpm_internal_force(world: &mut World) {
    let raw = world.resource::<Kinematics>().current.clone();
    let n_blocks = world.resource::<RkpmSetup>().block_kernel.len();
    let n = raw.len();
    let mut total = vec![DVec3::ZERO; n];
    let mut dilatation = world.resource::<LpsState>().dilatation.clone();
    for b in 0..n_blocks as u32 {
        let points = block_points(world.resource::<PointData>(), b);
        let mut view = raw.clone();
        {
            let setup = world.resource::<RkpmSetup>();
            if setup.block_kernel[b as usize].is_some() {
                let (p, bonds) = (
                    world.resource::<PointData>(),
                    world.resource::<BondFamily>(),
                );
                shapefunction::apply(
                    bonds,
                    &p.reference,
                    &points,
                    &setup.own,
                    &setup.bond,
                    &mut view,
                );
            }
        }
        world.resource_mut::<RkpmSetup>().view = b;
        world.resource_mut::<Kinematics>().current = view;
        world.run_schedule(RkpmBlockForce);
        let kin = world.resource::<Kinematics>();
        for (t, f) in total.iter_mut().zip(&kin.force_density) {
            *t += *f;
        }
        let lps = world.resource::<LpsState>();
        if lps.dilatation.len() == n {
            for &i in &points {
                dilatation[i as usize] = lps.dilatation[i as usize];
            }
        }
    }
    let mut kin = world.resource_mut::<Kinematics>();
    kin.current = raw;
    kin.force_density = total;
    world.resource_mut::<LpsState>().dilatation = dilatation;
}

#[cfg(test)]
mod tests;
