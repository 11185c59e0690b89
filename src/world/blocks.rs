//! `Materials`, `Damage Models` and `Blocks`: which material, damage model and horizon each
//! block of points has (spec §0, §1.4, §3, §4).
//!
//! A `Blocks` entry names its blocks in `Block Names` (space separated, `block_<N>`); an entry
//! naming `default` covers every block of the discretization not named elsewhere. The blocks of
//! the deck must match the discretization's exactly, as in Peridigm.
use systems::damage::critical_stretch::CriticalStretchParams;
use systems::damage::{DamageModel, PERIDIGM_DAMAGE_MODELS, SUPPORTED_DAMAGE_MODELS};
use systems::material::elastic::ElasticParams;
use systems::material::elastic_bond_based::ElasticBondBasedParams;
use systems::material::{
    ElasticConstants, MaterialModel, PERIDIGM_MODELS, PlaneCondition, SUPPORTED_MODELS,
};

use crate::deck::{DeckError, ParamList, Span};

/// One entry of the `Blocks` list.
#[derive(Debug, Clone)]
pub struct BlockEntry {
    /// Block names it covers (`default` for the default entry).
    pub names: Vec<String>,
    /// Material entry name.
    pub material: String,
    /// Damage model entry name, if any.
    pub damage: Option<String>,
    /// Constant horizon.
    pub horizon: f64,
    /// Where the entry is.
    pub span: Span,
}

/// A fully resolved block.
#[derive(Debug, Clone)]
pub struct ResolvedBlock {
    /// `block_<id>`.
    pub name: String,
    /// Block id.
    pub id: i64,
    /// Horizon.
    pub horizon: f64,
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
}

const BLOCK_KEYS: &[&str] = &["Block Names", "Material", "Damage Model", "Horizon"];

