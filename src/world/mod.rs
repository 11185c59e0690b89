//! Deck → world: points, bond families, blocks, node sets and conditions, validated once at
//! this boundary so kernels never see bad input.
//!
//! The order follows Peridigm's constructor (spec §7.1): discretization → node sets and
//! conditions → blocks with their materials and damage models.
use std::path::Path;

use components::DVec3;
use components::blocks::{Block, Blocks};
use components::bonds::{BondDamage, BondFamily};
use components::point::PointData;
use systems::bc::BoundaryConditions;
use systems::damage::{BlockDamageModels, DamageDisplay, DamageModel};
use systems::influence::{BondInfluence, InfluenceFunction};
use systems::material::BlockMaterials;

use crate::deck::{DeckError, ParamList};

pub mod blocks;
pub mod bond_associated_params;
pub mod bond_filters;
pub mod bond_table;
pub mod boundary_conditions;
pub mod contact;
pub mod correspondence_stabilization;
pub mod critical_energy_correspondence;
pub mod data_loader;
pub mod diffusion_params;
pub mod discretization;
pub mod dlr_damage;
pub mod dlr_fork;
pub mod fork_bond_associated_params;
pub mod hints;
pub mod hypoelastic;
pub mod linear_elastic_correspondence;
pub mod material_params;
pub mod multiphysics;
pub mod multiphysics_params;
pub mod neighbors;
pub mod node_sets;
pub mod partial_volume;
pub mod resources;
pub mod rkpm;
pub mod user_material;

pub use node_sets::NodeSet;

/// Everything the run needs that is fixed once the deck is read.
#[derive(Debug, Clone)]
pub struct Model {
    /// Constant point data.
    pub points: PointData,
    /// Bond families.
    pub bonds: BondFamily,
    /// Influence-function weight of every bond.
    pub influence: BondInfluence,
    /// Blocks in output order.
    pub blocks: Blocks,
    /// Material per block.
    pub materials: BlockMaterials,
    /// Damage model per block.
    pub damage: BlockDamageModels,
    /// Bond damage at the start: `Initial Damage` bonds broken, all others intact.
    pub bond_damage: BondDamage,
    /// How point `Damage` is reported.
    pub damage_display: DamageDisplay,
    /// Node sets: the mesh's, then the deck's (normalised names).
    pub node_sets: Vec<NodeSet>,
    /// Conditions in deck order.
    pub conditions: BoundaryConditions,
    /// The `Contact` list, if the deck has one.
    pub contact: Option<systems::contact::ContactSettings>,
    /// Things the user should know about the deck that do not stop the run.
    pub notes: Vec<String>,
    /// The `Data Loader` field, if the deck has one.
    pub data_loader: Option<std::sync::Arc<data_loader::DataLoader>>,
    /// Suspicious input that Peridigm accepts, so the run goes on: one `file:line:col: …` line
    /// each (printed as `warning: …`).
    pub warnings: Vec<String>,
    /// `Construct Interfaces`: the faces between bonded elements, written to `Interfaces.e`.
    pub interfaces: Option<std::sync::Arc<discretization::interfaces::Interfaces>>,
    /// `Point_Time` and `Local_Angles` of a `Text File` with extra columns (DLR fork).
    pub orientation: components::orientation::PointOrientation,
    /// The blocks' `RKPM Kernel`s and shape functions, when a block names one.
    pub rkpm: Option<systems::rkpm::RkpmSetup>,
}

