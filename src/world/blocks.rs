//! `Materials`, `Damage Models` and `Blocks`: which material, damage model and horizon each
//! block of points has (spec §0, §1.4, §3, §4).
//!
//! A `Blocks` entry names its blocks in `Block Names` (space separated: `block_<N>`, or the
//! names of an Exodus mesh's blocks); an entry naming `default` covers every block of the
//! discretization not named elsewhere. The blocks of the deck must match the discretization's
//! exactly, as in Peridigm.
use std::path::Path;

use systems::damage::critical_energy::{CriticalEnergyParams, EnergyCriterion};
use systems::damage::critical_stretch::CriticalStretchParams;
use systems::damage::{
    DamageModel, DamageWeighting, PERIDIGM_DAMAGE_MODELS, SUPPORTED_DAMAGE_MODELS,
};
use systems::material::correspondence::{CorrespondenceLaw, CorrespondenceParams};
use systems::material::elastic::ElasticParams;
use systems::material::elastic_bond_based::ElasticBondBasedParams;
use systems::material::elastic_correspondence::ElasticCorrespondenceParams;
use systems::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;
use systems::material::isotropic_hardening_correspondence::{
    Flaw, IsotropicHardeningCorrespondenceParams,
};
use systems::material::viscoplastic_needleman_correspondence::ViscoplasticNeedlemanCorrespondenceParams;
use systems::material::{
    ElasticConstants, MaterialModel, PERIDIGM_MODELS, PlaneCondition, SUPPORTED_MODELS,
};

use systems::function::Function;

use super::bond_filters::{self, BondFilter};
use super::discretization::MeshBlock;
use crate::deck::{DeckError, ParamList, Span};

/// A block horizon: a number, or a function of the reference position x, y, z (spec §1.4).
#[derive(Debug, Clone)]
pub enum Horizon {
    /// The same δ for every point of the block.
    Constant(f64),
    /// δ(x, y, z), evaluated once at each point's reference position.
    Function(Function),
}

/// Variables a horizon function may use, in `eval` order.
pub const HORIZON_VARIABLES: &[&str] = &["x", "y", "z"];

impl Horizon {
    /// δ at reference position `x`.
    pub fn at(&self, x: [f64; 3]) -> f64 {
        match self {
            Horizon::Constant(h) => *h,
            Horizon::Function(f) => f.eval(&x),
        }
    }

    /// The constant value, if the horizon is one.
    pub fn constant(&self) -> Option<f64> {
        match self {
            Horizon::Constant(h) => Some(*h),
            Horizon::Function(f) => f.constant_value(),
        }
    }
}

/// One entry of the `Blocks` list.
#[derive(Debug, Clone)]
pub struct BlockEntry {
    /// Block names it covers (`default` for the default entry).
    pub names: Vec<String>,
    /// Material entry name.
    pub material: String,
    /// Damage model entry name, if any.
    pub damage: Option<String>,
    /// Horizon of the block's points.
    pub horizon: Horizon,
    /// Where the `Horizon` entry is.
    pub horizon_span: Span,
    /// Where the entry is.
    pub span: Span,
}

/// A fully resolved block.
#[derive(Debug, Clone)]
pub struct ResolvedBlock {
    /// Block name as the discretization has it (`block_<id>`, or an Exodus block name).
    pub name: String,
    /// Block id.
    pub id: i64,
    /// Index of the block in the discretization's block list.
    pub mesh_index: usize,
    /// Horizon.
    pub horizon: Horizon,
    /// Where the `Horizon` entry is (for errors found when evaluating it).
    pub horizon_span: Span,
    /// Material entry name and model.
    pub material_name: String,
    /// Material with derived constants.
    pub material: MaterialModel,
    /// Density ρ.
    pub density: f64,
    /// Damage entry name and model.
    pub damage_name: Option<String>,
    /// Damage model.
    pub damage: DamageModel,
    /// How the block's point `Damage` weights bonds.
    pub damage_weighting: DamageWeighting,
    /// The `Bond Filters` of an `Initial Damage` model.
    pub initial_damage_filters: Vec<BondFilter>,
}

/// A damage-model entry as read: the model and what the world builder needs besides.
#[derive(Debug, Clone)]
pub struct DamageEntry {
    /// The model.
    pub model: DamageModel,
    /// `Damage Weighting`.
    pub weighting: DamageWeighting,
    /// `Bond Filters` of `Initial Damage`.
    pub filters: Vec<BondFilter>,
}

const BLOCK_KEYS: &[&str] = &[
    "Block Names",
    "Material",
    "Damage Model",
    "Horizon",
    super::rkpm::BLOCK_KEY,
];

