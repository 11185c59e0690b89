//! Deck settings of a `Verlet` solver list (spec §6.2, Users Guide §3.9.2).
use crate::deck::{DeckError, ParamList};

pub(super) const VERLET_KEYS: &[&str] = &[
    "Fixed dt",
    "Safety Factor",
    "Numerical Damping",
    "Output Frequency",
    "Adapt dt",
    "Stable Step Difference",
    "Maximum Bond Difference",
    "Stable Bond Difference",
    "max dt",
    "min dt",
    "dt Reduce Factor",
    "dt Raise Factor",
    "Stop before damage initiation",
    "Stop after damage initiation",
    "Stop after all nodes damaged",
];

/// What the `Verlet` sublist asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerletSettings {
    /// `Fixed dt`, if given.
    pub fixed_dt: Option<f64>,
    /// `Safety Factor`, if given.
    pub safety_factor: Option<f64>,
    /// `Numerical Damping` (DLR fork, default 0).
    pub numerical_damping: f64,
    /// The DLR fork's adaptive step, when `Adapt dt` is true (`super::adaptive_verlet`).
    pub adaptive: Option<super::adaptive_verlet::AdaptiveDeck>,
}

impl VerletSettings {
    /// Reads the sublist.
    ///
    /// # Errors
    /// Unknown keys, non-positive values, a damping outside [0, 1), the DLR fork's damage
    /// stops (`Unsupported`, see `crate::world::dlr_fork`). Both `Fixed dt` and `Safety
    /// Factor` are taken as Peridigm takes them (see [`VerletSettings::time_step`]), with a
    /// warning in `notes`.
    pub fn from_deck(list: &ParamList, notes: &mut Vec<String>) -> Result<Self, DeckError> {
        list.check_keys(VERLET_KEYS)?;
        if list.contains("Output Frequency") {
            // Only `Switch to Verlet` reads it; neither Peridigm's nor the fork's
            // `executeExplicit` does, so the run goes on as there.
            notes.push(format!(
                "warning: {}: \"Output Frequency\" in a Verlet solver list is not read (as in \
                 Peridigm, only a QuasiStatic solver's `Switch to Verlet` list reads it); set \
                 `Output Frequency` in the output list",
                list.span_of("Output Frequency")
            ));
        }
        let adaptive = super::adaptive_verlet::AdaptiveDeck::from_deck(list, notes)?;
        // The DLR fork's own keys (fork `src/core/Peridigm.cpp`, `executeExplicit`).
        for key in &VERLET_KEYS[4..] {
            if list.contains(key)
                && let Some(e) =
                    crate::world::dlr_fork::unsupported("Verlet", key, list.span_of(key))
            {
                return Err(e);
            }
        }
        let numerical_damping = list.f64("Numerical Damping")?.unwrap_or(0.0);
        if !(0.0..1.0).contains(&numerical_damping) {
            return Err(DeckError::invalid(
                list.span_of("Numerical Damping"),
                "Numerical Damping",
                format!("must lie in [0, 1), found {numerical_damping}"),
            ));
        }
        let fixed_dt = list.positive_f64("Fixed dt")?;
        let safety_factor = list.positive_f64("Safety Factor")?;
        if let (Some(dt), Some(f)) = (fixed_dt, safety_factor) {
            // Peridigm multiplies them (Peridigm.cpp executeExplicit: `dt = Fixed dt`, then
            // `dt *= Safety Factor`; spec Appendix A.12), so this runs with that product. A
            // user who tries a "safe" factor on a chosen step gets another step: say so.
            notes.push(format!(
                "warning: {}: both \"Fixed dt\" ({dt:e}) and \"Safety Factor\" ({f}) are given; \
                 as in Peridigm the step is their product, Δt = {:e}; give \"Fixed dt\" alone \
                 for that step, or \"Safety Factor\" alone for a fraction of the stable step",
                list.span_of("Safety Factor"),
                dt * f
            ));
        }
        Ok(VerletSettings {
            fixed_dt,
            safety_factor,
            numerical_damping,
            adaptive,
        })
    }

    /// Δt: the critical step, replaced by `Fixed dt` if given (no stability check), then
    /// multiplied by `Safety Factor` if given, also when `Fixed dt` is given (Peridigm, spec
    /// §6.2, Appendix A.12); [`VerletSettings::from_deck`] warns when a deck gives both.
    pub fn time_step(&self, critical: f64) -> f64 {
        self.fixed_dt.unwrap_or(critical) * self.safety_factor.unwrap_or(1.0)
    }
}
