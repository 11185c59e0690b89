//! Exodus II output of one stream: the mesh as Peridigm writes it (one SPHERE element per point,
//! one element block per block, node sets upper-cased), then one frame per written step
//! (spec §10.2).
use bevy_ecs::prelude::*;
use components::blocks::Blocks;
use components::point::PointData;
use systems::material::BlockMaterials;

use super::OutputSettings;
use super::fields::Layout;
use crate::exodus::{
    ExodusError, ExodusWriter, OutputBlock, OutputMesh, OutputNodeSet, OutputVariables,
};
use crate::world::NodeSet;

/// An open Exodus stream.
pub struct ExodusOutput {
    settings: OutputSettings,
    writer: ExodusWriter,
    counter: i64,
}

impl ExodusOutput {
    /// Creates the file and writes the mesh.
    ///
    /// # Errors
    /// The file cannot be created or a name is too long for Exodus.
    pub fn setup(
        settings: OutputSettings,
        world: &World,
        node_sets: &[NodeSet],
    ) -> Result<Self, ExodusError> {
        let points = world.resource::<PointData>();
        let blocks = world.resource::<Blocks>();
        let mats = world.resource::<BlockMaterials>();
        let mesh = OutputMesh {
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
                })
                .collect(),
            node_sets: node_sets
                .iter()
                .map(|s| OutputNodeSet {
                    name: s.name.clone(),
                    nodes: s.points.iter().map(|&p| p as usize).collect(),
                })
                .collect(),
        };
        let mut vars = OutputVariables {
            global: vec![],
            nodal: vec![],
            element: vec![],
            truth_table: vec![vec![]; blocks.0.len()],
        };
        for f in &settings.fields {
            let name = name_of(*f);
            match f.layout() {
                Layout::NodalVector => vars
                    .nodal
                    .extend(["X", "Y", "Z"].map(|c| format!("{name}{c}"))),
                Layout::ElementScalar => {
                    vars.element.push(name.to_string());
                    for (b, row) in vars.truth_table.iter_mut().enumerate() {
                        row.push(f.held_by(&mats.0[b]));
                    }
                }
            }
        }
        let writer = ExodusWriter::create(&settings.path, &mesh, &vars)?;
        Ok(ExodusOutput {
            settings,
            writer,
            counter: 0,
        })
    }

    /// Called once per solver start and once per step: writes a frame at time `t` when the
    /// frequency says so (spec §10.4).
    ///
    /// # Errors
    /// The write fails.
    pub fn write(&mut self, world: &World, t: f64) -> Result<bool, ExodusError> {
        self.counter += 1;
        if !self.settings.writes(self.counter) {
            return Ok(false);
        }
        let mut nodal: Vec<Vec<f64>> = Vec::new();
        let mut element: Vec<Vec<f64>> = Vec::new();
        for f in &self.settings.fields {
            match f.layout() {
                Layout::NodalVector => {
                    let v = f.vector(world);
                    for c in 0..3 {
                        nodal.push(v.iter().map(|x| x[c]).collect());
                    }
                }
                Layout::ElementScalar => element.push(f.scalar(world)),
            }
        }
        let nodal: Vec<&[f64]> = nodal.iter().map(Vec::as_slice).collect();
        let element: Vec<&[f64]> = element.iter().map(Vec::as_slice).collect();
        self.writer.write_frame(t, &[], &nodal, &element)?;
        Ok(true)
    }

    /// The file being written.
    pub fn path(&self) -> &std::path::Path {
        &self.settings.path
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.writer.frames_written()
    }

    /// Closes the file.
    ///
    /// # Errors
    /// The final flush fails.
    pub fn finish(self) -> Result<(), ExodusError> {
        self.writer.finish()
    }
}

/// Peridigm's spelling of a field.
pub fn name_of(f: super::Field) -> &'static str {
    super::fields::FIELDS
        .iter()
        .find(|(_, g)| *g == f)
        .map(|(n, _)| *n)
        .expect("invariant: every field has a name")
}