/// Parses the `Blocks` list.
///
/// # Errors
/// Unknown keys, a missing material, a non-positive constant horizon, a horizon expression that
/// does not compile.
pub fn block_entries(blocks: &ParamList) -> Result<Vec<BlockEntry>, DeckError> {
    let mut out = Vec::new();
    for entry in blocks.entries() {
        let Some(list) = entry.value.as_list() else {
            return Err(DeckError::invalid(
                &entry.span,
                &entry.name,
                "every entry of `Blocks` must be a list with Block Names, Material and Horizon",
            ));
        };
        list.check_keys(BLOCK_KEYS)?;
        let names: Vec<String> = list
            .req_str("Block Names")?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        if names.is_empty() {
            return Err(DeckError::invalid(
                list.span_of("Block Names"),
                "Block Names",
                "names no block",
            ));
        }
        let horizon = match list.get("Horizon").map(|p| &p.value) {
            // A string is a function of x, y, z (spec §1.4), even when it is a number in quotes.
            Some(crate::deck::Value::Str(src)) => {
                let f = Function::compile(src, HORIZON_VARIABLES).map_err(|e| {
                    DeckError::invalid(
                        list.span_of("Horizon"),
                        "Horizon",
                        format!(
                            "a horizon is a function of x, y, z: {}",
                            crate::deck::error::expression_message(src, &e.message, e.line, e.col)
                        ),
                    )
                })?;
                Horizon::Function(f)
            }
            _ => Horizon::Constant(list.req_positive_f64("Horizon")?),
        };
        let damage = match list.str("Damage Model")? {
            Some(d) if !d.eq_ignore_ascii_case("None") => Some(d.to_string()),
            _ => None,
        };
        out.push(BlockEntry {
            names,
            material: list.req_str("Material")?.to_string(),
            damage,
            horizon,
            horizon_span: list.span_of("Horizon").clone(),
            span: list.span.clone(),
        });
    }
    Ok(out)
}

/// The entry covering block `name`: the one naming it, else the `default` entry.
pub fn entry_for<'a>(entries: &'a [BlockEntry], name: &str) -> Option<&'a BlockEntry> {
    entries
        .iter()
        .find(|e| e.names.iter().any(|n| n.eq_ignore_ascii_case(name)))
        .or_else(|| {
            entries
                .iter()
                .find(|e| e.names.iter().any(|n| n.eq_ignore_ascii_case("default")))
        })
}

/// The block id of `block_<N>`: the integer after the last `_` (spec §0).
pub fn block_id_of(name: &str) -> Option<i64> {
    name.rsplit_once('_').and_then(|(_, n)| n.parse().ok())
}

/// Resolves the deck's blocks against the discretization's blocks (`mesh`: name and id of
/// each, in discretization order), in output order: deck order, then the blocks a `default`
/// entry covers, in discretization order (spec §10.2).
///
/// # Errors
/// A deck block missing from the discretization, a discretization block without an entry,
/// an unknown material or damage model entry, bad material parameters.
pub fn resolve(
    entries: &[BlockEntry],
    mesh: &[MeshBlock],
    materials: &ParamList,
    damage_models: Option<&ParamList>,
    blocks_span: &Span,
    base: &Path,
    notes: &mut Vec<String>,
) -> Result<Vec<ResolvedBlock>, DeckError> {
    let mut order: Vec<(usize, &BlockEntry)> = Vec::new();
    let mut default: Option<&BlockEntry> = None;
    for e in entries {
        for n in &e.names {
            if n.eq_ignore_ascii_case("default") {
                default = Some(e);
                continue;
            }
            let k = mesh
                .iter()
                .position(|m| m.name.eq_ignore_ascii_case(n))
                .ok_or_else(|| {
                    let valid: Vec<String> = mesh.iter().map(|m| m.name.clone()).collect();
                    DeckError::UnknownName {
                        span: e.span.clone(),
                        key: "Block Names".into(),
                        what: "block of the discretization".into(),
                        name: n.clone(),
                        suggestion: crate::deck::suggest(n, valid.iter().map(String::as_str))
                            .map(str::to_string),
                        valid,
                    }
                })?;
            if order.iter().any(|(o, _)| *o == k) {
                return Err(DeckError::invalid(
                    &e.span,
                    "Block Names",
                    format!(
                        "block '{n}' is named twice (Peridigm stops here too: \"blocks defined in mesh do not match blocks defined in input deck\")"
                    ),
                ));
            }
            order.push((k, e));
        }
    }
    for (k, block) in mesh.iter().enumerate() {
        if !order.iter().any(|(o, _)| *o == k) {
            match default {
                Some(e) => order.push((k, e)),
                None => {
                    return Err(DeckError::invalid(
                        blocks_span,
                        "Block Names",
                        format!(
                            "{} of the discretization has no entry in `Blocks` (add it to Block Names, or add a `default` entry); Peridigm stops here too (\"blocks defined in mesh do not match blocks defined in input deck\")",
                            block.name
                        ),
                    ));
                }
            }
        }
    }
    order
        .into_iter()
        .map(|(k, e)| {
            let mat_list = materials.sublist(&e.material)?.ok_or_else(|| {
                unknown_entry(materials, &e.material, &e.span, "Material", "material")
            })?;
            let (material, density) = material_model(mat_list)?;
            let damage = match &e.damage {
                None => DamageEntry {
                    model: DamageModel::None,
                    weighting: DamageWeighting::Count,
                    filters: Vec::new(),
                },
                Some(d) => {
                    let list = damage_models
                        .and_then(|dm| dm.sublist(d).ok().flatten())
                        .ok_or_else(|| match damage_models {
                            Some(dm) => {
                                unknown_entry(dm, d, &e.span, "Damage Model", "damage model")
                            }
                            None => DeckError::invalid(
                                &e.span,
                                "Damage Model",
                                format!(
                                    "damage model '{d}' is used but the deck has no `Damage Models` list"
                                ),
                            ),
                        })?;
                    let entry = damage_model(list, base, notes)?;
                    notes.extend(super::dlr_damage::material_warning(
                        &entry.model,
                        mat_list,
                        &e.span,
                        &mesh[k].name,
                    )?);
                    if matches!(entry.model, DamageModel::CriticalEnergyCorrespondence(_)) {
                        notes.extend(super::critical_energy_correspondence::material_warning(
                            &material,
                            &e.span,
                            &mesh[k].name,
                        ));
                    }
                    if matches!(entry.model, DamageModel::CriticalEnergy(_))
                        && !matches!(material, MaterialModel::Elastic(_))
                    {
                        return Err(DeckError::invalid(
                            &e.span,
                            "Damage Model",
                            format!(
                                "Critical Energy damage needs the Elastic material (it uses its dilatation and moduli, Users Guide §3.4.5), but {} uses '{}'",
                                mesh[k].name, e.material
                            ),
                        ));
                    }
                    entry
                }
            };
            Ok(ResolvedBlock {
                name: mesh[k].name.clone(),
                id: mesh[k].id,
                mesh_index: k,
                horizon: e.horizon.clone(),
                horizon_span: e.horizon_span.clone(),
                material_name: e.material.clone(),
                material,
                density,
                damage_name: e.damage.clone(),
                damage: damage.model,
                damage_weighting: damage.weighting,
                initial_damage_filters: damage.filters,
            })
        })
        .collect()
}

