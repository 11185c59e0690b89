//! "Accept what Peridigm accepts" (issue 21 item 1): decks that Peridigm runs but that are
//! suspicious run here too, with one `warning: file:line:col: …` line each, and give what
//! Peridigm gives. Each test runs the binary on a small deck and asserts the warning's text,
//! the exit code and the numbers written.
use std::process::{Command, Output};

mod common;

use peridigm::exodus::read_exodus;

fn run_deck(name: &str, deck: &str) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), deck).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg(name)
        .current_dir(dir.path())
        .output()
        .expect("the peridigm binary runs");
    (out, dir)
}

/// The run succeeded; its `warning:` lines.
fn warnings(out: &Output) -> Vec<String> {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    stderr
        .lines()
        .filter(|l| l.starts_with("warning: "))
        .map(str::to_string)
        .collect()
}

/// A 4×2×2 steel bar struck at x = 0 (the CLI test's deck), with `{FILTERS}` in its
/// Discretization, `{MATERIAL}` as its material model and `{VARIABLES}` as its outputs.
const BAR: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
{FILTERS}    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 4.0
      Y Length: 2.0
      Z Length: 2.0
      Number Points X: 4
      Number Points Y: 2
      Number Points Z: 2
  Materials:
    Steel:
      Material Model: "{MATERIAL}"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    Bar:
      Block Names: "block_1"
      Material: "Steel"
      Horizon: 1.75
  Boundary Conditions:
    Left Node Set: "1 5 9 13"
    Push:
      Type: "Initial Velocity"
      Node Set: "Left Node Set"
      Coordinate: "x"
      Value: "1.0"
  Solver:
    Final Time: 1.0e-5
    Verlet:
      Fixed dt: 1.0e-6
  Output:
    Output Filename: "bar"
    Output Frequency: 5
    Output Variables:
{VARIABLES}"#;

fn bar(filters: &str, material: &str, variables: &str) -> String {
    BAR.replace("{FILTERS}", filters)
        .replace("{MATERIAL}", material)
        .replace("{VARIABLES}", variables)
}

#[test]
fn per_component_output_variables_write_that_component_under_its_name() {
    let vars = "      DisplacementX: true\n      Deformation_GradientYZ: true\n      \
                Deformation_GradientXX: true\n      Velocity: true\n";
    let (out, dir) = run_deck("deck.yaml", &bar("", "Elastic", vars));
    assert_eq!(
        warnings(&out),
        [
            "warning: deck.yaml:41:7: `Peridigm/Output/Output Variables` asks for 3 single \
             components of vector or tensor fields (DisplacementX, Deformation_GradientYZ, \
             Deformation_GradientXX): each is written alone under that name, nodal for a vector \
             and element for a tensor, as the Peridigm versions with per-component fields wrote \
             them; current Peridigm knows only the whole fields (`Deformation_Gradient`, \
             `Displacement`, …), which write every component"
        ]
    );
    let e = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(
        e.nodal_var_names,
        ["DisplacementX", "VelocityX", "VelocityY", "VelocityZ"]
    );
    assert_eq!(
        e.element_var_names,
        ["Deformation_GradientYZ", "Deformation_GradientXX"]
    );
    // The same numbers as the whole fields write: run again asking for them.
    let whole = "      Displacement: true\n      Deformation_Gradient: true\n";
    let (out, whole_dir) = run_deck("deck.yaml", &bar("", "Elastic", whole));
    assert!(warnings(&out).is_empty());
    let w = read_exodus(&whole_dir.path().join("bar.e")).unwrap();
    let last = e.times.len() - 1;
    assert_eq!(e.nodal_var(last, 0), w.nodal_var(last, 0), "DisplacementX");
    let ux = w.nodal_var(last, 0);
    assert!(ux.iter().any(|u| *u != 0.0), "the bar moved: {ux:?}");
    // Deformation_Gradient is written XX, XY, XZ, YX, YY, YZ, …: YZ is the 6th, XX the 1st.
    assert_eq!(e.element_var(last, 0), w.element_var(last, 5), "YZ");
    assert_eq!(e.element_var(last, 1), w.element_var(last, 0), "XX");
}

