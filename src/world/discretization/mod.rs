//! `Discretization`: deck → points (positions, volumes, blocks, ids) and their bond families.
//!
//! Peridigm `src/io/discretization/Peridigm_DiscretizationFactory.cpp` dispatches on `Type`
//! (spec §1). PdQuickGrid builds its own neighbourhoods from the grid (spec §1.1); Text File
//! points are searched with each point's block horizon (spec §1.5, [`super::neighbors`]).
use std::path::Path;

use crate::deck::{DeckError, ParamList};

pub mod exodus;
pub mod interfaces;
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
    /// Index of each point's block in [`Discretized::blocks`].
    pub block: Vec<u32>,
    /// Peridigm global id (0-based).
    pub global_id: Vec<u64>,
    /// `Local_Angles` (degrees) of a `Text File` with 8 or 9 columns (DLR fork), else empty.
    pub angles: Vec<[f64; 3]>,
    /// `Point_Time` of a `Text File` with 6 or 9 columns (DLR fork), else empty.
    pub point_time: Vec<f64>,
}

/// A block of the discretization.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshBlock {
    /// Name: `block_<id>`, or the Exodus block name where the mesh has one (spec §1.3).
    pub name: String,
    /// Block id: the integer after the last `_` of the name (spec §0), else the mesh's id.
    pub id: i64,
}

impl MeshBlock {
    /// The block `block_<id>`.
    pub fn numbered(id: i64) -> Self {
        MeshBlock {
            name: format!("block_{id}"),
            id,
        }
    }
}

/// What the discretization hands to the world builder.
#[derive(Debug, Clone)]
pub struct Discretized {
    /// `warning:` lines about the mesh (what Peridigm reads silently but is likely a mistake).
    pub warnings: Vec<String>,
    /// The points.
    pub points: Points,
    /// Neighbour lists if the discretization makes its own (PdQuickGrid), else `None`.
    pub neighbors: Option<Vec<Vec<u32>>>,
    /// The blocks, in discretization order.
    pub blocks: Vec<MeshBlock>,
    /// Node sets the mesh defines (Exodus), with the mesh's names.
    pub node_sets: Vec<crate::world::NodeSet>,
    /// The element of every point, when `Compute Element-Horizon Intersections` is on (Exodus
    /// hex meshes only).
    pub element_hexes: Option<ElementHexes>,
    /// The mesh's element connectivity, when `Construct Interfaces` is on (Exodus only; the
    /// interfaces are made once the bond lists are known, [`interfaces::construct`]).
    pub interface_mesh: Option<interfaces::InterfaceMesh>,
}

/// The hex elements behind the points, kept for the element-horizon intersections.
#[derive(Debug, Clone)]
pub struct ElementHexes {
    /// Recursion level and samples.
    pub settings: crate::world::partial_volume::IntersectionSettings,
    /// Corner nodes of each point's element, in point order.
    pub nodes: Vec<[[f64; 3]; 8]>,
}

impl Discretized {
    /// Points grouped by block id: `(points, blocks)` from one block id per point, blocks in
    /// ascending id order (Text File, spec §1.2).
    pub fn blocks_from_ids(ids: &[i64]) -> (Vec<u32>, Vec<MeshBlock>) {
        let mut unique: Vec<i64> = ids.to_vec();
        unique.sort_unstable();
        unique.dedup();
        let index = ids
            .iter()
            .map(|id| {
                unique
                    .binary_search(id)
                    .expect("invariant: id is in the list") as u32
            })
            .collect();
        (index, unique.into_iter().map(MeshBlock::numbered).collect())
    }
}

/// How a discretization needs its horizons: PdQuickGrid needs the constant horizon of
/// `block_1` up front to build its neighbourhoods.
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
    crate::world::dlr_fork::unsupported_key("Discretization", list)?;
    list.check_keys(KEYS)?;
    if list.contains("Horizon") {
        return Err(DeckError::invalid(
            list.span_of("Horizon"),
            "Horizon",
            "the horizon is given per block (in `Blocks`), not in `Discretization` (Peridigm rejects it here too)",
        ));
    }
    let kind = list
        .choice("Type", "discretization type", TYPES)?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Type".into(),
            list_path: list.path.clone(),
        })?;
    if kind != "Exodus" && intersection_settings(list)?.is_some() {
        return Err(DeckError::invalid(
            list.span_of("Compute Element-Horizon Intersections"),
            "Compute Element-Horizon Intersections",
            format!("needs the mesh's elements, so `Type` must be Exodus (a hex mesh), not {kind}"),
        ));
    }
    match kind {
        "PdQuickGrid" => quick_grid::discretize(list, horizon_of),
        "Text File" => text_file::discretize(list, base),
        _ => exodus::discretize(list, base),
    }
}

/// `Compute Element-Horizon Intersections` and its two settings (Peridigm `src/core/Peridigm.cpp`:
/// defaults 2 and 2). `None` when the option is off. The settings without the option would do
/// nothing, so they are an error rather than ignored.
///
/// # Errors
/// A recursion level below 0, fewer than 1 sample, absurdly large values, or settings without the
/// option.
pub fn intersection_settings(
    list: &ParamList,
) -> Result<Option<crate::world::partial_volume::IntersectionSettings>, DeckError> {
    const COMPUTE: &str = "Compute Element-Horizon Intersections";
    const LEVEL: &str = "Element-Horizon Intersection Recursion Level";
    const SAMPLES: &str = "Element-Horizon Intersection Number Of Samples";
    let on = list.bool(COMPUTE)?.unwrap_or(false);
    if !on {
        for key in [LEVEL, SAMPLES] {
            if list.contains(key) {
                return Err(DeckError::invalid(
                    list.span_of(key),
                    key,
                    format!(
                        "has no effect unless `{COMPUTE}` is true; set that, or remove this line"
                    ),
                ));
            }
        }
        return Ok(None);
    }
    let mut settings = crate::world::partial_volume::IntersectionSettings::default();
    if let Some(level) = list.i64(LEVEL)? {
        // Each level multiplies the work on a cut element by up to 8.
        if !(0..=8).contains(&level) {
            return Err(DeckError::invalid(
                list.span_of(LEVEL),
                LEVEL,
                format!("is {level}; it must be an integer from 0 to 8 (Peridigm's default is 2)"),
            ));
        }
        settings.recursion_level = level as u32;
    }
    if let Some(samples) = list.i64(SAMPLES)? {
        if !(1..=64).contains(&samples) {
            return Err(DeckError::invalid(
                list.span_of(SAMPLES),
                SAMPLES,
                format!(
                    "is {samples}; it must be an integer from 1 to 64 (samples per direction; Peridigm's default is 2)"
                ),
            ));
        }
        settings.samples = samples as u32;
    }
    Ok(Some(settings))
}