fn unknown_entry(list: &ParamList, name: &str, span: &Span, key: &str, what: &str) -> DeckError {
    let valid: Vec<String> = list.sublists().map(|l| l.name.clone()).collect();
    DeckError::UnknownName {
        span: span.clone(),
        key: key.into(),
        what: format!("{what} entry"),
        name: name.into(),
        suggestion: crate::deck::suggest(name, valid.iter().map(String::as_str))
            .map(str::to_string),
        valid,
    }
}

const ELASTIC_KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Plane Strain",
    "Plane Stress",
    "Apply Shear Correction Factor",
    "Apply Automatic Differentiation Jacobian",
    "Finite Difference Probe Length",
    "Thermal Expansion Coefficient",
    "Compute Partial Stress",
    // Accepted with a note (see `world::build_model`): Peridigm accepts it here (the
    // Interfaces regression deck sets it on Elastic).
    "Hourglass Coefficient",
];

/// Keys every correspondence model accepts (spec §3.6; Users Guide §3.3.4, §3.3.10, §3.3.13;
/// Peridigm `Peridigm_ViscoPlasticNeedlemanCorrespondenceMaterial.cpp`); those of
/// [`MODEL_SPECIFIC_KEYS`] only for the models that read them.
const CORRESPONDENCE_KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Hourglass Coefficient",
    "Plane Strain",
    "Plane Stress",
    "Finite Difference Probe Length",
    "Apply Automatic Differentiation Jacobian",
    "Apply Shear Correction Factor",
    "Thermal Expansion Coefficient",
    "Compute Partial Stress",
    "Disable Plasticity",
    "Yield Stress",
    "Hardening Modulus",
    "Enable Flaw",
    "Flaw Location X",
    "Flaw Location Y",
    "Flaw Location Z",
    "Flaw Size",
    "Flaw Magnitude",
    "Strain Hardening Exponent",
    "Rate Hardening Exponent",
    "Reference Strain Rate",
    "Reference Strain 0",
    "Reference Strain 1",
    "Stabilizaton Type",
];

/// The keys of `CORRESPONDENCE_KEYS` only some correspondence models read.
const PLASTIC_KEYS: &[&str] = &["Disable Plasticity", "Yield Stress"];
const FLAW_KEYS: &[&str] = &[
    "Enable Flaw",
    "Flaw Location X",
    "Flaw Location Y",
    "Flaw Location Z",
    "Flaw Size",
    "Flaw Magnitude",
];
const NEEDLEMAN_KEYS: &[&str] = &[
    "Strain Hardening Exponent",
    "Rate Hardening Exponent",
    "Reference Strain Rate",
    "Reference Strain 0",
    "Reference Strain 1",
];
const MODEL_SPECIFIC_KEYS: [&[&str]; 4] = [
    PLASTIC_KEYS,
    &["Hardening Modulus"],
    FLAW_KEYS,
    NEEDLEMAN_KEYS,
];

/// Whether correspondence model `model` reads the model-specific `key`.
fn correspondence_model_reads(model: &str, key: &str) -> bool {
    let plastic = PLASTIC_KEYS.contains(&key);
    let flaw = FLAW_KEYS.contains(&key);
    match model {
        "Elastic Plastic Correspondence" => plastic,
        "Isotropic Hardening Correspondence" => plastic || flaw || key == "Hardening Modulus",
        "Viscoplastic Needleman Correspondence" => plastic || flaw || NEEDLEMAN_KEYS.contains(&key),
        _ => false,
    }
}

/// The Gaussian flaw of `Isotropic Hardening` and `Viscoplastic Needleman Correspondence`:
/// its parameters are required with `Enable Flaw: true` (default false).
fn flaw(list: &ParamList) -> Result<Option<Flaw>, DeckError> {
    if list.bool("Enable Flaw")?.unwrap_or(false) {
        return Ok(Some(Flaw {
            location: components::DVec3::new(
                required_f64(list, "Flaw Location X")?,
                required_f64(list, "Flaw Location Y")?,
                required_f64(list, "Flaw Location Z")?,
            ),
            size: required_nonnegative(list, "Flaw Size", true)?,
            magnitude: required_f64(list, "Flaw Magnitude")?,
        }));
    }
    // Peridigm reads the flaw parameters whenever `Enable Flaw` is given; without the flaw
    // they change nothing, but check them so a typo in a value is not hidden.
    for key in &FLAW_KEYS[1..] {
        list.f64(key)?;
    }
    Ok(None)
}

