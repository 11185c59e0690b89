//! The top-level `Multiphysics` key and the checks Peridigm makes of it before it builds a
//! model (`src/core/Peridigm.cpp`, the `Peridigm` constructor), so a multiphysics deck gets
//! Peridigm's verdict: exit 2 where Peridigm rejects it, and exit 3 (not implemented) where
//! Peridigm would run it.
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
//! Running a multiphysics deck is not implemented: Peridigm's `QuasiStatic` solver then solves
//! for 3 + 1 unknowns per point (displacement and the fluid pressure U, its residual the force
//! density and the `Flux_Density` of `Multiphysics Elastic`, `elastic.cxx`
//! `computeInternalForceLinearElasticCoupled` / `computeInternalFluidFlow`, with an
//! automatic-differentiation tangent over the four), and this build's solvers carry three.
use crate::deck::{DeckError, ParamList};
use crate::world::blocks::BlockEntry;

/// Applies Peridigm's checks (see the module docs); `Ok` when the deck has no multiphysics.
///
/// # Errors
/// Exit 2 for what Peridigm rejects, exit 3 for a multiphysics deck Peridigm would run.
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
        return Ok(());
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
    Err(DeckError::unsupported(
        &span,
        "Multiphysics",
        "not implemented: Peridigm solves a multiphysics deck in QuasiStatic with four unknowns per point (displacement and fluid pressure U; residual: the force density and the Flux_Density of `Multiphysics Elastic`; tangent by automatic differentiation over all four), and this build's solvers carry the three displacement unknowns only",
    ))
}
