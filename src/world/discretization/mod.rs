//! `Discretization`: deck → points (positions, volumes, blocks, ids) and their bond families.
//!
//! Peridigm `src/io/discretization/Peridigm_DiscretizationFactory.cpp` dispatches on `Type`
//! (spec §1). PdQuickGrid builds its own neighbourhoods from the grid (spec §1.1); Text File
//! points are searched with each point's block horizon (spec §1.5, [`super::neighbors`]).
use std::path::Path;

use crate::deck::{DeckError, ParamList};

pub mod quick_grid;
pub mod text_file;

/// The discretization types Peridigm knows.
pub const TYPES: &[&str] = &["PdQuickGrid", "Text File", "Exodus"];

/// Keys of the `Discretization` list (spec §1, Users Guide §3.1).
const KEYS: &[&str] = &[
    "Type",
    "Input Mesh File",
    "NeighborhoodType",
    "TensorProduct3DMeshGenerator",
    "TensorProductCylinderMeshGenerator",
    "Influence Function",
    "Bond Filters",
    "Omit Bonds Between Blocks",
    "Horizon",
    "Compute Element-Horizon Intersections",
    "Element-Horizon Intersection Recursion Level",
    "Element-Horizon Intersection Number Of Samples",
    "Construct Interfaces",
    "Store Exodus Mesh",
    "Verbose",
    "Construct Neighborhood Lists",
];

/// Points as the discretization produced them.
#[derive(Debug, Clone, Default)]
pub struct Points {
    /// Reference positions.
    pub reference: Vec<[f64; 3]>,
    /// Volumes.
    pub volume: Vec<f64>,
    /// Mesh block id of each point (`block_<id>`).
    pub block_id: Vec<i64>,
    /// Peridigm global id (0-based).
    pub global_id: Vec<u64>,
}

/// What the discretization hands to the world builder.
#[derive(Debug, Clone)]
pub struct Discretized {
    /// The points.
    pub points: Points,
    /// Neighbour lists if the discretization makes its own (PdQuickGrid), else `None`.
    pub neighbors: Option<Vec<Vec<u32>>>,
    /// Block ids present in the discretization, ascending.
    pub block_ids: Vec<i64>,
}

/// How a discretization needs its horizons: PdQuickGrid needs the horizon of `block_1` up
/// front to build its neighbourhoods.
pub type HorizonOf<'a> = &'a dyn Fn(&str) -> Result<f64, DeckError>;

/// Reads the `Discretization` list and produces the points.
///
/// # Errors
/// Unknown keys and types, keywords of later issues (as `Unsupported`), bad generator
/// parameters, and unreadable or malformed mesh files.
pub fn discretize(
    list: &ParamList,
    base: &Path,
    horizon_of: HorizonOf,
) -> Result<Discretized, DeckError> {
    list.check_keys(KEYS)?;
    if list.contains("Horizon") {
        return Err(DeckError::invalid(
            list.span_of("Horizon"),
            "Horizon",
            "the horizon is given per block (in `Blocks`), not in `Discretization` (Peridigm rejects it here too)",
        ));
    }
    check_later_keys(list)?;
    let kind = list
        .choice("Type", "discretization type", TYPES)?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Type".into(),
            list_path: list.path.clone(),
        })?;
    match kind {
        "PdQuickGrid" => quick_grid::discretize(list, horizon_of),
        "Text File" => text_file::discretize(list, base),
        _ => Err(DeckError::unsupported(
            list.span_of("Type"),
            "Type: Exodus",
            "Exodus meshes are not yet implemented (issue 4); use PdQuickGrid or Text File",
        )),
    }
}

fn check_later_keys(list: &ParamList) -> Result<(), DeckError> {
    if let Some(f) = list.str("Influence Function")?
        && !f.eq_ignore_ascii_case("One")
    {
        return Err(DeckError::unsupported(
            list.span_of("Influence Function"),
            &format!("Influence Function: {f}"),
            "only the influence function \"One\" is implemented yet (others: issue 4)",
        ));
    }
    if let Some(o) = list.str("Omit Bonds Between Blocks")?
        && !o.eq_ignore_ascii_case("None")
    {
        return Err(DeckError::unsupported(
            list.span_of("Omit Bonds Between Blocks"),
            "Omit Bonds Between Blocks",
            "not yet implemented (issue 4)",
        ));
    }
    for key in [
        "Bond Filters",
        "Compute Element-Horizon Intersections",
        "Element-Horizon Intersection Recursion Level",
        "Element-Horizon Intersection Number Of Samples",
        "Construct Interfaces",
    ] {
        if list.contains(key) {
            return Err(DeckError::unsupported(
                list.span_of(key),
                key,
                "not yet implemented (issue 4)",
            ));
        }
    }
    Ok(())
}