#[test]
fn a_component_and_its_whole_field_write_the_whole_field_once() {
    let vars = "      DisplacementY: true\n      Displacement: true\n      DisplacementZ: true\n";
    let (out, dir) = run_deck("deck.yaml", &bar("", "Elastic", vars));
    assert_eq!(warnings(&out).len(), 1);
    let e = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(
        e.nodal_var_names,
        ["DisplacementX", "DisplacementY", "DisplacementZ"]
    );
}

/// A rectangle in the plane x = 2 between the bar's columns x = 1.5 and x = 2.5, with normal
/// `n` and bottom vector `u_b` (corner (2, 0, 2), Bottom_Length 2, Side_Length 4).
fn rectangle(n: f64, ub: f64) -> String {
    format!(
        "    Bond Filters:
      Crack:
        Type: \"Rectangular_Plane\"
        Normal_X: {n:?}
        Normal_Y: 0.0
        Normal_Z: 0.0
        Lower_Left_Corner_X: 2.0
        Lower_Left_Corner_Y: 0.0
        Lower_Left_Corner_Z: 2.0
        Bottom_Unit_Vector_X: 0.0
        Bottom_Unit_Vector_Y: {ub:?}
        Bottom_Unit_Vector_Z: 0.0
        Bottom_Length: 2.0
        Side_Length: 4.0
"
    )
}

/// Σ Number_Of_Neighbors over the bar with `filters`, and the warnings.
fn total_neighbours(filters: &str) -> (f64, Vec<String>) {
    let vars = "      Number_Of_Neighbors: true\n";
    let (out, dir) = run_deck("deck.yaml", &bar(filters, "Elastic", vars));
    let w = warnings(&out);
    let e = read_exodus(&dir.path().join("bar.e")).unwrap();
    (e.element_var(0, 0).iter().map(|n| n.unwrap()).sum(), w)
}

#[test]
fn bond_filter_vectors_that_are_not_unit_are_used_as_given() {
    let (all, w) = total_neighbours("");
    assert!(w.is_empty());
    // The 16 bonds between the columns x = 1.5 and 2.5 (points at y, z ∈ {0.5, 1.5}, all
    // within the horizon) cross x = 2 at y, z ∈ {0.5, 1, 1.5}. Unit vectors: the rectangle is
    // y ∈ [0, 2], z ∈ [−2, 2] and cuts all 16 (32 family entries).
    let (unit, w) = total_neighbours(&rectangle(1.0, 1.0));
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(all - unit, 32.0);
    // n = (2,0,0), u_b = (0,2,0): Peridigm's FinitePlane keeps them, u_a = u_b × n = (0,0,−4),
    // β = 2y ∈ [0, 2] and α = −4(z − 2) ∈ [0, 4]: y ≤ 1 and z ≥ 1, 3 × 3 of the 16 bonds.
    let (long, w) = total_neighbours(&rectangle(2.0, 2.0));
    assert_eq!(all - long, 18.0);
    assert_eq!(
        w,
        [
            "warning: deck.yaml:8:9: bond filter `Crack`: Normal_X/Y/Z has length 2, \
             Bottom_Unit_Vector_X/Y/Z has length 2; Peridigm uses the vectors as given \
             (its PdBondFilter.cxx filters do not normalise them), and so does this run: the \
             rectangle's sides measure Bottom_Length/|u_b| along u_b and Side_Length/|u_b × n| \
             along u_b × n"
        ]
    );
}

#[test]
fn elastic_partial_volume_without_intersections_integrates_with_cell_volumes() {
    let vars = "      Displacement: true\n";
    let (out, dir) = run_deck("deck.yaml", &bar("", "Elastic Partial Volume", vars));
    assert_eq!(
        warnings(&out),
        [
            "warning: deck.yaml:17:7: `Steel` is an `Elastic Partial Volume` material, but \
             `Discretization` does not `Compute Element-Horizon Intersections`; it integrates \
             with the cell volumes V_j and V_i instead of partial volumes, as Peridigm's \
             partial-volume kernels do when the intersections are not computed"
        ]
    );
    // With V_ij = V_j and V_ji = V_i, elastic_pv.cxx's kernels are `Elastic`'s: the same
    // motion to rounding (the two sum in different orders).
    let (out, elastic) = run_deck("deck.yaml", &bar("", "Elastic", vars));
    assert!(warnings(&out).is_empty());
    let pv = read_exodus(&dir.path().join("bar.e")).unwrap();
    let el = read_exodus(&elastic.path().join("bar.e")).unwrap();
    let last = pv.times.len() - 1;
    let scale = el
        .nodal_var(last, 0)
        .iter()
        .fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(scale > 0.0);
    for k in 0..3 {
        for (a, b) in pv.nodal_var(last, k).iter().zip(el.nodal_var(last, k)) {
            assert!((a - b).abs() <= 1e-12 * scale, "component {k}: {a} vs {b}");
        }
    }
}

