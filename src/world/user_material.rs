//! Deck keys of `User Correspondence` (DLR's Peridigm fork, PeriHub/Peridigm:
//! `src/materials/Peridigm_UserCorrespondenceMaterial.cpp`), the library holding its routine,
//! and the fork's other material names this build does not have.
//!
//! The fork links the routine into its executable (CMake: `libabaqus.so` from
//! `USER_LIBRARY_DIRS`); this build loads it when the deck is read, from the material's
//! `User Library` (a path, relative to the current directory like mesh files) or, when the
//! deck does not name one (the fork's decks never do), from the environment variable
//! `PERIDIGM_USER_LIBRARY`. The routine is the Fortran `SUBROUTINE UMAT` (symbol `umat_`,
//! see `systems::material::user_routine`).
use std::path::PathBuf;

use systems::material::MaterialModel;
use systems::material::correspondence::{CorrespondenceLaw, CorrespondenceParams};
use systems::material::user_correspondence::UserCorrespondenceParams;
use systems::material::user_routine;

use crate::deck::{DeckError, ParamList};

/// The environment variable naming the library when the deck does not.
pub const LIBRARY_VARIABLE: &str = "PERIDIGM_USER_LIBRARY";

/// The deck key naming the library (this build's; the fork links the routine instead).
pub const LIBRARY_KEY: &str = "User Library";

const MODEL: &str = "User Correspondence";

/// Keys of `User Correspondence` besides `Prop_1` … (the fork reads these; `User Library`
/// is this build's).
const KEYS: &[&str] = &[
    "Material Model",
    "Density",
    "Bulk Modulus",
    "Shear Modulus",
    "Young's Modulus",
    "Poisson's Ratio",
    "Hourglass Coefficient",
    "Stabilizaton Type",
    "Plane Strain",
    "Plane Stress",
    "Thermal Expansion Coefficient",
    "Number of Properties",
    "Number of State Vars",
    LIBRARY_KEY,
];

/// The `k` of a `Prop_k` key (k ≥ 1), ASCII case-insensitive as Peridigm's lists are here.
pub(crate) fn prop_index(name: &str) -> Option<usize> {
    let (head, digits) = name.split_at_checked(5)?;
    if !head.eq_ignore_ascii_case("Prop_") || digits.is_empty() {
        return None;
    }
    if !digits.bytes().all(|b| b.is_ascii_digit()) || digits.starts_with('0') {
        return None;
    }
    digits.parse().ok()
}

/// The library named by the deck or by [`LIBRARY_VARIABLE`], and where to point a message.
fn library(list: &ParamList) -> Result<PathBuf, DeckError> {
    if let Some(path) = list.str(LIBRARY_KEY)? {
        if path.trim().is_empty() {
            return Err(DeckError::invalid(
                list.span_of(LIBRARY_KEY),
                LIBRARY_KEY,
                "is empty; give the path of the shared library with the UMAT routine",
            ));
        }
        return Ok(PathBuf::from(path));
    }
    match std::env::var_os(LIBRARY_VARIABLE) {
        Some(path) if !path.is_empty() => Ok(PathBuf::from(path)),
        _ => Err(DeckError::invalid(
            list.span_of("Material Model"),
            LIBRARY_KEY,
            format!(
                "User Correspondence calls a user routine (Fortran `SUBROUTINE UMAT`, symbol \
                 `{}`) from a shared library: name it with `{LIBRARY_KEY}` in this material or \
                 with the environment variable {LIBRARY_VARIABLE} (Peridigm's fork links it into \
                 the executable at build time instead)",
                user_routine::UMAT_SYMBOL
            ),
        )),
    }
}