/// A required parameter that must be finite.
pub(super) fn required_finite(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    let v = required_f64(list, key)?;
    if !v.is_finite() {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be finite, found {v}"),
        ));
    }
    Ok(v)
}

fn required_f64(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    list.f64(key)?.ok_or_else(|| DeckError::MissingKey {
        span: list.span.clone(),
        key: key.into(),
        list_path: list.path.clone(),
    })
}

/// A required parameter that must be finite and ≥ 0 (> 0 with `positive`).
pub(super) fn required_nonnegative(
    list: &ParamList,
    key: &str,
    positive: bool,
) -> Result<f64, DeckError> {
    let v = required_f64(list, key)?;
    if !v.is_finite() || v < 0.0 || (positive && v == 0.0) {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!(
                "must be {}, found {v}",
                if positive {
                    "positive"
                } else {
                    "zero or positive"
                }
            ),
        ));
    }
    Ok(v)
}

/// `Elastic Correspondence`, `Elastic Plastic Correspondence`, `Isotropic Hardening
/// Correspondence` (spec §3.6–3.8), `Viscoplastic Needleman Correspondence` (Peridigm
/// `Peridigm_ViscoPlasticNeedlemanCorrespondenceMaterial.cpp`: every parameter required). A key
/// another correspondence model reads is an error here.
fn correspondence_model(
    list: &ParamList,
    model: &str,
    (k, g): (f64, f64),
) -> Result<MaterialModel, DeckError> {
    list.check_keys(CORRESPONDENCE_KEYS)?;
    for key in [
        "Apply Automatic Differentiation Jacobian",
        "Apply Shear Correction Factor",
    ] {
        if list.contains(key) {
            // Peridigm rejects the key itself, whatever its value (spec §3.6).
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                "the correspondence models do not support it (Peridigm rejects the key whatever its value); remove it",
            ));
        }
    }
    // `Compute Partial Stress` is accepted and not read: Peridigm's correspondence models
    // always compute `Partial_Stress` (`Peridigm_CorrespondenceMaterial.cpp`); a warning says
    // so (see `world::build_model`).
    // Peridigm: `Elastic Correspondence` reads `Thermal Expansion Coefficient`, `Elastic
    // Plastic Correspondence` aborts on it ("Thermal expansion is not currently supported for
    // the selected correspondence material model"), and the isotropic-hardening and
    // Needleman models never read it (a note says so, see `world::build_model`)
    // (`Peridigm_*CorrespondenceMaterial.cpp`).
    let thermal_expansion = list.f64("Thermal Expansion Coefficient")?.unwrap_or(0.0);
    if !thermal_expansion.is_finite() {
        return Err(DeckError::invalid(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient",
            format!("must be finite, found {thermal_expansion}"),
        ));
    }
    if model == "Elastic Plastic Correspondence" && list.contains("Thermal Expansion Coefficient") {
        return Err(DeckError::invalid(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient",
            "Peridigm rejects it for Elastic Plastic Correspondence (thermal expansion is not supported for this correspondence model); remove it",
        ));
    }
    // Peridigm's correspondence models read their own keys with `get` and ignore the others'
    // (PeriHub writes some on every material), so they have no effect here either.
    for key in MODEL_SPECIFIC_KEYS
        .iter()
        .flat_map(|keys| keys.iter())
        .filter(|key| list.contains(key) && !correspondence_model_reads(model, key))
    {
        crate::deck::note_deck_warning(format!(
            "{}: `{key}` has no effect on {model} (it does not read it; Peridigm ignores it too)",
            list.span_of(key)
        ));
    }
    if list.bool("Disable Plasticity")? == Some(true) {
        return Err(DeckError::invalid(
            list.span_of("Disable Plasticity"),
            "Disable Plasticity",
            "Peridigm's correspondence models never read this flag (they stay plastic); use \"Elastic Correspondence\" for an elastic block",
        ));
    }
    // The fork's correspondence base class (PeriHub/Peridigm Peridigm_CorrespondenceMaterial.cpp)
    // replaces the hourglass force by its `Stabilizaton Type` for every model.
    let (hourglass, stabilization) =
        match super::correspondence_stabilization::of_model(list, (k, g))? {
            Some(s) => s,
            None => (
                required_nonnegative(list, "Hourglass Coefficient", false)?,
                None,
            ),
        };
    let law = match model {
        "Elastic Correspondence" => {
            CorrespondenceLaw::Elastic(ElasticCorrespondenceParams { thermal_expansion })
        }
        "Elastic Plastic Correspondence" => {
            CorrespondenceLaw::ElasticPlastic(ElasticPlasticCorrespondenceParams {
                yield_stress: required_nonnegative(list, "Yield Stress", true)?,
            })
        }
        "Isotropic Hardening Correspondence" => {
            CorrespondenceLaw::IsotropicHardening(IsotropicHardeningCorrespondenceParams {
                yield_stress: required_nonnegative(list, "Yield Stress", true)?,
                hardening_modulus: required_nonnegative(list, "Hardening Modulus", false)?,
                flaw: flaw(list)?,
            })
        }
        _ => CorrespondenceLaw::ViscoplasticNeedleman(ViscoplasticNeedlemanCorrespondenceParams {
            yield_stress: required_nonnegative(list, "Yield Stress", true)?,
            strain_hardening_exponent: required_finite(list, "Strain Hardening Exponent")?,
            // m = 0 is the rate-independent limit; m < 0 would soften with rate.
            rate_hardening_exponent: required_nonnegative(list, "Rate Hardening Exponent", false)?,
            // ε̇₀, ε₀ and ε₁ divide.
            reference_strain_rate: required_nonnegative(list, "Reference Strain Rate", true)?,
            reference_strain_0: required_nonnegative(list, "Reference Strain 0", true)?,
            reference_strain_1: required_nonnegative(list, "Reference Strain 1", true)?,
            flaw: flaw(list)?,
        }),
    };
    Ok(MaterialModel::Correspondence(CorrespondenceParams {
        bulk_modulus: k,
        shear_modulus: g,
        hourglass_coefficient: hourglass,
        stabilization,
        law,
    }))
}

