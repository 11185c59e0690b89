//! Where every frame of a run goes: the Exodus outputs and, when asked for, the rerun stream.
//!
//! The solvers only say "this step is done"; this module decides which sink writes it (each at
//! its own frequency) and forces the frame out when the run ends early (see [`super::stop`]).
use std::sync::Arc;

use bevy_ecs::prelude::World;

use crate::Error;
use crate::output::ComputeClasses;
use crate::output::exodus::ExodusOutput;
use crate::output::fields::FrameData;
use crate::output::rerun::{RerunLogger, RerunSettings};
use crate::world::NodeSet;

use super::stop::StopRequest;

/// What the rerun stream needs to start: it starts at the run's first frame, so that its
/// static scene (blocks, node sets, deck) and first cloud show the initial state.
pub(super) struct RerunStart {
    pub settings: RerunSettings,
    pub node_sets: Vec<NodeSet>,
    pub deck: Option<(String, String)>,
}

/// The run's sinks.
pub(super) struct Sinks {
    pub exodus: Vec<ExodusOutput>,
    /// Per Exodus output: whether it writes the run's initial frame (a stream continued after a
    /// restart already has it).
    initial: Vec<bool>,
    rerun_start: Option<RerunStart>,
    rerun: Option<RerunLogger>,
    computes: Arc<ComputeClasses>,
    /// Step number of the run's initial state (non-zero for a run continued from a restart).
    offset: u64,
    /// Step number of the run's last step.
    last_step: u64,
    /// Also write the run's last step to every stream whose frequency skips it (the
    /// `--write-last-frame` option; off by default, so the files are Peridigm's).
    pub write_last: bool,
}

impl Sinks {
    pub fn new(
        exodus: Vec<ExodusOutput>,
        initial: Vec<bool>,
        rerun: Option<RerunStart>,
        computes: Arc<ComputeClasses>,
        offset: u64,
        steps: u64,
    ) -> Self {
        Sinks {
            exodus,
            initial,
            rerun_start: rerun.filter(|r| r.settings.sinks.any()),
            rerun: None,
            computes,
            offset,
            last_step: offset + steps,
            write_last: false,
        }
    }

    /// A solver planned to take `from` steps takes `to`: a Verlet solver with the DLR fork's
    /// `Adapt dt` changes its step count as it runs (`adaptive_verlet`).
    pub fn replan(&mut self, from: u64, to: u64) {
        self.last_step = (self.last_step - from.min(self.last_step)).saturating_add(to);
    }

    /// The initial frame of solver number `index` of the sequence (spec §6.1: every solver
    /// writes its initial state; the first one's may be in a continued stream already). The
    /// rerun stream logs the run's initial state once: a later solver's initial state is the
    /// previous one's last step, logged already.
    pub fn initial_frame(&mut self, world: &World, index: usize, time: f64) -> Result<(), Error> {
        let _timed = systems::timing::Phase::Output.start();
        self.initial_frame_of(&FrameData::new(world), index, time)
    }

    /// [`Sinks::initial_frame`] of a frame computed elsewhere (a distributed run's gather).
    pub fn initial_frame_of(
        &mut self,
        frame: &FrameData,
        index: usize,
        time: f64,
    ) -> Result<(), Error> {
        let _timed = systems::timing::Phase::Output.start();
        for (o, first) in self.exodus.iter_mut().zip(&self.initial) {
            if index > 0 || *first {
                o.write(frame, time)?;
            }
        }
        if let Some(start) = self.rerun_start.take() {
            let mut logger = RerunLogger::start(
                &start.settings,
                frame,
                &self.computes,
                &start.node_sets,
                start.deck,
            )?;
            if let Some(r) = &mut logger {
                r.frame(frame, &self.computes, self.offset, time, self.last_step)?;
            }
            self.rerun = logger;
        }
        Ok(())
    }

    /// The frame after step `step` of the run (1-based, over the whole solver sequence), to
    /// every sink whose frequency asks for it; with `force` (the run ends here) to all of them.
    pub fn step(&mut self, world: &World, step: u64, time: f64, force: bool) -> Result<(), Error> {
        let _timed = systems::timing::Phase::Output.start();
        self.step_of(&FrameData::new(world), step, time, force)
    }

    /// [`Sinks::step`] of a frame computed elsewhere (a distributed run's gather).
    pub fn step_of(
        &mut self,
        frame: &FrameData,
        step: u64,
        time: f64,
        force: bool,
    ) -> Result<(), Error> {
        let _timed = systems::timing::Phase::Output.start();
        let last = self.write_last && self.offset + step == self.last_step;
        for o in self.exodus.iter_mut() {
            if !o.write(frame, time)? && (force || (last && o.in_step_range())) {
                o.write_now(frame, time)?;
            }
        }
        if let Some(r) = &mut self.rerun {
            let step = self.offset + step;
            let last = if force { step } else { self.last_step };
            r.frame(frame, &self.computes, step, time, last)?;
        }
        Ok(())
    }

    /// After a converged step of an implicit solver: its frame, and the end of the run when a
    /// stop was requested (then the frame is written whatever the frequency; see `stop`).
    pub fn solver_step(
        &mut self,
        world: &World,
        time: f64,
        stop: &StopRequest,
        step: u64,
        total: u64,
    ) -> Result<(), Error> {
        let signal = stop.requested();
        self.step(world, step, time, signal.is_some())?;
        match signal {
            Some(signal) => Err(Error::Stopped {
                signal,
                step,
                steps: total,
                time,
                restart: None,
            }),
            None => Ok(()),
        }
    }

    /// Every Exodus output's `Output Frequency` times `factor`, truncated to a whole number
    /// as Peridigm's int `frequency *= multiplier` does (`OutputManagerContainer::
    /// multiplyOutputFrequency`, called per halved load step with `Adaptive output
    /// frequency`). The write counters carry on.
    pub fn multiply_frequency(&mut self, factor: f64) {
        for o in &mut self.exodus {
            o.multiply_frequency(factor);
        }
    }

    /// Every Exodus output's `Output Frequency` set to `frequency` (Peridigm's
    /// `changeOutputFrequency`, the `Output Frequency` of `Switch to Verlet`).
    pub fn set_frequency(&mut self, frequency: i64) {
        for o in &mut self.exodus {
            o.set_frequency(frequency);
        }
    }

    /// Whether [`Sinks::step`] of step `step`, the next one, writes a frame to some sink
    /// (rerun included); a distributed run gathers the frame only then.
    pub fn writes_at(&self, step: u64) -> bool {
        self.rerun
            .as_ref()
            .is_some_and(|r| r.logs(self.offset + step, self.last_step))
            || self.exodus.iter().any(ExodusOutput::writes_next)
            || (self.write_last && self.offset + step == self.last_step)
    }

    /// Closes every sink; returns each Exodus output's and CSV's path with its frame count,
    /// and the recording's path with its frame count.
    pub fn finish(self) -> Result<Vec<(std::path::PathBuf, usize)>, Error> {
        let _timed = systems::timing::Phase::Output.start();
        let mut written = Vec::new();
        for o in &self.exodus {
            written.push((o.path().to_path_buf(), o.frames()));
            written.push((o.csv_path().to_path_buf(), o.frames()));
            written.extend(o.interfaces_written());
        }
        for o in self.exodus {
            o.finish()?;
        }
        if let Some(r) = self.rerun {
            let recording = r.recording().map(|(p, n)| (p.to_path_buf(), n));
            r.finish()?;
            written.extend(recording);
        }
        Ok(written)
    }
}
