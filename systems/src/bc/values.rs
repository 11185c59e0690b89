//! g(X, t) of a condition over its node set, evaluated in parallel, with the previous step's
//! values kept for the next step.
//!
//! A prescribed increment needs g(X, t) and g(X, t_prev) at every point of the node set each
//! step (`prescribed_displacement`), and evaluated one point after the other those two calls
//! of the function language were an eighth of twist_and_pull's Verlet pull (two node sets of
//! six conditions, while the other threads waited). The points are independent, so they are
//! evaluated in parallel into a buffer; and the step's g(X, t_prev) is the last step's
//! g(X, t) whenever that was evaluated at the same t, so it is read back instead of evaluated
//! again. A function of the same inputs gives the same bits (the language has no state: its
//! random functions hash their inputs, `function` module docs), so both are exact: the values
//! are those of evaluating twice, in any thread count.
use components::DVec3;
use rayon::prelude::*;

use super::{BoundaryCondition, value_at};

/// Points per rayon task: an evaluation is a few hundred nanoseconds.
const GRAIN: usize = 64;

/// The values of one condition at its last time.
#[derive(Debug, Default)]
struct Cached {
    /// Which condition (its node set's buffer and length, and its source) the values are of,
    /// so that a replaced condition is never read from another's values.
    owner: (usize, usize, String),
    /// The time of `now`, NaN before the first evaluation.
    t: f64,
    /// g(X, t_prev) of the last call.
    prev: Vec<f64>,
    /// g(X, t) of the last call.
    now: Vec<f64>,
}

/// The last values of every condition that a system evaluates each step (a `Local` of that
/// system, or a caller's own for one evaluation). Its buffers are allocated on the first step
/// only.
#[derive(Debug, Default)]
pub struct ConditionValues(Vec<Cached>);

impl ConditionValues {
    /// (g(X, t_prev), g(X, t)) at the points of condition `index` of the deck's list, `bc`,
    /// in the order of `bc.points`; `reference` gives X.
    pub fn at(
        &mut self,
        index: usize,
        bc: &BoundaryCondition,
        reference: &[DVec3],
        t: f64,
        t_prev: f64,
    ) -> (&[f64], &[f64]) {
        let cached = self.entry(index, bc);
        let n = bc.points.len();
        // The last g(X, t) becomes this step's g(X, t_prev) when its time is t_prev.
        std::mem::swap(&mut cached.prev, &mut cached.now);
        if cached.t != t_prev || cached.prev.len() != n {
            evaluate(bc, reference, t_prev, &mut cached.prev);
        }
        evaluate(bc, reference, t, &mut cached.now);
        cached.t = t;
        (&cached.prev, &cached.now)
    }

    /// g(X, t) at the points of condition `index`, `bc` (as [`ConditionValues::at`], without
    /// the earlier time; evaluated again only where t or the condition changed).
    pub fn now(
        &mut self,
        index: usize,
        bc: &BoundaryCondition,
        reference: &[DVec3],
        t: f64,
    ) -> &[f64] {
        let cached = self.entry(index, bc);
        if cached.t != t || cached.now.len() != bc.points.len() {
            evaluate(bc, reference, t, &mut cached.now);
            cached.t = t;
        }
        &cached.now
    }

    /// The values of condition `index`, emptied of another condition's.
    fn entry(&mut self, index: usize, bc: &BoundaryCondition) -> &mut Cached {
        if self.0.len() <= index {
            self.0.resize_with(index + 1, || Cached {
                t: f64::NAN,
                ..Cached::default()
            });
        }
        let cached = &mut self.0[index];
        let n = bc.points.len();
        let same_owner = cached.owner.0 == bc.points.as_ptr() as usize
            && cached.owner.1 == n
            && cached.owner.2 == bc.value.source();
        if !same_owner {
            cached.owner = (
                bc.points.as_ptr() as usize,
                n,
                bc.value.source().to_string(),
            );
            cached.t = f64::NAN;
        }
        cached
    }
}

/// `out[k] = g(X_{points[k]}, t)`, in parallel (each value by one call, so nothing depends on
/// the split).
fn evaluate(bc: &BoundaryCondition, reference: &[DVec3], t: f64, out: &mut Vec<f64>) {
    out.resize(bc.points.len(), 0.0);
    out.par_iter_mut()
        .zip(bc.points.par_iter())
        .with_min_len(GRAIN)
        .for_each(|(v, &i)| *v = value_at(bc, reference[i as usize], t));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bc::BcKind;
    use crate::function::Function;

    fn condition(points: Vec<u32>, value: &str) -> BoundaryCondition {
        BoundaryCondition {
            name: "c".into(),
            kind: BcKind::PrescribedDisplacement,
            points,
            coordinate: 0,
            value: Function::compile(value, &["x", "y", "z", "t"]).unwrap(),
        }
    }

    /// The values are those of evaluating g twice per point, step after step, including a
    /// random function's, a step whose t_prev is not the last t, and a condition replaced at
    /// the same index.
    #[test]
    fn reused_values_are_the_bits_of_evaluating_again() {
        let reference: Vec<DVec3> = (0..500)
            .map(|i| DVec3::new(i as f64 * 0.37, 1.0 - i as f64 * 0.01, 0.5))
            .collect();
        let points: Vec<u32> = (0..500).rev().step_by(3).collect();
        let a = condition(
            points.clone(),
            "x*cos(1.5*t) - y*sin(1.5*t) + rand(0.0, 1.0)*t",
        );
        let b = condition(points, "if(t < 0.3) { value = x*t; } else { value = y; }");
        let mut values = ConditionValues::default();
        let times = [0.0, 0.1, 0.2, 0.3, 0.3, 0.45, 0.5];
        for (step, pair) in times.windows(2).enumerate() {
            // Step 3 restarts from an earlier time: nothing stale is read.
            let (t_prev, t) = if step == 3 {
                (0.05, 0.3)
            } else {
                (pair[0], pair[1])
            };
            let bc = if step < 4 { &a } else { &b };
            let (prev, now) = values.at(0, bc, &reference, t, t_prev);
            for (k, &i) in bc.points.iter().enumerate() {
                let x = reference[i as usize];
                assert_eq!(prev[k].to_bits(), value_at(bc, x, t_prev).to_bits());
                assert_eq!(now[k].to_bits(), value_at(bc, x, t).to_bits());
            }
        }
    }
}
