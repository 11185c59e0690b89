//! `Time Dependent Critical Stretch`: the critical stretch is a function of time, s_c = f(t),
//! written in the function language (variable `t`; `value = ` is prepended when absent), e.g.
//! `if(t <= 7.0e-5){ value = 50.0; } else { value = 0.015; }` (Users Guide §3.4.3; Peridigm
//! `src/damage/Peridigm_UserDefinedTimeDependentCriticalStretchDamageModel.cpp`; spec §4.3).
//!
//! The breaking rule and the point damage are those of [`super::critical_stretch`]; the
//! system there evaluates f at the time of the state being computed.
//!
//! Peridigm: f is re-evaluated only by the Verlet solver, so its implicit solvers keep f(0); and
//! its NP1 damage is not reset from N, so a bond broken in step n is re-broken in step n + 1 only
//! if it is still over-stretched (spec §4.3, Appendix A.5). Here f(t) is evaluated in every
//! evaluation of every solver, and broken bonds stay broken, as users expect.

/// Variables of a time-dependent critical stretch, in `eval` order.
pub const VARIABLES: &[&str] = &["t"];
