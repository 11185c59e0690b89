//! Damage models beyond Critical Stretch, run end to end on small lattices (Users Guide §3.4,
//! spec §4): Critical Energy breaking bonds at the strain its energy formula predicts, Initial
//! Damage and pre-cracks shown as damage, a critical stretch from an energy release rate, and a
//! notched plate that breaks along its notch. The four-point cases are in `tests/damage.rs`.

use std::path::{Path, PathBuf};

#[path = "common/genesis.rs"]
mod genesis;

/// Runs a YAML deck in a temporary directory; returns the directory and the output file.
fn run_yaml(deck: &str, output: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let out = dir.path().join(format!("{output}.e"));
    (dir, out)
}

fn element_var(f: &peridigm::exodus::ExodusFile, name: &str, step: usize) -> Vec<f64> {
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} not in {:?}", f.element_var_names));
    f.element_var(step, k)
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

/// A 7×7×7 unit lattice centred at the origin, δ = 1.5 (18 neighbours inside), every point
/// driven by u = t·x (isotropic strain ε = t), with a Critical Energy model.
fn expansion_deck(damage: &str) -> String {
    format!(
        r#"
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -3.5
      Y Origin: -3.5
      Z Origin: -3.5
      X Length: 7.0
      Y Length: 7.0
      Z Length: 7.0
      Number Points X: 7
      Number Points Y: 7
      Number Points Z: 7
  Materials:
    Solid:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 100.0
      Shear Modulus: 60.0
  Damage Models:
    Energy:
{damage}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Energy"
      Horizon: 1.5
  Boundary Conditions:
    Stretch X:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "x"
      Value: "t*x"
    Stretch Y:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "t*y"
    Stretch Z:
      Type: "Prescribed Displacement"
      Node Set: "Full Domain"
      Coordinate: "z"
      Value: "t*z"
  Solver:
    Initial Time: 0.0
    Final Time: 0.06
    Verlet:
      Fixed dt: 1.0e-4
  Output:
    Output File Type: "ExodusII"
    Output Filename: "expansion"
    Output Frequency: 2
    Output Variables:
      Damage: true
      Dilatation: true
"#
    )
}

#[test]
fn critical_energy_breaks_bonds_at_the_predicted_strain() {
    // The centre point and its neighbours have complete families: m = 6·1² + 12·(√2)² = 30.
    // Under isotropic strain ε, θ = 3ε and a bond of length ζ stores (spec §4.7)
    // W = 2·9(K/m)·εζ·εζ, so it breaks once W > G_t q, q = 8/(π δ⁴):
    // ε_c(ζ) = sqrt(G_t q m / (18 K ζ²)). The diagonal bonds (ζ = √2) go first.
    let g_t = 0.6;
    let (k, m, delta) = (100.0f64, 30.0f64, 1.5f64);
    let q = 8.0 / (std::f64::consts::PI * delta.powi(4));
    let eps_c = |zeta: f64| (g_t * q * m / (18.0 * k * zeta * zeta)).sqrt();
    let damage = format!(
        "      Damage Model: \"Critical Energy\"\n      Critical Energy Tension: {g_t}\n      Type: \"Energy Criterion\"\n"
    );
    let (_dir, out) = run_yaml(&expansion_deck(&damage), "expansion");
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let centre = 3 + 3 * 7 + 3 * 49;
    let first = (0..f.num_steps())
        .find(|&s| element_var(&f, "Damage", s)[centre] > 0.0)
        .expect("the centre point's bonds break");
    let (eps_before, eps_at) = (f.times[first - 1], f.times[first]);
    let predicted = eps_c(2f64.sqrt());
    println!("centre breaks between ε = {eps_before} and {eps_at}; predicted ε_c = {predicted:.6}");
    assert!(eps_before <= predicted && predicted <= eps_at + 1e-12);
    assert!((eps_at / predicted - 1.0).abs() < 0.02);
    // At that frame the 12 diagonal bonds are broken and the 6 face bonds (ε_c(1) = √2 ε_c(√2))
    // hold: volume-weighted damage 12/18 with unit volumes.
    let d = element_var(&f, "Damage", first)[centre];
    assert!((d - 12.0 / 18.0).abs() < 1e-12, "D = {d}");
}