/// Builds the model from a deck. Relative file names resolve against `base` (the current
/// directory, as Peridigm does).
///
/// # Errors
/// Any deck problem, as a [`DeckError`] that names the keyword and its location.
pub fn build_model(deck: &ParamList, base: &Path) -> Result<Model, DeckError> {
    let blocks_list = deck.req_sublist("Blocks")?;
    let entries = blocks::block_entries(blocks_list)?;
    multiphysics::check(deck, &entries)?;
    let disc_list = deck.req_sublist("Discretization")?;
    let horizon_of = |name: &str| -> Result<f64, DeckError> {
        let e = blocks::entry_for(&entries, name).ok_or_else(|| {
            DeckError::invalid(
                &blocks_list.span,
                "Block Names",
                format!(
                    "no entry of `Blocks` covers {name}, the one block PdQuickGrid makes; \
                     `Block Names` lists {}: name {name} there (or use `default`); Peridigm stops here \
                     too (\"blocks defined in mesh do not match blocks defined in input deck\")",
                    entries
                        .iter()
                        .flat_map(|e| e.names.iter().map(|n| format!("'{n}'")))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        e.horizon.constant().ok_or_else(|| {
            DeckError::invalid(
                &e.horizon_span,
                "Horizon",
                "PdQuickGrid builds its neighbourhoods from one constant horizon; give a number (a function of x, y, z needs a Text File or Exodus discretization)",
            )
        })
    };
    let disc = discretization::discretize(disc_list, base, &horizon_of)?;
    let mut notes = Vec::new();
    let mut resolved = blocks::resolve(
        &entries,
        &disc.blocks,
        deck.req_sublist("Materials")?,
        deck.sublist("Damage Models")?,
        &blocks_list.span,
        base,
        &mut notes,
    )?;

    let p = &disc.points;
    let n = p.reference.len();
    let mut resolved_of_mesh = vec![0u32; disc.blocks.len()];
    for (r, b) in resolved.iter().enumerate() {
        resolved_of_mesh[b.mesh_index] = r as u32;
    }
    let block: Vec<u32> = p
        .block
        .iter()
        .map(|&m| resolved_of_mesh[m as usize])
        .collect();
    let reference: Vec<DVec3> = p.reference.iter().map(|&x| DVec3::from_array(x)).collect();
    let mut horizon = Vec::with_capacity(n);
    for i in 0..n {
        let b = &resolved[block[i] as usize];
        let h = b.horizon.at(p.reference[i]);
        if !(h.is_finite() && h > 0.0) {
            let x = p.reference[i];
            return Err(DeckError::invalid(
                &b.horizon_span,
                "Horizon",
                format!(
                    "the horizon of {} is {h} at point {} ({}, {}, {}); it must be positive",
                    b.name,
                    p.global_id[i] + 1,
                    x[0],
                    x[1],
                    x[2]
                ),
            ));
        }
        horizon.push(h);
    }
    let density: Vec<f64> = block
        .iter()
        .map(|&b| resolved[b as usize].density)
        .collect();

    let mut lists = match disc.neighbors {
        Some(l) => l,
        None => {
            resources::MemoryEstimate::point_cloud(&p.volume, &horizon)
                .check(disc_list.span_of("Type"), "Type")?;
            match &disc.element_hexes {
                Some(e) => {
                    partial_volume::intersecting_neighbor_lists(&p.reference, &horizon, &e.nodes)
                }
                None => neighbors::neighbor_lists(&p.reference, &horizon),
            }
            .map_err(|m| DeckError::invalid(&disc_list.span, "Discretization", m))?
        }
    };
    let mut warnings = disc.warnings.clone();
    let filters = match disc_list.sublist("Bond Filters")? {
        Some(f) => {
            warnings.extend(bond_filters::suspicious_vectors(f));
            bond_filters::read_with_display(
                f,
                bond_filters::Reader::Discretization,
                base,
                &mut notes,
            )?
        }
        None => Vec::new(),
    };
    // `Initial Damage` models carry filters of their own; each list is checked once, however
    // many blocks use it.
    if let Some(models) = deck.sublist("Damage Models")? {
        for m in models.sublists() {
            if let Some(f) = m.sublist("Bond Filters")? {
                warnings.extend(bond_filters::suspicious_vectors(f));
            }
        }
    }
    let block_index = |name: &str| -> Option<u32> {
        resolved
            .iter()
            .position(|b| b.name.eq_ignore_ascii_case(name))
            .map(|k| k as u32)
    };
    let omit = bond_filters::OmitBonds::read(disc_list, &block_index)?;
    let precrack =
        bond_filters::apply(&mut lists, &p.reference, &p.volume, &block, &filters, &omit);
    // Peridigm builds the interfaces from the filtered neighbourhoods
    // (`ExodusDiscretization` constructor: `createNeighborhoodData`, then
    // `constructInterfaceData`).
    let interfaces = match disc.interface_mesh {
        Some(mesh) => Some(std::sync::Arc::new(
            discretization::interfaces::construct(mesh, &lists, &p.global_id).map_err(|m| {
                DeckError::invalid(
                    disc_list.span_of("Construct Interfaces"),
                    "Construct Interfaces",
                    m,
                )
            })?,
        )),
        None => {
            if disc_list.bool("Construct Interfaces")? == Some(true) {
                // Only Peridigm's Exodus discretization reads the option.
                warnings.push(format!(
                    "{}: `Construct Interfaces` is read only by the Exodus discretization; this \
                     one ignores it, as Peridigm does, and no Interfaces.e is written",
                    disc_list.span_of("Construct Interfaces")
                ));
            }
            None
        }
    };
    let mut bonds = bond_table::bond_family(lists, &reference);
    if let Some(e) = &disc.element_hexes {
        let neighbor = partial_volume::partial_volumes(
            &bonds.offsets,
            &bonds.neighbors,
            &p.reference,
            &horizon,
            &e.nodes,
            e.settings,
        );
        bonds.partial = Some(components::bonds::PartialVolumes { neighbor });
    }
    if let Some(b) = bonds.length.iter().position(|&l| l <= 0.0) {
        // A bond of length 0 has no direction and an infinite stretch: two mesh lines give the
        // same position (a duplicated line, typically).
        let (i, j) = (bonds.owner(b), bonds.neighbors[b] as usize);
        let x = p.reference[i];
        return Err(DeckError::invalid(
            disc_list.span_of("Input Mesh File"),
            "Input Mesh File",
            format!(
                "points {} and {} are both at ({}, {}, {}); every point needs its own position \
                 (is a mesh line duplicated?)",
                p.global_id[i].min(p.global_id[j]) + 1,
                p.global_id[i].max(p.global_id[j]) + 1,
                x[0],
                x[1],
                x[2]
            ),
        ));
    }
    // The partial-volume materials integrate over the element-horizon intersections when they
    // were computed. Without them Peridigm's kernels (`src/materials/elastic_pv.cxx`:
    // `computeWeightedVolumePV`, `computeDilatationPV`, `computeInternalForceLinearElasticPV`)
    // fall back to the cell volumes V_j and V_i wherever the `Self_Volume`/`Neighbor_Volume`
    // pointers are null, so `Elastic Partial Volume` runs as LPS with cell volumes (the
    // LinearLPSBar regression deck comments the intersections out). `Linear LPS Partial Volume`
    // with `Use Partial Volume: true` asks `FieldManager::getFieldId("Self_Volume")`, a field no
    // discretization made, and Peridigm stops (`Peridigm_LinearLPSPVMaterial.cpp::initialize`).
    if bonds.partial.is_none() {
        let mut warned: Vec<&str> = Vec::new();
        for r in &resolved {
            let list = || -> Result<&ParamList, DeckError> {
                deck.req_sublist("Materials")?.req_sublist(&r.material_name)
            };
            match &r.material {
                systems::material::MaterialModel::ElasticPartialVolume(_)
                    if !warned.contains(&r.material_name.as_str()) =>
                {
                    warned.push(&r.material_name);
                    let list = list()?;
                    warnings.push(format!(
                        "{}: `{}` is an `Elastic Partial Volume` material, but `Discretization` does not `Compute Element-Horizon Intersections`; it integrates with the cell volumes V_j and V_i instead of partial volumes, as Peridigm's partial-volume kernels do when the intersections are not computed",
                        list.span_of("Material Model"),
                        r.material_name
                    ));
                }
                systems::material::MaterialModel::LinearLpsPartialVolume(p)
                    if p.use_partial_volume =>
                {
                    let list = list()?;
                    return Err(DeckError::invalid(
                        list.span_of("Use Partial Volume"),
                        "Use Partial Volume",
                        format!(
                            "{} integrates over partial volumes, which need `Compute Element-Horizon Intersections: true` in `Discretization` (with an Exodus hex mesh); Peridigm stops here too (its material asks for the `Self_Volume` field, which only the intersections make)",
                            r.material_name
                        ),
                    ));
                }
                _ => {}
            }
        }
    }
    let mut bond_damage = BondDamage::intact(bonds.n_bonds());
    for (k, r) in resolved.iter().enumerate() {
        if r.initial_damage_filters.is_empty() {
            continue;
        }
        systems::damage::initial_damage::mark_initial_damage(
            &bonds,
            |i| block[i] == k as u32,
            |i, j| {
                r.initial_damage_filters
                    .iter()
                    .any(|f| f.cuts(p.reference[i], p.reference[j]))
            },
            &mut bond_damage,
        );
    }
    let damage_display = DamageDisplay {
        weighting: resolved.iter().map(|r| r.damage_weighting).collect(),
        precrack,
    };

    let influence_name = disc_list.str("Influence Function")?.unwrap_or("One");
    let function = InfluenceFunction::from_name(influence_name).map_err(|e| {
        DeckError::invalid(
            disc_list.span_of("Influence Function"),
            "Influence Function",
            format!(
                "\"{influence_name}\" is neither One, Parabolic Decay nor Gaussian, so it is read as a function of zeta and horizon: {}",
                crate::deck::error::expression_message(influence_name, &e.message, e.line, e.col)
            ),
        )
    })?;
    let influence = BondInfluence::new(&function, &bonds, &horizon).map_err(|b| {
        let i = bonds.owner(b);
        DeckError::invalid(
            disc_list.span_of("Influence Function"),
            "Influence Function",
            format!(
                "\"{influence_name}\" is not finite for the bond of point {} with ζ = {} and horizon {}",
                p.global_id[i] + 1,
                bonds.length[b],
                horizon[i]
            ),
        )
    })?;

    // The hypoelastic models evaluate the influence function on current bond lengths.
    hypoelastic::set_influence(
        &mut resolved
            .iter_mut()
            .map(|r| &mut r.material)
            .collect::<Vec<_>>(),
        &function,
        disc_list,
    )?;
    let hypoelastic_blocks = resolved
        .iter()
        .filter(|r| matches!(r.material, systems::material::MaterialModel::Hypoelastic(_)))
        .count();
    if let Some(w) = hypoelastic::enable_flag_warning(deck, hypoelastic_blocks, resolved.len())? {
        notes.push(w);
    }

    // A correspondence family needs bonds spanning three dimensions (Users Guide §3.3.1.2).
    let is_correspondence = |i: usize| {
        matches!(
            resolved[block[i] as usize].material,
            systems::material::MaterialModel::Correspondence(_)
        )
    };
    if let Some((i, count)) = systems::material::correspondence::first_singular_shape_tensor(
        &bonds,
        &influence.0,
        &reference,
        &p.volume,
        is_correspondence,
    ) {
        let b = &resolved[block[i] as usize];
        let x = p.reference[i];
        return Err(DeckError::invalid(
            &b.horizon_span,
            "Horizon",
            format!(
                "point {} of {} (at {}, {}, {}) has {count} bond(s) that do not span three dimensions, so its shape tensor is singular and {} cannot compute a deformation gradient; a correspondence family needs at least three non-coplanar bonds: increase the horizon",
                p.global_id[i] + 1,
                b.name,
                x[0],
                x[1],
                x[2],
                b.material_name,
            ),
        ));
    }

    // 1-based node numbers map to global id − 1 (spec §8.1).
    let mut by_gid: Vec<(u64, u32)> = p
        .global_id
        .iter()
        .enumerate()
        .map(|(i, &g)| (g, i as u32))
        .collect();
    by_gid.sort_unstable();
    let point_of = |num: i64| -> Option<u32> {
        let gid = (num - 1) as u64;
        by_gid
            .binary_search_by_key(&gid, |&(g, _)| g)
            .ok()
            .map(|k| by_gid[k].1)
    };
    // Mesh node sets join the deck's under their upper-cased names (spec §8.1).
    let mesh_sets: Vec<NodeSet> = disc
        .node_sets
        .iter()
        .map(|s| NodeSet {
            name: node_sets::normalize(&s.name),
            points: s.points.clone(),
        })
        .collect();
    let bc = match deck.sublist("Boundary Conditions")? {
        Some(list) => {
            boundary_conditions::read(list, base, n, &point_of, mesh_sets, &mut warnings)?
        }
        None => boundary_conditions::BoundaryConditionDeck {
            node_sets: mesh_sets,
            conditions: Vec::new(),
        },
    };

    let mut block_points: Vec<Vec<u32>> = vec![Vec::new(); resolved.len()];
    for (i, &b) in block.iter().enumerate() {
        block_points[b as usize].push(i as u32);
    }
    let blocks = Blocks(
        resolved
            .iter()
            .zip(block_points)
            .map(|(r, points)| Block {
                name: r.name.clone(),
                id: r.id,
                density: r.density,
                bulk_modulus: r.material.bulk_modulus(),
                material_name: r.material_name.clone(),
                damage_name: r.damage_name.clone(),
                points,
            })
            .collect(),
    );
    let contact = match deck.sublist("Contact")? {
        Some(list) => {
            let (settings, contact_warnings) = contact::read(list, &resolved)?;
            warnings.extend(contact_warnings);
            Some(settings)
        }
        None => None,
    };
    let materials = BlockMaterials(resolved.iter().map(|r| r.material.clone()).collect());
    let damage = BlockDamageModels(
        resolved
            .iter()
            .map(|r| r.damage.clone().with_influence(&function))
            .collect::<Vec<DamageModel>>(),
    );
    // Peridigm accepts `Hourglass Coefficient` in any material list and uses it only in the
    // correspondence models; upstream decks set it on Pals (InterfaceAwareDamageModel) and on
    // Elastic (Interfaces). It is accepted on the state-based models, with a note, rather than
    // silently.
    for list in deck.req_sublist("Materials")?.sublists() {
        let model = list.str("Material Model")?.unwrap_or("");
        notes.extend(user_material::warnings(list));
        notes.extend(fork_bond_associated_params::warnings(list));
        notes.extend(bond_associated_params::hardening_rule_warnings(list));
        if list.contains("Hourglass Coefficient")
            && (!model.contains("Correspondence") || model.contains("Bond Associated"))
        {
            notes.push(format!(
                "warning: {}: `Hourglass Coefficient` has no effect on the {model} material (only the hourglass-stabilised correspondence models use it); accepted as Peridigm accepts it",
                list.span_of("Hourglass Coefficient")
            ));
        }
        // Peridigm's correspondence models never read `Compute Partial Stress`: they always
        // compute `Partial_Stress` (`Peridigm_CorrespondenceMaterial.cpp`).
        if list.contains("Compute Partial Stress") && model.contains("Correspondence") {
            notes.push(format!(
                "warning: {}: `Compute Partial Stress` has no effect on {model} (Peridigm's correspondence models never read it and always compute Partial_Stress); accepted as Peridigm accepts it",
                list.span_of("Compute Partial Stress")
            ));
        }
        // DLR fork (`Peridigm_CorrespondenceMaterial.cpp`): `Linear Elastic Correspondence`
        // reads `Hourglass Coefficient` only with a `Stabilizaton Type`; without one it is 0.
        if model.eq_ignore_ascii_case("Linear Elastic Correspondence")
            && list.contains("Hourglass Coefficient")
            && !list.contains("Stabilizaton Type")
        {
            notes.push(format!(
                "warning: {}: `Hourglass Coefficient` has no effect without a `Stabilizaton Type` (DLR's Peridigm reads it only with one, and stabilises with coefficient 0); accepted as the fork accepts it",
                list.span_of("Hourglass Coefficient")
            ));
        }
        // Peridigm reads `Thermal Expansion Coefficient` in `Elastic Correspondence` only; its
        // isotropic-hardening and Needleman correspondence models ignore it (no thermal strain).
        if list.contains("Thermal Expansion Coefficient")
            && [
                "Isotropic Hardening Correspondence",
                "Viscoplastic Needleman Correspondence",
            ]
            .iter()
            .any(|m| model.eq_ignore_ascii_case(m))
        {
            notes.push(format!(
                "warning: {}: `Thermal Expansion Coefficient` has no effect on {model} (Peridigm's model has no thermal strain; only Elastic Correspondence reads it); accepted as Peridigm accepts it",
                list.span_of("Thermal Expansion Coefficient")
            ));
        }
    }
    let data_loader = match deck.sublist("Data Loader")? {
        Some(list) => Some(std::sync::Arc::new(data_loader::read(
            list,
            base,
            &p.global_id,
        )?)),
        None => None,
    };
    let mut model = Model {
        rkpm: None,
        notes,
        data_loader,
        warnings,
        interfaces,
        points: PointData {
            reference,
            volume: p.volume.clone(),
            block,
            global_id: p.global_id.clone(),
            horizon,
            density,
        },
        bonds,
        influence,
        blocks,
        materials,
        damage,
        bond_damage,
        damage_display,
        node_sets: bc.node_sets,
        conditions: BoundaryConditions(bc.conditions),
        contact,
        orientation: components::orientation::PointOrientation {
            angles: p.angles.clone(),
            time: p.point_time.clone(),
        },
    };
    model.rkpm = rkpm::read(
        deck,
        &resolved,
        &model.points,
        &model.bonds,
        &model.bond_damage,
    )?;
    Ok(model)
}
