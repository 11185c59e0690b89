//! The `Interfaces.e` stream of `Construct Interfaces` (Peridigm
//! `src/core/Peridigm_InterfaceData.cpp`, see [`crate::world::discretization::interfaces`]).
//! It rides on the run's first Exodus output: Peridigm's `OutputManager_ExodusII::write` calls
//! `InterfaceData::WriteExodusOutput` with every frame it writes, at the same time.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::OutputError;
use super::fields::{Field, FrameData, Values};
use crate::exodus::ExodusWriter;
use crate::world::discretization::interfaces::Interfaces;

/// An open interfaces file.
pub struct InterfaceStream {
    interfaces: Arc<Interfaces>,
    writer: ExodusWriter,
    /// Apertures computed at the previous frame: Peridigm writes them, then updates them.
    aperture: Vec<f64>,
}

impl InterfaceStream {
    /// Creates the file with the faces and no frame (`InitializeExodusOutput`).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn create(path: &Path, interfaces: Arc<Interfaces>) -> Result<Self, OutputError> {
        let (mesh, vars) = interfaces.output_mesh();
        let writer = ExodusWriter::create(path, &mesh, &vars)?;
        let aperture = vec![0.0; interfaces.left.len()];
        Ok(InterfaceStream {
            interfaces,
            writer,
            aperture,
        })
    }

    /// One frame at `t` (`WriteExodusOutput`): the time and the apertures as floats, as
    /// Peridigm writes them, then the apertures of this frame's positions for the next one.
    ///
    /// # Errors
    /// The write fails.
    pub fn write(&mut self, frame: &FrameData, t: f64) -> Result<(), OutputError> {
        let values: Vec<f64> = self
            .interfaces
            .in_file_order(&self.aperture)
            .into_iter()
            .map(|a| a as f32 as f64)
            .collect();
        self.writer
            .write_frame(t as f32 as f64, &[], &[], &[&values])?;
        let positions = |f: Field| -> Vec<[f64; 3]> {
            match &*frame.values(f) {
                Values::Vector(v) => v.iter().map(|p| p.to_array()).collect(),
                _ => unreachable!("invariant: coordinates are vectors"),
            }
        };
        self.aperture = self.interfaces.apertures(
            &positions(Field::ModelCoordinates),
            &positions(Field::Coordinates),
        );
        Ok(())
    }

    /// The file, with its frame count.
    pub fn written(&self) -> (PathBuf, usize) {
        (
            self.writer.path().to_path_buf(),
            self.writer.frames_written(),
        )
    }

    /// Closes the file.
    ///
    /// # Errors
    /// The final flush fails.
    pub fn finish(self) -> Result<(), OutputError> {
        self.writer.finish()?;
        Ok(())
    }
}