/// Parses the `Blocks` list.
///
/// # Errors
/// Unknown keys, a missing material, a non-positive horizon, a string (variable) horizon,
/// which is issue 4.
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
            Some(crate::deck::Value::Str(s)) => {
                return Err(DeckError::unsupported(
                    list.span_of("Horizon"),
                    "Horizon (as a function)",
                    format!(
                        "a horizon given as a string (\"{s}\") is a variable horizon, not yet implemented (issue 4); write the number without quotes"
                    ),
                ));
            }
            _ => list.req_f64("Horizon")?,
        };
        if !(horizon.is_finite() && horizon > 0.0) {
            return Err(DeckError::invalid(
                list.span_of("Horizon"),
                "Horizon",
                format!("must be positive, found {horizon}"),
            ));
        }
        let damage = match list.str("Damage Model")? {
            Some(d) if !d.eq_ignore_ascii_case("None") => Some(d.to_string()),
            _ => None,
        };
        out.push(BlockEntry {
            names,
            material: list.req_str("Material")?.to_string(),
            damage,
            horizon,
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

/// Resolves the deck's blocks against the discretization's block ids, in output order (deck
/// order, then default-expanded blocks ascending).
///
/// # Errors
/// A deck block missing from the discretization, a discretization block without an entry,
/// an unknown material or damage model entry, bad material parameters.
pub fn resolve(
    entries: &[BlockEntry],
    mesh_ids: &[i64],
    materials: &ParamList,
    damage_models: Option<&ParamList>,
    blocks_span: &Span,
) -> Result<Vec<ResolvedBlock>, DeckError> {
    let mut order: Vec<(i64, &BlockEntry)> = Vec::new();
    let mut default: Option<&BlockEntry> = None;
    for e in entries {
        for n in &e.names {
            if n.eq_ignore_ascii_case("default") {
                default = Some(e);
                continue;
            }
            let id = block_id_of(n)
                .filter(|id| mesh_ids.contains(id))
                .ok_or_else(|| {
                    DeckError::invalid(
                        &e.span,
                        "Block Names",
                        format!(
                            "block '{n}' is not in the discretization, which has {}",
                            mesh_ids
                                .iter()
                                .map(|i| format!("block_{i}"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
            if order.iter().any(|(o, _)| *o == id) {
                return Err(DeckError::invalid(
                    &e.span,
                    "Block Names",
                    format!("block '{n}' is named twice"),
                ));
            }
            order.push((id, e));
        }
    }
    for &id in mesh_ids {
        if !order.iter().any(|(o, _)| *o == id) {
            match default {
                Some(e) => order.push((id, e)),
                None => {
                    return Err(DeckError::invalid(
                        blocks_span,
                        "Block Names",
                        format!(
                            "block_{id} of the discretization has no entry in `Blocks` (add it to Block Names, or add a `default` entry)"
                        ),
                    ));
                }
            }
        }
    }
    order
        .into_iter()
        .map(|(id, e)| {
            let mat_list = materials.sublist(&e.material)?.ok_or_else(|| unknown_entry(materials, &e.material, &e.span, "Material", "material"))?;
            let (material, density) = material_model(mat_list, e.horizon)?;
            let damage = match &e.damage {
                None => DamageModel::None,
                Some(d) => {
                    let list = damage_models
                        .and_then(|dm| dm.sublist(d).ok().flatten())
                        .ok_or_else(|| match damage_models {
                            Some(dm) => unknown_entry(dm, d, &e.span, "Damage Model", "damage model"),
                            None => DeckError::invalid(&e.span, "Damage Model", format!("damage model '{d}' is used but the deck has no `Damage Models` list")),
                        })?;
                    damage_model(list)?
                }
            };
            Ok(ResolvedBlock {
                name: format!("block_{id}"),
                id,
                horizon: e.horizon,
                material_name: e.material.clone(),
                material,
                density,
                damage_name: e.damage.clone(),
                damage,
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
];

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
pub fn material_model(list: &ParamList, horizon: f64) -> Result<(MaterialModel, f64), DeckError> {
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
        return Err(DeckError::unsupported(
            list.span_of("Material Model"),
            &format!("Material Model: {model}"),
            format!(
                "not yet implemented (issue 7); this build has {}",
                SUPPORTED_MODELS.join(", ")
            ),
        ));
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
            for key in ["Thermal Expansion Coefficient", "Compute Partial Stress"] {
                if list.contains(key) {
                    return Err(DeckError::unsupported(
                        list.span_of(key),
                        key,
                        "not yet implemented for Elastic (issue 7)",
                    ));
                }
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
            })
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
                horizon,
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
/// Unknown model names, models of later issues (`Unsupported`), a non-positive critical stretch.
pub fn damage_model(list: &ParamList) -> Result<DamageModel, DeckError> {
    let model = list
        .choice("Damage Model", "damage model", PERIDIGM_DAMAGE_MODELS)?
        .ok_or_else(|| DeckError::MissingKey {
            span: list.span.clone(),
            key: "Damage Model".into(),
            list_path: list.path.clone(),
        })?;
    if !SUPPORTED_DAMAGE_MODELS.contains(&model) {
        return Err(DeckError::unsupported(
            list.span_of("Damage Model"),
            &format!("Damage Model: {model}"),
            "not yet implemented (issue 8); this build has Critical Stretch",
        ));
    }
    list.check_keys(&[
        "Damage Model",
        "Critical Stretch",
        "Thermal Expansion Coefficient",
    ])?;
    if list.contains("Thermal Expansion Coefficient") {
        return Err(DeckError::unsupported(
            list.span_of("Thermal Expansion Coefficient"),
            "Thermal Expansion Coefficient",
            "thermal strain is not yet implemented (issue 7)",
        ));
    }
    let sc = list.req_f64("Critical Stretch")?;
    if !(sc.is_finite() && sc > 0.0) {
        return Err(DeckError::invalid(
            list.span_of("Critical Stretch"),
            "Critical Stretch",
            format!("must be positive, found {sc}"),
        ));
    }
    Ok(DamageModel::CriticalStretch(CriticalStretchParams {
        critical_stretch: sc,
    }))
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

    fn material(yaml_body: &str, horizon: f64) -> Result<(MaterialModel, f64), DeckError> {
        let text = format!("Peridigm:\n  Materials:\n    M:\n{yaml_body}");
        let deck = crate::deck::parse_yaml(&text, std::path::Path::new("m.yaml")).unwrap();
        let m = deck
            .req_sublist("Materials")
            .unwrap()
            .req_sublist("M")
            .unwrap()
            .clone();
        material_model(&m, horizon)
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
                shear_modulus: 4.0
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
        assert!((p.micromodulus - 18.0 * 2.0 / (pi * 16.0)).abs() < 1e-15);
        let planar = format!("{body}      Plane Strain: true\n      Height: 0.5\n");
        let MaterialModel::ElasticBondBased(p) = material(&planar, 2.0).unwrap().0 else {
            panic!()
        };
        // Plane strain: K = 0.8E = 2.4, c = 12K/(πhδ³).
        assert!((p.bulk_modulus - 2.4).abs() < 1e-15);
        assert!((p.micromodulus - 12.0 * 2.4 / (pi * 0.5 * 8.0)).abs() < 1e-14);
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
