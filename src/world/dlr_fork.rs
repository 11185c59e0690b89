//! Keywords of DLR's Peridigm fork (`PeriHub/Peridigm`) that this build does not implement:
//! each stops the run with exit 3, "DLR fork feature, not implemented", and the reason, rather
//! than the "unknown keyword" of exit 2 (issue 23, item 6). The audit behind the table compares
//! the fork's factories (`src/materials/Peridigm_MaterialFactory.cpp`,
//! `src/damage/Peridigm_DamageModelFactory.cpp`, `src/core/Peridigm.cpp` `execute`,
//! `src/io/Peridigm_BoundaryAndInitialConditionManager.cpp`,
//! `src/compute/compute_includes.hpp`) with this build; docs/FEATURES.md "DLR fork keywords"
//! lists the decision for every keyword.
use crate::deck::{DeckError, Span};

/// (where the name appears, the fork keyword, why it is not implemented).
pub const NOT_IMPLEMENTED: &[(&str, &str, &str)] = &[(
    "Damage Model",
    "Critical Energy Correspondence",
    "the fork's energy-release damage for correspondence materials \
     (Peridigm_EnergyReleaseDamageCorrepondenceModel.cpp) integrates bond energies from the \
     correspondence stress with the Wan et al. hourglass term and a detached-node search; \
     it is not ported yet",
)];

/// The exit-3 error for a fork keyword this build does not implement, if `name` is one of
/// them in the context `what` (`Damage Model`, `Material Model`, …).
pub fn unsupported(what: &str, name: &str, span: &Span) -> Option<DeckError> {
    NOT_IMPLEMENTED
        .iter()
        .find(|(w, n, _)| *w == what && *n == name)
        .map(|(w, n, reason)| {
            DeckError::unsupported(
                span,
                &format!("{w}: {n}"),
                format!("DLR fork feature, not implemented: {reason}"),
            )
        })
}
