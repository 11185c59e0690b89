//! The compute classes of WaveInBar_MultiBlock against that case's gold, before Exodus meshes
//! exist in this build: the gold's own points (reference coordinates, blocks, `Volume`) and
//! node sets are written as a Text File mesh and inline node sets, the deck is pointed at
//! them, and the run's 20 global variables (`Block_Data` sums of `Volume` over 8 blocks,
//! `Node_Set_Data` sums, maximum and minimum over 10 node sets) must match the gold's at every
//! frame under the case's `.comp` tolerance (absolute 1e-12); so must the whole `.comp` check
//! (displacements, velocities, force densities, dilatation, … of every frame).
//!
//! Upstream looks mesh node sets up by their mesh names (`nodelist_11`); a deck-defined set
//! needs "Node Set" in its name, so the test names them `Node Set 11` and rewrites the deck's
//! references to match. Skips when the shared cases are absent (fails under CI=true).
mod common;

use std::fmt::Write;
use std::process::Command;

use peridigm::exodus::read_exodus;

/// The gold's points as a Text File mesh (`x y z block volume`, one line per node in id
/// order), and its `NODELIST_<id>` node sets as `(id, "node ids…")`.
fn rendition(gold: &peridigm::exodus::ExodusFile) -> (String, Vec<(String, String)>) {
    let volume_var = gold
        .element_var_names
        .iter()
        .position(|n| n == "Volume")
        .unwrap();
    let volumes = gold.element_var(0, volume_var);
    // Element e of block b is node connectivity[e].
    let mut block_of = vec![0i64; gold.num_nodes()];
    let mut volume_of = vec![0.0f64; gold.num_nodes()];
    let mut e = 0;
    for b in &gold.blocks {
        for &node in &b.connectivity {
            block_of[node] = b.id;
            volume_of[node] = volumes[e].unwrap();
            e += 1;
        }
    }
    // Lines in the order of the gold's node ids, so that point k + 1 of the text mesh has the
    // gold's id k + 1 (exodiff pairs nodes by id, and ElasticBondBased3D numbers its nodes
    // block by block out of file order, spec §10.2).
    let mut order: Vec<usize> = (0..gold.num_nodes()).collect();
    order.sort_by_key(|&k| gold.node_num_map[k]);
    assert!(
        order
            .iter()
            .enumerate()
            .all(|(line, &k)| gold.node_num_map[k] == line as i64 + 1)
    );
    let mut mesh = String::from("# x y z block volume (from the gold file)\n");
    for &k in &order {
        let x = gold.coords[k];
        writeln!(
            mesh,
            "{:?} {:?} {:?} {} {:?}",
            x[0], x[1], x[2], block_of[k], volume_of[k]
        )
        .unwrap();
    }
    let sets = gold
        .node_sets
        .iter()
        .filter_map(|s| {
            let id = s.name.strip_prefix("NODELIST_")?;
            let nodes: Vec<String> = s
                .nodes
                .iter()
                .map(|&n| gold.node_num_map[n].to_string())
                .collect();
            Some((id.to_string(), nodes.join(" ")))
        })
        .collect();
    (mesh, sets)
}

fn run(dir: &std::path::Path, deck_name: &str, deck: &str, mesh: &str) {
    std::fs::write(dir.join(deck_name), deck).unwrap();
    std::fs::write(dir.join("mesh.txt"), mesh).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg(deck_name)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn wave_in_bar_multiblock_globals_match_the_gold() {
    let Some(case) = common::case("WaveInBar_MultiBlock") else {
        return;
    };
    let gold = read_exodus(&case.join("WaveInBar_MultiBlock_gold.e")).unwrap();
    let (mesh, node_sets) = rendition(&gold);
    let mut sets = String::new();
    for (id, nodes) in &node_sets {
        writeln!(
            sets,
            "    <Parameter name=\"Node Set {id}\" type=\"string\" value=\"{nodes}\"/>"
        )
        .unwrap();
    }
    let original = std::fs::read_to_string(case.join("WaveInBar_MultiBlock.xml")).unwrap();
    let deck = original
        .replace("value=\"Exodus\"", "value=\"Text File\"")
        .replace("WaveInBar_MultiBlock.g", "mesh.txt")
        .replace(
            "<ParameterList name=\"Boundary Conditions\">\n",
            &format!("<ParameterList name=\"Boundary Conditions\">\n{sets}"),
        )
        .replace("value=\"nodelist_", "value=\"Node Set ");
    assert!(deck.contains("Text File") && deck.contains("Node Set 30"));
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), "wave.xml", &deck, &mesh);
    let result = read_exodus(&dir.path().join("WaveInBar_MultiBlock.e")).unwrap();
    assert_eq!(result.global_var_names, gold.global_var_names);
    assert_eq!(result.num_steps(), gold.num_steps());
    assert_eq!(gold.global_var_names.len(), 20);
    let mut worst = 0.0f64;
    for step in 0..gold.num_steps() {
        for (a, b) in result.global_vars(step).iter().zip(gold.global_vars(step)) {
            worst = worst.max((a - b).abs());
        }
    }
    println!("WaveInBar_MultiBlock globals: largest difference from the gold {worst:e}");
    assert!(
        worst <= 1e-12,
        "largest difference {worst:e} (tolerance 1e-12)"
    );
    // The case's own .comp file, every section (exodiff semantics).
    let report = peridigm::compare::compare_files(
        &dir.path().join("WaveInBar_MultiBlock.e"),
        &case.join("WaveInBar_MultiBlock_gold.e"),
        &case.join("WaveInBar_MultiBlock.comp"),
        &peridigm::compare::CompareOptions {
            last_step_only: false,
        },
    )
    .unwrap();
    assert!(report.passed, "{report}");
}

