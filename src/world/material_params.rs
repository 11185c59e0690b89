//! Deck parameters of the ordinary state-based models beyond `Elastic` (spec §3.3–3.5, §3.9,
//! §3.10; Users Guide §3.3). Every parameter a model takes is accepted with Peridigm's default;
//! one it does not take is an error naming the key and its deck line.
use systems::material::MaterialModel;
use systems::material::elastic_partial_volume::ElasticPartialVolumeParams;
use systems::material::elastic_plastic::ElasticPlasticParams;
use systems::material::elastic_plastic_hardening::ElasticPlasticHardeningParams;
use systems::material::linear_lps_partial_volume::LinearLpsPartialVolumeParams;
use systems::material::pals::{PalsInfluence, PalsParams};
use systems::material::viscoelastic::ViscoelasticParams;

use crate::deck::{DeckError, ParamList};

/// Keys every material takes (spec §3.0; `Horizon` is rejected earlier, it is a block key).
const COMMON_KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Plane Strain",
    "Plane Stress",
    "Finite Difference Probe Length",
    // Accepted with a note (see `world::build_model`): Peridigm accepts it in any list.
    "Hourglass Coefficient",
];

/// Checks the keys of a material list: [`COMMON_KEYS`] and the model's `own`.
pub(crate) fn check_keys(list: &ParamList, own: &[&str]) -> Result<(), DeckError> {
    let keys: Vec<&str> = COMMON_KEYS.iter().chain(own).copied().collect();
    list.check_keys(&keys)
}

/// A key Peridigm rejects for this model (its constructor throws), as an error naming why.
pub(crate) fn rejected(
    list: &ParamList,
    key: &str,
    model: &str,
    why: &str,
) -> Result<(), DeckError> {
    if list.contains(key) {
        return Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("{model} does not take \"{key}\" ({why}); remove it"),
        ));
    }
    Ok(())
}

/// σ_Y from `Yield Stress` (required even with `Disable Plasticity`, as in Peridigm) and
/// `Disable Plasticity` (default false → DBL_MAX).
fn yield_stress(list: &ParamList) -> Result<f64, DeckError> {
    let sigma = list.req_f64("Yield Stress")?;
    let disabled = list.bool("Disable Plasticity")?.unwrap_or(false);
    if disabled {
        return Ok(f64::MAX);
    }
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(DeckError::invalid(
            list.span_of("Yield Stress"),
            "Yield Stress",
            format!("must be positive, found {sigma} (or set \"Disable Plasticity\" to true)"),
        ));
    }
    Ok(sigma)
}

/// `Elastic Plastic` (spec §3.3).
///
/// `Apply Shear Correction Factor` is accepted (the Users Guide lists it, default true, and the
/// BondBreakingInitialVelocity-EP deck sets it) but Peridigm's `elastic_plastic.cxx` has no
/// surface correction, so it changes nothing; see docs/FEATURES.md, "Differences".
///
/// # Errors
/// Unknown keys, a missing or non-positive `Yield Stress`, a `Planar Problem` without a
/// positive `Thickness`, `Thermal Expansion Coefficient` (Peridigm: not supported).
pub fn elastic_plastic(list: &ParamList, k: f64, g: f64) -> Result<MaterialModel, DeckError> {
    check_keys(
        list,
        &[
            "Yield Stress",
            "Disable Plasticity",
            "Apply Automatic Differentiation Jacobian",
            "Apply Shear Correction Factor",
            "Planar Problem",
            "Thickness",
            "Thermal Expansion Coefficient",
        ],
    )?;
    rejected(
        list,
        "Thermal Expansion Coefficient",
        "Elastic Plastic",
        "Peridigm: thermal expansion is not supported for this model",
    )?;
    list.bool("Apply Automatic Differentiation Jacobian")?;
    list.bool("Apply Shear Correction Factor")?;
    let planar = list.bool("Planar Problem")?.unwrap_or(false);
    let planar_thickness = if planar {
        Some(list.req_positive_f64("Thickness")?)
    } else {
        if list.contains("Thickness") {
            // Peridigm reads it only for a planar problem; PeriHub writes it on every material.
            crate::deck::note_deck_warning(format!(
                "{}: `Thickness` has no effect on Elastic Plastic without `Planar Problem: \
                 true` (Peridigm reads it only then)",
                list.span_of("Thickness")
            ));
        }
        None
    };
    Ok(MaterialModel::ElasticPlastic(ElasticPlasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        yield_stress: yield_stress(list)?,
        planar_thickness,
    }))
}

