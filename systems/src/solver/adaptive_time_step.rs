//! The DLR fork's adaptive time step of `Verlet` (`Adapt dt`; PeriHub/Peridigm
//! `src/core/Peridigm.cpp`, `executeExplicit`), followed line by line:
//!
//! - At the top of every pass of the step loop the fork decides from the flags the previous
//!   pass left. A "high" pass (a point lost ≥ `Maximum Bond Difference` bonds) with
//!   Δt × `dt Reduce Factor` ≥ `min dt` makes this pass a *retry*: the step counter goes back
//!   one, Δt × reduce, u and v restored from the start of the abandoned step, the time the
//!   last kept step's plus the new Δt. A "low" pass (no point lost more than `Stable Bond
//!   Difference`) more than `Stable Step Difference` steps after the last change, with
//!   Δt × `dt Raise Factor` ≤ `max dt`, raises Δt. Either change (and a high pass that cannot
//!   reduce) sets the last-change step; every change recomputes the step count
//!   ⌊(t_f − t₀)/Δt⌋ while the step counter carries on, so the run ends when the counter
//!   passes the new count, wherever that leaves the time.
//! - After the damage evaluation the points' `Bond_Damage_Diff` are scanned in order,
//!   stopping at the first above `Stable Bond Difference`: the pass is high if a point seen
//!   has ≥ `Maximum Bond Difference`, low if none was above. A high pass with
//!   Δt × reduce ≥ min is abandoned there (`continue`, before the force evaluation, no
//!   output, no state update).
//! - A retry imports u, y, v into STEP_NP1 but exports from STEP_N: its `Bond_Damage_Diff`
//!   scan and its force (so its acceleration) are those of the last kept step, plus this
//!   step's contact and body force.
//!
//! [`AdaptiveDt`] is that state machine alone; [`AdaptiveTimeStep`] is the resource the
//! Verlet schedule's hooks read ([`count_broken_bonds`], [`scan_bond_damage_diff`],
//! [`retry_acceleration`], [`accept_bond_damage_diff`], the run condition [`step_kept`]).
use bevy_ecs::prelude::*;
use components::DVec3;
use components::bonds::{BondDamage, BondDamageDiff, BondFamily};
use components::point::{Kinematics, PointData};
use components::time::SimTime;
use rayon::prelude::*;

/// The `Verlet` list's adaptive settings, defaults resolved (fork `executeExplicit`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveDtSettings {
    /// `Stable Step Difference` (default 4): steps after the last change before a raise.
    pub stable_step_difference: i64,
    /// `Maximum Bond Difference` (default 4): a point losing this many bonds makes the step high.
    pub maximum_bond_difference: i64,
    /// `Stable Bond Difference` (default 1): the scan stops at the first point above it.
    pub stable_bond_difference: i64,
    /// `max dt` (default: the solver's Δt).
    pub max_dt: f64,
    /// `min dt` (default: Δt/5).
    pub min_dt: f64,
    /// `dt Reduce Factor` (default 0.5).
    pub reduce_factor: f64,
    /// `dt Raise Factor` (default 1.2).
    pub raise_factor: f64,
}

/// What the decision at the top of the fork's loop made of a pass (its `stepType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// `stepType = 0`: the next step with the same Δt.
    Normal,
    /// `stepType = 1`: the abandoned step again, from its start, with Δt × reduce.
    Retry,
    /// `stepType = 2`: the next step with Δt × raise.
    Raise,
}

/// The fork's loop variables: Δt, the step count, the step counter and the two flags.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveDt {
    settings: AdaptiveDtSettings,
    /// Current Δt.
    dt: f64,
    /// t_f − t₀.
    span: f64,
    /// `nsteps`.
    steps: u64,
    /// The fork's `step` at the next decision.
    next: u64,
    /// The step number of the current pass (after a retry's `step -= 1`).
    step: u64,
    /// `highNumOfBondDetached`.
    high: bool,
    /// `lowNumOfBondDetached`.
    low: bool,
    /// `stepTimeChanged`.
    changed_at: u64,
    /// Time origin and step offset of the solver: before any change step k is at
    /// origin + (offset + k)Δt, the fixed-step formula.
    origin: f64,
    offset: u64,
    /// After a change: (time, step) of the last kept step before it, from which later steps
    /// count k − step steps of the new Δt.
    anchor: Option<(f64, u64)>,
}

