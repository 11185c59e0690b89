//! The DLR fork's adaptive time step in `Verlet` (`Adapt dt`, PeriHub/Peridigm
//! `src/core/Peridigm.cpp` `executeExplicit`; the state machine and its schedule hooks are
//! `systems::solver::adaptive_time_step`): the deck keys, the start-up checks, and the step
//! clock of the Verlet loop (`Simulation::run_verlet`), which is the fixed one without it.
use bevy_ecs::prelude::*;
use components::bonds::BondDamageDiff;
use components::point::Kinematics;
use components::time::SimTime;
use systems::solver::adaptive_time_step::{AdaptiveDt, AdaptiveDtSettings, AdaptiveTimeStep};

use super::Timeline;
use crate::deck::{DeckError, ParamList};
use crate::world::Model;

/// The fork's damage model that fills `Bond_Damage_Diff` itself (matched by name: its
/// implementation lives in the damage models).
const COUNTING_MODEL: &str = "Critical Energy Correspondence";

/// The adaptive keys after `Adapt dt` in the Verlet list's keys (`Stable Step Difference` …
/// `dt Raise Factor`), as the fork reads them.
const KEYS: &[&str] = super::verlet::VERLET_KEYS.split_at(5).1.split_at(7).0;

/// What the `Verlet` list asks of the adaptive step (`max dt` and `min dt` default to Δt and
/// Δt/5, known once Δt is).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveDeck {
    stable_step_difference: i64,
    maximum_bond_difference: i64,
    stable_bond_difference: i64,
    max_dt: Option<f64>,
    min_dt: Option<f64>,
    reduce_factor: f64,
    raise_factor: f64,
}

impl AdaptiveDeck {
    /// The settings when `Adapt dt` is true, with the fork's defaults (4, 4, 1, Δt, Δt/5,
    /// 0.5, 1.2). The keys are read (and type-checked) either way, as the fork does; without
    /// `Adapt dt` they have no effect, which a warning says.
    ///
    /// # Errors
    /// A wrong type; a factor, `max dt` or `min dt` that is not positive (Δt × a factor ≤ 0
    /// ends the step count at 0 or makes it infinite; the fork would run on with it).
    pub fn from_deck(list: &ParamList, notes: &mut Vec<String>) -> Result<Option<Self>, DeckError> {
        let on = list.bool("Adapt dt")?.unwrap_or(false);
        let int = |k: &str, default| list.i64(k).map(|v| v.unwrap_or(default));
        let deck = AdaptiveDeck {
            stable_step_difference: int(KEYS[0], 4)?,
            maximum_bond_difference: int(KEYS[1], 4)?,
            stable_bond_difference: int(KEYS[2], 1)?,
            max_dt: list.positive_f64(KEYS[3])?,
            min_dt: list.positive_f64(KEYS[4])?,
            reduce_factor: list.positive_f64(KEYS[5])?.unwrap_or(0.5),
            raise_factor: list.positive_f64(KEYS[6])?.unwrap_or(1.2),
        };
        if on {
            return Ok(Some(deck));
        }
        if let Some(key) = KEYS.iter().find(|k| list.contains(k)) {
            notes.push(format!(
                "warning: {}: \"{key}\" has no effect without \"Adapt dt: true\" (the DLR fork \
                 reads it and uses it only then)",
                list.span_of(key)
            ));
        }
        Ok(None)
    }

    /// The plan of a solver whose Δt (after `Safety Factor`) is `dt`; [`complete`] adds the
    /// blocks.
    pub fn resolve(&self, dt: f64) -> AdaptivePlan {
        let settings = AdaptiveDtSettings {
            stable_step_difference: self.stable_step_difference,
            maximum_bond_difference: self.maximum_bond_difference,
            stable_bond_difference: self.stable_bond_difference,
            max_dt: self.max_dt.unwrap_or(dt),
            min_dt: self.min_dt.unwrap_or(dt / 5.0),
            reduce_factor: self.reduce_factor,
            raise_factor: self.raise_factor,
        };
        AdaptivePlan {
            settings,
            counted_by_model: Vec::new(),
        }
    }
}

/// An adaptive `Verlet` solver's plan: the settings and, per block, whether its damage model
/// fills `Bond_Damage_Diff` itself.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptivePlan {
    /// The resolved settings.
    pub settings: AdaptiveDtSettings,
    /// Per block (deck order): its damage model is `Critical Energy Correspondence`.
    pub counted_by_model: Vec<bool>,
}

/// The deck's `Damage Model` name of every block (`None` without one).
fn damage_model_names(deck: &ParamList, model: &Model) -> Vec<Option<String>> {
    let list = deck.sublist("Damage Models").ok().flatten();
    model
        .blocks
        .0
        .iter()
        .map(|b| {
            let entry = list?.sublist(b.damage_name.as_deref()?).ok().flatten()?;
            entry.str("Damage Model").ok().flatten().map(str::to_string)
        })
        .collect()
}