#[test]
fn linear_lps_partial_volume_using_partial_volumes_without_them_stops_as_peridigm() {
    let deck = bar(
        "",
        "Linear LPS Partial Volume",
        "      Displacement: true\n",
    )
    .replace(
        "      Shear Modulus: 78.0e9\n",
        "      Shear Modulus: 78.0e9\n      Use Partial Volume: true\n",
    );
    let (out, _dir) = run_deck("deck.yaml", &deck);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("deck.yaml:21:7:") && stderr.contains("Peridigm stops here too"),
        "{stderr}"
    );
}

/// The bar in the free format, `Steel` given twice (the earlier list with a key no material
/// has, which would stop the run if it were kept) and indented with tabs, except `Solver`,
/// which is indented with blanks.
const FREE: &str = "Discretization
\tType \"PdQuickGrid\"
\tNeighborhoodType \"Spherical\"
\tTensorProduct3DMeshGenerator
\t\tX Origin 0.0
\t\tY Origin 0.0
\t\tZ Origin 0.0
\t\tX Length 4.0
\t\tY Length 2.0
\t\tZ Length 2.0
\t\tNumber Points X 4
\t\tNumber Points Y 2
\t\tNumber Points Z 2
Materials
\tSteel
\t\tMaterial Model \"Elastic\"
\t\tDensity 1.0
\t\tNo Such Key 1.0
\tSteel
\t\tMaterial Model \"Elastic\"
\t\tDensity 7800.0
\t\tBulk Modulus 130.0e9
\t\tShear Modulus 78.0e9
Blocks
\tBar
\t\tBlock Names \"block_1\"
\t\tMaterial \"Steel\"
\t\tHorizon 1.75
Boundary Conditions
\tLeft Node Set \"1 5 9 13\"
\tPush
\t\tType \"Initial Velocity\"
\t\tNode Set \"Left Node Set\"
\t\tCoordinate \"x\"
\t\tValue \"1.0\"
Solver
 Final Time 1.0e-5
 Verlet
  Fixed dt 1.0e-6
Output
\tOutput Filename \"bar\"
\tOutput Frequency 5
\tOutput Variables
\t\tDisplacement true
";

#[test]
fn free_format_repeated_list_is_replaced_and_tab_indented_deck_runs() {
    let (out, dir) = run_deck("deck.peridigm", FREE);
    assert_eq!(
        warnings(&out),
        [
            "warning: deck.peridigm:2:1: line 2 is indented with tabs and line 37 with blanks; \
             Peridigm's free-format reader accepts this (its check is per line) and, as here, \
             counts a tab as one column, so a tab nests like one blank",
            "warning: deck.peridigm:19:2: 'Steel' is given twice in 'Peridigm/Materials' \
             (lines 15 and 19): the later list replaces the earlier one, dropping its 'No Such \
             Key', as Peridigm's free-format reader does (Teuchos::ParameterList::set replaces)",
        ]
    );
    // The later Steel (ρ = 7800) moved the bar as the YAML deck with that material does.
    let (yaml, ydir) = run_deck(
        "deck.yaml",
        &bar("", "Elastic", "      Displacement: true\n"),
    );
    assert!(warnings(&yaml).is_empty());
    let f = read_exodus(&dir.path().join("bar.e")).unwrap();
    let y = read_exodus(&ydir.path().join("bar.e")).unwrap();
    let last = y.times.len() - 1;
    assert_eq!(f.times, y.times);
    for k in 0..3 {
        assert_eq!(f.nodal_var(last, k), y.nodal_var(last, k), "component {k}");
    }
}

