//! The deck parameters of the bond-associated correspondence models (Peridigm
//! `Peridigm_BondAssociatedCorrespondenceMaterial.cpp` and its `Elastic`, `Elastic Plastic`
//! and `Isotropic Hardening` subclasses; the last one's hardening rule in
//! [`hardening_rule`]).
//!
//! Peridigm reads `Density`, the elastic constants, `Gradient Order Of Accuracy` (an int,
//! default 1) and, for the plastic model, `Yield Stress`; it throws on `Apply Automatic
//! Differentiation Jacobian`, `Apply Shear Correction Factor` and `Thermal Expansion
//! Coefficient` whatever their values (exit 2 here, saying so). The model is three-dimensional
//! (`Plane Strain`/`Plane Stress` true is exit 2 as for the other correspondence models).
//! `Hourglass Coefficient` is accepted with a warning (see `world::build_model`): Peridigm
//! ignores keys a material does not read, and these models have no hourglass force.
use systems::material::MaterialModel;
use systems::material::bond_associated_kinematics::{BondAssociatedLaw, BondAssociatedParams};
use systems::material::elastic_plastic_correspondence::ElasticPlasticCorrespondenceParams;

use crate::deck::{DeckError, ParamList};

mod hardening_rule;
pub use hardening_rule::warnings as hardening_rule_warnings;

/// Keys the bond-associated models accept.
pub const BOND_ASSOCIATED_KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Gradient Order Of Accuracy",
    "Yield Stress",
    "Hourglass Coefficient",
    "Plane Strain",
    "Plane Stress",
    "Apply Automatic Differentiation Jacobian",
    "Apply Shear Correction Factor",
    "Thermal Expansion Coefficient",
    "Hardening Rule",
    "Hardening Parameters",
];

/// `Elastic Bond Associated Correspondence`, `Elastic Plastic Bond Associated
/// Correspondence` or `Isotropic Hardening Bond Associated Correspondence` with bulk and shear
/// moduli `(k, g)`.
///
/// # Errors
/// Keys Peridigm rejects, a `Gradient Order Of Accuracy` below 1 (Peridigm indexes past its
/// moment matrix), a missing or non-positive `Yield Stress` on the plastic model, `Yield
/// Stress` on the elastic and the hardening ones (the latter reads it from `Hardening
/// Parameters`), the hardening rule's errors ([`hardening_rule::hardening_rule`]), its keys on
/// the other models.
pub fn bond_associated_model(
    list: &ParamList,
    model: &str,
    (k, g): (f64, f64),
) -> Result<MaterialModel, DeckError> {
    list.check_keys(BOND_ASSOCIATED_KEYS)?;
    let order = accuracy_order(list, model)?;
    let elastic = model == "Elastic Bond Associated Correspondence";
    let hardening = model == hardening_rule::MODEL;
    if hardening {
        super::material_params::rejected(
            list,
            "Yield Stress",
            model,
            "Peridigm reads its yield stress from \"Hardening Parameters\"; put it there",
        )?;
    } else {
        for key in hardening_rule::KEYS {
            super::material_params::rejected(
                list,
                key,
                model,
                "Peridigm does not read it: only \"Isotropic Hardening Bond Associated Correspondence\" has a hardening rule",
            )?;
        }
    }
    if elastic && list.contains("Yield Stress") {
        // Peridigm's elastic model never reads it (PeriHub writes it on every material).
        crate::deck::note_deck_warning(format!(
            "{}: `Yield Stress` has no effect on {model} (it stays elastic; use \"Elastic \
             Plastic Bond Associated Correspondence\" for a plastic block); Peridigm ignores it \
             too",
            list.span_of("Yield Stress")
        ));
    }
    let law = if elastic {
        BondAssociatedLaw::Elastic
    } else if hardening {
        BondAssociatedLaw::IsotropicHardening(hardening_rule::hardening_rule(list)?)
    } else {
        let yield_stress = list
            .f64("Yield Stress")?
            .ok_or_else(|| DeckError::MissingKey {
                span: list.span.clone(),
                key: "Yield Stress".into(),
                list_path: list.path.clone(),
            })?;
        if !yield_stress.is_finite() || yield_stress <= 0.0 {
            return Err(DeckError::invalid(
                list.span_of("Yield Stress"),
                "Yield Stress",
                format!("must be positive, found {yield_stress}"),
            ));
        }
        BondAssociatedLaw::ElasticPlastic(ElasticPlasticCorrespondenceParams { yield_stress })
    };
    Ok(MaterialModel::BondAssociatedCorrespondence(
        BondAssociatedParams {
            bulk_modulus: k,
            shear_modulus: g,
            accuracy_order: order,
            law,
        },
    ))
}

/// The checks every bond-associated model shares (`BondAssociatedCorrespondenceMaterial`'s
/// constructor): the keys Peridigm rejects whatever their values, and `Gradient Order Of
/// Accuracy` (default 1).
///
/// # Errors
/// A rejected key, an order below 1.
pub fn accuracy_order(list: &ParamList, model: &str) -> Result<usize, DeckError> {
    for key in [
        "Apply Automatic Differentiation Jacobian",
        "Apply Shear Correction Factor",
        "Thermal Expansion Coefficient",
    ] {
        super::material_params::rejected(
            list,
            key,
            model,
            "Peridigm rejects it whatever its value: \"not supported for the bond-associated correspondence material model\"",
        )?;
    }
    let order = list.i64("Gradient Order Of Accuracy")?.unwrap_or(1);
    if order < 1 {
        return Err(DeckError::invalid(
            list.span_of("Gradient Order Of Accuracy"),
            "Gradient Order Of Accuracy",
            format!(
                "must be 1 or more (the gradient weights need the first-order terms), found {order}"
            ),
        ));
    }
    Ok(order as usize)
}

/// The first `Materials` entry of the deck with a bond-level correspondence model (the
/// bond-associated and the hypoelastic ones: their force reads the gradients of every
/// neighbour, which read their own neighbours), if any.
///
/// # Errors
/// A malformed `Materials` list.
pub fn bond_level_list(deck: &ParamList) -> Result<Option<&ParamList>, DeckError> {
    let Some(materials) = deck.sublist("Materials")? else {
        return Ok(None);
    };
    for list in materials.sublists() {
        if list.str("Material Model")?.is_some_and(|m| {
            m.contains("Bond Associated Correspondence") || m.contains("Hypoelastic Correspondence")
        }) {
            return Ok(Some(list));
        }
    }
    Ok(None)
}