/// Completes the plan of an adaptive Verlet solver (read from `list`, the solver list) with
/// the blocks whose damage model counts itself, and warns: the fork fills `Bond_Damage_Diff`
/// only in `Critical Energy Correspondence`, so on any other block (or one without damage)
/// its Δt is never reduced, where this build counts the bonds broken in the step for every
/// damage model.
pub fn complete(
    deck: &ParamList,
    model: &Model,
    list: &ParamList,
    plan: &mut AdaptivePlan,
    warnings: &mut Vec<String>,
) {
    let names = damage_model_names(deck, model);
    let others: Vec<&str> = model
        .blocks
        .0
        .iter()
        .zip(&names)
        .filter(|(_, n)| n.as_deref() != Some(COUNTING_MODEL))
        .map(|(b, _)| b.name.as_str())
        .collect();
    if !others.is_empty() {
        let span = match list.sublist("Verlet") {
            Ok(Some(v)) => v.span_of("Adapt dt"),
            _ => list.span_of("Verlet"),
        };
        warnings.push(format!(
            "warning: {span}: \"Adapt dt\" on blocks without the damage model \
             \"{COUNTING_MODEL}\" ({}): the DLR fork would never reduce the time step there \
             (only that model writes Bond_Damage_Diff); this build counts the bonds each point \
             loses in a step for every damage model, so the step may shrink where the fork's \
             would not",
            others.join(", ")
        ));
    }
    plan.counted_by_model = names
        .iter()
        .map(|n| n.as_deref() == Some(COUNTING_MODEL))
        .collect();
}

/// Puts the controller of an adaptive solver running from `origin` over `span` with Δt =
/// `dt` into the world (with `Bond_Damage_Diff` if missing), or takes it out for a fixed one.
pub(super) fn install(
    world: &mut World,
    plan: Option<&AdaptivePlan>,
    dt: f64,
    span: f64,
    timeline: Timeline,
) {
    let Some(plan) = plan else {
        world.remove_resource::<AdaptiveTimeStep>();
        return;
    };
    systems::material::pair_force::compact::keep_previous_damage(world);
    let n = world.resource::<components::point::PointData>().len();
    let mut counted = vec![false; n];
    let blocks = world.resource::<components::blocks::Blocks>();
    for (block, &by_model) in blocks.0.iter().zip(&plan.counted_by_model) {
        for &p in &block.points {
            counted[p as usize] = by_model;
        }
    }
    world
        .get_resource_or_insert_with(|| BondDamageDiff(vec![0.0; n]))
        .0
        .resize(n, 0.0);
    let control = AdaptiveDt::new(plan.settings, dt, span, timeline.origin, timeline.offset);
    world.insert_resource(AdaptiveTimeStep::new(control, counted));
}

/// The step clock of the Verlet loop: fixed (Δt, N steps, t_k = t₀ + kΔt) or the adaptive
/// controller in the world.
pub(super) enum Clock {
    Fixed {
        dt: f64,
        steps: u64,
        timeline: Timeline,
    },
    /// `planned`: the solver's step count as the outputs know it.
    Adaptive { planned: u64 },
}

impl Clock {
    /// The clock of the solver about to run (adaptive when [`install`] put a controller in).
    pub(super) fn new(world: &World, dt: f64, steps: u64, timeline: Timeline) -> Self {
        if world.contains_resource::<AdaptiveTimeStep>() {
            Clock::Adaptive { planned: steps }
        } else {
            Clock::Fixed {
                dt,
                steps,
                timeline,
            }
        }
    }

    /// The step count now.
    pub(super) fn steps(&self, world: &World) -> u64 {
        match self {
            Clock::Fixed { steps, .. } => *steps,
            Clock::Adaptive { .. } => world.resource::<AdaptiveTimeStep>().control.steps(),
        }
    }

    /// Whether another pass runs after `kept` kept steps.
    pub(super) fn more(&self, world: &World, kept: u64) -> bool {
        match self {
            Clock::Fixed { steps, .. } => kept < *steps,
            Clock::Adaptive { .. } => world.resource::<AdaptiveTimeStep>().control.more(),
        }
    }

    /// Starts the pass after `kept` kept steps: its time (adaptive: after the decision and
    /// the save or restore of u and v).
    pub(super) fn begin(&self, world: &mut World, kept: u64) -> SimTime {
        match self {
            Clock::Fixed { dt, timeline, .. } => SimTime {
                t: timeline.time(kept + 1, *dt),
                t_prev: timeline.time(kept, *dt),
                dt: *dt,
                step: timeline.offset + kept + 1,
            },
            Clock::Adaptive { .. } => {
                world.resource_scope(|world, mut ctl: Mut<AdaptiveTimeStep>| {
                    ctl.begin_step(&mut world.resource_mut::<Kinematics>())
                })
            }
        }
    }

    /// Whether the pass just run was abandoned (no output, no step counted).
    pub(super) fn abandoned(&self, world: &World) -> bool {
        matches!(self, Clock::Adaptive { .. }) && world.resource::<AdaptiveTimeStep>().abandoned
    }

    /// After kept step `kept`: the outputs learn where the solver ends (`--write-last-frame`
    /// and the rerun stream's last frame): not before its last pass, then at `kept`.
    pub(super) fn replan(&mut self, world: &World, kept: u64, sinks: &mut super::sinks::Sinks) {
        let Clock::Adaptive { planned } = self else {
            return;
        };
        let to = if world.resource::<AdaptiveTimeStep>().control.more() {
            u64::MAX / 4
        } else {
            kept
        };
        if to != *planned {
            sinks.replan(*planned, to);
            *planned = to;
        }
    }

    /// After the solver's last pass: the controller leaves the world.
    pub(super) fn finish(&self, world: &mut World) {
        world.remove_resource::<AdaptiveTimeStep>();
    }
}