/// `Elastic Plastic Hardening` (spec §3.4).
///
/// # Errors
/// Unknown keys, a missing or non-positive `Yield Stress` or `Hardening Modulus`,
/// `Thermal Expansion Coefficient`.
pub fn elastic_plastic_hardening(
    list: &ParamList,
    k: f64,
    g: f64,
) -> Result<MaterialModel, DeckError> {
    check_keys(
        list,
        &[
            "Yield Stress",
            "Hardening Modulus",
            "Disable Plasticity",
            "Apply Automatic Differentiation Jacobian",
            "Apply Shear Correction Factor",
            "Thermal Expansion Coefficient",
        ],
    )?;
    rejected(
        list,
        "Thermal Expansion Coefficient",
        "Elastic Plastic Hardening",
        "Peridigm: thermal expansion is not supported for this model",
    )?;
    list.bool("Apply Automatic Differentiation Jacobian")?;
    let correction = list.bool("Apply Shear Correction Factor")?.unwrap_or(true);
    Ok(MaterialModel::ElasticPlasticHardening(
        ElasticPlasticHardeningParams {
            bulk_modulus: k,
            shear_modulus: g,
            yield_stress: yield_stress(list)?,
            hardening_modulus: list.req_positive_f64("Hardening Modulus")?,
            shear_correction: correction,
        },
    ))
}

/// `Viscoelastic` (spec §3.5). Peridigm reads the relaxation time as `tau b`; the Users Guide
/// writes `tau_b`, so both spellings are accepted (not both at once).
///
/// # Errors
/// Unknown keys, `lambda_i` outside [0, 1], a non-positive relaxation time, the keys Peridigm
/// rejects for this model.
pub fn viscoelastic(list: &ParamList, k: f64, g: f64) -> Result<MaterialModel, DeckError> {
    check_keys(
        list,
        &[
            "lambda_i",
            "tau b",
            "tau_b",
            "Apply Automatic Differentiation Jacobian",
            "Apply Shear Correction Factor",
            "Thermal Expansion Coefficient",
        ],
    )?;
    for (key, why) in [
        (
            "Apply Automatic Differentiation Jacobian",
            "Peridigm: automatic differentiation is not supported for this model",
        ),
        (
            "Apply Shear Correction Factor",
            "Peridigm: the shear correction factor is not supported for this model",
        ),
        (
            "Thermal Expansion Coefficient",
            "Peridigm: thermal expansion is not supported for this model",
        ),
    ] {
        rejected(list, key, "Viscoelastic", why)?;
    }
    let lambda_i = list.req_f64("lambda_i")?;
    if !(0.0..=1.0).contains(&lambda_i) {
        return Err(DeckError::invalid(
            list.span_of("lambda_i"),
            "lambda_i",
            format!("must lie in [0, 1], found {lambda_i}"),
        ));
    }
    let tau_key = match (list.contains("tau b"), list.contains("tau_b")) {
        (true, true) => {
            return Err(DeckError::invalid(
                list.span_of("tau_b"),
                "tau_b",
                "give the relaxation time once, as \"tau b\" (Peridigm's spelling) or \"tau_b\"",
            ));
        }
        (false, true) => "tau_b",
        _ => "tau b",
    };
    Ok(MaterialModel::Viscoelastic(ViscoelasticParams {
        bulk_modulus: k,
        shear_modulus: g,
        lambda_i,
        tau_b: list.req_positive_f64(tau_key)?,
    }))
}

