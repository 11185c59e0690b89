//! Deck entries of the DLR fork's stress-based damage models, `Von Mises Stress` and `Johnson
//! Cook` (fork `src/damage/Peridigm_VonMisesStressDamageModel.cpp`,
//! `Peridigm_JohnsonCookDamageModel.cpp`): every parameter their constructors read, with the
//! fork's defaults and the fork's own checks (which end the fork's run, so exit 2 here).
use crate::deck::{DeckError, ParamList, Span};
use systems::damage::DamageModel;
use systems::damage::johnson_cook::JohnsonCookParams;
use systems::damage::von_mises_stress::VonMisesStressParams;
use systems::influence::InfluenceFunction;

/// `Critical Damage To Neglect Material Point`, the fork's default 95 %.
const NEGLECT_POINT_DEFAULT: f64 = 0.95;

fn finite(list: &ParamList, key: &str, v: f64) -> Result<f64, DeckError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(DeckError::invalid(
            list.span_of(key),
            key,
            format!("must be finite, found {v}"),
        ))
    }
}

fn req(list: &ParamList, key: &str) -> Result<f64, DeckError> {
    let v = list.req_f64(key)?;
    finite(list, key, v)
}

fn opt(list: &ParamList, key: &str, default: f64) -> Result<f64, DeckError> {
    match list.f64(key)? {
        Some(v) => finite(list, key, v),
        None => Ok(default),
    }
}

/// A `Von Mises Stress` entry.
///
/// # Errors
/// Unknown keys, a missing or non-positive `Critical Von Mises Stress` (the fork divides by
/// it), `Critical Damage` below `Threshold Damage` (the fork stops: "Threshold Damage cannot be
/// greater than Critical Damage").
pub fn von_mises_stress(list: &ParamList) -> Result<VonMisesStressParams, DeckError> {
    list.check_keys(&[
        "Damage Model",
        "Critical Von Mises Stress",
        "Critical Damage",
        "Threshold Damage",
        "Critical Damage To Neglect Material Point",
        "Damage Weighting",
    ])?;
    let sigma = req(list, "Critical Von Mises Stress")?;
    if sigma <= 0.0 {
        return Err(DeckError::invalid(
            list.span_of("Critical Von Mises Stress"),
            "Critical Von Mises Stress",
            format!(
                "must be positive, found {sigma}: the fork divides the bond stress by it, so a \
                 zero breaks every bond with NaN ratios and a negative one never breaks any"
            ),
        ));
    }
    let critical_damage = opt(list, "Critical Damage", 1.0)?;
    let threshold_damage = opt(list, "Threshold Damage", 0.99)?;
    if critical_damage < threshold_damage {
        return Err(DeckError::invalid(
            list.span_of("Threshold Damage"),
            "Threshold Damage",
            format!(
                "Threshold Damage ({threshold_damage}) cannot be greater than Critical Damage \
                 ({critical_damage}); the DLR fork rejects this too"
            ),
        ));
    }
    Ok(VonMisesStressParams {
        critical_von_mises_stress: sigma,
        critical_damage,
        threshold_damage,
        neglect_point: opt(
            list,
            "Critical Damage To Neglect Material Point",
            NEGLECT_POINT_DEFAULT,
        )?,
        influence: InfluenceFunction::One,
    })
}

/// A `Johnson Cook` entry.
///
/// # Errors
/// Unknown or missing keys (the fork requires `Damage Parameter 1`–`3`, `Critical Damage` and
/// `Threshold Damage`), `Critical Damage` ≥ 1 or `Threshold Damage` ≥ `Critical Damage` (the
/// fork stops on both).
pub fn johnson_cook(list: &ParamList) -> Result<JohnsonCookParams, DeckError> {
    list.check_keys(&[
        "Damage Model",
        "Damage Parameter 1",
        "Damage Parameter 2",
        "Damage Parameter 3",
        "Critical Damage",
        "Threshold Damage",
        "Critical Damage To Neglect Material Point",
        "Damage Weighting",
    ])?;
    let d = [
        req(list, "Damage Parameter 1")?,
        req(list, "Damage Parameter 2")?,
        req(list, "Damage Parameter 3")?,
    ];
    let critical_damage = req(list, "Critical Damage")?;
    if critical_damage >= 1.0 {
        return Err(DeckError::invalid(
            list.span_of("Critical Damage"),
            "Critical Damage",
            format!(
                "must be less than 1.0, found {critical_damage}; the DLR fork rejects this too"
            ),
        ));
    }
    let threshold_damage = req(list, "Threshold Damage")?;
    if critical_damage <= threshold_damage {
        return Err(DeckError::invalid(
            list.span_of("Threshold Damage"),
            "Threshold Damage",
            format!(
                "must be less than Critical Damage ({critical_damage}), found \
                 {threshold_damage}; the DLR fork rejects this too"
            ),
        ));
    }
    Ok(JohnsonCookParams {
        d,
        critical_damage,
        threshold_damage,
        neglect_point: opt(
            list,
            "Critical Damage To Neglect Material Point",
            NEGLECT_POINT_DEFAULT,
        )?,
        influence: InfluenceFunction::One,
    })
}

/// The bond fields a material must compute for a stress-based damage model, and the materials
/// of the fork that do (`Elastic Bond Associated Correspondence` computes the bond von Mises
/// stress only; the plastic ones also the bond plastic strain and triaxiality).
fn needs(model: &DamageModel) -> Option<(&'static str, &'static str, &'static [&'static str])> {
    const VM: &[&str] = &[
        "Elastic Bond Associated Correspondence",
        "User Bond Associated Correspondence",
        "Elastic Plastic Bond Associated Correspondence",
        "Isotropic Hardening Bond Associated Correspondence",
    ];
    const JC: &[&str] = &[
        "Elastic Plastic Bond Associated Correspondence",
        "Isotropic Hardening Bond Associated Correspondence",
    ];
    match model {
        DamageModel::VonMisesStress(_) => Some(("Von Mises Stress", "Bond_Von_Mises_Stress", VM)),
        DamageModel::JohnsonCook(_) => Some((
            "Johnson Cook",
            "Bond_Equivalent_Plastic_Strain and Bond_Stress_Triaxiality",
            JC,
        )),
        _ => None,
    }
}

/// A `warning:` when a stress-based damage model sits on a material that does not compute the
/// bond fields it reads: the fork runs such a deck, and no bond of the block ever breaks.
///
/// # Errors
/// The material list's `Material Model` is not a string.
pub fn material_warning(
    model: &DamageModel,
    material: &ParamList,
    span: &Span,
    block: &str,
) -> Result<Option<String>, DeckError> {
    let Some((name, fields, providers)) = needs(model) else {
        return Ok(None);
    };
    let material_model = material.str("Material Model")?.unwrap_or("");
    if providers.contains(&material_model) {
        return Ok(None);
    }
    Ok(Some(format!(
        "warning: {span}: damage model \"{name}\" reads {fields}, which only {} compute; \
         {block} uses \"{material_model}\", so, as in the DLR fork, no bond of it ever breaks",
        providers.join(", ")
    )))
}