#[test]
fn free_format_line_mixing_tabs_and_blanks_stops_as_peridigm() {
    let deck = FREE.replace("\t\tHorizon 1.75", "\t \tHorizon 1.75");
    let (out, _dir) = run_deck("deck.peridigm", &deck);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with(
            "error: deck.peridigm:28:1: syntax error: this line's indentation mixes tabs and \
             blanks; Peridigm's free-format reader stops on it too"
        ),
        "{stderr}"
    );
}

/// `Fixed dt` and `Safety Factor` together: Peridigm's executeExplicit takes `Fixed dt`, then
/// multiplies it by the factor, so the run takes half-size steps here, with a warning.
#[test]
fn fixed_dt_with_a_safety_factor_takes_their_product_as_peridigm() {
    let deck = bar("", "Elastic", "      Displacement: true\n").replace(
        "      Fixed dt: 1.0e-6\n",
        "      Fixed dt: 1.0e-6\n      Safety Factor: 0.5\n",
    );
    let (out, dir) = run_deck("deck.yaml", &deck);
    let w = warnings(&out);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("warning: deck.yaml:")
            && w[0].contains("both \"Fixed dt\" (1e-6) and \"Safety Factor\" (0.5)")
            && w[0].contains("Δt = 5e-7"),
        "{w:?}"
    );
    // 1e-5 / 5e-7 = 20 steps, a frame every 5: frames at 0, 2.5e-6, …, 1e-5.
    let f = read_exodus(&dir.path().join("bar.e")).unwrap();
    assert_eq!(f.num_steps(), 5);
    assert!((f.times[1] - 2.5e-6).abs() < 1e-18, "{:?}", f.times);
    let summary = String::from_utf8_lossy(&out.stdout) + String::from_utf8_lossy(&out.stderr);
    assert!(summary.contains("20 steps"), "{summary}");
}

/// A `Critical Stretch` of zero or below: Peridigm breaks a bond whenever its stretch exceeds
/// the value (Peridigm_CriticalStretchDamageModel.cpp, no check), so with zero every bond the
/// strike stretches breaks, and with a negative value every bond at rest breaks too.
#[test]
fn a_critical_stretch_of_zero_or_below_runs_as_peridigm_with_a_warning() {
    let damaged = |sc: &str| {
        let deck = bar("", "Elastic", "      Damage: true\n").replace(
            "      Horizon: 1.75\n",
            "      Horizon: 1.75\n      Damage Model: \"Brittle\"\n",
        );
        let deck = deck.replace(
            "  Blocks:\n",
            &format!(
                "  Damage Models:\n    Brittle:\n      Damage Model: \"Critical Stretch\"\n      \
                 Critical Stretch: {sc}\n  Blocks:\n"
            ),
        );
        let (out, dir) = run_deck("deck.yaml", &deck);
        let w = warnings(&out);
        let f = read_exodus(&dir.path().join("bar.e")).unwrap();
        let k = f
            .element_var_names
            .iter()
            .position(|n| n == "Damage")
            .unwrap();
        let last: Vec<f64> = f
            .element_var(f.num_steps() - 1, k)
            .into_iter()
            .map(Option::unwrap)
            .collect();
        (w, last)
    };
    let (w, zero) = damaged("0.0");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("\"Critical Stretch\" is 0: every bond stretched at all breaks"),
        "{w:?}"
    );
    assert!(zero.iter().any(|&d| d > 0.0), "{zero:?}");
    let (w, negative) = damaged("-1.0e-3");
    assert!(w[0].contains("compressed ones included"), "{w:?}");
    // Every bond's stretch at rest (0) exceeds -1e-3: every bond breaks at once.
    assert!(negative.iter().all(|&d| d == 1.0), "{negative:?}");
    let (w, positive) = damaged("1.0");
    assert!(w.is_empty() && positive.iter().all(|&d| d == 0.0));
}

