//! Deck parameters of `Diffusion` (Peridigm `src/materials/Peridigm_DiffusionMaterial.cpp`)
//! and the rule that ties its blocks to the `ImplicitDiffusion` solver.
use systems::material::MaterialModel;
use systems::material::diffusion::DiffusionParams;

use crate::deck::{DeckError, ParamList};

/// `Diffusion`: `Coefficient` (required, as upstream's `params.get<double>`) and `Use Improved
/// Quadrature` (default false). The model has no density (its blocks carry no mass).
///
/// # Errors
/// Unknown keys, a missing or non-finite `Coefficient`; `Use Improved Quadrature: true` is
/// unsupported (exit 3): Peridigm computes those weights with its `nonlocalDiffusionQuad`
/// class, built only with `USE_IMPROVED_QUADRATURE` (a default build stops with "Improved
/// quadrature not available"), and that class's source is not available to reproduce.
pub fn diffusion(list: &ParamList) -> Result<(MaterialModel, f64), DeckError> {
    list.check_keys(&["Material Model", "Coefficient", "Use Improved Quadrature"])?;
    let coefficient = list.req_f64("Coefficient")?;
    if !coefficient.is_finite() {
        return Err(DeckError::invalid(
            list.span_of("Coefficient"),
            "Coefficient",
            format!("must be finite, found {coefficient}"),
        ));
    }
    if list.bool("Use Improved Quadrature")? == Some(true) {
        return Err(DeckError::unsupported(
            list.span_of("Use Improved Quadrature"),
            "Use Improved Quadrature",
            "not implemented: Peridigm's quadrature weights come from its nonlocalDiffusionQuad \
             class, compiled only with USE_IMPROVED_QUADRATURE (a default Peridigm build stops \
             with \"Improved quadrature not available\"); set it to false",
        ));
    }
    Ok((
        MaterialModel::Diffusion(DiffusionParams { coefficient }),
        0.0,
    ))
}