/// ⌊span/Δt⌋ as the fork's `static_cast<int>(floor((timeFinal-timeInitial)/dt))`.
fn step_count(span: f64, dt: f64) -> u64 {
    (span / dt).floor().max(0.0) as u64
}

impl AdaptiveDt {
    /// The controller of a solver with Δt = `dt` from `origin` over `span`, steps counted
    /// from `offset`.
    pub fn new(settings: AdaptiveDtSettings, dt: f64, span: f64, origin: f64, offset: u64) -> Self {
        AdaptiveDt {
            settings,
            dt,
            span,
            steps: step_count(span, dt),
            next: 1,
            step: 0,
            high: false,
            low: false,
            changed_at: 0,
            origin,
            offset,
            anchor: None,
        }
    }

    /// Current Δt.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Current step count `nsteps`.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The step number of the current pass (1-based; after a retry, the step it redoes).
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Whether the loop goes on (`step <= nsteps` with the incremented counter).
    pub fn more(&self) -> bool {
        self.next <= self.steps
    }

    /// Time of step `k` (k steps kept), from the current step's Δt: `k` at or after the last
    /// kept step before the last change.
    pub fn time(&self, k: u64) -> f64 {
        match self.anchor {
            None => self.origin + (self.offset + k) as f64 * self.dt,
            Some((t, at)) => t + (k - at) as f64 * self.dt,
        }
    }

    /// The decision at the top of a pass (fork: the `stepType` choice and its `switch`).
    pub fn begin_step(&mut self) -> StepKind {
        let s = &self.settings;
        let step = self.next;
        let kind = if self.high {
            self.high = false;
            self.changed_at = step;
            if self.dt * s.reduce_factor >= s.min_dt {
                StepKind::Retry
            } else {
                StepKind::Normal
            }
        } else if self.low
            && self.dt * s.raise_factor <= s.max_dt
            && step as i64 - self.changed_at as i64 > s.stable_step_difference
        {
            self.low = false;
            self.changed_at = step;
            StepKind::Raise
        } else {
            StepKind::Normal
        };
        self.step = if kind == StepKind::Retry {
            step - 1
        } else {
            step
        };
        self.next = self.step + 1;
        let factor = match kind {
            StepKind::Normal => return kind,
            StepKind::Retry => s.reduce_factor,
            StepKind::Raise => s.raise_factor,
        };
        // Both continue from the last kept step, step − 1, at its time.
        let kept = self.step - 1;
        self.anchor = Some((self.time(kept), kept));
        self.dt *= factor;
        self.steps = step_count(self.span, self.dt);
        kind
    }

    /// The scan of the points' `Bond_Damage_Diff` after the damage evaluation, in point
    /// order, stopping at the first above `Stable Bond Difference`.
    pub fn scan(&mut self, counts: &[f64]) {
        let marks = self.marks(counts.iter().enumerate().map(|(i, &c)| (i as u64, c)));
        self.scan_marks(marks);
    }

    /// The scan's marks over `counts` ((position in the point order, count), ascending): the
    /// first position above `Stable Bond Difference` and the first at or above `Maximum Bond
    /// Difference` before or at it (a later one is never seen).
    pub fn marks(&self, counts: impl Iterator<Item = (u64, f64)>) -> ScanMarks {
        let s = &self.settings;
        let mut marks = ScanMarks::default();
        for (i, c) in counts {
            if c >= s.maximum_bond_difference as f64 && marks.first_high.is_none() {
                marks.first_high = Some(i);
            }
            if c > s.stable_bond_difference as f64 {
                marks.first_above_stable = Some(i);
                break;
            }
        }
        marks
    }

