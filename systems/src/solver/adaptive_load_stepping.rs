//! `Adaptive Load-Stepping` of the `QuasiStatic` solver: the load-step schedule that halves a
//! failed step and, optionally, shrinks every later one (Peridigm `src/core/Peridigm.cpp`,
//! `executeQuasiStatic`; Users Guide §3.9.4; spec §6.6).
//!
//! Peridigm keeps the times t₀ … t_N in a vector and walks it with an index `step`:
//! * A step whose residual stays at or above 100 × tolerance counts one failure in this step
//!   and one in total. When either count then exceeds its limit (`Maximum load step
//!   reductions in one step`, `Maximum total load step reductions`), the solver stops (or
//!   switches to Verlet); otherwise t_{k−1} + Δt/2 is inserted before t_k and the step is redone
//!   from the same converged state, t_{k−1} → t_{k−1} + Δt/2, with the output frequencies ×2
//!   when `Adaptive output frequency` is on.
//! * The counter of this step is reset when a step is accepted; the total never is.
//! * With `Reduce all remaining load steps`, the first step accepted after a reduction
//!   replaces every later time by t_k + iΔt (i = 1, 2, …, Δt the accepted step's length) until
//!   one reaches the last time of the original list, so the last load step may end past it,
//!   as in Peridigm.
use std::collections::VecDeque;

/// `Switch to Verlet`: what the explicit solver that takes over after the last allowed
/// reduction uses (Peridigm builds a `Verlet` list from these and calls `executeExplicit`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwitchToVerlet {
    /// `Fixed dt`, if given (then the `Safety Factor` is not passed on).
    pub fixed_dt: Option<f64>,
    /// `Safety Factor` (1.0): Δt = factor × the critical time step.
    pub safety_factor: f64,
    /// `Output Frequency`: every output's frequency from the switch on, if given.
    pub output_frequency: Option<i64>,
}

impl SwitchToVerlet {
    /// Δt of the explicit run for the critical time step `critical`.
    pub fn time_step(&self, critical: f64) -> f64 {
        self.fixed_dt.unwrap_or(self.safety_factor * critical)
    }
}

/// `Adaptive Load-Stepping`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveLoadStepping {
    /// `Maximum load step reductions in one step`.
    pub max_in_one_step: u32,
    /// `Maximum total load step reductions`.
    pub max_total: u32,
    /// `Reduce all remaining load steps` (false).
    pub reduce_all_remaining: bool,
    /// `Adaptive output frequency` (false): every output's frequency ×2 per reduction.
    pub adaptive_output_frequency: bool,
    /// `Switch to Verlet`, if given.
    pub switch_to_verlet: Option<SwitchToVerlet>,
}

/// What to do after a failed load step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OnFailure {
    /// Redo the step to this time (the midpoint).
    Halve(f64),
    /// A limit is exceeded: stop the solver (or switch to Verlet).
    GiveUp,
}

/// The remaining load-step times and the reduction counters.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// t_k of the step under way first, then the later ones.
    times: VecDeque<f64>,
    /// The last time of the original list (Peridigm's `timeFinal`).
    final_time: f64,
    adaptive: Option<AdaptiveLoadStepping>,
    in_this_step: u32,
    total: u32,
}

impl Schedule {
    /// The schedule of `times` = t₀ … t_N (t₀ is the start, not a step).
    pub fn new(times: &[f64], adaptive: Option<AdaptiveLoadStepping>) -> Self {
        Schedule {
            times: times.iter().skip(1).copied().collect(),
            final_time: times.last().copied().unwrap_or(0.0),
            adaptive,
            in_this_step: 0,
            total: 0,
        }
    }

    /// The end time of the next load step, if any is left.
    pub fn next(&self) -> Option<f64> {
        self.times.front().copied()
    }

    /// The last time of the original list: where a `Switch to Verlet` run ends.
    pub fn final_time(&self) -> f64 {
        self.final_time
    }

    /// Failed steps so far (all steps): each led to a halving except one that gave up.
    pub fn failures(&self) -> u32 {
        self.total
    }

    /// The step t_prev → t (the front) failed. Without adaptive load stepping the solver
    /// stops. Peridigm counts the failure first and gives up when a count then exceeds its
    /// limit, so each limit is the number of halvings allowed.
    pub fn failed(&mut self, t_prev: f64) -> OnFailure {
        let Some(a) = self.adaptive else {
            return OnFailure::GiveUp;
        };
        let Some(&t) = self.times.front() else {
            return OnFailure::GiveUp;
        };
        self.in_this_step += 1;
        self.total += 1;
        if self.total > a.max_total || self.in_this_step > a.max_in_one_step {
            return OnFailure::GiveUp;
        }
        // `timePrevious + timeIncrement/2.0`, timeIncrement = t_k − t_{k−1}.
        let mid = t_prev + (t - t_prev) / 2.0;
        self.times.push_front(mid);
        OnFailure::Halve(mid)
    }

