//! Exodus II output of one stream: the mesh as Peridigm writes it (one SPHERE element per point,
//! one element block per block, node sets upper-cased), then one frame per written step
//! (spec §10.2). A globals-only stream writes the `.h` file's one-point dummy mesh instead
//! (`OutputManager_ExodusII::initializeExodusDatabaseWithOnlyGlobalData`). Next to it goes the
//! CSV time series; an ASCII stream gets its CDL text when it is finished.
use std::sync::Arc;

use bevy_ecs::prelude::*;
use components::blocks::Blocks;
use components::point::PointData;
use systems::material::BlockMaterials;

use super::csv::CsvSeries;
use super::fields::{FrameData, Layout, Values};
use super::{ComputeClasses, OutputError, OutputSettings, Variable};
use crate::exodus::{ExodusWriter, OutputBlock, OutputMesh, OutputNodeSet, OutputVariables};
use crate::world::NodeSet;

/// Where a stream stood when a restart file was written (see `crate::restart`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct OutputResume {
    /// The file's name in the output directory.
    pub file: String,
    /// Calls of `write` so far (the frequency counter, spec §10.4).
    pub counter: i64,
    /// Frames in the file.
    pub frames: u64,
}

/// How a stream was set up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Start {
    /// A new file; the initial state is written as usual.
    New,
    /// An existing file continued after a restart: frames and counter carry on, so the file
    /// ends up as one uninterrupted run would have written it.
    Continued,
    /// A restart state named this file, but it could not be continued (the reason); it was
    /// written anew.
    Recreated(String),
}

/// An open Exodus stream.
pub struct ExodusOutput {
    settings: OutputSettings,
    computes: Arc<ComputeClasses>,
    writer: ExodusWriter,
    csv: CsvSeries,
    /// Compute classes the stream does not list: they go to the CSV only.
    csv_only: Vec<usize>,
    counter: i64,
    /// `Bond_Damage`: the bond files.
    bonds: Option<super::bonds_vtp::BondOutput>,
    /// `Construct Interfaces`: the interfaces file, written with every frame of this stream.
    interfaces: Option<super::interfaces::InterfaceStream>,
}

impl ExodusOutput {
    /// Creates the file and writes the mesh, or, when `resume` names this stream's file,
    /// continues it from the restart state.
    ///
    /// # Errors
    /// A file cannot be created, or a name is too long for Exodus.
    pub fn setup(
        settings: OutputSettings,
        computes: Arc<ComputeClasses>,
        world: &World,
        node_sets: &[NodeSet],
        resume: Option<&OutputResume>,
    ) -> Result<(Self, Start), OutputError> {
        let (mesh, vars) = layout(&settings, &computes, world, node_sets);
        let listed: Vec<usize> = settings
            .variables
            .iter()
            .filter_map(|v| match v {
                Variable::Compute(k) => Some(*k),
                _ => None,
            })
            .collect();
        let csv_only: Vec<usize> = (0..computes.0.len())
            .filter(|k| !listed.contains(k))
            .collect();
        let mut csv_names = vars.global.clone();
        for &k in &csv_only {
            csv_names.extend(computes.0[k].names());
        }
        let wants_bonds = settings.variables.contains(&Variable::BondDamage);
        let bonds_of = |keep: usize| -> Result<_, OutputError> {
            if wants_bonds {
                Ok(Some(super::bonds_vtp::BondOutput::create(
                    &settings.path,
                    keep,
                )?))
            } else {
                Ok(None)
            }
        };
        let mut start = Start::New;
        if let Some(r) = resume {
            let frames = r.frames as usize;
            match ExodusWriter::reopen(&settings.path, &mesh, &vars, Some(frames)) {
                Ok(writer) if writer.frames_written() == frames => {
                    match CsvSeries::reopen(&settings.csv_path, &csv_names, frames)? {
                        Some(csv) => {
                            let bonds = bonds_of(frames)?;
                            let out = ExodusOutput {
                                settings,
                                computes,
                                writer,
                                csv,
                                csv_only,
                                counter: r.counter,
                                bonds,
                                interfaces: None,
                            };
                            return Ok((out, Start::Continued));
                        }
                        None => {
                            start = Start::Recreated(format!(
                                "{} does not hold the {frames} rows of the restart state",
                                settings.csv_path.display()
                            ))
                        }
                    }
                }
                Ok(writer) => {
                    start = Start::Recreated(format!(
                        "it holds {} of the {frames} frames of the restart state",
                        writer.frames_written()
                    ))
                }
                Err(e) => start = Start::Recreated(e.to_string()),
            }
        }
        let writer = ExodusWriter::create(&settings.path, &mesh, &vars)?;
        let csv = CsvSeries::create(&settings.csv_path, &csv_names)?;
        let bonds = bonds_of(0)?;
        let out = ExodusOutput {
            settings,
            computes,
            writer,
            csv,
            csv_only,
            counter: 0,
            bonds,
            interfaces: None,
        };
        Ok((out, start))
    }

