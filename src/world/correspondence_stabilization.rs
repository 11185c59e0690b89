//! `Stabilizaton Type` (sic) of DLR's Peridigm fork on the classic correspondence models
//! (PeriHub/Peridigm `Peridigm_CorrespondenceMaterial.cpp`, the base class of `Elastic`,
//! `Elastic Plastic`, `Isotropic Hardening`, `Viscoplastic Needleman`, `User` and `Linear
//! Elastic Correspondence`); the forces are `systems::material::correspondence_stabilization`.
use systems::material::correspondence_stabilization::{ForkStabilization, Stabilization};
use systems::material::linear_elastic_correspondence::{Stiffness, isotropic_stiffness};

use super::linear_elastic_correspondence::finite;
use crate::deck::{DeckError, ParamList};

/// The stabilisations the fork's `Stabilizaton Type` names (`Sub Horizon` is commented out
/// there).
const STABILIZATIONS: &[&str] = &["Global Stiffness", "Bond Based", "State Based"];

/// The list's `Stabilizaton Type` and the `Hourglass Coefficient` C_hg ≥ 0 that the fork's base
/// class then reads (required: its `params.get<double>` throws without it); `None` without a
/// `Stabilizaton Type`.
///
/// # Errors
/// A type the fork does not know, a missing, non-finite or negative coefficient.
pub fn choice(list: &ParamList) -> Result<Option<(Stabilization, f64)>, DeckError> {
    let Some(name) = list.choice("Stabilizaton Type", "stabilization type", STABILIZATIONS)? else {
        return Ok(None);
    };
    let c = finite(list, "Hourglass Coefficient")?.ok_or_else(|| DeckError::MissingKey {
        span: list.span.clone(),
        key: "Hourglass Coefficient".into(),
        list_path: list.path.clone(),
    })?;
    if c < 0.0 {
        return Err(DeckError::invalid(
            list.span_of("Hourglass Coefficient"),
            "Hourglass Coefficient",
            format!("must be zero or positive, found {c}"),
        ));
    }
    let kind = match name {
        "Bond Based" => Stabilization::BondBased,
        "State Based" => Stabilization::StateBased,
        _ => Stabilization::GlobalStiffness,
    };
    Ok(Some((kind, c)))
}

/// The stabilisation of a correspondence model other than `Linear Elastic Correspondence`
/// with isotropic constants (k, g): `None` without a `Stabilizaton Type` (the model keeps
/// Peridigm's hourglass force), else the hourglass coefficient (C_hg for `Bond Based`, the
/// fork's `computeHourglassForce`; 0 otherwise) and the `State Based` / `Global Stiffness`
/// stabilisation, whose C is the isotropic stiffness of k and g (`getStiffnessmatrix` without
/// `Material Symmetry`).
///
/// # Errors
/// See [`choice`].
pub fn of_model(
    list: &ParamList,
    (k, g): (f64, f64),
) -> Result<Option<(f64, Option<ForkStabilization>)>, DeckError> {
    Ok(choice(list)?.map(|(kind, c)| match kind {
        Stabilization::BondBased => (c, None),
        _ => (
            0.0,
            Some(ForkStabilization {
                kind,
                coefficient: c,
                stiffness: Stiffness::from_full(&isotropic_stiffness(k, g)),
            }),
        ),
    }))
}
