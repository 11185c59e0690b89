//! Deck parameters of `Multiphysics Elastic` (Peridigm
//! `src/materials/Peridigm_MultiphysicsElasticMaterial.cpp`, its constructor): every fluid
//! parameter is a required double there (`params.get<double>`), and so it is here.
use systems::material::MaterialModel;
use systems::material::elastic::ElasticParams;
use systems::material::multiphysics_elastic::MultiphysicsElasticParams;

use super::discretization::quick_grid::finite;
use super::linear_elastic_correspondence::finite as optional_finite;
use crate::deck::{DeckError, ParamList};

/// Keys the model reads besides the common ones (`Multiphysics` is the int upstream's deck
/// repeats in the material list, which the model does not read).
const KEYS: &[&str] = &[
    "Multiphysics",
    "Apply Automatic Differentiation Jacobian",
    "Apply Shear Correction Factor",
    "Thermal Expansion Coefficient",
    "Permeability",
    "Fluid density",
    "Fluid compressibility",
    "Fluid dynamic viscosity",
    "Fluid linear thermal expansion",
    "Fluid Reynolds viscosity temperature effect",
    "Permeability curve inflection damage",
    "Max permeability",
    "Permeability alpha",
];

/// `Multiphysics Elastic` with the bulk and shear moduli `(k, g)` already derived.
///
/// # Errors
/// Unknown keys; a missing or non-finite parameter; `Apply Automatic Differentiation
/// Jacobian: false`, which Peridigm rejects ("Multiphysics Elastic currently supports only AD
/// jacobian"); a viscosity that is not positive (every flow would be infinite or NaN);
/// `Apply Shear Correction Factor: true` is not implemented (exit 3).
pub fn material(list: &ParamList, (k, g): (f64, f64)) -> Result<MaterialModel, DeckError> {
    super::material_params::check_keys(list, KEYS)?;
    if list.i64("Multiphysics")?.is_some_and(|v| v != 1) {
        return Err(DeckError::invalid(
            list.span_of("Multiphysics"),
            "Multiphysics",
            "the material's copy of the top-level key must be 1 (one fluid-pressure unknown per point)",
        ));
    }
    if list.bool("Apply Automatic Differentiation Jacobian")? == Some(false) {
        return Err(DeckError::invalid(
            list.span_of("Apply Automatic Differentiation Jacobian"),
            "Apply Automatic Differentiation Jacobian",
            "Peridigm rejects false (\"Multiphysics Elastic currently supports only AD jacobian\"); remove it or set it to true",
        ));
    }
    if list.bool("Apply Shear Correction Factor")? == Some(true) {
        return Err(DeckError::unsupported(
            list.span_of("Apply Shear Correction Factor"),
            "Apply Shear Correction Factor",
            "not implemented for Multiphysics Elastic (Peridigm's computeShearCorrectionFactor); set it to false",
        ));
    }
    let thermal = optional_finite(list, "Thermal Expansion Coefficient")?;
    let viscosity = finite(list, "Fluid dynamic viscosity")?;
    if viscosity <= 0.0 {
        return Err(DeckError::invalid(
            list.span_of("Fluid dynamic viscosity"),
            "Fluid dynamic viscosity",
            format!("must be positive (every bond flow divides by it), found {viscosity}"),
        ));
    }
    Ok(MaterialModel::MultiphysicsElastic(
        MultiphysicsElasticParams {
            elastic: ElasticParams {
                bulk_modulus: k,
                shear_modulus: g,
                thermal_expansion: thermal.unwrap_or(0.0),
                compute_partial_stress: false,
            },
            thermal_strains: thermal.is_some(),
            permeability: finite(list, "Permeability")?,
            fluid_density: finite(list, "Fluid density")?,
            fluid_compressibility: finite(list, "Fluid compressibility")?,
            fluid_dynamic_viscosity: viscosity,
            fluid_linear_thermal_expansion: finite(list, "Fluid linear thermal expansion")?,
            reynolds_viscosity_temperature_effect: finite(
                list,
                "Fluid Reynolds viscosity temperature effect",
            )?,
            permeability_inflection_damage: finite(list, "Permeability curve inflection damage")?,
            max_permeability: finite(list, "Max permeability")?,
            permeability_alpha: finite(list, "Permeability alpha")?,
        },
    ))
}