/// ElasticBondBased3D: PMB under a prescribed displacement field, `Block_Data` sums of `Force`
/// over the top and bottom blocks, written both into the `.e` (Output1) and a globals-only `.h`
/// (Output2, same `Output Filename`). Upstream's `.comp` compares no globals; here the six
/// reaction-force components must match the gold's `.e` globals to 1e-9 relative to the largest
/// (the per-node `Force` tolerance is 1e-3 absolute on forces of order 1e6), the `.h` must hold
/// the same values, and the nodal variables must pass the case's `.comp`.
#[test]
fn elastic_bond_based_3d_reaction_forces_match_the_gold() {
    let Some(case) = common::case("WaveInBar_MultiBlock") else {
        return;
    };
    let case = case.with_file_name("ElasticBondBased3D");
    let gold = read_exodus(&case.join("ElasticBondBased3D_gold.e")).unwrap();
    let (mesh, node_sets) = rendition(&gold);
    let mut sets = String::new();
    for (id, nodes) in &node_sets {
        writeln!(sets, "      Node Set {id}: \"{nodes}\"").unwrap();
    }
    let original = std::fs::read_to_string(case.join("ElasticBondBased3D.yaml")).unwrap();
    let deck = original
        .replace("Type: \"Exodus\"", "Type: \"Text File\"")
        .replace("ElasticBondBased3D.g", "mesh.txt")
        .replace(
            "  Boundary Conditions:\n",
            &format!("  Boundary Conditions:\n{sets}"),
        )
        .replace("\"nodelist_", "\"Node Set ");
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), "ebb.yaml", &deck, &mesh);
    let result = read_exodus(&dir.path().join("ElasticBondBased3D.e")).unwrap();
    let h = read_exodus(&dir.path().join("ElasticBondBased3D.h")).unwrap();
    assert_eq!(result.global_var_names, gold.global_var_names);
    assert_eq!(h.global_var_names, gold.global_var_names);
    assert_eq!(gold.global_var_names.len(), 6);
    assert_eq!(result.num_steps(), gold.num_steps());
    assert_eq!(h.times, result.times);
    let scale = (0..gold.num_steps())
        .flat_map(|s| gold.global_vars(s))
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for step in 0..gold.num_steps() {
        assert_eq!(h.global_vars(step), result.global_vars(step));
        for (a, b) in result.global_vars(step).iter().zip(gold.global_vars(step)) {
            worst = worst.max((a - b).abs());
        }
    }
    println!("ElasticBondBased3D reaction forces: largest difference {worst:e} of {scale:e}");
    assert!(
        scale > 1.0,
        "the gold's reaction forces are not trivial ({scale:e})"
    );
    assert!(
        worst <= 1e-9 * scale,
        "largest difference {worst:e} of {scale:e}"
    );
    // Both streams share a name: the CSVs are named after the whole files.
    assert!(dir.path().join("ElasticBondBased3D.e.csv").is_file());
    assert!(dir.path().join("ElasticBondBased3D.h.csv").is_file());
    let report = peridigm::compare::compare_files(
        &dir.path().join("ElasticBondBased3D.e"),
        &case.join("ElasticBondBased3D_gold.e"),
        &case.join("ElasticBondBased.comp"),
        &peridigm::compare::CompareOptions {
            last_step_only: false,
        },
    )
    .unwrap();
    assert!(report.passed, "{report}");
}
