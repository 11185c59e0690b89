//! Deck keys of `Linear Elastic Correspondence` (DLR's Peridigm fork, PeriHub/Peridigm
//! `Peridigm_ElasticLinearCorrespondenceMaterial.cpp`, `Peridigm_Material.cpp`
//! `getStiffnessmatrix`, `Peridigm_CorrespondenceMaterial.cpp`); the law itself is
//! `systems::material::linear_elastic_correspondence`.
use systems::material::MaterialModel;
use systems::material::correspondence::{CorrespondenceLaw, CorrespondenceParams};
use systems::material::linear_elastic_correspondence::{
    LinearElasticCorrespondenceParams, Stabilization, Stiffness, isotropic_stiffness,
};

use crate::deck::{DeckError, ParamList};

/// The stiffness entries the fork reads, upper triangle.
pub const STIFFNESS_KEYS: [&str; 21] = [
    "C11", "C12", "C13", "C14", "C15", "C16", "C22", "C23", "C24", "C25", "C26", "C33", "C34",
    "C35", "C36", "C44", "C45", "C46", "C55", "C56", "C66",
];

/// Keys of the model besides the stiffness entries.
const KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Hourglass Coefficient",
    "Stabilizaton Type",
    "Material Symmetry",
    "Plane Strain",
    "Plane Stress",
    "Hencky Strain",
    "Incremental",
    "Thickness",
    "Finite Difference Probe Length",
    "Apply Automatic Differentiation Jacobian",
    "Tension pressure separation for damage model",
];

/// `key` as a finite double, if present (shared with `critical_energy_correspondence`).
pub(crate) fn finite(list: &ParamList, key: &str) -> Result<Option<f64>, DeckError> {
    match list.f64(key)? {
        Some(v) if !v.is_finite() => Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be finite, found {v}"),
        )),
        v => Ok(v),
    }
}

/// The material of a `Linear Elastic Correspondence` block with isotropic constants (K, G)
/// (required, as the fork's base class requires two of them).
///
/// # Errors
/// Unknown keys, a `Material Symmetry` or `Stabilizaton Type` the fork does not know, a
/// missing `C11`/`C44` of `Isotropic` symmetry, or options this build does not implement
/// (`Unsupported`).
pub fn material(list: &ParamList, (k, g): (f64, f64)) -> Result<MaterialModel, DeckError> {
    let mut keys: Vec<&str> = KEYS.to_vec();
    keys.extend(STIFFNESS_KEYS);
    list.check_keys(&keys)?;
    for key in [
        "Plane Strain",
        "Plane Stress",
        "Hencky Strain",
        "Incremental",
    ] {
        if list.bool(key)? == Some(true) {
            return Err(DeckError::unsupported(
                list.span_of(key),
                &format!("Linear Elastic Correspondence: {key}"),
                "only the three-dimensional Green-Lagrange form of the fork's model is implemented",
            ));
        }
    }
    let stiffness = stiffness(list, (k, g))?;
    // The fork reads `Hourglass Coefficient` only with a `Stabilizaton Type`; its default is
    // `Global Stiffness` with coefficient 0.
    let (stabilization, coefficient) = super::correspondence_stabilization::choice(list)?
        .unwrap_or((Stabilization::GlobalStiffness, 0.0));
    let bond_based = if stabilization == Stabilization::BondBased {
        coefficient
    } else {
        0.0
    };
    let law = CorrespondenceLaw::LinearElastic(LinearElasticCorrespondenceParams {
        stiffness: Stiffness::from_full(&stiffness),
        stabilization,
        global_stiffness_coefficient: if stabilization == Stabilization::BondBased {
            0.0
        } else {
            coefficient
        },
    });
    Ok(MaterialModel::Correspondence(CorrespondenceParams {
        bulk_modulus: k,
        shear_modulus: g,
        hourglass_coefficient: bond_based,
        stabilization: None,
        law,
    }))
}

/// The material-frame stiffness of `Material Symmetry` (`Peridigm_Material.cpp`
/// `getStiffnessmatrix`), shared with `Anisotropic Elastic Bond Associated Correspondence`:
/// the engineering constants (k, g) without one, `C11`/`C44` for `Isotropic`, the upper
/// triangle `C11` … `C66` (a missing entry 0) for `Anisotropic`.
///
/// # Errors
/// A `Material Symmetry` the fork does not know, a missing `C11`/`C44` of `Isotropic`
/// symmetry, a non-finite entry or a non-positive diagonal.
pub fn stiffness(list: &ParamList, (k, g): (f64, f64)) -> Result<[[f64; 6]; 6], DeckError> {
    let symmetry = list.choice(
        "Material Symmetry",
        "material symmetry",
        &["Isotropic", "Anisotropic"],
    )?;
    let stiffness = match symmetry {
        None => isotropic_stiffness(k, g),
        Some("Isotropic") => {
            // `Peridigm_CorrespondenceMaterial.cpp`: C11 and C44, C12 = C11 − 2 C44.
            let need = |key: &str| {
                finite(list, key)?.ok_or_else(|| DeckError::MissingKey {
                    span: list.span.clone(),
                    key: key.into(),
                    list_path: list.path.clone(),
                })
            };
            let (c11, c44) = (need("C11")?, need("C44")?);
            let c12 = c11 - 2.0 * c44;
            let mut c = [[0.0; 6]; 6];
            for (i, row) in c.iter_mut().enumerate().take(3) {
                for (j, v) in row.iter_mut().enumerate().take(3) {
                    *v = if i == j { c11 } else { c12 };
                }
            }
            for (i, row) in c.iter_mut().enumerate().skip(3) {
                row[i] = c44;
            }
            c
        }
        Some(_) => {
            // `getStiffnessmatrix`: the upper triangle, a missing entry 0, mirrored.
            let mut upper = [0.0; 21];
            for (v, key) in upper.iter_mut().zip(STIFFNESS_KEYS) {
                *v = finite(list, key)?.unwrap_or(0.0);
            }
            Stiffness(upper).full()
        }
    };
    if (0..6).any(|i| stiffness[i][i] <= 0.0) {
        return Err(DeckError::invalid(
            list.span_of("Material Symmetry"),
            "Material Symmetry",
            "the stiffness needs positive diagonal entries C11, C22, …, C66",
        ));
    }
    Ok(stiffness)
}
