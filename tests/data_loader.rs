//! `Data Loader` (Peridigm `src/core/Peridigm_DataLoader.cpp`): the time interpolation of the
//! loaded field, and the decks Peridigm refuses. The Notched_Plate_Data_Loader gold checks the
//! whole path (`tests/acceptance.rs`).
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use peridigm::world::data_loader::DataLoader;

fn loader() -> DataLoader {
    DataLoader {
        field: "Fluid_Concentration",
        path: PathBuf::new(),
        times: vec![0.0, 1.0, 3.0],
        steps: vec![vec![0.0, 10.0], vec![2.0, 20.0], vec![6.0, 20.0]],
        // The points of global ids 5 and 9 are the file's nodes 1 and 0.
        column: HashMap::from([(9, 0), (5, 1)]),
    }
}

#[test]
fn interpolates_linearly_between_the_bracketing_steps_by_global_id() {
    let l = loader();
    assert_eq!(l.values_at(0.0, &[9, 5]), Some(vec![0.0, 10.0]));
    // c = 0.25: 0.75·0 + 0.25·2 and 0.75·10 + 0.25·20, exact in binary.
    assert_eq!(l.values_at(0.25, &[9, 5]), Some(vec![0.5, 12.5]));
    // A stored time ends the first interval holding it (c = 1): its own value.
    assert_eq!(l.interval(1.0), Some(0));
    assert_eq!(l.values_at(1.0, &[9, 5]), Some(vec![2.0, 20.0]));
    assert_eq!(l.values_at(2.0, &[5, 9]), Some(vec![20.0, 4.0]));
    assert_eq!(l.values_at(3.0, &[9]), Some(vec![6.0]));
}

#[test]
fn a_time_outside_the_file_has_no_value() {
    let l = loader();
    assert_eq!(l.values_at(-1.0e-9, &[9]), None);
    assert_eq!(l.values_at(3.0 + 1.0e-9, &[9]), None);
}

fn prepare(deck: &str) -> Result<(), String> {
    let dir = tempfile::tempdir().unwrap();
    let d = peridigm::deck::parse_yaml(deck, Path::new("deck.yaml")).map_err(|e| e.to_string())?;
    peridigm::run::Simulation::prepare(&d, dir.path(), dir.path())
        .map(|_| ())
        .map_err(|e| e.to_string())
}

const DECK: &str = r#"Peridigm:
  Discretization:
    Type: "PdQuickGrid"
    NeighborhoodType: "Spherical"
    TensorProduct3DMeshGenerator:
      X Origin: 0.0
      Y Origin: 0.0
      Z Origin: 0.0
      X Length: 3.0
      Y Length: 3.0
      Z Length: 3.0
      Number Points X: 3
      Number Points Y: 3
      Number Points Z: 3
  Materials:
    M:
      Material Model: "Elastic"
      Density: 7800.0
      Bulk Modulus: 130.0e9
      Shear Modulus: 78.0e9
  Blocks:
    B:
      Block Names: "block_1"
      Material: "M"
      Horizon: 1.75
  Data Loader:
    File Name: "no_such_file.e"
    Field Name: "Fluid_Concentration"
  Solver:
    Final Time: 1.0e-6
    Verlet:
      Fixed dt: 1.0e-7
"#;

#[test]
fn a_missing_data_file_is_a_deck_error_naming_it() {
    let message = prepare(DECK).unwrap_err();
    assert!(
        message.contains("File Name") && message.contains("no_such_file.e"),
        "{message}"
    );
}

#[test]
fn data_loader_keys_are_checked() {
    let message = prepare(&DECK.replace("    Field Name:", "    Field:")).unwrap_err();
    assert!(message.contains("Field"), "{message}");
}
