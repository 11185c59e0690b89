//! Exodus II input and output without a C library (spec §10, "Exodus output").
//!
//! * [`write`](mod@write): an appending writer of netCDF classic "64-bit offset" (CDF-2)
//!   Exodus II files laid out like the Peridigm gold files (`test/regression/*/..._gold.e`):
//!   SPHERE element blocks of one node per point, node sets numbered 1..n in byte order of their
//!   names, nodal, element and global result variables (spec §10.2). Each frame is appended and
//!   then counted in the header, so a reader, or what a killed run leaves behind, always holds
//!   complete frames only; [`ExodusWriter::reopen`] continues such a file after a restart.
//! * [`read`](mod@read): a reader of any Exodus II file in the netCDF classic formats (CDF-1 and
//!   CDF-2) through the pure-Rust `netcdf3` crate; netCDF-4 (HDF5) files are read through the
//!   `netcdf` crate when the cargo feature `netcdf` is on.
//!
//! The format facts used here (variable names, dimension names, NUL-padded name arrays of
//! `len_name` = 33 characters, `maximum_name_length` = 32, one QA record) are those of the golds, as
//! described in spec §10.2 and `docs/exodus-io-notes.md`.

pub mod cdl;
pub mod conjoin;
mod header_check;
#[cfg(feature = "netcdf")]
mod netcdf4;
pub mod read;
pub mod write;

#[cfg(test)]
pub(crate) mod tests;

use std::path::{Path, PathBuf};

pub use read::{ExodusBlock, ExodusFile, ExodusNodeSet, read_exodus, read_exodus_bytes};
pub use write::{
    ElementShape, ExodusWriter, OutputBlock, OutputMesh, OutputNodeSet, OutputVariables,
};

/// Longest name (block, node set, variable, coordinate) Exodus stores: the golds' global attribute
/// `maximum_name_length`.
pub const MAX_NAME_LENGTH: usize = 32;

/// Longest title Exodus stores (`MAX_LINE_LENGTH`).
pub const MAX_TITLE_LENGTH: usize = 80;

/// Everything that can go wrong reading or writing an Exodus file. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ExodusError {
    /// The operating system refused a read, write or seek.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not a (readable) Exodus II file, or lacks something every Exodus file holds.
    #[error("{}: not a readable Exodus II file: {message}", path.display())]
    Format { path: PathBuf, message: String },
    /// The file is netCDF-4 (HDF5) or CDF-5, and this build has no reader for it.
    #[error(
        "{}: this is a {format} file; this build reads only netCDF classic (CDF-1/CDF-2) Exodus files: rebuild with `--features netcdf` (needs the system libnetcdf) to read it",
        path.display()
    )]
    UnsupportedFormat { path: PathBuf, format: &'static str },
    /// What the caller asked to write does not fit the format or is inconsistent.
    #[error("{}: cannot write: {message}", path.display())]
    InvalidOutput { path: PathBuf, message: String },
    /// Two results cannot be joined into one time series ([`conjoin::conjoin`]).
    #[error("{}: cannot be joined with {}: {message}", path.display(), first.display())]
    Conjoin {
        path: PathBuf,
        first: PathBuf,
        message: String,
    },
    /// A frame does not match the variables declared in [`ExodusWriter::create`].
    #[error("{}: frame {frame}: {message}", path.display())]
    BadFrame {
        path: PathBuf,
        frame: usize,
        message: String,
    },
}

impl ExodusError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        ExodusError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn format(path: &Path, message: impl Into<String>) -> Self {
        ExodusError::Format {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn invalid(path: &Path, message: impl Into<String>) -> Self {
        ExodusError::InvalidOutput {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}
