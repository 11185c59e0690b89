//! The deck entry of the DLR fork's `Critical Energy Correspondence` damage model: every
//! parameter the constructor of PeriHub/Peridigm
//! `src/damage/Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp` reads, with its defaults.
//! The fork requires `Critical Energy`, `Hourglass Coefficient` and, in a plane model,
//! `Thickness` (its `params.get` throws without them); what it reads and never uses is
//! accepted with a `warning:`.
use crate::deck::{DeckError, ParamList, Span};
use systems::damage::critical_energy_correspondence::{
    CriticalEnergyCorrespondenceParams, NO_STABLE_BOND_DIFFERENCE,
};
use systems::material::MaterialModel;

use super::linear_elastic_correspondence::finite;

/// The fork's inter-block energy keys (`block[0..8]`).
const INTER_BLOCK: [&str; 8] = [
    "Block_12", "Block_21", "Block_34", "Block_43", "Block_56", "Block_65", "Block_78", "Block_87",
];

fn required(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    list.req_f64(key)?;
    // Present, so `finite` returns it.
    Ok(finite(list, key)?.unwrap_or(0.0))
}

/// A `Critical Energy Correspondence` entry and its warnings.
///
/// # Errors
/// Unknown keys; a missing `Critical Energy`, `Hourglass Coefficient`, or `Thickness` of a
/// plane model (the fork stops on each); a non-positive `Thickness` (the fork divides by it,
/// so no bond would ever break) or a negative `Stable Bond Difference`.
pub fn params(
    list: &ParamList,
) -> Result<(CriticalEnergyCorrespondenceParams, Vec<String>), DeckError> {
    let mut keys = vec![
        "Damage Model",
        "Critical Energy",
        "Hourglass Coefficient",
        "Degradation Factor",
        "Plastic",
        "Detached Nodes Check",
        "Plane Strain",
        "Plane Stress",
        "Thickness",
        "Only Tension",
        "Interblock damage energy",
        "Stable Bond Difference",
        "Thermal Expansion Coefficient",
        "Damage Weighting",
    ];
    keys.extend(INTER_BLOCK);
    list.check_keys(&keys)?;
    let mut warnings = Vec::new();
    let critical_energy = required(list, "Critical Energy")?;
    if critical_energy <= 0.0 {
        warnings.push(format!(
            "warning: {}: `Critical Energy` is {critical_energy}: the DLR fork breaks a bond \
             only for a positive critical energy, so no bond of this model ever breaks",
            list.span_of("Critical Energy")
        ));
    }
    let plane =
        list.bool("Plane Strain")?.unwrap_or(false) || list.bool("Plane Stress")?.unwrap_or(false);
    let thickness = if plane {
        list.req_positive_f64("Thickness")?
    } else {
        finite(list, "Thickness")?.unwrap_or(1.0)
    };
    let stable_bond_difference = match list.i64("Stable Bond Difference")? {
        Some(v) if v < 0 => {
            return Err(DeckError::invalid(
                list.span_of("Stable Bond Difference"),
                "Stable Bond Difference",
                format!("must not be negative, found {v}: it is a number of bonds"),
            ));
        }
        Some(v) => v as f64,
        None => NO_STABLE_BOND_DIFFERENCE,
    };
    // Read by the fork and never used: `m_criticalEnergyInterBlock` applies only where a
    // neighbour's block id equals the `blockInterfaceId` argument of computeDamage, which the
    // fork's ModelEvaluator never passes (it stays −1); the `Block_nm` values fill an array
    // nothing reads; the thermal expansion sets a flag nothing reads.
    for key in INTER_BLOCK {
        list.i64(key)?;
    }
    finite(list, "Interblock damage energy")?;
    finite(list, "Thermal Expansion Coefficient")?;
    for key in INTER_BLOCK
        .iter()
        .copied()
        .chain(["Interblock damage energy", "Thermal Expansion Coefficient"])
    {
        if list.contains(key) {
            warnings.push(format!(
                "warning: {}: `{key}` has no effect on `Critical Energy Correspondence`: the DLR \
                 fork reads it but never uses it",
                list.span_of(key)
            ));
        }
    }
    Ok((
        CriticalEnergyCorrespondenceParams {
            critical_energy,
            hourglass_coefficient: required(list, "Hourglass Coefficient")?,
            degradation_factor: finite(list, "Degradation Factor")?.unwrap_or(1.0),
            plastic: list.bool("Plastic")?.unwrap_or(false),
            detached_nodes_check: list.bool("Detached Nodes Check")?.unwrap_or(false),
            plane,
            thickness,
            only_tension: list.bool("Only Tension")?.unwrap_or(false),
            stable_bond_difference,
        },
        warnings,
    ))
}

/// A `warning:` when the model sits on a material without the correspondence stress: the fork
/// runs such a deck, reading zero stress tensors, and no bond of the block ever breaks (only
/// the detached-node search can cut points loose).
pub fn material_warning(material: &MaterialModel, span: &Span, block: &str) -> Option<String> {
    (!matches!(material, MaterialModel::Correspondence(_))).then(|| {
        format!(
            "warning: {span}: damage model \"Critical Energy Correspondence\" reads the \
             correspondence stress (P K⁻¹), which only Elastic, Elastic Plastic, Isotropic \
             Hardening, Viscoplastic Needleman, User and Linear Elastic Correspondence keep \
             here; {block} uses another material, so, as in the DLR fork, no bond of it breaks \
             by its energy"
        )
    })
}