    /// The scan's outcome from its marks (those of all the points, which a distributed run
    /// takes as the smallest of every rank's): high if a point at or above `Maximum Bond
    /// Difference` comes no later than the first above `Stable Bond Difference`, low if none
    /// is above.
    pub fn scan_marks(&mut self, marks: ScanMarks) {
        if marks
            .first_high
            .is_some_and(|h| marks.first_above_stable.is_none_or(|s| h <= s))
        {
            self.high = true;
        }
        self.low = marks.first_above_stable.is_none();
    }

    /// Whether the scanned pass is abandoned before its force evaluation.
    pub fn abandons(&self) -> bool {
        self.high && self.dt * self.settings.reduce_factor >= self.settings.min_dt
    }
}

/// What the scan of [`AdaptiveDt::marks`] found, as positions in the point order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ScanMarks {
    /// The first point above `Stable Bond Difference` (where the fork's scan stops).
    pub first_above_stable: Option<u64>,
    /// The first point at or above `Maximum Bond Difference`, if the scan reaches it.
    pub first_high: Option<u64>,
}

/// What a distributed run lends the scan (the fork's scan goes over the points in global
/// order; a rank holds some of them): the marks of its owned points by their global indices,
/// and the smallest over the ranks.
pub trait ScanRanks {
    /// The global index of local point `i` if this rank owns it.
    fn owned_global(&self, i: usize) -> Option<u64>;
    /// Each mark's smallest over all ranks (a collective).
    fn smallest(&self, marks: ScanMarks) -> ScanMarks;
}

/// A rank's [`ScanRanks`] (a non-send resource of a distributed run's world).
pub struct ScanRanksHook(pub Box<dyn ScanRanks>);

/// The controller of the running `Verlet` solver, present only while one with `Adapt dt` runs.
#[derive(Resource, Debug, Clone)]
pub struct AdaptiveTimeStep {
    /// The state machine.
    pub control: AdaptiveDt,
    /// The kind of the current pass.
    pub kind: StepKind,
    /// Whether the scan of the current pass abandoned it.
    pub abandoned: bool,
    /// Per point: whether its block's damage model fills `Bond_Damage_Diff` itself (the
    /// fork's `Critical Energy Correspondence`); [`count_broken_bonds`] fills the others.
    pub counted_by_model: Vec<bool>,
    /// `Bond_Damage_Diff` at STEP_N (the last kept step's), which a retry scans.
    pub counts_n: Vec<f64>,
    /// u and v at the start of the last non-retry pass (the fork's `u_previous`, `v_previous`).
    saved_u: Vec<DVec3>,
    saved_v: Vec<DVec3>,
    /// The internal force density of the last kept step (the fork's STEP_N force), which a
    /// retry's acceleration uses.
    saved_internal: Vec<DVec3>,
}

impl AdaptiveTimeStep {
    /// The resource for `n` points.
    pub fn new(control: AdaptiveDt, counted_by_model: Vec<bool>) -> Self {
        let n = counted_by_model.len();
        AdaptiveTimeStep {
            control,
            kind: StepKind::Normal,
            abandoned: false,
            counted_by_model,
            counts_n: vec![0.0; n],
            saved_u: Vec::new(),
            saved_v: Vec::new(),
            saved_internal: Vec::new(),
        }
    }

    /// Starts a pass: the decision, then (fork `switch (stepType)`) a retry restores u and v,
    /// any other pass saves them and the force of the last kept step. Returns the pass's time.
    pub fn begin_step(&mut self, kin: &mut Kinematics) -> SimTime {
        self.kind = self.control.begin_step();
        self.abandoned = false;
        if self.kind == StepKind::Retry {
            kin.displacement.copy_from_slice(&self.saved_u);
            kin.velocity.copy_from_slice(&self.saved_v);
        } else {
            self.saved_u.clone_from(&kin.displacement);
            self.saved_v.clone_from(&kin.velocity);
            self.saved_internal.clear();
            self.saved_internal.extend(
                kin.force_density
                    .iter()
                    .zip(&kin.contact_force_density)
                    .map(|(f, c)| *f - *c),
            );
        }
        let c = &self.control;
        let k = c.step();
        SimTime {
            t: c.time(k),
            t_prev: c.time(k - 1),
            dt: c.dt(),
            step: c.offset + k,
        }
    }
}