const BOND_BASED_KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Young's Modulus",
    "Shear Modulus",
    "Poisson's Ratio",
    "Plane Strain",
    "Plane Stress",
    "Height",
    "Finite Difference Probe Length",
];

fn plane(list: &ParamList) -> Result<PlaneCondition, DeckError> {
    let strain = list.bool("Plane Strain")?.unwrap_or(false);
    let stress = list.bool("Plane Stress")?.unwrap_or(false);
    match (strain, stress) {
        (true, true) => Err(DeckError::invalid(
            list.span_of("Plane Stress"),
            "Plane Stress",
            "\"Plane Strain\" and \"Plane Stress\" exclude each other",
        )),
        (true, false) => Ok(PlaneCondition::PlaneStrain),
        (false, true) => Ok(PlaneCondition::PlaneStress),
        _ => Ok(PlaneCondition::None),
    }
}

/// Builds the material of one block from its `Materials` entry.
///
/// # Errors
/// Unknown model names (with a suggestion), models of later issues (`Unsupported`), missing or
/// out-of-range parameters.
pub fn material_model(list: &ParamList) -> Result<(MaterialModel, f64), DeckError> {
    if let Some(name) = list.str("Material Model")?
        && let Some(e) =
            super::dlr_fork::unsupported("Material Model", name, list.span_of("Material Model"))
    {
        return Err(e);
    }
    let model = list
        .choice("Material Model", "material model", PERIDIGM_MODELS)?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Material Model".into(),
            list_path: list.path.clone(),
        })?;
    if list.contains("Horizon") {
        return Err(DeckError::invalid(
            list.span_of("Horizon"),
            "Horizon",
            "the horizon is given per block (in `Blocks`), not in a material (Peridigm rejects it here too)",
        ));
    }
    if !SUPPORTED_MODELS.contains(&model) {
        let why = match model {
            "LCM" | "Vector Poisson" => {
                "not supported by this build (out of scope)".to_string()
            }
            "Pressure Dependent Elastic Plastic" => "not supported: Peridigm builds it only with -D USE_CJL from a source (LammiConcreteModel) that was never public (peridigm/peridigm issue #109), and neither the spec, the Users Guide (§3.3.11 lists no parameters) nor any public source gives its equations or parameters".to_string(),
            "Elastic Correspondence Partial Stress" => "not supported: Peridigm builds it only with -D USE_SANDIA_INTERNAL from a source (Peridigm_ElasticCorrespondencePartialStressMaterial) that was never public, and its public build rejects it (\"material model unavailable, recompile with -DUSE_SANDIA_INTERNAL\", Peridigm_MaterialFactory.cpp); neither the spec nor the Users Guide gives its equations. `Elastic Correspondence` writes `Partial_Stress` (its first Piola-Kirchhoff stress), and `Elastic` does with `Compute Partial Stress: true`".to_string(),
            _ => "not implemented in this build".to_string(),
        };
        return Err(DeckError::unsupported(
            list.span_of("Material Model"),
            &format!("Material Model: {model}"),
            format!("{why}; this build has {}", SUPPORTED_MODELS.join(", ")),
        ));
    }
    if model == "Diffusion" {
        return super::diffusion_params::diffusion(list);
    }
    let density = list
        .positive_f64("Density")?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Density".into(),
            list_path: list.path.clone(),
        })?;
    let constants = ElasticConstants {
        bulk_modulus: list.positive_f64("Bulk Modulus")?,
        shear_modulus: list.positive_f64("Shear Modulus")?,
        youngs_modulus: list.positive_f64("Young's Modulus")?,
        poissons_ratio: list.f64("Poisson's Ratio")?,
    };
    let plane = plane(list)?;
    let bad = |e: String| DeckError::invalid(&list.span, "Material Model", e);
    let material = match model {
        "Elastic" => {
            list.check_keys(ELASTIC_KEYS)?;
            // Peridigm `Peridigm_ElasticMaterial.cpp` reads it (a bool, default false) and
            // then registers the `Partial_Stress` field.
            let compute_partial_stress = list.bool("Compute Partial Stress")?.unwrap_or(false);
            let thermal_expansion = list.f64("Thermal Expansion Coefficient")?.unwrap_or(0.0);
            if !thermal_expansion.is_finite() {
                return Err(DeckError::invalid(
                    list.span_of("Thermal Expansion Coefficient"),
                    "Thermal Expansion Coefficient",
                    format!("must be finite, found {thermal_expansion}"),
                ));
            }
            if list.bool("Apply Shear Correction Factor")? == Some(true) {
                return Err(DeckError::invalid(
                    list.span_of("Apply Shear Correction Factor"),
                    "Apply Shear Correction Factor",
                    "Peridigm's Elastic model has no surface correction (the option was removed upstream); set it to false or remove it",
                ));
            }
            list.bool("Apply Automatic Differentiation Jacobian")?;
            let (k, g) = constants.bulk_and_shear(plane).map_err(bad)?;
            MaterialModel::Elastic(ElasticParams {
                bulk_modulus: k,
                shear_modulus: g,
                thermal_expansion,
                compute_partial_stress,
            })
        }
        "Elastic Plastic"
        | "Elastic Plastic Hardening"
        | "Viscoelastic"
        | "Pals"
        | "Elastic Partial Volume"
        | "Linear LPS Partial Volume" => {
            let (k, g) = constants.bulk_and_shear(plane).map_err(bad)?;
            match model {
                "Elastic Partial Volume" => {
                    super::material_params::elastic_partial_volume(list, k, g)?
                }
                "Linear LPS Partial Volume" => {
                    super::material_params::linear_lps_partial_volume(list, k, g)?
                }
                "Elastic Plastic" => super::material_params::elastic_plastic(list, k, g)?,
                "Elastic Plastic Hardening" => {
                    super::material_params::elastic_plastic_hardening(list, k, g)?
                }
                "Viscoelastic" => super::material_params::viscoelastic(list, k, g)?,
                _ => super::material_params::pals(list, k, g)?,
            }
        }
        "Elastic Correspondence"
        | "Elastic Plastic Correspondence"
        | "Isotropic Hardening Correspondence"
        | "Viscoplastic Needleman Correspondence" => {
            if plane != PlaneCondition::None {
                let key = if list.contains("Plane Strain") {
                    "Plane Strain"
                } else {
                    "Plane Stress"
                };
                return Err(DeckError::invalid(
                    list.span_of(key),
                    key,
                    format!("{model} is three-dimensional only; remove it"),
                ));
            }
            let kg = constants.bulk_and_shear(plane).map_err(bad)?;
            correspondence_model(list, model, kg)?
        }
        "User Correspondence" => {
            let kg = constants
                .bulk_and_shear(PlaneCondition::None)
                .map_err(bad)?;
            super::user_material::user_correspondence(list, kg)?
        }
        "Multiphysics Elastic" => {
            let kg = constants.bulk_and_shear(plane).map_err(bad)?;
            super::multiphysics_params::material(list, kg)?
        }
        "Linear Elastic Correspondence" => {
            let kg = constants
                .bulk_and_shear(PlaneCondition::None)
                .map_err(bad)?;
            super::linear_elastic_correspondence::material(list, kg)?
        }
        "Elastic Bond Associated Correspondence"
        | "Elastic Plastic Bond Associated Correspondence"
        | "Isotropic Hardening Bond Associated Correspondence" => {
            if plane != PlaneCondition::None {
                let key = if list.contains("Plane Strain") {
                    "Plane Strain"
                } else {
                    "Plane Stress"
                };
                return Err(DeckError::invalid(
                    list.span_of(key),
                    key,
                    format!("{model} is three-dimensional only; remove it"),
                ));
            }
            let kg = constants.bulk_and_shear(plane).map_err(bad)?;
            super::bond_associated_params::bond_associated_model(list, model, kg)?
        }
        "Anisotropic Elastic Bond Associated Correspondence"
        | "User Bond Associated Correspondence" => {
            let kg = constants
                .bulk_and_shear(PlaneCondition::None)
                .map_err(bad)?;
            super::fork_bond_associated_params::fork_bond_associated_model(list, model, kg)?
        }
        "Elastic Hypoelastic Correspondence"
        | "Elastic Plastic Hypoelastic Correspondence"
        | "Isotropic Hardening Hypoelastic Correspondence" => {
            let kg = constants.bulk_and_shear(plane).map_err(bad)?;
            super::hypoelastic::hypoelastic_model(list, model, kg)?
        }
        _ => {
            list.check_keys(BOND_BASED_KEYS)?;
            for key in ["Shear Modulus", "Poisson's Ratio"] {
                if list.contains(key) {
                    return Err(DeckError::invalid(
                        list.span_of(key),
                        key,
                        "the bond-based model fixes Poisson's ratio (1/4, or 1/3 in plane stress): give only \"Bulk Modulus\" or \"Young's Modulus\"",
                    ));
                }
            }
            let height = list.positive_f64("Height")?;
            let p = ElasticBondBasedParams::new(
                constants.bulk_modulus,
                constants.youngs_modulus,
                plane,
                height,
            )
            .map_err(bad)?;
            MaterialModel::ElasticBondBased(p)
        }
    };
    Ok((material, density))
}

