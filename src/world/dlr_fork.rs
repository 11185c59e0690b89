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
pub const NOT_IMPLEMENTED: &[(&str, &str, &str)] = &[
    (
        "Material Model",
        "FEM Elastic Material",
        "PeriHub/Peridigm src/materials/fem/FEM_ElasticMaterial.cpp couples finite elements on \
         the mesh's element connectivity to peridynamics; this build has no finite-element \
         discretisation",
    ),
    (
        "Material Model",
        "Thermal Elastic",
        "PeriHub/Peridigm Peridigm_ThermalElasticMaterial.cpp is LPS with thermal dilatation \
         coupled to a peridynamic heat-flow equation (`Thermal Conductivity`, `Specific Heat`, \
         optional `Fluid Temperature`/`Convection Constant`), with temperature as a solved \
         field, which this build's mechanical solvers do not carry",
    ),
    ("Verlet", "Stop before damage initiation", STOPS),
    ("Verlet", "Stop after damage initiation", STOPS),
    ("Verlet", "Stop after all nodes damaged", STOPS),
    (
        "Output Variables",
        "Damage_Model_Data",
        CRITICAL_ENERGY_FIELDS,
    ),
];

/// Output and discretization keys of the fork: (list, key, why). Checked before the list's
/// keys, so that a deck with them stops at exit 3 rather than at the output list's exit 2
/// (Peridigm validates that list) or a discretization warning.
pub const FORK_KEYS: &[(&str, &str, &str)] = &[
    (
        "Output",
        "Write After Damage",
        "the fork's output manager (Peridigm_OutputManager_ExodusII.cpp) writes a frame only \
         once damage exists when it is true; not ported (false, the default, is accepted)",
    ),
    (
        "Discretization",
        "Input FEM Topology File",
        "the fork's Text File discretization adds one point per finite element of that file \
         (its nodes' mean position, angle and volume, a horizon of 1.01 × its largest node \
         distance) for the FEM-coupled materials, which this build does not have",
    ),
];

/// The exit-3 error for a fork key of `list_kind` (`Output`, `Discretization`) that `list`
/// sets, if any (`Write After Damage: false` is the default and accepted).
pub fn unsupported_key(list_kind: &str, list: &crate::deck::ParamList) -> Result<(), DeckError> {
    for (kind, key, reason) in FORK_KEYS.iter().filter(|(k, _, _)| *k == list_kind) {
        if !list.contains(key) || (*key == "Write After Damage" && list.bool(key)? == Some(false)) {
            continue;
        }
        return Err(DeckError::unsupported(
            list.span_of(key),
            &format!("{kind}: {key}"),
            format!("DLR fork feature, not implemented: {reason}"),
        ));
    }
    Ok(())
}

/// Why the fork's Critical Energy working fields are not output variables here.
const CRITICAL_ENERGY_FIELDS: &str = "a working field of the fork's Critical Energy models \
     (θ, K, G per point; bonds broken in the step; points cut loose by Critical Energy \
     Correspondence); this build keeps no such field";

/// Why the fork's damage stops are not here.
const STOPS: &str = "the fork ends the Verlet loop at the first damaged point (before or after \
     writing that step) or once every point is damaged, judged from correspondence blocks' \
     damage of the step before; not ported yet";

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