/// Run condition: the pass goes on to the force, the acceleration and the state update (no
/// adaptive step, or one whose scan did not abandon it).
pub fn step_kept(ctl: Option<Res<AdaptiveTimeStep>>) -> bool {
    ctl.is_none_or(|c| !c.abandoned)
}

/// Run condition: an adaptive step runs.
pub fn adaptive(ctl: Option<Res<AdaptiveTimeStep>>) -> bool {
    ctl.is_some()
}

/// Bonds of point `i` that broke in this step: bond damage below 1 at N and 1 at NP1.
pub fn broken_in_step(bonds: &BondFamily, damage: &BondDamage, i: usize) -> f64 {
    bonds
        .range(i)
        .filter(|&b| damage.n[b] < 1.0 && damage.np1[b] >= 1.0)
        .count() as f64
}

/// `Bond_Damage_Diff` of every point whose damage model does not fill it itself: the bonds it
/// lost in this step (the fork counts only in `Critical Energy Correspondence`; here every
/// damage model counts, see docs/FEATURES.md "Differences from Peridigm").
pub fn count_broken_bonds(
    bonds: Res<BondFamily>,
    damage: Res<BondDamage>,
    ctl: Res<AdaptiveTimeStep>,
    mut diff: ResMut<BondDamageDiff>,
) {
    let n = ctl.counted_by_model.len();
    diff.0.resize(n, 0.0);
    diff.0
        .par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, c)| {
            if !ctl.counted_by_model[i] {
                *c = broken_in_step(&bonds, &damage, i);
            }
        });
}

/// The fork's scan after the damage evaluation (STEP_N counts in a retry), and whether the
/// pass is abandoned.
pub fn scan_bond_damage_diff(
    mut ctl: ResMut<AdaptiveTimeStep>,
    diff: Res<BondDamageDiff>,
    ranks: Option<NonSend<ScanRanksHook>>,
) {
    let ctl = &mut *ctl;
    let counts = if ctl.kind == StepKind::Retry {
        &ctl.counts_n
    } else {
        &diff.0
    };
    match ranks {
        None => ctl.control.scan(counts),
        Some(r) => {
            let owned = counts
                .iter()
                .enumerate()
                .filter_map(|(i, &c)| r.0.owned_global(i).map(|g| (g, c)));
            let marks = r.0.smallest(ctl.control.marks(owned));
            ctl.control.scan_marks(marks);
        }
    }
    ctl.abandoned = ctl.control.abandons();
}

/// A retry's acceleration: the last kept step's internal force with this step's contact and
/// body force, a = (f_N + f^c + b)/ρ (the fork exports the force from STEP_N there).
pub fn retry_acceleration(
    ctl: Res<AdaptiveTimeStep>,
    points: Res<PointData>,
    mut kin: ResMut<Kinematics>,
) {
    if ctl.kind != StepKind::Retry {
        return;
    }
    let kin = &mut *kin;
    for i in 0..kin.acceleration.len() {
        let f = ctl.saved_internal[i] + kin.contact_force_density[i];
        kin.acceleration[i] = (f + kin.external_force_density[i]) / points.density[i];
    }
}