    /// The step t_prev → t (the front) was accepted.
    pub fn accepted(&mut self, t_prev: f64) {
        let Some(t) = self.times.pop_front() else {
            return;
        };
        let reduced = self.in_this_step > 0;
        self.in_this_step = 0;
        if let Some(a) = self.adaptive
            && a.reduce_all_remaining
            && reduced
        {
            // The smallest step so far for the rest of the run: t + (i+1)Δt while the last
            // time is before the final one (Peridigm's loop, overshoot included).
            let dt = t - t_prev;
            self.times.clear();
            // A zero-length (or NaN) step would never reach the final time.
            if dt.is_nan() || dt <= 0.0 {
                return;
            }
            let mut last = t;
            let mut i = 0u64;
            while last < self.final_time {
                last = t + (i + 1) as f64 * dt;
                self.times.push_back(last);
                i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn adaptive(one: u32, total: u32, reduce_all: bool) -> Option<AdaptiveLoadStepping> {
        Some(AdaptiveLoadStepping {
            max_in_one_step: one,
            max_total: total,
            reduce_all_remaining: reduce_all,
            adaptive_output_frequency: false,
            switch_to_verlet: None,
        })
    }

    #[test]
    fn without_adaptive_stepping_a_failure_stops() {
        let mut s = Schedule::new(&[0.0, 1.0, 2.0], None);
        assert_eq!(s.next(), Some(1.0));
        assert_eq!(s.failed(0.0), OnFailure::GiveUp);
    }

    #[test]
    fn a_failed_step_is_halved_then_the_original_target_follows() {
        let mut s = Schedule::new(&[0.0, 1.0, 2.0], adaptive(2, 5, false));
        assert_eq!(s.failed(0.0), OnFailure::Halve(0.5));
        assert_eq!(s.failed(0.0), OnFailure::Halve(0.25));
        // A third failure in the same step exceeds "in one step" = 2.
        let mut t = s.clone();
        assert_eq!(t.failed(0.0), OnFailure::GiveUp);
        s.accepted(0.0);
        assert_eq!(s.next(), Some(0.5));
        s.accepted(0.25);
        assert_eq!(s.next(), Some(1.0));
        // The per-step counter was reset by the acceptance: two more halvings are allowed.
        assert_eq!(s.failed(0.5), OnFailure::Halve(0.75));
        s.accepted(0.5);
        assert_eq!(s.next(), Some(1.0));
        s.accepted(0.75);
        assert_eq!(s.next(), Some(2.0));
        assert_eq!(s.failures(), 3);
    }

    #[test]
    fn the_total_limit_counts_every_step() {
        let mut s = Schedule::new(&[0.0, 1.0, 2.0, 3.0], adaptive(1, 2, false));
        assert_eq!(s.failed(0.0), OnFailure::Halve(0.5));
        s.accepted(0.0);
        s.accepted(0.5);
        assert_eq!(s.failed(1.0), OnFailure::Halve(1.5));
        s.accepted(1.0);
        s.accepted(1.5);
        // Third reduction: the total limit 2 is exceeded, though this step had none yet.
        assert_eq!(s.failed(2.0), OnFailure::GiveUp);
    }

    #[test]
    fn reduce_all_remaining_uses_the_accepted_step_to_the_end_and_may_overshoot() {
        // t = 0, 1, 2.2: the step 0 → 1 is halved to 0.5; once it is accepted every later
        // step is 0.5 long, 1.0 … 2.5, the last past the final time 2.2 (Peridigm's loop).
        let mut s = Schedule::new(&[0.0, 1.0, 2.2], adaptive(3, 3, true));
        assert_eq!(s.failed(0.0), OnFailure::Halve(0.5));
        s.accepted(0.0);
        let mut rest = Vec::new();
        let mut prev = 0.5;
        while let Some(t) = s.next() {
            rest.push(t);
            // Later acceptances (no reduction in their step) keep the list.
            s.accepted(prev);
            prev = t;
        }
        assert_eq!(rest, vec![1.0, 1.5, 2.0, 2.5]);
        assert_eq!(s.final_time(), 2.2);
    }

    #[test]
    fn reduce_all_remaining_without_a_reduction_keeps_the_list() {
        let mut s = Schedule::new(&[0.0, 1.0, 3.0], adaptive(1, 1, true));
        s.accepted(0.0);
        assert_eq!(s.next(), Some(3.0));
    }

    #[test]
    fn switch_to_verlet_time_step() {
        let sw = SwitchToVerlet {
            fixed_dt: None,
            safety_factor: 0.6,
            output_frequency: None,
        };
        assert_eq!(sw.time_step(2.0), 0.6 * 2.0);
        let fixed = SwitchToVerlet {
            fixed_dt: Some(1.0e-3),
            ..sw
        };
        assert_eq!(fixed.time_step(2.0), 1.0e-3);
    }
}
