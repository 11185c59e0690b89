//! Discretization tools end to end: horizons as functions of position (asymmetric families),
//! influence functions, Omit Bonds Between Blocks and bond filters, checked on the world the
//! deck builds (spec §1.4–§1.7, §2).
use std::path::Path;

use components::DVec3;
use components::bonds::BondFamily;
use components::point::{Kinematics, PointData};
use peridigm::run::Simulation;
use systems::material::elastic::LpsState;
use systems::schedule::ModelEvaluation;

#[path = "common/genesis.rs"]
mod genesis;

/// A text mesh of an nx × ny × nz lattice of unit cells; points with x < `split` are block 1,
/// the others block 2.
fn lattice(n: [usize; 3], split: f64) -> String {
    let mut s = String::from("# x y z block volume\n");
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let b = if (i as f64) < split { 1 } else { 2 };
                s.push_str(&format!("{i}.0 {j}.0 {k}.0 {b} 1.0\n"));
            }
        }
    }
    s
}

/// A deck over `mesh.txt` with two Elastic blocks; `horizon2` is block 2's `Horizon` line
/// value, `disc_extra` is added to the Discretization list and `bc` to the conditions.
fn deck(horizon2: &str, disc_extra: &str, bc: &str) -> String {
    format!(
        r#"Peridigm:
  Discretization:
    Type: "Text File"
    Input Mesh File: "mesh.txt"
{disc_extra}
  Materials:
    M:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 3.0
      Shear Modulus: 2.0
  Blocks:
    One:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.5
    Two:
      Block Names: "block_2"
      Material: "M"
      Horizon: {horizon2}
  Boundary Conditions:
{bc}
  Solver:
    Final Time: 0.0
    Verlet:
      Fixed dt: 0.01
"#
    )
}

fn prepare(deck: &str, mesh: &str) -> (Simulation, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), mesh).unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let sim = Simulation::prepare(&d, dir.path(), dir.path()).unwrap_or_else(|e| panic!("{e}"));
    (sim, dir)
}

/// Brute-force |X_j − X_i|² ≤ δ_i² families (spec §1.5).
fn brute_force(points: &PointData) -> Vec<Vec<u32>> {
    let x = &points.reference;
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| j != i && (x[j] - x[i]).length_squared() <= points.horizon[i].powi(2))
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

fn families(bonds: &BondFamily) -> Vec<Vec<u32>> {
    (0..bonds.n_points())
        .map(|i| bonds.neighbors[bonds.range(i)].to_vec())
        .collect()
}

#[test]
fn horizon_function_gives_asymmetric_families_and_balanced_forces() {
    // Block 2's horizon grows with x: 1.2 + 0.3x; block 1 keeps 1.5. Families differ across
    // the interface, so some bonds exist in one direction only.
    let bc = "    Shake:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"0.01*sin(x + 2.0*y) + 0.002*z*z\"";
    let (mut sim, _d) = prepare(&deck("\"1.2 + 0.3*x\"", "", bc), &lattice([6, 4, 3], 2.5));
    let world = sim.world_mut();
    world.run_schedule(ModelEvaluation);
    let points = world.resource::<PointData>();
    let bonds = world.resource::<BondFamily>();
    for i in 0..points.len() {
        let x = points.reference[i].x;
        let expected = if x < 2.5 { 1.5 } else { 1.2 + 0.3 * x };
        assert_eq!(points.horizon[i], expected, "point {i}");
    }
    assert_eq!(families(bonds), brute_force(points));
    assert!(
        !bonds.incoming_bonds.is_empty(),
        "the families are asymmetric"
    );
    // Internal forces are pairwise equal and opposite (spec §0), whatever the families:
    // Σ f_i V_i = 0 to rounding.
    let kin = world.resource::<Kinematics>();
    let total: DVec3 = kin
        .force_density
        .iter()
        .zip(&points.volume)
        .map(|(f, v)| *f * *v)
        .sum();
    let scale: f64 = kin.force_density.iter().map(|f| f.length()).sum();
    assert!(scale > 0.0);
    assert!(
        total.length() < 1e-13 * scale,
        "net force {total} vs scale {scale}"
    );
}