/// `Pals` (spec §3.9): `Dilatation Influence Function` and `Deviatoric Influence Function`
/// name predefined functions (default `One`), as Peridigm's `getPredefinedInfluenceFunction`.
///
/// # Errors
/// Unknown keys, an influence function that is not predefined.
pub fn pals(list: &ParamList, k: f64, g: f64) -> Result<MaterialModel, DeckError> {
    check_keys(
        list,
        &[
            "Dilatation Influence Function",
            "Deviatoric Influence Function",
            // Accepted with a note (see `world::build_model`): Peridigm accepts it here.
            "Hourglass Coefficient",
        ],
    )?;
    let influence = |key: &str| -> Result<PalsInfluence, DeckError> {
        match list.str(key)? {
            None => Ok(PalsInfluence::One),
            Some(name) => PalsInfluence::from_name(name).ok_or_else(|| {
                DeckError::invalid(
                    list.span_of(key),
                    key,
                    format!(
                        "Pals takes a predefined influence function (\"One\", \"Parabolic Decay\" or \"Gaussian\"), found \"{name}\""
                    ),
                )
            }),
        }
    };
    Ok(MaterialModel::Pals(PalsParams {
        bulk_modulus: k,
        shear_modulus: g,
        dilatation_influence: influence("Dilatation Influence Function")?,
        deviatoric_influence: influence("Deviatoric Influence Function")?,
    }))
}

/// `Elastic Partial Volume` (Users Guide §3.3.5): the elastic constants only; it needs
/// `Compute Element-Horizon Intersections` (checked once the bonds exist).
///
/// # Errors
/// Keys the model does not take.
pub fn elastic_partial_volume(
    list: &ParamList,
    k: f64,
    g: f64,
) -> Result<MaterialModel, DeckError> {
    check_keys(list, &[])?;
    Ok(MaterialModel::ElasticPartialVolume(
        ElasticPartialVolumeParams {
            bulk_modulus: k,
            shear_modulus: g,
        },
    ))
}

/// `Linear LPS Partial Volume` (Users Guide §3.3.7; Peridigm `Peridigm_LinearLPSPVMaterial.cpp`):
/// `Use Partial Volume` (default false), `Use Analytic Weighted Volume` (default false) with
/// `Analytic Weighted Volume` (required then), `Verbose`. `Use Partial Centroid` and `Use Improved
/// Quadrature` (other `USE_PV` / `USE_IMPROVED_QUADRATURE` options) are accepted only as false.
///
/// # Errors
/// Keys the model does not take, a missing or non-positive analytic weighted volume, and the
/// unsupported options set to true.
pub fn linear_lps_partial_volume(
    list: &ParamList,
    k: f64,
    g: f64,
) -> Result<MaterialModel, DeckError> {
    check_keys(
        list,
        &[
            "Use Partial Volume",
            "Use Analytic Weighted Volume",
            "Analytic Weighted Volume",
            "Use Partial Centroid",
            "Use Improved Quadrature",
            "Verbose",
        ],
    )?;
    for key in ["Use Partial Centroid", "Use Improved Quadrature"] {
        if list.bool(key)? == Some(true) {
            return Err(DeckError::unsupported(
                list.span_of(key),
                key,
                "not supported: partial centroids and improved quadrature need code that is not in Peridigm's public source (USE_PV / USE_IMPROVED_QUADRATURE builds); set it to false",
            ));
        }
    }
    list.bool("Verbose")?;
    let use_partial_volume = list.bool("Use Partial Volume")?.unwrap_or(false);
    let analytic_weighted_volume = if list.bool("Use Analytic Weighted Volume")?.unwrap_or(false) {
        let m = list.req_f64("Analytic Weighted Volume")?;
        if !(m.is_finite() && m > 0.0) {
            return Err(DeckError::invalid(
                list.span_of("Analytic Weighted Volume"),
                "Analytic Weighted Volume",
                format!("must be a positive number, found {m}"),
            ));
        }
        Some(m)
    } else {
        if list.contains("Analytic Weighted Volume") {
            crate::deck::note_deck_warning(format!(
                "{}: `Analytic Weighted Volume` has no effect without `Use Analytic Weighted \
                 Volume: true` (Peridigm reads it only then)",
                list.span_of("Analytic Weighted Volume")
            ));
        }
        None
    };
    Ok(MaterialModel::LinearLpsPartialVolume(
        LinearLpsPartialVolumeParams {
            bulk_modulus: k,
            shear_modulus: g,
            use_partial_volume,
            analytic_weighted_volume,
        },
    ))
}
