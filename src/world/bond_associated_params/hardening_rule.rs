//! `Hardening Rule` and `Hardening Parameters` of `Isotropic Hardening Bond Associated
//! Correspondence` (Peridigm
//! `Peridigm_IsotropicHardeningPlasticBondAssociatedCorrespondenceMaterial.cpp`, constructor).
//!
//! Peridigm reads the string `Hardening Rule` and the sublist `Hardening Parameters` (both
//! required: Teuchos throws on a missing one) and, from the sublist, the doubles of the rule:
//! `Power-law` takes `Yield Stress`, `Hardening Characteristic Strain` and `Hardening
//! Exponent`; `Saturation type exponential` takes `Initial Yield Stress`, `Saturated Yield
//! Stress`, `Exponential Constant` and `Linear Constant`. Any other rule name throws
//! ("Unrecognized hardening rule type"). All are exit 2 here, saying Peridigm rejects them too.
//!
//! Beyond Peridigm, values that would make the return mapping meaningless are exit 2: a yield
//! stress (σ_Y, σ₀) that is not positive (nothing would carry a deviatoric stress, or it
//! would flip sign) and a characteristic strain ε₀ that is not positive (σ_y divides by it,
//! and (1 + ε̄ᵖ/ε₀) turns negative: NaN); every value must be finite. A key of the other rule
//! in the sublist is accepted with a `warning:` (Peridigm ignores it).
use systems::material::hardening_rules::HardeningRule;

use crate::deck::{DeckError, ParamList};

/// The model's name.
pub const MODEL: &str = "Isotropic Hardening Bond Associated Correspondence";
/// The keys the model reads from its material list.
pub const KEYS: &[&str] = &["Hardening Rule", "Hardening Parameters"];

const POWER_LAW: &str = "Power-law";
const SATURATION: &str = "Saturation type exponential";
const POWER_LAW_KEYS: &[&str] = &[
    "Yield Stress",
    "Hardening Characteristic Strain",
    "Hardening Exponent",
];
const SATURATION_KEYS: &[&str] = &[
    "Initial Yield Stress",
    "Saturated Yield Stress",
    "Exponential Constant",
    "Linear Constant",
];

/// The rule's name and its `Hardening Parameters`.
fn rule_and_parameters(list: &ParamList) -> Result<(&'static str, &ParamList), DeckError> {
    let rule = list
        .choice("Hardening Rule", "hardening rule", &[POWER_LAW, SATURATION])
        .map_err(|e| match e {
            DeckError::UnknownName {
                span, name, valid, ..
            } => DeckError::invalid(
                &span,
                "Hardening Rule",
                format!(
                    "unrecognized hardening rule \"{name}\"; it must be one of {} (Peridigm rejects it too)",
                    valid
                        .iter()
                        .map(|v| format!("\"{v}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ),
            e => e,
        })?
        .ok_or_else(|| missing(list, "Hardening Rule"))?;
    let params = list
        .sublist("Hardening Parameters")?
        .ok_or_else(|| missing(list, "Hardening Parameters"))?;
    let all: Vec<&str> = POWER_LAW_KEYS
        .iter()
        .chain(SATURATION_KEYS)
        .copied()
        .collect();
    params.check_keys(&all)?;
    Ok((rule, params))
}

/// A required key that is absent from `list` (Peridigm's `get` and `sublist` throw).
fn missing(list: &ParamList, key: &str) -> DeckError {
    DeckError::invalid(
        &list.span,
        key,
        format!(
            "{MODEL} needs \"{key}\" in \"{}\" (Peridigm rejects the deck without it too)",
            list.path
        ),
    )
}

/// A required finite double of the rule (Peridigm throws on a missing one), positive where
/// `positive` says so.
fn value(params: &ParamList, key: &str, positive: bool) -> Result<f64, DeckError> {
    let v = params.f64(key)?.ok_or_else(|| missing(params, key))?;
    if !v.is_finite() || (positive && v <= 0.0) {
        let need = if positive { "positive" } else { "finite" };
        return Err(DeckError::invalid(
            params.span_of(key),
            key,
            format!("must be {need}, found {v}"),
        ));
    }
    Ok(v)
}

/// The hardening rule of the model's material list.
///
/// # Errors
/// A missing or unknown `Hardening Rule`, a missing `Hardening Parameters` or rule parameter
/// (Peridigm rejects these too), an unknown key in the sublist, a non-finite value, a
/// non-positive yield stress or characteristic strain.
pub fn hardening_rule(list: &ParamList) -> Result<HardeningRule, DeckError> {
    let (rule, params) = rule_and_parameters(list)?;
    Ok(if rule == POWER_LAW {
        HardeningRule::PowerLaw {
            yield_stress: value(params, "Yield Stress", true)?,
            characteristic_strain: value(params, "Hardening Characteristic Strain", true)?,
            exponent: value(params, "Hardening Exponent", false)?,
        }
    } else {
        HardeningRule::SaturationExponential {
            initial_yield_stress: value(params, "Initial Yield Stress", true)?,
            saturated_yield_stress: value(params, "Saturated Yield Stress", false)?,
            exponential_constant: value(params, "Exponential Constant", false)?,
            linear_constant: value(params, "Linear Constant", false)?,
        }
    })
}

/// A `warning:` for every key of the other rule in `Hardening Parameters` of a material list
/// of this model (Peridigm never reads it). Nothing for other lists or malformed ones (their
/// errors come from [`hardening_rule`]).
pub fn warnings(list: &ParamList) -> Vec<String> {
    if !list
        .str("Material Model")
        .ok()
        .flatten()
        .is_some_and(|m| m.eq_ignore_ascii_case(MODEL))
    {
        return Vec::new();
    }
    let Ok((rule, params)) = rule_and_parameters(list) else {
        return Vec::new();
    };
    let (other, other_keys) = if rule == POWER_LAW {
        (SATURATION, SATURATION_KEYS)
    } else {
        (POWER_LAW, POWER_LAW_KEYS)
    };
    other_keys
        .iter()
        .filter(|k| params.contains(k))
        .map(|k| {
            format!(
                "warning: {}: `{k}` belongs to the \"{other}\" hardening rule and has no effect with \"{rule}\" (Peridigm ignores it); accepted as Peridigm accepts it",
                params.span_of(k)
            )
        })
        .collect()
}