    /// Called once per solver start and once per step: writes a frame at time `t` when the
    /// frequency says so (spec §10.4). Compute classes and globals are evaluated only then.
    ///
    /// # Errors
    /// The write fails.
    pub fn write(&mut self, frame: &FrameData, t: f64) -> Result<bool, OutputError> {
        self.counter += 1;
        if !self.settings.writes(self.counter) {
            return Ok(false);
        }
        self.append(frame, t)?;
        Ok(true)
    }

    /// Writes a frame at time `t` whatever the frequency says, leaving the frequency counter
    /// as it is: the last frame of a run stopped early (see `crate::run::stop`). A stream
    /// that writes no frames at all (`Output Frequency` ≤ 0) writes none here either.
    ///
    /// # Errors
    /// The write fails.
    pub fn write_now(&mut self, frame: &FrameData, t: f64) -> Result<(), OutputError> {
        if self.settings.frequency > 0 {
            self.append(frame, t)?;
        }
        Ok(())
    }

    /// Whether the last [`ExodusOutput::write`] lay within `Initial Output Step` and `Final
    /// Output Step`, of a stream that writes at all: a frame the frequency skipped there may be
    /// written with [`ExodusOutput::write_now`] (`--write-last-frame`).
    pub fn in_step_range(&self) -> bool {
        let s = &self.settings;
        s.frequency > 0 && self.counter >= s.initial_step && self.counter <= s.final_step + 1
    }

    /// `Output Frequency` × `factor`, truncated toward zero like Peridigm's int
    /// `frequency *= multiplier` (`OutputManager_ExodusII::multiplyOutputFrequency`).
    pub fn multiply_frequency(&mut self, factor: f64) {
        self.settings.frequency = (self.settings.frequency as f64 * factor) as i64;
    }

    /// `Output Frequency` = `frequency` (`OutputManager_ExodusII::changeOutputFrequency`).
    pub fn set_frequency(&mut self, frequency: i64) {
        self.settings.frequency = frequency;
    }

    /// Whether the next [`ExodusOutput::write`] writes a frame.
    pub fn writes_next(&self) -> bool {
        self.settings.writes(self.counter + 1)
    }

    fn append(&mut self, frame: &FrameData, t: f64) -> Result<(), OutputError> {
        let mut globals: Vec<f64> = Vec::new();
        let mut nodal: Vec<Vec<f64>> = Vec::new();
        let mut element: Vec<Vec<f64>> = Vec::new();
        for v in &self.settings.variables {
            match v {
                Variable::Point(f) => match &*frame.values(*f) {
                    Values::Vector(v) => {
                        for c in 0..3 {
                            nodal.push(v.iter().map(|x| x[c]).collect());
                        }
                    }
                    Values::Scalar(s) if f.layout() == Layout::NodalScalar => {
                        nodal.push(s.clone());
                    }
                    Values::Scalar(s) => element.push(s.clone()),
                    Values::Tensor(t) => {
                        for c in 0..9 {
                            element.push(t.iter().map(|m| m[c]).collect());
                        }
                    }
                },
                Variable::Component(f, c) => match &*frame.values(*f) {
                    Values::Vector(v) => nodal.push(v.iter().map(|x| x[*c]).collect()),
                    Values::Tensor(t) => element.push(t.iter().map(|m| m[*c]).collect()),
                    Values::Scalar(_) => {
                        unreachable!("invariant: a component is of a vector or tensor")
                    }
                },
                Variable::Global(g) => globals.push(g.value(frame)),
                Variable::Compute(k) => globals.extend(self.computes.0[*k].evaluate(frame)),
                Variable::BondDamage => {}
            }
        }
        if let Some(b) = &mut self.bonds {
            b.write(frame.world, t)?;
        }
        if let Some(i) = &mut self.interfaces {
            i.write(frame, t)?;
        }
        let nodal: Vec<&[f64]> = nodal.iter().map(Vec::as_slice).collect();
        let element: Vec<&[f64]> = element.iter().map(Vec::as_slice).collect();
        self.writer.write_frame(t, &globals, &nodal, &element)?;
        for &k in &self.csv_only {
            globals.extend(self.computes.0[k].evaluate(frame));
        }
        self.csv.append(t, &globals)?;
        Ok(())
    }

    /// Writes the interfaces file with every frame of this stream from now on.
    pub fn attach_interfaces(&mut self, stream: super::interfaces::InterfaceStream) {
        self.interfaces = Some(stream);
    }

    /// The interfaces file this stream writes, with its frame count.
    pub fn interfaces_written(&self) -> Option<(std::path::PathBuf, usize)> {
        self.interfaces.as_ref().map(|i| i.written())
    }

