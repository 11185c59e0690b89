//! Deck parameters of the hypoelastic correspondence models (`Elastic Hypoelastic
//! Correspondence`, `Elastic Plastic Hypoelastic Correspondence`, `Isotropic Hardening
//! Hypoelastic Correspondence`) and the top-level `Enable Bond-Associated Hypoelastic Model`.
//!
//! Peridigm `Peridigm_HypoelasticCorrespondenceMaterial.cpp` (constructor): `Actual Horizon`
//! is required, `Gradient Order Of Accuracy` defaults to 1, and `Apply Automatic
//! Differentiation Jacobian`, `Apply Shear Correction Factor` and `Thermal Expansion
//! Coefficient` abort the run whatever their value. The plastic models add `Yield Stress`
//! (`Peridigm_ElasticPlasticHypoelasticCorrespondenceMaterial.cpp`), and the power law's
//! `Hardening Characteristic Strain` and `Hardening Exponent`
//! (`Peridigm_IsotropicHardeningPlasticHypoelasticCorrespondenceMaterial.cpp`, whose
//! constructor `get`s all three: a missing one aborts Peridigm).
//!
//! `Enable Bond-Associated Hypoelastic Model` (Peridigm `Peridigm.cpp`): when true, Peridigm
//! allocates `Damage`, `Jacobian_Determinant`, `Weighted_Volume` and `Velocity_Gradient_X/Y/Z`
//! in every block, so the bond velocity gradient of a bond between two blocks reads the
//! neighbour's current values. This build holds every point in one array, so a neighbour in
//! another block is always current; with the flag false or absent on a hypoelastic deck of
//! several blocks, Peridigm's bonds across blocks would read values that are not kept up to
//! date, so the run goes on with a warning saying that this build does not reproduce that.
use systems::influence::InfluenceFunction;
use systems::material::MaterialModel;
use systems::material::hardening_rules::HardeningRule;
use systems::material::hypoelastic::kinematics::HypoInfluence;
use systems::material::hypoelastic::{HypoelasticLaw, HypoelasticParams};

use crate::deck::{DeckError, ParamList};

/// The top-level key.
pub const ENABLE_KEY: &str = "Enable Bond-Associated Hypoelastic Model";

/// Keys the hypoelastic models accept (those only some of them read are checked below).
pub const KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Plane Strain",
    "Plane Stress",
    "Finite Difference Probe Length",
    "Hourglass Coefficient",
    "Actual Horizon",
    "Gradient Order Of Accuracy",
    "Yield Stress",
    "Hardening Characteristic Strain",
    "Hardening Exponent",
    "Hardening Modulus",
    "Apply Automatic Differentiation Jacobian",
    "Apply Shear Correction Factor",
    "Thermal Expansion Coefficient",
];

/// A required value that must be finite and > 0 (`Actual Horizon`, `Yield Stress`,
/// `Hardening Characteristic Strain`, which divides ε̄ᵖ).
fn positive(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    super::blocks::required_nonnegative(list, key, true)
}

