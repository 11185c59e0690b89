//! Every example deck in `decks/` runs to completion, and its Exodus output opens in VTK's
//! Exodus reader (what ParaView uses) when `PERIDIGM_VTK_PYTHON` names a Python with vtk and
//! netCDF4 installed (`.ci/run` sets it up; see `../shared/tools/README.md`).
use std::path::{Path, PathBuf};
use std::process::Command;

fn decks() -> Vec<PathBuf> {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/decks"));
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("yaml" | "xml")))
        .collect();
    v.sort();
    v
}

/// `read_exodus.py` from the shared tools, if present.
fn vtk_checker() -> Option<(PathBuf, PathBuf)> {
    let python = PathBuf::from(std::env::var_os("PERIDIGM_VTK_PYTHON")?);
    let tools = std::env::var_os("PERIDIGM_TOOLS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/tools")));
    Some((python, tools.join("read_exodus.py")))
}

/// Every example writes the kinetic and strain energy of each frame to its CSV (the README
/// points at them), with the initial kinetic energy of its initial velocities.
fn energies_are_written_and_conserved(deck: &Path, csv: &Path) {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{}: no {name} in {header:?}", deck.display()))
    };
    let (ke, se) = (col("Global_Kinetic_Energy"), col("Global_Strain_Energy"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert_eq!(first[se], 0.0, "{}: undeformed at t = 0", deck.display());
    if deck.ends_with("bar_impact.yaml") {
        // ½ ρ V v² of the 25 struck points (1 mm cubes, 10 m/s): 9.75e-3 J.
        let expected = 0.5 * 7800.0 * 1e-9 * 25.0 * 100.0;
        assert!((first[ke] - expected).abs() < 1e-12 * expected, "{first:?}");
        // No damage, no loads: Verlet keeps kinetic + strain energy to 3.2 % over the run
        // (0.01006 against 0.00975); 5 % would catch a lost or doubled energy term.
        let total = last[ke] + last[se];
        assert!((total / expected - 1.0).abs() < 0.05, "{last:?}");
    } else {
        assert!(
            first[ke] > 0.0 && last[se] > 0.0,
            "{}: {last:?}",
            deck.display()
        );
    }
}

#[test]
fn every_example_deck_runs_and_opens_in_vtk() {
    let decks = decks();
    assert!(decks.len() >= 2, "decks/ holds the examples");
    let checker = vtk_checker();
    if checker.is_none() {
        eprintln!("note: PERIDIGM_VTK_PYTHON is not set, so outputs are not opened with VTK");
    }
    for deck in decks {
        let out = tempfile::tempdir().unwrap();
        let run = Command::new(env!("CARGO_BIN_EXE_peridigm"))
            .arg(&deck)
            .arg("-o")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}: {}",
            deck.display(),
            String::from_utf8_lossy(&run.stderr)
        );
        let files: Vec<PathBuf> = std::fs::read_dir(out.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "e"))
            .collect();
        assert_eq!(files.len(), 1, "{}: one Exodus file", deck.display());
        let file = peridigm::exodus::read_exodus(&files[0]).unwrap();
        assert!(file.times.len() > 1, "{}: several frames", deck.display());
        energies_are_written_and_conserved(&deck, &files[0].with_extension("csv"));
        if let Some((python, script)) = &checker {
            let check = Command::new(python)
                .arg(script)
                .arg(&files[0])
                .output()
                .unwrap();
            assert!(
                check.status.success(),
                "{} does not open in VTK: {}{}",
                files[0].display(),
                String::from_utf8_lossy(&check.stdout),
                String::from_utf8_lossy(&check.stderr)
            );
        }
    }
}
