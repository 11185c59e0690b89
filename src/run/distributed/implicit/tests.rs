//! The distributed tangent against the serial one: each rank's owned rows, assembled on its
//! world of owned and ghost points by `RanksModel::assemble`, are the serial assembly's rows
//! bit for bit (the per-owner correspondence tangent reads the families of the owned points'
//! neighbours, which the layer-1 ghosts hold, and the positions of their neighbours, which
//! the layer-2 ghosts hold; `crate::parallel::ghosts`).
use std::path::Path;
use std::rc::Rc;

use bevy_ecs::prelude::*;
use components::DVec3;
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use systems::schedule::ModelEvaluation;
use systems::solver::model_host::HostedModel;
use systems::solver::newton::{TangentCache, TangentKind};

use super::RanksModel;
use crate::parallel::comm::Communicator;
use crate::parallel::ghosts::{ExchangePlan, layered_points};
use crate::parallel::local::local_model;

/// One rank of `size` that takes part in no collective (an assembly needs none).
struct NoPeers {
    rank: u32,
    size: u32,
}

impl Communicator for NoPeers {
    fn rank(&self) -> u32 {
        self.rank
    }
    fn size(&self) -> u32 {
        self.size
    }
    fn exchange(&self, _: &ExchangePlan, _: &[Vec<f64>], _: &mut [Vec<f64>]) {
        unreachable!("a tangent assembly exchanges nothing")
    }
    fn gather(&self, _: &[f64]) -> Option<Vec<Vec<f64>>> {
        unreachable!("a tangent assembly gathers nothing")
    }
    fn all_gather(&self, _: &[f64]) -> Vec<f64> {
        unreachable!("a tangent assembly gathers nothing")
    }
    fn all_gather_varcount(&self, _: &[f64], _: &[usize]) -> Vec<f64> {
        unreachable!("a tangent assembly gathers nothing")
    }
    fn all_max(&self, _: f64) -> f64 {
        unreachable!("a tangent assembly reduces nothing")
    }
    fn broadcast(&self, _: u64) -> u64 {
        unreachable!("a tangent assembly broadcasts nothing")
    }
}

/// A 6×3×3 grid (δ = 1.75) of the material `law` (with `extra` keys) under QuasiStatic, in
/// YAML's flow style.
fn deck(law: &str, extra: &str) -> String {
    let grid = "X Origin: 0.0, Y Origin: 0.0, Z Origin: 0.0, X Length: 6.0, Y Length: 3.0, \
                Z Length: 3.0, Number Points X: 6, Number Points Y: 3, Number Points Z: 3";
    format!(
        "Peridigm:\n  Discretization: {{Type: PdQuickGrid, NeighborhoodType: Spherical, \
         TensorProduct3DMeshGenerator: {{{grid}}}}}\n  Materials: {{M: {{Material Model: \
         \"{law}\", Density: 1.0, Bulk Modulus: 1.0, Shear Modulus: 0.6, Hourglass \
         Coefficient: 0.05{extra}}}}}\n  Blocks: {{B: {{Block Names: block_1, Material: M, \
         Horizon: 1.75}}}}\n  Solver: {{Final Time: 1.0, QuasiStatic: {{Number of Load \
         Steps: 1}}}}\n"
    )
}

/// Every rank's owned rows against the serial tangent, at a deformed, moving state (v = u/Δt
/// over Δt = 1, so the velocity probes count), three ranks splitting the grid along x.
fn check_rows(law: &str, extra: &str) {
    let text = deck(law, extra);
    let deck = crate::deck::parse_yaml(&text, Path::new("tangent.yaml")).expect("deck");
    let model = crate::world::build_model(&deck, Path::new(".")).expect("model");
    let (_, plan) =
        super::super::super::solvers::solver_plans(&deck, &model, &mut Vec::new(), &mut Vec::new())
            .expect("solver");
    let mut serial = super::super::super::world_of(&model, &plan);
    {
        let mut time = serial.resource_mut::<SimTime>();
        (time.t, time.t_prev, time.dt, time.step) = (1.0, 0.0, 1.0, 1);
    }
    {
        // A smooth non-affine motion, with v = u/Δt.
        let reference = serial.resource::<PointData>().reference.clone();
        let mut kin = serial.resource_mut::<Kinematics>();
        for (i, x) in reference.iter().enumerate() {
            let u = 0.01 * DVec3::new(x.x * x.y, (1.3 * x.z).sin() - 2.0 * x.y, x.x * x.z);
            (kin.displacement[i], kin.current[i], kin.velocity[i]) = (u, *x + u, u);
        }
    }
    serial.run_schedule(ModelEvaluation);
    let cache = TangentCache::new(&serial);
    assert_eq!(cache.kind, TangentKind::CorrespondenceOwners);
    let whole = cache.assemble(&mut serial, 1.0);

    let reference = &model.points.reference;
    let ranks = 3;
    let owner: Vec<u32> = reference.iter().map(|x| (x.x / 2.0) as u32).collect();
    let all = layered_points(&model.bonds, &owner, ranks, 1);
    let owned_of: Rc<Vec<Vec<u32>>> = Rc::new(
        all.iter()
            .map(|p| p.owned().iter().map(|&l| p.global[l as usize]).collect())
            .collect(),
    );
    for local in &all {
        let mut rank = RanksModel::new(
            super::super::super::world_of(&local_model(&model, local), &plan),
            Rc::new(NoPeers {
                rank: local.rank,
                size: ranks as u32,
            }),
            local.global.clone(),
            local.owned(),
            Rc::clone(&owned_of),
            None,
        );
        rank.copy_state(&serial);
        rank.local.run_schedule(ModelEvaluation);
        // The solver world of a distributed run: its model hosted by the rank.
        let mut solver = std::mem::replace(&mut serial, World::new());
        solver.insert_non_send(HostedModel(Box::new(rank)));
        let hosted = TangentCache::new(&solver);
        assert_eq!(hosted.kind, TangentKind::CorrespondenceOwners);
        let held = hosted.assemble(&mut solver, 1.0);
        solver.remove_non_send::<HostedModel>();
        serial = solver;
        let split = held.split.as_ref().expect("a rank holds its rows");
        assert_eq!(split.rows, owned_of[local.rank as usize]);
        assert!(!split.rows.is_empty());
        let (p, q) = (&*whole.pattern, &*held.pattern);
        for (i, &g) in split.rows.iter().enumerate() {
            let g = g as usize;
            let mine = &held.values[q.offsets[i]..q.offsets[i + 1]];
            assert_eq!(
                &q.cols[q.offsets[i]..q.offsets[i + 1]],
                &p.cols[p.offsets[g]..p.offsets[g + 1]]
            );
            let theirs = &whole.values[p.offsets[g]..p.offsets[g + 1]];
            assert!(mine.iter().flatten().any(|v| *v != 0.0), "row {g} is zero");
            // Bitwise: the same sums in the same order.
            let bits =
                |r: &[[f64; 9]]| -> Vec<u64> { r.iter().flatten().map(|v| v.to_bits()).collect() };
            assert_eq!(
                bits(mine),
                bits(theirs),
                "row of point {g} on rank {}",
                local.rank
            );
        }
    }
}

#[test]
fn elastic_correspondence_rows_of_every_rank_are_the_serial_rows() {
    check_rows("Elastic Correspondence", "");
}

#[test]
fn plastic_correspondence_rows_of_every_rank_are_the_serial_rows() {
    // Yield below the state's stress: the return map is active.
    check_rows("Elastic Plastic Correspondence", ", Yield Stress: 0.004");
}