/// ElasticPlasticCorrespondenceFullyPrescribedTension asks for 72 tensor components by name
/// (`Deformation_GradientXX`, …, `Unrotated_Cauchy_StressZZ`). Upstream's CTest script
/// (`np1/….py`) runs the case folder's deck, whose first output list writes every 10th step;
/// the shared copy is the `np1/` deck, which writes every step. With that one value as
/// upstream's, every quantity of the gold passes.
#[test]
fn per_component_tensor_outputs_match_the_elastic_plastic_correspondence_gold() {
    let name = "ElasticPlasticCorrespondenceFullyPrescribedTension";
    let Some(case) = common::case(name) else {
        return;
    };
    let np1 = std::fs::read_to_string(case.join(format!("{name}.xml"))).unwrap();
    let every_step = r#"<Parameter name="Output Frequency" type="int" value="1"/>"#;
    assert_eq!(
        np1.matches(every_step).count(),
        2,
        "the shared deck changed"
    );
    // The first list (the Exodus file); the second (globals) keeps frequency 1, as upstream.
    let text = np1.replacen(
        every_step,
        r#"<Parameter name="Output Frequency" type="int" value="10"/>"#,
        1,
    );
    let deck =
        peridigm::deck::parse_xml(&text, std::path::Path::new(&format!("{name}.xml"))).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut sim = peridigm::run::Simulation::prepare(&deck, &case, dir.path()).unwrap();
    assert!(
        sim.warnings()
            .iter()
            .any(|w| w.contains("Deformation_GradientXX")),
        "{:?}",
        sim.warnings()
    );
    sim.run(&mut |_| {}).unwrap();
    let result = dir.path().join(format!("{name}.e"));
    let f = read_exodus(&result).unwrap();
    assert!(
        f.element_var_names
            .iter()
            .any(|n| n == "Unrotated_Cauchy_StressZZ")
    );
    let report = peridigm::compare::compare_files(
        &result,
        &case.join(format!("{name}_gold.e")),
        &case.join(format!("{name}.comp")),
        &Default::default(),
    )
    .unwrap();
    assert!(report.passed, "{report}");
    assert!(report.problems.is_empty(), "{report}");
    assert!(report.rows.len() > 70, "{report}");
}

/// Peridigm's materials ignore keys they do not read: `Hourglass Coefficient` (read by the
/// correspondence models only) on `Elastic` runs, with a warning, and changes nothing (the
/// Interfaces regression deck sets it).
#[test]
fn hourglass_coefficient_on_elastic_is_accepted_and_has_no_effect() {
    let plain = bar("", "Elastic", "      Displacement: true\n");
    let with = plain.replace(
        "      Density: 7800.0",
        "      Hourglass Coefficient: 0.02\n      Density: 7800.0",
    );
    let (a, dir_a) = run_deck("plain.yaml", &plain);
    let (b, dir_b) = run_deck("with.yaml", &with);
    assert!(warnings(&a).is_empty());
    let w = warnings(&b);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with(
            "warning: with.yaml:18:7: `Hourglass Coefficient` has no effect on the Elastic material"
        ),
        "{w:?}"
    );
    let ua = read_exodus(&dir_a.path().join("bar.e")).unwrap();
    let ub = read_exodus(&dir_b.path().join("bar.e")).unwrap();
    for step in 0..ua.times.len() {
        assert_eq!(ua.nodal_var(step, 0), ub.nodal_var(step, 0));
    }
}

/// A Solver list holding two solver types: Peridigm's `execute` runs the first of Verlet,
/// QuasiStatic, NOXQuasiStatic, Implicit (an if/else chain) and never reads the other, so the
/// run here is the Verlet-only run, bit for bit, with a warning at the ignored sublist.
#[test]
fn a_solver_list_with_two_types_runs_the_first_as_peridigm() {
    let plain = bar("", "Elastic", "      Displacement: true\n");
    let both = plain.replace(
        "      Fixed dt: 1.0e-6\n",
        "      Fixed dt: 1.0e-6\n    QuasiStatic:\n      Number of Load Steps: 10\n",
    );
    let (a, dir_a) = run_deck("plain.yaml", &plain);
    let (b, dir_b) = run_deck("both.yaml", &both);
    assert!(warnings(&a).is_empty());
    let w = warnings(&b);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("warning: both.yaml:37:5: ")
            && w[0].contains("only `Verlet` runs and `QuasiStatic` is never read"),
        "{w:?}"
    );
    let ua = read_exodus(&dir_a.path().join("bar.e")).unwrap();
    let ub = read_exodus(&dir_b.path().join("bar.e")).unwrap();
    assert_eq!(ua.times, ub.times);
    for step in 0..ua.times.len() {
        assert_eq!(ua.nodal_var(step, 0), ub.nodal_var(step, 0));
    }
}