#[test]
fn dilatation_is_three_epsilon_for_every_influence_function() {
    // θ = 3/m Σ ω ζ e V with e = εζ under u = εX, so θ = 3ε whatever ω is (spec §3.1).
    let bc = "    Stretch X:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"x\"\n      Value: \"0.001*x\"\n    Stretch Y:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"y\"\n      Value: \"0.001*y\"\n    Stretch Z:\n      Type: \"Initial Displacement\"\n      Node Set: \"Full Domain\"\n      Coordinate: \"z\"\n      Value: \"0.001*z\"";
    for function in [
        "One",
        "Parabolic Decay",
        "Gaussian",
        "1.0 - 0.5*zeta/horizon",
    ] {
        let extra = format!("    Influence Function: \"{function}\"");
        let (mut sim, _d) = prepare(&deck("1.5", &extra, bc), &lattice([5, 5, 5], 2.5));
        let world = sim.world_mut();
        world.run_schedule(ModelEvaluation);
        let theta = &world.resource::<LpsState>().dilatation;
        for (i, t) in theta.iter().enumerate() {
            // |(1+ε)ξ| − ζ = εζ up to rounding of ~1e-16 ζ.
            assert!((t - 0.003).abs() < 1e-12, "{function}: point {i}: θ = {t}");
        }
        let m = &world.resource::<LpsState>().weighted_volume;
        if function == "One" {
            // The centre point (2,2,2) of a 5³ lattice with δ = 1.5: 6 faces (ζ=1) and
            // 12 edges (ζ=√2): m = 6 + 24 = 30.
            assert_eq!(m[62], 30.0);
        }
    }
}

#[test]
fn omit_bonds_between_blocks_all_and_pairs() {
    let mesh = lattice([6, 2, 2], 2.5);
    for (option, cross_bonds_expected) in
        [("None", true), ("All", false), ("block_2 block_1", false)]
    {
        let extra = format!("    Omit Bonds Between Blocks: \"{option}\"");
        let (sim, _d) = prepare(&deck("1.5", &extra, ""), &mesh);
        let points = sim.world().resource::<PointData>();
        let bonds = sim.world().resource::<BondFamily>();
        let crossing = (0..points.len()).any(|i| {
            bonds
                .range(i)
                .any(|b| points.block[bonds.neighbors[b] as usize] != points.block[i])
        });
        assert_eq!(crossing, cross_bonds_expected, "option {option}");
        // Bonds inside each block are all kept.
        let inside = brute_force(points)
            .iter()
            .enumerate()
            .map(|(i, l)| {
                l.iter()
                    .filter(|&&j| points.block[j as usize] == points.block[i])
                    .count()
            })
            .sum::<usize>();
        let kept_inside = (0..points.len())
            .map(|i| {
                bonds
                    .range(i)
                    .filter(|&b| points.block[bonds.neighbors[b] as usize] == points.block[i])
                    .count()
            })
            .sum::<usize>();
        assert_eq!(inside, kept_inside);
    }
}

