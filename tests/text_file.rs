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
    let stderr = run_two_point_case(
        "# x y z block volume\n-1.0 0.0 0.0 1 2.0\n1.0 0.0 0.0 1 2.0\n",
        "block_1",
    );
    if let Some(stderr) = stderr {
        // (The case's horizon-equals-spacing warning is the deck's, not the mesh's.)
        assert!(!stderr.contains("two_points.txt"), "{stderr}");
    }
}

/// Peridigm reads a text mesh line with `istream_iterator<double>` and the block id with
/// `static_cast<int>` (`Peridigm_TextFileDiscretization.cpp`): block id 0 is `block_0`, a
/// fractional id is truncated, and text after the numbers is not read. The same two points
/// then give the same gold, with a warning for the truncation and the ignored text.
#[test]
fn block_id_zero_fractional_ids_and_trailing_text_are_read_as_peridigm_reads_them() {
    let stderr = run_two_point_case(
        "-1.0 0.0 0.0 0 2.0 # left\n1.0 0.0 0.0 0.6 2.0\n",
        "block_0",
    );
    if let Some(stderr) = stderr {
        assert!(
            stderr.contains("two_points.txt:1: '# left' after the 5 numbers is ignored"),
            "{stderr}"
        );
        assert!(
            stderr.contains("two_points.txt:2: block id '0.6' is read as 0"),
            "{stderr}"
        );
    }
}

/// Runs Compression_2x1x1 on `mesh` (block `block`) and compares with its gold; the run's
/// stderr, or `None` when the shared cases are absent.
fn run_two_point_case(mesh: &str, block: &str) -> Option<String> {
    let case = common::case("Compression_2x1x1")?;
    let original = std::fs::read_to_string(case.join("Compression_2x1x1.yaml")).unwrap();
    let start = original.find("  Discretization:").unwrap();
    let end = original.find("  Materials:").unwrap();
    let deck = format!(
        "{}  Discretization:\n      Type: \"Text File\"\n      Input Mesh File: \"two_points.txt\"\n{}",
        &original[..start],
        &original[end..]
    )
    .replace("Min X Node Set: \"1\"", "Min X Node Set: \"min_x.txt\"")
    .replace("block_1", block);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("deck.yaml"), deck).unwrap();
    std::fs::write(dir.path().join("two_points.txt"), mesh).unwrap();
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
    Some(String::from_utf8_lossy(&out.stderr).into_owned())
}