/// Builds a damage model from its `Damage Models` entry.
///
/// # Errors
/// Unknown model names, models that are not supported (`Unsupported`), parameters a model does
/// not use, non-positive critical values.
pub fn damage_model(
    list: &ParamList,
    base: &Path,
    notes: &mut Vec<String>,
) -> Result<DamageEntry, DeckError> {
    let model = list
        .choice("Damage Model", "damage model", PERIDIGM_DAMAGE_MODELS)?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Damage Model".into(),
            list_path: list.path.clone(),
        })?;
    if let Some(e) =
        super::dlr_fork::unsupported("Damage Model", model, list.span_of("Damage Model"))
    {
        return Err(e);
    }
    if !SUPPORTED_DAMAGE_MODELS.contains(&model) {
        return Err(DeckError::unsupported(
            list.span_of("Damage Model"),
            &format!("Damage Model: {model}"),
            "the spec (§4.5) does not define it beyond its parameter names, so it cannot be reproduced; this build has Critical Stretch, Time Dependent Critical Stretch, Interface Aware, Critical Energy and Initial Damage",
        ));
    }
    let weighting =
        match list.choice("Damage Weighting", "damage weighting", &["Count", "Volume"])? {
            None => {
                if model == "Critical Energy" || model == "Critical Energy Correspondence" {
                    DamageWeighting::Volume
                } else {
                    DamageWeighting::Count
                }
            }
            Some("Volume") => DamageWeighting::Volume,
            Some(_) => DamageWeighting::Count,
        };
    let entry = |model: DamageModel| DamageEntry {
        model,
        weighting,
        filters: Vec::new(),
    };
    match model {
        "Critical Energy" => return Ok(entry(DamageModel::CriticalEnergy(critical_energy(list)?))),
        "Critical Energy Correspondence" => {
            let (p, warnings) = super::critical_energy_correspondence::params(list)?;
            notes.extend(warnings);
            return Ok(entry(DamageModel::CriticalEnergyCorrespondence(p)));
        }
        "Von Mises Stress" => {
            let p = super::dlr_damage::von_mises_stress(list)?;
            return Ok(entry(DamageModel::VonMisesStress(p)));
        }
        "Johnson Cook" => {
            let p = super::dlr_damage::johnson_cook(list)?;
            return Ok(entry(DamageModel::JohnsonCook(p)));
        }
        "Initial Damage" => {
            list.check_keys(&["Damage Model", "Bond Filters", "Damage Weighting"])?;
            let filters = bond_filters::read(
                list.req_sublist("Bond Filters")?,
                bond_filters::Reader::InitialDamage,
                base,
                notes,
            )?;
            return Ok(DamageEntry {
                model: DamageModel::InitialDamage,
                weighting,
                filters,
            });
        }
        _ => {}
    }
    list.check_keys(&[
        "Damage Model",
        "Critical Stretch",
        "Time Dependent Critical Stretch",
        "Thermal Expansion Coefficient",
        "Damage Weighting",
    ])?;
    if model != "Critical Stretch" && list.contains("Thermal Expansion Coefficient") {
        return Err(DeckError::invalid(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient",
            format!(
                "thermal strain is implemented for Critical Stretch only, not {model}; remove it"
            ),
        ));
    }
    let thermal_expansion = list.f64("Thermal Expansion Coefficient")?.unwrap_or(0.0);
    if !thermal_expansion.is_finite() {
        return Err(DeckError::invalid(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient",
            format!("must be finite, found {thermal_expansion}"),
        ));
    }
    if model == "Time Dependent Critical Stretch" {
        let key = "Time Dependent Critical Stretch";
        let src = list.req_str(key)?;
        let f = Function::compile(
            src,
            systems::damage::time_dependent_critical_stretch::VARIABLES,
        )
        .map_err(|e| {
            DeckError::invalid(
                list.span_of(key),
                key,
                format!(
                    "a critical stretch is a function of t: {}",
                    crate::deck::error::expression_message(src, &e.message, e.line, e.col)
                ),
            )
        })?;
        return Ok(entry(DamageModel::TimeDependentCriticalStretch(f)));
    }
    let sc = list.req_f64("Critical Stretch")?;
    if !sc.is_finite() {
        return Err(DeckError::invalid(
            list.span_of("Critical Stretch"),
            "Critical Stretch",
            format!("must be finite, found {sc}"),
        ));
    }
    if sc <= 0.0 {
        // Peridigm takes any value (Peridigm_CriticalStretchDamageModel.cpp breaks a bond when
        // its stretch exceeds it, with no check), so such a deck runs as there.
        notes.push(format!(
            "warning: {}: \"Critical Stretch\" is {sc}: every bond {} breaks at its first \
             evaluation, as in Peridigm",
            list.span_of("Critical Stretch"),
            if sc == 0.0 {
                "stretched at all"
            } else {
                "stretched more than that, compressed ones included,"
            }
        ));
    }
    let params = CriticalStretchParams {
        critical_stretch: sc,
        thermal_expansion,
    };
    Ok(entry(if model == "Interface Aware" {
        DamageModel::InterfaceAware(params)
    } else {
        DamageModel::CriticalStretch(params)
    }))
}

