//! Text File discretization and node-set files against a Peridigm gold: the two points of
//! Compression_2x1x1, written as a text mesh with one node set from a file and one inline,
//! must reproduce that case's gold file under its `.comp` tolerances.
//!
//! Why they are the same problem: PdQuickGrid 2×1×1 on [−2, 2]×[−½, ½]² puts points at x = ±1
//! with volume 2·1·1 = 2 (spec §1.1), and the text-file search keeps |ξ| = 2 ≤ δ = 2 (inclusive,
//! spec §1.5), so each point has the other as its only neighbour, as in the quick grid.
mod common;

use std::process::Command;

#[test]
fn text_file_mesh_reproduces_the_compression_2x1x1_gold() {
    let Some(case) = common::case("Compression_2x1x1") else {
        return;
    };
    let original = std::fs::read_to_string(case.join("Compression_2x1x1.yaml")).unwrap();
    let start = original.find("  Discretization:").unwrap();
    let end = original.find("  Materials:").unwrap();
    let deck = format!(
        "{}  Discretization:\n      Type: \"Text File\"\n      Input Mesh File: \"two_points.txt\"\n{}",
        &original[..start],
        &original[end..]
    )
    .replace("Min X Node Set: \"1\"", "Min X Node Set: \"min_x.txt\"");
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck).unwrap();
    std::fs::write(
        dir.path().join("two_points.txt"),
        "# x y z block volume\n-1.0 0.0 0.0 1 2.0\n1.0 0.0 0.0 1 2.0\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("min_x.txt"), "# node numbers\n1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_peridigm"))
        .arg("deck.yaml")
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = peridigm::compare::compare_files(
        &dir.path().join("Compression_2x1x1.e"),
        &case.join("Compression_2x1x1_gold.e"),
        &case.join("Compression_2x1x1.comp"),
        &peridigm::compare::CompareOptions {
            last_step_only: false,
        },
    )
    .unwrap();
    assert!(report.passed, "{report}");
}
