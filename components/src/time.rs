//! Simulation time of the step being computed.
use bevy_ecs::prelude::*;

/// Times of the current step (spec §6.2: t_prev = t_n, t = t_{n+1}).
#[derive(Resource, Debug, Default, Clone, Copy, PartialEq)]
pub struct SimTime {
    /// Time of the state being computed (t_{n+1}).
    pub t: f64,
    /// Time of the last accepted state (t_n).
    pub t_prev: f64,
    /// Time step Δt.
    pub dt: f64,
    /// Step number n+1 of the state being computed (0 during initialisation).
    pub step: u64,
}