/// The parameters of a `Critical Energy` entry (Users Guide §3.4.5, spec §4.7).
fn critical_energy(list: &ParamList) -> Result<CriticalEnergyParams, DeckError> {
    list.check_keys(&[
        "Damage Model",
        "Critical Energy Tension",
        "Critical Energy Compression",
        "Critical Energy Shear",
        "Critical Energy",
        "Type",
        "Energy Criterion",
        "Power Law",
        "Separated",
        "Plane Stress",
        "Plane Strain",
        "Thickness",
        "Only Tension",
        "Rot Sym",
        "Thermal Expansion Coefficient",
        "Damage Weighting",
    ])?;
    if list.contains("Critical Energy") {
        return Err(DeckError::invalid(
            list.span_of("Critical Energy"),
            "Critical Energy",
            "give the energy release rate as `Critical Energy Tension` (and optionally `Critical Energy Compression`, `Critical Energy Shear`); the DLR fork reads a plain `Critical Energy` but then leaves the criterion undefined",
        ));
    }
    if list.contains("Thermal Expansion Coefficient") {
        return Err(DeckError::unsupported(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient (Critical Energy)",
            "the DLR fork reads it but never applies it (spec §4.7), so there is no reference behaviour to reproduce",
        ));
    }
    let tension = Some(list.req_positive_f64("Critical Energy Tension")?);
    let compression = list.positive_f64("Critical Energy Compression")?;
    let shear = list.positive_f64("Critical Energy Shear")?;
    let by_type = list
        .choice(
            "Type",
            "critical energy type",
            &["Energy Criterion", "Power Law", "Separated"],
        )?
        .map(|t| match t {
            "Power Law" => EnergyCriterion::PowerLaw,
            "Separated" => EnergyCriterion::Separated,
            _ => EnergyCriterion::Energy,
        });
    // The fork's selector booleans; the last true one in this order wins (spec §4.7).
    let mut by_flags = None;
    for (key, c) in [
        ("Energy Criterion", EnergyCriterion::Energy),
        ("Power Law", EnergyCriterion::PowerLaw),
        ("Separated", EnergyCriterion::Separated),
    ] {
        if list.bool(key)? == Some(true) {
            by_flags = Some((key, c));
        }
    }
    let criterion = match (by_type, by_flags) {
        (Some(t), Some((key, f))) if t != f => {
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                "contradicts `Type`; give the criterion once, as `Type`",
            ));
        }
        (Some(t), _) => t,
        (None, Some((_, f))) => f,
        (None, None) => EnergyCriterion::Energy,
    };
    let plane_stress = list.bool("Plane Stress")?.unwrap_or(false);
    let plane_strain = list.bool("Plane Strain")?.unwrap_or(false);
    let plane = match (plane_stress, plane_strain) {
        (true, true) => {
            return Err(DeckError::invalid(
                list.span_of("Plane Strain"),
                "Plane Strain",
                "a model is either plane stress or plane strain, not both",
            ));
        }
        (true, false) => PlaneCondition::PlaneStress,
        (false, true) => PlaneCondition::PlaneStrain,
        (false, false) => PlaneCondition::None,
    };
    let thickness = match plane {
        PlaneCondition::None => list.positive_f64("Thickness")?.unwrap_or(1.0),
        _ => list.req_positive_f64("Thickness")?,
    };
    Ok(CriticalEnergyParams {
        tension,
        compression,
        shear,
        criterion,
        plane,
        thickness,
        only_tension: list.bool("Only Tension")?.unwrap_or(false),
        rot_sym: list.positive_f64("Rot Sym")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_id_is_the_integer_after_the_last_underscore() {
        assert_eq!(block_id_of("block_12"), Some(12));
        assert_eq!(block_id_of("my_block_3"), Some(3));
        assert_eq!(block_id_of("block"), None);
    }

    fn material(yaml_body: &str, _horizon: f64) -> Result<(MaterialModel, f64), DeckError> {
        let text = format!("Peridigm:\n  Materials:\n    M:\n{yaml_body}");
        let deck = crate::deck::parse_yaml(&text, std::path::Path::new("m.yaml")).unwrap();
        let m = deck
            .req_sublist("Materials")
            .unwrap()
            .req_sublist("M")
            .unwrap()
            .clone();
        material_model(&m)
    }

    #[test]
    fn elastic_plane_strain_changes_only_the_bulk_modulus() {
        let body = "      Material Model: \"Elastic\"\n      Density: 1.0\n      Young's Modulus: 10.0\n      Poisson's Ratio: 0.25\n      Plane Strain: true\n";
        let (m, rho) = material(body, 1.0).unwrap();
        assert_eq!(rho, 1.0);
        // K = E/(2(1 − ν − 2ν²)) = 10/(2·0.625) = 8; G = E/(2(1 + ν)) = 4 (spec §3.0).
        assert_eq!(
            m,
            MaterialModel::Elastic(ElasticParams {
                bulk_modulus: 8.0,
                shear_modulus: 4.0,
                thermal_expansion: 0.0,
                compute_partial_stress: false,
            })
        );
    }

    #[test]
    fn bond_based_constants_follow_the_fixed_poisson_ratio() {
        let pi = std::f64::consts::PI;
        let body = "      Material Model: \"Elastic Bond Based\"\n      Density: 1.0\n      Young's Modulus: 3.0\n";
        let MaterialModel::ElasticBondBased(p) = material(body, 2.0).unwrap().0 else {
            panic!()
        };
        // 3-D: ν = 1/4, K = 2E/3 = 2, c = 18K/(πδ⁴) (spec §3.2).
        assert_eq!(p.bulk_modulus, 2.0);
        assert!((p.micromodulus(2.0) - 18.0 * 2.0 / (pi * 16.0)).abs() < 1e-15);
        let planar = format!("{body}      Plane Strain: true\n      Height: 0.5\n");
        let MaterialModel::ElasticBondBased(p) = material(&planar, 2.0).unwrap().0 else {
            panic!()
        };
        // Plane strain: K = 0.8E = 2.4, c = 12K/(πhδ³).
        assert!((p.bulk_modulus - 2.4).abs() < 1e-15);
        assert!((p.micromodulus(2.0) - 12.0 * 2.4 / (pi * 0.5 * 8.0)).abs() < 1e-14);
        let no_height = format!("{body}      Plane Stress: true\n");
        assert!(
            material(&no_height, 2.0)
                .unwrap_err()
                .to_string()
                .contains("Height")
        );
        let two = format!("{body}      Poisson's Ratio: 0.3\n");
        assert!(
            material(&two, 2.0)
                .unwrap_err()
                .to_string()
                .contains("fixes Poisson's ratio")
        );
    }
}