/// `User Correspondence`: `Number of Properties` N ≥ 1 with `Prop_1` … `Prop_N` (required, as
/// the fork's `params.get<double>` requires them), optional `Number of State Vars` ≥ 1, the
/// elastic constants of the correspondence base class (critical time step), and the library.
///
/// # Errors
/// Keys the model does not take, N < 1 or a missing `Prop_k` (the fork terminates on both),
/// `Plane Strain`/`Plane Stress` (exit 3), a bad `Stabilizaton Type`, no library, a library that
/// cannot be loaded or lacks the routine.
pub fn user_correspondence(
    list: &ParamList,
    (k, g): (f64, f64),
) -> Result<MaterialModel, DeckError> {
    let mut allowed: Vec<&str> = KEYS.to_vec();
    allowed.extend(
        list.entries()
            .iter()
            .map(|p| p.name.as_str())
            .filter(|n| prop_index(n).is_some()),
    );
    list.check_keys(&allowed)?;
    for key in ["Plane Strain", "Plane Stress"] {
        if list.bool(key)? == Some(true) {
            return Err(DeckError::unsupported(
                list.span_of(key),
                &format!("{MODEL}: {key}"),
                "the fork passes planar user routines the six-component 3-D arrays with NTENS = 3 or 4, so a planar routine would read the wrong components; only 3-D User Correspondence is implemented",
            ));
        }
    }
    let nprops = list.req_i64("Number of Properties")?;
    if nprops < 1 {
        return Err(DeckError::invalid(
            list.span_of("Number of Properties"),
            "Number of Properties",
            format!(
                "must be at least 1, found {nprops} (Peridigm's fork rejects it too: \"The number properties must be greater than zero\")"
            ),
        ));
    }
    let props = (1..=nprops)
        .map(|i| list.req_f64(&format!("Prop_{i}")))
        .collect::<Result<Vec<f64>, DeckError>>()?;
    let state_vars = match list.i64("Number of State Vars")? {
        None => 0,
        Some(n) if n >= 1 => n as usize,
        Some(n) => {
            return Err(DeckError::invalid(
                list.span_of("Number of State Vars"),
                "Number of State Vars",
                format!(
                    "must be at least 1 when given, found {n} (Peridigm's fork rejects it too: \"The number of state variables must be greater than zero\")"
                ),
            ));
        }
    };
    let path = library(list)?;
    let routine = user_routine::load(&path).map_err(|e| {
        let key_span = if list.contains(LIBRARY_KEY) {
            list.span_of(LIBRARY_KEY)
        } else {
            list.span_of("Material Model")
        };
        DeckError::invalid(key_span, LIBRARY_KEY, e)
    })?;
    // The fork's correspondence base class applies the coefficient only with a `Stabilizaton
    // Type` (`Peridigm_CorrespondenceMaterial.cpp`); without one it is 0.
    let (hourglass_coefficient, stabilization) =
        super::correspondence_stabilization::of_model(list, (k, g))?.unwrap_or((0.0, None));
    Ok(MaterialModel::Correspondence(CorrespondenceParams {
        bulk_modulus: k,
        shear_modulus: g,
        hourglass_coefficient,
        stabilization,
        law: CorrespondenceLaw::User(UserCorrespondenceParams {
            routine,
            props: Box::leak(props.into_boxed_slice()),
            state_vars,
            name: Box::leak(list.name.clone().into_boxed_str()),
        }),
    }))
}

/// `warning:` lines for what the fork accepts but never reads: `Prop_k` beyond `Number of
/// Properties`, and `Hourglass Coefficient` (no `Stabilizaton Type`).
pub fn warnings(list: &ParamList) -> Vec<String> {
    let model = list.str("Material Model").ok().flatten().unwrap_or("");
    if !model.eq_ignore_ascii_case(MODEL) {
        return Vec::new();
    }
    let mut out = Vec::new();
    let nprops = list.i64("Number of Properties").ok().flatten().unwrap_or(0);
    for p in list.entries() {
        if let Some(k) = prop_index(&p.name)
            && k as i64 > nprops
        {
            out.push(format!(
                "warning: {}: `{}` is not passed to the user routine: `Number of Properties` is {nprops}, and the fork reads Prop_1 … Prop_{nprops} only; accepted as Peridigm accepts it",
                p.span, p.name
            ));
        }
    }
    if list.contains("Hourglass Coefficient") && !list.contains("Stabilizaton Type") {
        out.push(format!(
            "warning: {}: `Hourglass Coefficient` has no effect on User Correspondence (the fork applies it only with a `Stabilizaton Type`); accepted as Peridigm accepts it",
            list.span_of("Hourglass Coefficient")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prop_keys() {
        assert_eq!(prop_index("Prop_1"), Some(1));
        assert_eq!(prop_index("prop_12"), Some(12));
        for bad in ["Prop_", "Prop_0", "Prop_01", "Prop_x", "Props_1", "Pro"] {
            assert_eq!(prop_index(bad), None, "{bad}");
        }
    }
}