    /// The file being written.
    pub fn path(&self) -> &std::path::Path {
        &self.settings.path
    }

    /// The CSV time series.
    pub fn csv_path(&self) -> &std::path::Path {
        self.csv.path()
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.writer.frames_written()
    }

    /// Where the stream stands, for a restart file.
    pub fn resume_info(&self) -> OutputResume {
        OutputResume {
            file: self
                .settings
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            counter: self.counter,
            frames: self.writer.frames_written() as u64,
        }
    }

    /// Closes the file; an ASCII stream then gets its CDL text (`<file>.cdl`).
    ///
    /// # Errors
    /// The final flush or the CDL file fails.
    pub fn finish(self) -> Result<(), OutputError> {
        self.writer.finish()?;
        if let Some(i) = self.interfaces {
            i.finish()?;
        }
        if let Some(cdl) = self.settings.cdl_path() {
            let text = crate::exodus::cdl::dump(&self.settings.path)?;
            std::fs::write(&cdl, text).map_err(|source| OutputError::Io { path: cdl, source })?;
        }
        Ok(())
    }
}

/// The mesh and variable names of a stream.
fn layout(
    settings: &OutputSettings,
    computes: &ComputeClasses,
    world: &World,
    node_sets: &[NodeSet],
) -> (OutputMesh, OutputVariables) {
    let points = world.resource::<PointData>();
    let blocks = world.resource::<Blocks>();
    let mats = world.resource::<BlockMaterials>();
    let globals_only = settings.globals_only();
    let mesh = if globals_only {
        // One node at the origin in one SPHERE element of block 1, maps = 1, no node sets and
        // no block name (Peridigm writes none for it).
        OutputMesh {
            title: "Peridigm".into(),
            coords: vec![[0.0; 3]],
            node_num_map: vec![1],
            blocks: vec![OutputBlock {
                id: 1,
                name: String::new(),
                elems: vec![0],
                shape: None,
            }],
            node_sets: vec![],
        }
    } else {
        OutputMesh {
            title: "Peridigm".into(),
            coords: points.reference.iter().map(|x| x.to_array()).collect(),
            node_num_map: points.global_id.iter().map(|&g| g as i64 + 1).collect(),
            blocks: blocks
                .0
                .iter()
                .map(|b| OutputBlock {
                    id: b.id,
                    name: b.name.clone(),
                    elems: b.points.iter().map(|&p| p as usize).collect(),
                    shape: None,
                })
                .collect(),
            node_sets: node_sets
                .iter()
                .map(|s| OutputNodeSet {
                    name: s.name.clone(),
                    nodes: s.points.iter().map(|&p| p as usize).collect(),
                })
                .collect(),
        }
    };
    let mut vars = OutputVariables {
        global: vec![],
        nodal: vec![],
        element: vec![],
        truth_table: vec![vec![]; mesh.blocks.len()],
    };
    for v in &settings.variables {
        match v {
            Variable::Point(f) => {
                let name = name_of(*f);
                match f.layout() {
                    Layout::NodalVector => vars
                        .nodal
                        .extend(["X", "Y", "Z"].map(|c| format!("{name}{c}"))),
                    Layout::NodalScalar => vars.nodal.push(name.to_string()),
                    Layout::ElementScalar => {
                        vars.element.push(name.to_string());
                        for (b, row) in vars.truth_table.iter_mut().enumerate() {
                            row.push(f.held_by(&mats.0[b]));
                        }
                    }
                    Layout::ElementTensor => {
                        for c in super::fields::TENSOR_COMPONENTS {
                            vars.element.push(format!("{name}{c}"));
                            for (b, row) in vars.truth_table.iter_mut().enumerate() {
                                row.push(f.held_by(&mats.0[b]));
                            }
                        }
                    }
                }
            }
            Variable::Component(f, c) => {
                let name = name_of(*f);
                if f.layout() == Layout::NodalVector {
                    vars.nodal
                        .push(format!("{name}{}", super::fields::VECTOR_COMPONENTS[*c]));
                } else {
                    vars.element
                        .push(format!("{name}{}", super::fields::TENSOR_COMPONENTS[*c]));
                    for (b, row) in vars.truth_table.iter_mut().enumerate() {
                        row.push(f.held_by(&mats.0[b]));
                    }
                }
            }
            Variable::Global(g) => vars.global.push(g.name().to_string()),
            Variable::Compute(k) => vars.global.extend(computes.0[*k].names()),
            Variable::BondDamage => {}
        }
    }
    (mesh, vars)
}

/// Peridigm's spelling of a field.
pub fn name_of(f: super::Field) -> &'static str {
    if let super::Field::Loaded(name) = f {
        return name;
    }
    super::fields::FIELDS
        .iter()
        .find(|(_, g)| *g == f)
        .map(|(n, _)| *n)
        .expect("invariant: every field has a name")
}