/// A kept step's `Bond_Damage_Diff` becomes STEP_N (the fork's `updateState`).
pub fn accept_bond_damage_diff(mut ctl: ResMut<AdaptiveTimeStep>, diff: Res<BondDamageDiff>) {
    let ctl = &mut *ctl;
    ctl.counts_n.clear();
    ctl.counts_n.extend_from_slice(&diff.0);
    ctl.counts_n.resize(ctl.counted_by_model.len(), 0.0);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> AdaptiveDtSettings {
        AdaptiveDtSettings {
            stable_step_difference: 4,
            maximum_bond_difference: 4,
            stable_bond_difference: 1,
            max_dt: 1.0,
            min_dt: 0.2,
            reduce_factor: 0.5,
            raise_factor: 1.2,
        }
    }

    /// A controller with Δt = 1 over 100.
    fn control() -> AdaptiveDt {
        AdaptiveDt::new(settings(), 1.0, 100.0, 0.0, 0)
    }

    #[test]
    fn a_high_step_is_abandoned_and_redone_with_the_reduced_step_until_min() {
        let mut c = control();
        assert_eq!(c.begin_step(), StepKind::Normal);
        c.scan(&[0.0, 0.0]);
        assert!(!c.abandons());
        assert_eq!(c.begin_step(), StepKind::Normal);
        assert_eq!((c.step(), c.time(2)), (2, 2.0));
        // Step 3: a point loses 5 bonds: abandoned, redone as step 3 from t = 2 with Δt/2.
        assert_eq!(c.begin_step(), StepKind::Normal);
        assert_eq!(c.step(), 3);
        c.scan(&[0.0, 5.0, 9.0]);
        assert!(c.abandons());
        assert_eq!(c.begin_step(), StepKind::Retry);
        assert_eq!((c.step(), c.dt(), c.time(2), c.time(3)), (3, 0.5, 2.0, 2.5));
        assert_eq!(c.steps(), 200, "⌊100/0.5⌋, the counter carries on");
        // High again: 0.25 ≥ 0.2 reduces once more, then 0.125 < 0.2 does not.
        c.scan(&[4.0]);
        assert!(c.abandons());
        assert_eq!(c.begin_step(), StepKind::Retry);
        assert_eq!((c.step(), c.dt(), c.time(3)), (3, 0.25, 2.25));
        assert_eq!(c.steps(), 400);
        c.scan(&[4.0]);
        assert!(!c.abandons(), "Δt × reduce = 0.125 < min dt 0.2");
        assert_eq!(c.begin_step(), StepKind::Normal);
        assert_eq!((c.step(), c.dt(), c.time(4)), (4, 0.25, 2.5));
    }

    /// A distributed run's scan: each rank's marks over its own points (by global index),
    /// the smallest of each over the ranks, give the serial scan's high and low, however the
    /// points are split.
    #[test]
    fn the_smallest_marks_of_the_ranks_give_the_serial_scan() {
        let cases: [&[f64]; 5] = [
            &[0.0, 2.0, 0.0, 5.0, 1.0],
            &[0.0, 5.0, 0.0, 2.0, 1.0],
            &[1.0, 0.0, 1.0, 0.0, 1.0],
            &[0.0, 0.0, 4.0, 0.0, 9.0],
            &[3.0, 0.0, 0.0, 0.0, 0.0],
        ];
        for counts in cases {
            let mut serial = control();
            serial.scan(counts);
            // Every split of the 5 points over 2 ranks (bit k: the rank of point k).
            for split in 0u32..32 {
                let mut split_run = control();
                let rank_marks = |r: u32| {
                    split_run.marks(
                        (0..counts.len())
                            .filter(|&k| (split >> k) & 1 == r)
                            .map(|k| (k as u64, counts[k])),
                    )
                };
                let (a, b) = (rank_marks(0), rank_marks(1));
                let min = |x: Option<u64>, y: Option<u64>| match (x, y) {
                    (Some(x), Some(y)) => Some(x.min(y)),
                    (x, y) => x.or(y),
                };
                split_run.scan_marks(ScanMarks {
                    first_above_stable: min(a.first_above_stable, b.first_above_stable),
                    first_high: min(a.first_high, b.first_high),
                });
                assert_eq!(
                    (split_run.high, split_run.low),
                    (serial.high, serial.low),
                    "{counts:?}, split {split:05b}"
                );
            }
        }
    }

    #[test]
    fn the_scan_stops_at_the_first_point_above_the_stable_difference() {
        let mut c = control();
        c.begin_step();
        // The first point above 1 has 2 (< 4): the later 7 is never seen.
        c.scan(&[1.0, 2.0, 7.0]);
        assert!(!c.abandons() && !c.low);
        c.scan(&[1.0, 0.0, 1.0]);
        assert!(c.low && !c.high);
    }

    #[test]
    fn quiet_steps_raise_the_step_after_the_stable_step_difference_up_to_max() {
        let mut s = settings();
        s.max_dt = 1.5;
        let mut c = AdaptiveDt::new(s, 1.0, 100.0, 0.0, 0);
        let (mut kinds, mut times) = (Vec::new(), vec![0.0]);
        for _ in 0..12 {
            kinds.push(c.begin_step());
            times.push(c.time(c.step()));
            c.scan(&[0.0]);
        }
        use StepKind::{Normal as N, Raise as R};
        // step − last change > 4: the first raise at step 5 (changed_at 0), Δt 1.2; the next
        // 1.44 at step 10; 1.728 > 1.5 never.
        assert_eq!(kinds, [N, N, N, N, R, N, N, N, N, R, N, N]);
        assert!((c.dt() - 1.44).abs() < 1e-15);
        assert_eq!(c.steps(), (100.0f64 / (1.2 * 1.2)).floor() as u64);
        // Steps 1–4 at 1, 5–9 at 1.2, 10– at 1.44.
        assert_eq!(times[4], 4.0);
        assert!((times[9] - (4.0 + 5.0 * 1.2)).abs() < 1e-13);
        assert!((times[12] - (times[9] + 3.0 * c.dt())).abs() < 1e-13);
    }

    #[test]
    fn a_reduction_recomputes_the_count_and_the_loop_ends_when_the_counter_passes_it() {
        // Δt = 1 over 10: reduce at step 3 (→ 20 steps), raise back later; the counter runs on.
        let mut s = settings();
        s.stable_step_difference = 2;
        let mut c = AdaptiveDt::new(s, 1.0, 10.0, 0.0, 0);
        let (mut kept, mut times) = (0, vec![0.0; 14]);
        while c.more() {
            c.begin_step();
            times[c.step() as usize] = c.time(c.step());
            let counts = if c.step() == 3 && c.dt() == 1.0 {
                [6.0]
            } else {
                [0.0]
            };
            c.scan(&counts);
            if !c.abandons() {
                kept += 1;
            }
        }
        // Step 3 redone at 0.5 (20 steps, last change at 4), raised at 7 (0.6, 16 steps), 10
        // (0.72, 13) and 13 (0.864, 11): the counter, at 13, has passed the count.
        assert_eq!((kept, c.step(), c.steps()), (13, 13, 11));
        assert!((c.dt() - 0.864).abs() < 1e-12, "{}", c.dt());
        assert_eq!((times[2], times[3]), (2.0, 2.5));
        let end = 4.0 + 3.0 * 0.6 + 3.0 * 0.72 + 0.864;
        assert!((times[13] - end).abs() < 1e-12, "{} {end}", times[13]);
        // The last abandoned step of a run is not redone when the counter passes the count.
        let mut c = AdaptiveDt::new(settings(), 1.0, 3.0, 0.0, 0);
        for _ in 0..3 {
            c.begin_step();
            c.scan(&[0.0]);
        }
        c.scan(&[9.0]);
        assert!(c.abandons());
        assert!(!c.more(), "step 3 was the last: the fork's loop ends");
    }

    #[test]
    fn the_count_of_bonds_broken_in_the_step() {
        let x = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let bonds = BondFamily::from_lists(&[vec![1, 2], vec![0, 2], vec![0, 1]], &x);
        let damage = BondDamage {
            n: vec![0.0, 1.0, 0.0, 0.5, 1.0, 0.0],
            np1: vec![1.0, 1.0, 0.5, 1.0, 1.0, 1.0],
            binary: Vec::new(),
        };
        let counts: Vec<f64> = (0..3).map(|i| broken_in_step(&bonds, &damage, i)).collect();
        assert_eq!(counts, [1.0, 1.0, 1.0]);
    }
}
