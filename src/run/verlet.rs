//! Deck settings of a `Verlet` solver list (spec §6.2, Users Guide §3.9.2).
use crate::deck::{DeckError, ParamList};

const VERLET_KEYS: &[&str] = &[
    "Fixed dt",
    "Safety Factor",
    "Numerical Damping",
    "Output Frequency",
    "Stable Step Difference",
    "Maximum Bond Difference",
    "Stable Bond Difference",
    "max dt",
    "min dt",
    "dt Reduce Factor",
    "dt Raise Factor",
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
}

impl VerletSettings {
    /// Reads the sublist.
    ///
    /// # Errors
    /// Unknown keys, non-positive values, a damping outside [0, 1), keys of the DLR fork's
    /// adaptive time step (issue 11 territory, `Unsupported`). Both `Fixed dt` and `Safety
    /// Factor` are taken as Peridigm takes them (see [`VerletSettings::time_step`]), with a
    /// warning in `notes`.
    pub fn from_deck(list: &ParamList, notes: &mut Vec<String>) -> Result<Self, DeckError> {
        list.check_keys(VERLET_KEYS)?;
        for key in &VERLET_KEYS[3..] {
            if list.contains(key) {
                return Err(DeckError::unsupported(
                    list.span_of(key),
                    key,
                    "the DLR fork's adaptive time step is not implemented",
                ));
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
        })
    }

    /// Δt: the critical step, replaced by `Fixed dt` if given (no stability check), then
    /// multiplied by `Safety Factor` if given, also when `Fixed dt` is given (Peridigm, spec
    /// §6.2, Appendix A.12); [`VerletSettings::from_deck`] warns when a deck gives both.
    pub fn time_step(&self, critical: f64) -> f64 {
        self.fixed_dt.unwrap_or(critical) * self.safety_factor.unwrap_or(1.0)
    }
}
