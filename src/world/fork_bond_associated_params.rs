//! Deck keys of the DLR fork's two bond-associated models beyond Sandia's: `Anisotropic
//! Elastic Bond Associated Correspondence` (PeriHub/Peridigm
//! `Peridigm_AnisotropicElasticBondAssociatedCorrespondenceMaterial.cpp`) and `User Bond
//! Associated Correspondence` (`Peridigm_UserBondAssociatedCorrespondenceMaterial.cpp`). Both
//! derive from `BondAssociatedCorrespondenceMaterial`, so they share its keys and checks
//! ([`super::bond_associated_params`]); the laws are
//! `systems::material::anisotropic_elastic_bond_associated_correspondence` and
//! `systems::material::user_bond_associated_correspondence`.
//!
//! The anisotropic model reads the stiffness as `Linear Elastic Correspondence` does
//! (`getStiffnessmatrix`: `Material Symmetry`, `C11` … `C66`, or the engineering constants)
//! and `Plane Strain`/`Plane Stress` (its planar stress code, not implemented here: exit 3).
//! The fork's factory as stored does not list either name, but PeriHub writes them and the
//! classes exist, so both are accepted. `User Bond Associated Correspondence` reads no
//! parameter of its own: the `User Correspondence` keys a deck may carry over (`Number of
//! Properties`, `Prop_k`, `Number of State Vars`) are accepted with a warning, as the fork
//! ignores them. `Stabilizaton Type`, which the bond-associated base class never reads, is
//! accepted with a warning on both.
use systems::material::MaterialModel;
use systems::material::bond_associated_kinematics::{BondAssociatedLaw, BondAssociatedParams};
use systems::material::linear_elastic_correspondence::Stiffness;

use super::bond_associated_params::{BOND_ASSOCIATED_KEYS, accuracy_order};
use crate::deck::{DeckError, ParamList};

/// The anisotropic model's name.
pub const ANISOTROPIC: &str = "Anisotropic Elastic Bond Associated Correspondence";
/// The user model's name.
pub const USER: &str = "User Bond Associated Correspondence";

/// `User Correspondence` keys the user model accepts and ignores (besides `Prop_k`).
const USER_KEYS: &[&str] = &["Number of Properties", "Number of State Vars"];

/// The keys of `model` (one of the two): the bond-associated keys without `Yield Stress`, and
/// the model's own.
fn keys<'a>(list: &'a ParamList, model: &str) -> Vec<&'a str> {
    let mut keys: Vec<&str> = BOND_ASSOCIATED_KEYS
        .iter()
        .copied()
        .filter(|k| *k != "Yield Stress")
        .collect();
    keys.push("Stabilizaton Type");
    if model == ANISOTROPIC {
        keys.push("Material Symmetry");
        keys.extend(super::linear_elastic_correspondence::STIFFNESS_KEYS);
    } else {
        keys.extend(USER_KEYS);
        keys.extend(
            list.entries()
                .iter()
                .map(|p| p.name.as_str())
                .filter(|n| super::user_material::prop_index(n).is_some()),
        );
    }
    keys
}

/// The material of an `Anisotropic Elastic Bond Associated Correspondence` or `User Bond
/// Associated Correspondence` block with bulk and shear moduli `(k, g)` (the base class reads
/// them for the time step and, for the user model, the stress).
///
/// # Errors
/// Unknown keys, the base class's rejected keys and order, the stiffness's errors
/// ([`super::linear_elastic_correspondence::stiffness`]), `Plane Strain`/`Plane Stress` true
/// (exit 3 on the anisotropic model, whose fork code has a planar form; exit 2 on the user
/// model, which is three-dimensional as every bond-associated model).
pub fn fork_bond_associated_model(
    list: &ParamList,
    model: &str,
    (k, g): (f64, f64),
) -> Result<MaterialModel, DeckError> {
    list.check_keys(&keys(list, model))?;
    let accuracy_order = accuracy_order(list, model)?;
    for key in ["Plane Strain", "Plane Stress"] {
        if list.bool(key)? != Some(true) {
            continue;
        }
        return Err(if model == ANISOTROPIC {
            DeckError::unsupported(
                list.span_of(key),
                &format!("{model}: {key}"),
                "the fork's planar stress code (its `m_type` 1 and 2) is not implemented; only the three-dimensional model is",
            )
        } else {
            DeckError::invalid(
                list.span_of(key),
                key,
                format!("{model} is three-dimensional only; remove it"),
            )
        });
    }
    let law = if model == ANISOTROPIC {
        let c = super::linear_elastic_correspondence::stiffness(list, (k, g))?;
        BondAssociatedLaw::AnisotropicElastic(Stiffness::from_full(&c))
    } else {
        BondAssociatedLaw::User
    };
    Ok(MaterialModel::BondAssociatedCorrespondence(
        BondAssociatedParams {
            bulk_modulus: k,
            shear_modulus: g,
            accuracy_order,
            law,
        },
    ))
}

/// `warning:` lines for the keys the two models accept but never read.
pub fn warnings(list: &ParamList) -> Vec<String> {
    let model = list.str("Material Model").ok().flatten().unwrap_or("");
    if model != ANISOTROPIC && model != USER {
        return Vec::new();
    }
    list.entries()
        .iter()
        .filter(|p| {
            p.name.eq_ignore_ascii_case("Stabilizaton Type")
                || (model == USER
                    && (USER_KEYS.iter().any(|k| k.eq_ignore_ascii_case(&p.name))
                        || super::user_material::prop_index(&p.name).is_some()))
        })
        .map(|p| {
            format!(
                "warning: {}: `{}` has no effect on {model} (the fork's class never reads it{}); accepted as the fork accepts it",
                p.span,
                p.name,
                if model == USER {
                    ": it calls no user routine and updates the stress with the built-in elastic law"
                } else {
                    ""
                }
            )
        })
        .collect()
}