/// The material of a hypoelastic block with bulk and shear moduli `(k, g)`; the influence
/// function is set by [`set_influence`] once the discretization's is known.
///
/// # Errors
/// A key the model does not take or Peridigm rejects, a missing or non-positive `Actual
/// Horizon`, a `Gradient Order Of Accuracy` below 1 (Peridigm indexes an empty moment matrix
/// and crashes), a missing `Yield Stress`, `Hardening Characteristic Strain` or `Hardening
/// Exponent`.
pub fn hypoelastic_model(
    list: &ParamList,
    model: &str,
    (k, g): (f64, f64),
) -> Result<MaterialModel, DeckError> {
    list.check_keys(KEYS)?;
    for key in [
        "Apply Automatic Differentiation Jacobian",
        "Apply Shear Correction Factor",
        "Thermal Expansion Coefficient",
    ] {
        super::material_params::rejected(
            list,
            key,
            model,
            "Peridigm rejects it whatever its value: the hypoelastic correspondence models do not support it",
        )?;
    }
    for key in ["Plane Strain", "Plane Stress"] {
        if list.bool(key)? == Some(true) {
            return Err(DeckError::invalid(
                list.span_of(key),
                key,
                format!("{model} is three-dimensional only; remove it"),
            ));
        }
    }
    const POWER_LAW: [&str; 2] = ["Hardening Characteristic Strain", "Hardening Exponent"];
    let hardening = model == systems::material::hypoelastic::isotropic_hardening::NAME;
    let reads = |key: &str| match key {
        "Yield Stress" => model != systems::material::hypoelastic::elastic::NAME,
        k if POWER_LAW.contains(&k) => hardening,
        // No hypoelastic model reads it (`Isotropic Hardening Correspondence` does).
        "Hardening Modulus" => false,
        _ => true,
    };
    for key in [
        "Yield Stress",
        POWER_LAW[0],
        POWER_LAW[1],
        "Hardening Modulus",
    ] {
        if list.contains(key) && !reads(key) {
            let hint = if hardening {
                "; its power law reads `Hardening Characteristic Strain` and `Hardening Exponent`"
            } else {
                ""
            };
            crate::deck::note_deck_warning(format!(
                "{}: `{key}` has no effect on {model} (it does not read it; Peridigm ignores it \
                 too){hint}",
                list.span_of(key)
            ));
        }
    }
    let actual_horizon = positive(list, "Actual Horizon")?;
    let order = list.i64("Gradient Order Of Accuracy")?.unwrap_or(1);
    if order < 1 {
        return Err(DeckError::invalid(
            list.span_of("Gradient Order Of Accuracy"),
            "Gradient Order Of Accuracy",
            format!(
                "must be 1 or more, found {order} (Peridigm's moment matrix would be empty and it would crash)"
            ),
        ));
    }
    let law = match model {
        "Elastic Plastic Hypoelastic Correspondence" => HypoelasticLaw::ElasticPlastic {
            yield_stress: positive(list, "Yield Stress")?,
        },
        "Isotropic Hardening Hypoelastic Correspondence" => HypoelasticLaw::IsotropicHardening {
            rule: HardeningRule::PowerLaw {
                yield_stress: positive(list, "Yield Stress")?,
                characteristic_strain: positive(list, POWER_LAW[0])?,
                exponent: super::blocks::required_finite(list, POWER_LAW[1])?,
            },
        },
        _ => HypoelasticLaw::Elastic,
    };
    Ok(MaterialModel::Hypoelastic(HypoelasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        actual_horizon,
        order: order as usize,
        influence: HypoInfluence::One,
        law,
    }))
}

/// The influence function of the hypoelastic blocks: Peridigm evaluates it on current bond
/// lengths with the `Actual Horizon`, so it cannot use the per-bond reference weights.
///
/// # Errors
/// A user-defined influence function with a hypoelastic block (unsupported here: exit 3).
pub fn set_influence(
    materials: &mut [&mut MaterialModel],
    function: &InfluenceFunction,
    disc: &ParamList,
) -> Result<(), DeckError> {
    let influence = match function {
        InfluenceFunction::One => HypoInfluence::One,
        InfluenceFunction::ParabolicDecay => HypoInfluence::ParabolicDecay,
        InfluenceFunction::Gaussian => HypoInfluence::Gaussian,
        InfluenceFunction::User(_) => {
            if materials
                .iter()
                .any(|m| matches!(m, MaterialModel::Hypoelastic(_)))
            {
                return Err(DeckError::unsupported(
                    disc.span_of("Influence Function"),
                    "Influence Function",
                    "a user-defined influence function with a hypoelastic correspondence model is not implemented in this build (One, Parabolic Decay and Gaussian are)",
                ));
            }
            return Ok(());
        }
    };
    for m in materials.iter_mut() {
        if let MaterialModel::Hypoelastic(p) = m {
            p.influence = influence;
        }
    }
    Ok(())
}

/// The warning for `Enable Bond-Associated Hypoelastic Model` false or absent on a deck whose
/// hypoelastic material covers blocks that touch others (see the module docs), if any.
///
/// # Errors
/// The key is not a bool.
pub fn enable_flag_warning(
    deck: &ParamList,
    hypoelastic_blocks: usize,
    total_blocks: usize,
) -> Result<Option<String>, DeckError> {
    let enabled = deck.bool(ENABLE_KEY)?.unwrap_or(false);
    if enabled || hypoelastic_blocks == 0 || total_blocks < 2 {
        return Ok(None);
    }
    let at = if deck.contains(ENABLE_KEY) {
        deck.span_of(ENABLE_KEY).to_string()
    } else {
        deck.span.to_string()
    };
    Ok(Some(format!(
        "warning: {at}: `{ENABLE_KEY}` is not true on a deck with {total_blocks} blocks and a hypoelastic correspondence material: Peridigm then does not keep the velocity gradient, Jacobian and weighted volume of a neighbour in another block up to date, so its bonds across blocks differ; this build always uses the current values (set it to true to match Peridigm)"
    )))
}