#[test]
fn critical_energy_damage_weighting_can_be_the_count() {
    // The same run with count weighting gives the same centre damage (all volumes are 1) but
    // exercises the option; an unknown weighting is an error naming the choices.
    let damage = "      Damage Model: \"Critical Energy\"\n      Critical Energy Tension: 0.6\n      Damage Weighting: \"Count\"\n";
    let (_dir, out) = run_yaml(&expansion_deck(damage), "expansion");
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let last = element_var(&f, "Damage", f.num_steps() - 1);
    assert!((last[3 + 3 * 7 + 3 * 49] - 12.0 / 18.0).abs() < 1e-12);
    let bad = expansion_deck(
        "      Damage Model: \"Critical Energy\"\n      Critical Energy Tension: 0.6\n      Damage Weighting: \"Mass\"\n",
    );
    let d = peridigm::deck::parse_yaml(&bad, Path::new("deck.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .err()
        .expect("unknown weighting is rejected")
        .to_string();
    assert!(
        err.contains("Damage Weighting") && err.contains("Volume"),
        "{err}"
    );
}

#[test]
fn critical_energy_needs_the_elastic_material() {
    let deck = expansion_deck(
        "      Damage Model: \"Critical Energy\"\n      Critical Energy Tension: 0.6\n",
    )
    .replace(
        "Material Model: \"Elastic\"",
        "Material Model: \"Elastic Bond Based\"",
    )
    .replace("      Shear Modulus: 60.0\n", "");
    let d = peridigm::deck::parse_yaml(&deck, Path::new("deck.yaml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let err = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .err()
        .expect("Critical Energy on a bond-based material is rejected")
        .to_string();
    assert!(err.contains("needs the Elastic material"), "{err}");
}

/// A 12×6×1 plate of unit cells cut at x = 0 over its lower half, with δ = 2.
fn plate_deck(damage: &str, filter_extra: &str, in_discretization: bool) -> String {
    let filter = format!(
        r#"
      Notch:
        Type: "Rectangular_Plane"
        Normal_X: 1.0
        Normal_Y: 0.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: 0.0
        Lower_Left_Corner_Y: -3.0
        Lower_Left_Corner_Z: 1.0
        Bottom_Unit_Vector_X: 0.0
        Bottom_Unit_Vector_Y: 1.0
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 3.0
        Side_Length: 2.0
{filter_extra}"#
    );
    let (disc_filters, damage_filters) = if in_discretization {
        (format!("    Bond Filters:{filter}"), String::new())
    } else {
        (
            String::new(),
            format!(
                "      Bond Filters:{}",
                filter.replace("\n      ", "\n        ")
            ),
        )
    };
    format!(
        r#"
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -6.0
      Y Origin: -3.0
      Z Origin: -0.5
      X Length: 12.0
      Y Length: 6.0
      Z Length: 1.0
      Number Points X: 12
      Number Points Y: 6
      Number Points Z: 1
{disc_filters}
  Materials:
    Solid:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
  Damage Models:
    D:
{damage}{damage_filters}
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "D"
      Horizon: 2.0
  Solver:
    Initial Time: 0.0
    Final Time: 1.0
    Verlet:
      Fixed dt: 0.1
  Output:
    Output File Type: "ExodusII"
    Output Filename: "plate"
    Output Frequency: 10
    Output Variables:
      Damage: true
      Number_Of_Neighbors: true
"#
    )
}

#[test]
fn initial_damage_and_precracks_shown_as_damage_agree() {
    // Initial Damage keeps the cut bonds (broken) in the families; a discretization filter with
    // `Show As Damage` removes them but counts them as broken. Both report the same Damage; the
    // neighbour counts differ by exactly the cut bonds.
    let (_a, initial) = run_yaml(
        &plate_deck("      Damage Model: \"Initial Damage\"\n", "", false),
        "plate",
    );
    let (_b, shown) = run_yaml(
        &plate_deck(
            "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 10.0\n",
            "        Show As Damage: true\n",
            true,
        ),
        "plate",
    );
    let (_c, hidden) = run_yaml(
        &plate_deck(
            "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: 10.0\n",
            "",
            true,
        ),
        "plate",
    );
    let (fi, fs, fh) = (
        peridigm::exodus::read_exodus(&initial).unwrap(),
        peridigm::exodus::read_exodus(&shown).unwrap(),
        peridigm::exodus::read_exodus(&hidden).unwrap(),
    );
    let last = fi.num_steps() - 1;
    let (di, ds, dh) = (
        element_var(&fi, "Damage", last),
        element_var(&fs, "Damage", last),
        element_var(&fh, "Damage", last),
    );
    let (ni, ns) = (
        element_var(&fi, "Number_Of_Neighbors", last),
        element_var(&fs, "Number_Of_Neighbors", last),
    );
    let mut cut_points = 0;
    for p in 0..di.len() {
        assert!(
            (di[p] - ds[p]).abs() < 1e-15,
            "point {p}: {} vs {}",
            di[p],
            ds[p]
        );
        assert_eq!(dh[p], 0.0, "a hidden filter shows nothing");
        let cut = ni[p] - ns[p];
        assert!((di[p] - cut / ni[p]).abs() < 1e-15);
        if cut > 0.0 {
            cut_points += 1;
            // Only points within one horizon of the plane x = 0 and below y = 0 lose bonds.
            let x = fi.coords[p];
            assert!(x[0].abs() < 2.0 && x[1] < 2.0, "point at {x:?}");
        }
    }
    assert!(cut_points >= 8, "{cut_points} points next to the notch");
}

/// The notch of `plate_deck` (x = 0, y ∈ [−3, 0], z ∈ [−1, 1]) as the shell mesh `notch.g`
/// of `Initial Damage`: runs the deck with the mesh written next to it; returns the last
/// frame's Damage and the run's notes.
fn initial_damage_from_shell_mesh(ty: &str, npe: usize, conn: &[usize]) -> (Vec<f64>, Vec<String>) {
    let deck = plate_deck("      Damage Model: \"Initial Damage\"\n", "", false);
    let start = deck.find("Type: \"Rectangular_Plane\"").unwrap();
    let end = deck.find("Side_Length: 2.0").unwrap() + "Side_Length: 2.0".len();
    let deck = format!(
        "{}Type: \"Exodus Mesh\"\n          File Name: \"notch.g\"{}",
        &deck[..start],
        &deck[end..]
    );
    let dir = tempfile::tempdir().unwrap();
    let corners = [
        [0.0, -3.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [0.0, -3.0, -1.0],
    ];
    genesis::write_surface_mesh(&dir.path().join("notch.g"), ty, npe, &corners, conn);
    let d = peridigm::deck::parse_yaml(&deck, Path::new("deck.yaml")).unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    let notes = sim.notes().to_vec();
    sim.run(&mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    let f = peridigm::exodus::read_exodus(&dir.path().join("plate.e")).unwrap();
    (element_var(&f, "Damage", f.num_steps() - 1), notes)
}

#[test]
fn initial_damage_from_a_shell_mesh_matches_the_same_rectangle() {
    let (_a, rect) = run_yaml(
        &plate_deck("      Damage Model: \"Initial Damage\"\n", "", false),
        "plate",
    );
    let f = peridigm::exodus::read_exodus(&rect).unwrap();
    let rect = element_var(&f, "Damage", f.num_steps() - 1);
    // Two triangles covering the rectangle damage exactly the same bonds.
    let (tri, notes) = initial_damage_from_shell_mesh("TRI3", 3, &[0, 1, 2, 0, 2, 3]);
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(tri, rect);
    assert!(rect.iter().any(|&d| d > 0.0));
    // A quad: Peridigm's Initial Damage keeps the triangle of its first three nodes only
    // (y ∈ [−1.5, 0] at z = 0), so it damages a subset, with a note saying so.
    let (quad, notes) = initial_damage_from_shell_mesh("QUAD4", 4, &[0, 1, 2, 3]);
    assert!(
        notes
            .iter()
            .any(|n| n.contains("first three nodes") && n.starts_with("warning: deck.yaml:")),
        "{notes:?}"
    );
    assert!(quad.iter().zip(&rect).all(|(q, r)| q <= r));
    let (sq, sr) = (quad.iter().sum::<f64>(), rect.iter().sum::<f64>());
    assert!(sq > 0.0 && sq < sr, "{sq} vs {sr}");
}

#[test]
fn critical_stretch_can_be_given_as_an_energy_release_rate_expression() {
    // Users Guide eq. 3.2 (state based): with G₀c = 0.0216, K = 100, G = 60, δ = 1.5,
    // s_c = sqrt(0.0216/([180 + 0.31640625·0] · 1.5)) = 0.008944 (K − 5G/3 = 0). The deck gives it
    // through deck variables; the run must break exactly what a literal s_c breaks.
    let literal = (0.0216f64 / (180.0 * 1.5)).sqrt();
    let expr = "      Damage Model: \"Critical Stretch\"\n      Critical Stretch: {critical_stretch_state_based(G0C, KB, GS, DELTA)}\n";
    let with_vars = format!(
        "#{{G0C = 0.0216}}\n#{{KB = 100.0}}\n#{{GS = 60.0}}\n#{{DELTA = 1.5}}\n{}",
        expansion_deck(expr)
    );
    let (_a, a) = run_yaml(&with_vars, "expansion");
    let lit =
        format!("      Damage Model: \"Critical Stretch\"\n      Critical Stretch: {literal:e}\n");
    let (_b, b) = run_yaml(&expansion_deck(&lit), "expansion");
    let (fa, fb) = (
        peridigm::exodus::read_exodus(&a).unwrap(),
        peridigm::exodus::read_exodus(&b).unwrap(),
    );
    let last = fa.num_steps() - 1;
    let da = element_var(&fa, "Damage", last);
    assert_eq!(da, element_var(&fb, "Damage", last));
    // ε = 0.06 > s_c: every bond is broken by the end; at ε = 0.0088 (frame 44) none is.
    assert!(da.iter().all(|&d| d == 1.0));
    assert!(element_var(&fa, "Damage", 44).iter().all(|&d| d == 0.0));
}

/// A 60 × 30 single-layer plate (unit spacing, δ = 3.015) with an edge notch cut by a bond
/// filter in the plane y = 0 from the left edge to x = −22, pulled apart in y by its top and
/// bottom three rows (mode I): a
/// slow ramp to a far-field strain of 0.003 (below the critical stretch 0.005), then held, so
/// only the notch tip, where the strain concentrates, starts a crack.
fn notched_plate_deck() -> String {
    let (nx, ny) = (60usize, 30usize);
    let row_ids = |rows: std::ops::Range<usize>| -> String {
        rows.flat_map(|j| (0..nx).map(move |i| (j * nx + i + 1).to_string()))
            .collect::<Vec<_>>()
            .join(" ")
    };
    format!(
        r#"
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: -30.0
      Y Origin: -15.0
      Z Origin: -0.5
      X Length: 60.0
      Y Length: 30.0
      Z Length: 1.0
      Number Points X: {nx}
      Number Points Y: {ny}
      Number Points Z: 1
    Bond Filters:
      Notch:
        Type: "Rectangular_Plane"
        Normal_X: 0.0
        Normal_Y: 1.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: -31.0
        Lower_Left_Corner_Y: 0.0
        Lower_Left_Corner_Z: -1.0
        Bottom_Unit_Vector_X: 1.0
        Bottom_Unit_Vector_Y: 0.0
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 9.0
        Side_Length: 2.0
        Show As Damage: true
  Materials:
    Solid:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 1.0
      Shear Modulus: 0.6
  Damage Models:
    Brittle:
      Damage Model: "Critical Stretch"
      Critical Stretch: 0.005
  Blocks:
    Plate:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Brittle"
      Horizon: 3.015
  Boundary Conditions:
    Bottom Node Set: "{bottom}"
    Top Node Set: "{top}"
    Pull Down:
      Type: "Prescribed Displacement"
      Node Set: "Bottom Node Set"
      Coordinate: "y"
      Value: "if (t < 72.0) {{ value = -0.0005*t; }} else {{ value = -0.036; }}"
    Pull Up:
      Type: "Prescribed Displacement"
      Node Set: "Top Node Set"
      Coordinate: "y"
      Value: "if (t < 72.0) {{ value = 0.0005*t; }} else {{ value = 0.036; }}"
  Solver:
    Initial Time: 0.0
    Final Time: 400.0
    Verlet:
      Safety Factor: 0.8
  Output:
    Output File Type: "ExodusII"
    Output Filename: "notched_plate"
    Output Frequency: 100
    Output Variables:
      Displacement: true
      Damage: true
"#,
        bottom = row_ids(0..3),
        top = row_ids(ny - 3..ny)
    )
}

#[test]
fn notched_plate_breaks_along_the_notch_plane() {
    let (_dir, out) = run_yaml(&notched_plate_deck(), "notched_plate");
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let last = f.num_steps() - 1;
    let damage = element_var(&f, "Damage", last);
    let png = Path::new(env!("CARGO_TARGET_TMPDIR")).join("notched_plate_damage.png");
    // The picture first, so a failing run can be looked at.
    let req = peridigm::snapshot::SnapshotRequest {
        file: out.clone(),
        variable: "Damage".into(),
        step: None,
        plane: peridigm::snapshot::Plane::Xy,
        deformed: true,
        range: Some((0.0, 1.0)),
        size: (1000, 560),
    };
    peridigm::snapshot::snapshot(&req, &png).unwrap();
    println!("damage field: {}", png.display());
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let delta = 3.015;
    let mut crack_tip = f64::NEG_INFINITY;
    for (p, &d) in damage.iter().enumerate() {
        let x = f.coords[p];
        if d > 0.3 {
            assert!(
                x[1].abs() <= delta,
                "damage {d} at ({}, {}), farther than one horizon from the notch plane",
                x[0],
                x[1]
            );
            crack_tip = crack_tip.max(x[0]);
        }
    }
    // The crack ran from the notch tip (x = −22) across the plate.
    println!("crack tip at x = {crack_tip}");
    assert!(crack_tip > 20.0, "crack reached x = {crack_tip}");
}

#[test]
fn quasi_static_holds_the_points_interface_aware_disconnects() {
    // A chain under a body force: every point has at most two bonds, so Interface Aware
    // disconnects all of them at the first evaluation. Their unknowns join the prescribed ones
    // (zero increments, residual rows zeroed), so the load step converges although no bond is
    // left to carry the load (unconstrained, the tangent would be zero), and only the pulled
    // end moves.
    let deck = r#"
Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 6.0
      Y Length: 1.0
      Z Length: 1.0
      Number Points X: 6
      Number Points Y: 1
      Number Points Z: 1
  Materials:
    Solid:
      Material Model: "Elastic"
      Density: 1.0
      Bulk Modulus: 100.0
      Shear Modulus: 60.0
  Damage Models:
    Aware:
      Damage Model: "Interface Aware"
      Critical Stretch: 0.5
  Blocks:
    All:
      Block Names: "block_1"
      Material: "Solid"
      Damage Model: "Aware"
      Horizon: 1.5
  Boundary Conditions:
    End Node Set: "6"
    Pull:
      Type: "Prescribed Displacement"
      Node Set: "End Node Set"
      Coordinate: "x"
      Value: "0.01*t"
    Gravity:
      Type: "Body Force"
      Node Set: "Full Domain"
      Coordinate: "y"
      Value: "-1.0"
  Solver:
    Initial Time: 0.0
    Final Time: 1.0
    QuasiStatic:
      Number of Load Steps: 2
      Absolute Tolerance: 1.0e-10
  Output:
    Output File Type: "ExodusII"
    Output Filename: "chain"
    Output Frequency: 1
    Output Variables:
      Displacement: true
      Damage: true
"#;
    let (_dir, out) = run_yaml(deck, "chain");
    let f = peridigm::exodus::read_exodus(&out).unwrap();
    let last = f.num_steps() - 1;
    assert_eq!(element_var(&f, "Damage", last), vec![1.0; 6]);
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == "DisplacementX")
        .unwrap();
    let ux = f.nodal_var(last, k);
    assert_eq!(&ux[..5], &[0.0; 5]);
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == "DisplacementY")
        .unwrap();
    assert_eq!(f.nodal_var(last, k), vec![0.0; 6]);
    assert!((ux[5] - 0.01).abs() < 1e-15, "{}", ux[5]);
}
