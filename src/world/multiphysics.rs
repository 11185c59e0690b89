//! The top-level `Multiphysics` key and the checks Peridigm makes of it before it builds a
//! model (`src/core/Peridigm.cpp`, the `Peridigm` constructor), so a multiphysics deck gets
//! Peridigm's verdict: exit 2 where Peridigm rejects it, a run where Peridigm runs it.
//!
//! What Peridigm checks, in its order:
//! * `Multiphysics` together with `Restart`: "Restart for Multiphysics is not implemented yet";
//! * `Multiphysics` is an int, and only 1 (one fluid-pressure degree of freedom per point) is
//!   accepted: "number of requested Multiphysics DoFs cannot be accomodated";
//! * with multiphysics on, every block's material *entry name* must contain `Multiphysics`
//!   ("material model is not multiphysics compatible"); with it off, an entry name containing
//!   `Multiphysics` is an error ("multiphysics must be enabled at the top level of the input
//!   deck"). Peridigm tests the name of the `Materials` entry, not its `Material Model`.
//!
//! A deck that passes them runs: QuasiStatic solves for the displacement and the fluid
//! pressure U (`systems::solver::multiphysics_quasi_static`), the blocks' `Multiphysics
//! Elastic` couples them (`systems::material::multiphysics_elastic`). This build also needs
//! every block's model to be `Multiphysics Elastic` (Peridigm would put another model's
//! three-unknown tangent into the four-unknown matrix), and refuses the fluid-pressure
//! conditions and the model without `Multiphysics: 1` (Peridigm has no fluid-pressure vector
//! then): both exit 3.
use crate::deck::{DeckError, ParamList};
use crate::world::blocks::BlockEntry;

/// Applies Peridigm's checks (see the module docs); `Ok` when the deck has no multiphysics.
///
/// # Errors
/// Exit 2 for what Peridigm rejects, exit 3 for what this build does not run (module docs).
pub fn check(deck: &ParamList, entries: &[BlockEntry]) -> Result<(), DeckError> {
    let Some(param) = deck.get("Multiphysics") else {
        if let Some(e) = entries.iter().find(|e| e.material.contains("Multiphysics")) {
            return Err(DeckError::invalid(
                &e.span,
                "Material",
                format!(
                    "the material entry '{}' has `Multiphysics` in its name, which Peridigm \
                     reserves for multiphysics materials: it rejects the deck (\"multiphysics \
                     must be enabled at the top level of the input deck\"); add \
                     `Multiphysics: 1` at the top level or rename the entry",
                    e.material
                ),
            ));
        }
        return check_without_key(deck, entries);
    };
    let span = param.span.clone();
    if deck.contains("Restart") {
        return Err(DeckError::invalid(
            deck.span_of("Restart"),
            "Restart",
            "Peridigm rejects `Restart` with `Multiphysics` (\"Restart for Multiphysics is not implemented yet\")",
        ));
    }
    let dofs = deck.req_i64("Multiphysics")?;
    if dofs != 1 {
        return Err(DeckError::invalid(
            &span,
            "Multiphysics",
            format!(
                "Peridigm accepts only 1 (one fluid-pressure degree of freedom per point) and rejects {dofs} (\"number of requested Multiphysics DoFs cannot be accomodated\")"
            ),
        ));
    }
    if let Some(e) = entries
        .iter()
        .find(|e| !e.material.contains("Multiphysics"))
    {
        return Err(DeckError::invalid(
            &e.span,
            "Material",
            format!(
                "with `Multiphysics: 1` Peridigm requires every block's material entry name to \
                 contain `Multiphysics` and rejects '{}' (\"material model is not multiphysics \
                 compatible\")",
                e.material
            ),
        ));
    }
    for e in entries {
        if model_of(deck, &e.material)? != Some(MODEL) {
            return Err(DeckError::unsupported(
                &e.span,
                "Multiphysics with a model other than Multiphysics Elastic",
                format!(
                    "the material entry '{}' is not a `Multiphysics Elastic` model; only that \
                     model computes the flux of the fluid-pressure unknown (another model's \
                     three-unknown tangent does not fit Peridigm's four-unknown system)",
                    e.material
                ),
            ));
        }
    }
    Ok(())
}

/// The model name the multiphysics solve needs.
const MODEL: &str = "Multiphysics Elastic";

/// `Material Model` of the `Materials` entry `name`, if the entry and key exist.
fn model_of<'a>(deck: &'a ParamList, name: &str) -> Result<Option<&'a str>, DeckError> {
    let Some(materials) = deck.sublist("Materials")? else {
        return Ok(None);
    };
    match materials.sublist(name)? {
        Some(list) => list.str("Material Model"),
        None => Ok(None),
    }
}

/// Without `Multiphysics: 1`: a block of `Multiphysics Elastic` or a fluid-pressure condition
/// is exit 3 (see the module docs).
fn check_without_key(deck: &ParamList, entries: &[BlockEntry]) -> Result<(), DeckError> {
    for e in entries {
        if model_of(deck, &e.material)? == Some(MODEL) {
            return Err(DeckError::unsupported(
                &e.span,
                "Material Model: Multiphysics Elastic",
                "not implemented without `Multiphysics: 1` at the top level: its force couples \
                 the fluid pressure that only a multiphysics run carries (Peridigm allocates it \
                 only then)",
            ));
        }
    }
    if let Some(bcs) = deck.sublist("Boundary Conditions")? {
        for bc in bcs.sublists() {
            let Some(ty) = bc.str("Type")? else { continue };
            let norm = super::node_sets::normalize(ty);
            for kind in ["Prescribed Fluid Pressure U", "Initial Fluid Pressure U"] {
                if norm == super::node_sets::normalize(kind) {
                    return Err(DeckError::unsupported(
                        bc.span_of("Type"),
                        &format!("Type: {kind}"),
                        "not implemented without `Multiphysics: 1` at the top level: the fluid \
                         pressure it sets exists only in a multiphysics run",
                    ));
                }
            }
        }
    }
    Ok(())
}

impl super::Model {
    /// Whether the run solves for the fluid pressure: the deck has `Multiphysics: 1`, which
    /// [`check`] ties to blocks of `Multiphysics Elastic` only.
    pub fn multiphysics(&self) -> bool {
        self.materials
            .0
            .iter()
            .any(|m| matches!(m, systems::material::MaterialModel::MultiphysicsElastic(_)))
    }
}