#[test]
fn rectangular_plane_filter_removes_exactly_the_crossing_bonds() {
    // The plane x = 2.5 limited to y ∈ [0, 1.5] (bottom along +y), z ∈ [−0.5, 2] (side along
    // u_b × n = (0,1,0) × (1,0,0) = (0,0,−1) from the corner at z = 2, length 2.5).
    let filter = r#"    Bond Filters:
      Crack:
        Type: "Rectangular_Plane"
        Normal_X: 1.0
        Normal_Y: 0.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: 2.5
        Lower_Left_Corner_Y: 0.0
        Lower_Left_Corner_Z: 2.0
        Bottom_Unit_Vector_X: 0.0
        Bottom_Unit_Vector_Y: 1.0
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 1.5
        Side_Length: 2.5"#;
    let (sim, _d) = prepare(&deck("1.5", filter, ""), &lattice([6, 4, 2], 2.5));
    let points = sim.world().resource::<PointData>();
    let bonds = sim.world().resource::<BondFamily>();
    let x = &points.reference;
    let mut removed = 0;
    for (i, family) in brute_force(points).iter().enumerate() {
        for &j in family {
            let (a, b) = (x[i], x[j as usize]);
            // Where the bond meets x = 2.5 (if it does), is it inside the rectangle?
            let cut = (a.x - 2.5) * (b.x - 2.5) < 0.0 && {
                let t = (2.5 - a.x) / (b.x - a.x);
                let q = a + t * (b - a);
                (0.0..=1.5).contains(&q.y) && (-0.5..=2.0).contains(&q.z)
            };
            let kept = bonds.neighbors[bonds.range(i)].contains(&j);
            assert_eq!(kept, !cut, "bond {i} -> {j}");
            removed += cut as usize;
        }
    }
    assert!(removed > 0, "the filter cut something");
}

#[test]
fn exodus_mesh_filter_cuts_exactly_the_bonds_through_its_faces() {
    // The rectangle of the test above, x = 2.5, y ∈ [0, 1.5], z ∈ [−0.5, 2], as a surface
    // mesh: two TRI3 (split along a diagonal) or one QUAD4. Bonds through its edges (q.y = 0
    // or 1.5) are cut, as Peridigm's barycentric test with tolerance 10⁻¹⁴ cuts them.
    let corners = [
        [2.5, 0.0, -0.5],
        [2.5, 1.5, -0.5],
        [2.5, 1.5, 2.0],
        [2.5, 0.0, 2.0],
    ];
    let filter = "    Bond Filters:\n      Crack:\n        Type: \"Exodus Mesh\"\n        File Name: \"crack.g\"";
    for (ty, npe, conn) in [
        ("TRI3", 3, vec![0, 1, 2, 0, 2, 3]),
        ("QUAD4", 4, vec![0, 1, 2, 3]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("mesh.txt"), lattice([6, 4, 2], 2.5)).unwrap();
        genesis::write_surface_mesh(&dir.path().join("crack.g"), ty, npe, &corners, &conn);
        let d =
            peridigm::deck::parse_yaml(&deck("1.5", filter, ""), Path::new("deck.yaml")).unwrap();
        let sim = Simulation::prepare(&d, dir.path(), dir.path()).unwrap_or_else(|e| panic!("{e}"));
        let points = sim.world().resource::<PointData>();
        let bonds = sim.world().resource::<BondFamily>();
        let x = &points.reference;
        let (mut removed, mut on_edges) = (0, 0);
        for (i, family) in brute_force(points).iter().enumerate() {
            for &j in family {
                let (a, b) = (x[i], x[j as usize]);
                let q = a + (2.5 - a.x) / (b.x - a.x) * (b - a);
                let crosses = (a.x - 2.5) * (b.x - 2.5) < 0.0;
                let cut = crosses && (0.0..=1.5).contains(&q.y) && (-0.5..=2.0).contains(&q.z);
                let kept = bonds.neighbors[bonds.range(i)].contains(&j);
                assert_eq!(kept, !cut, "{ty}: bond {i} -> {j}");
                removed += cut as usize;
                on_edges += (cut && (q.y == 0.0 || q.y == 1.5)) as usize;
            }
        }
        assert!(
            removed > 0 && on_edges > 0,
            "{ty}: {removed} cut, {on_edges} on edges"
        );
    }
    // A missing file is a deck error naming the key.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("mesh.txt"), lattice([6, 4, 2], 2.5)).unwrap();
    let d = peridigm::deck::parse_yaml(&deck("1.5", filter, ""), Path::new("deck.yaml")).unwrap();
    let err = Simulation::prepare(&d, dir.path(), dir.path())
        .err()
        .expect("a missing shell mesh is refused")
        .to_string();
    assert!(
        err.contains("File Name") && err.contains("crack.g"),
        "{err}"
    );
}
