//! `Data Loader`: a nodal scalar field read from the time steps of an Exodus file and
//! interpolated linearly in time (Peridigm `src/core/Peridigm_DataLoader.cpp`).
//!
//! Peridigm registers the field (`Field Name`, nodal, scalar, two-step), checks that the data
//! file's node map is the mesh's, finds the nodal variable of that exact name, and at the
//! time t of every explicit step and output (`Peridigm::executeExplicit`) reads the two
//! stored steps t₁ ≤ t ≤ t₂ of the first such interval and writes
//! (1 − c) d₁ + c d₂ with c = (t − t₁)/(t₂ − t₁). A time outside the file's range stops it.
//! No material of this build reads the field, so it only shows in the output: it is
//! interpolated at each frame's time, the value Peridigm writes there.
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use bevy_ecs::prelude::*;

use crate::deck::{DeckError, ParamList};
use crate::exodus::read_exodus;

/// The field a `Data Loader` list reads, with every stored step.
#[derive(Debug, Clone, PartialEq)]
pub struct DataLoader {
    /// `Field Name`: the nodal variable and the output variable it becomes.
    pub field: &'static str,
    /// `File Name`, as resolved.
    pub path: PathBuf,
    /// Times of the stored steps, in file order.
    pub times: Vec<f64>,
    /// The variable at every stored step, in the file's node order.
    pub steps: Vec<Vec<f64>>,
    /// File node (column) of each global point id.
    pub column: HashMap<u64, usize>,
}

/// The world's data loader, if the deck has one.
#[derive(Resource, Debug, Clone, Default)]
pub struct LoadedField(pub Option<std::sync::Arc<DataLoader>>);

impl DataLoader {
    /// The interval Peridigm reads for time `t`: the first stored pair t_k ≤ t ≤ t_{k+1}.
    pub fn interval(&self, t: f64) -> Option<usize> {
        self.times.windows(2).position(|w| t >= w[0] && t <= w[1])
    }

    /// The field at time `t` for the points of global ids `global_ids`, or `None` when `t` is
    /// outside the file's times (where Peridigm stops).
    pub fn values_at(&self, t: f64, global_ids: &[u64]) -> Option<Vec<f64>> {
        let k = self.interval(t)?;
        let (t1, t2) = (self.times[k], self.times[k + 1]);
        let (d1, d2) = (&self.steps[k], &self.steps[k + 1]);
        let c = (t - t1) / (t2 - t1);
        Some(
            global_ids
                .iter()
                .map(|g| {
                    let j = self.column[g];
                    (1.0 - c) * d1[j] + c * d2[j]
                })
                .collect(),
        )
    }
}

/// Reads the deck's `Data Loader` list (`File Name`, `Field Name`, both required), relative
/// to `base`, for a model whose points have global ids `global_ids`.
///
/// # Errors
/// Unknown keys, an unreadable file, a node map that is not the mesh's, a missing variable
/// (Peridigm lists the file's variables), fewer than two stored steps, or a field name that is
/// one of this build's own fields.
pub fn read(list: &ParamList, base: &Path, global_ids: &[u64]) -> Result<DataLoader, DeckError> {
    list.check_keys(&["File Name", "Field Name"])?;
    let name = list.req_str("File Name")?;
    let field = list.req_str("Field Name")?;
    let file_span = list.span_of("File Name");
    let invalid = |m: String| DeckError::invalid(file_span, "File Name", m);
    if crate::output::fields::FIELDS
        .iter()
        .any(|(n, _)| n.eq_ignore_ascii_case(field))
    {
        return Err(DeckError::unsupported(
            list.span_of("Field Name"),
            "Data Loader: Field Name",
            format!(
                "{field} is a field this build computes; loading it over the computed one is not implemented"
            ),
        ));
    }
    let path = base.join(name);
    let file = read_exodus(&path)
        .map_err(|e| invalid(format!("cannot read the Data Loader file: {e}")))?;
    let n = file.num_nodes();
    if n != global_ids.len() {
        return Err(invalid(format!(
            "it has {n} nodes where the model has {} points (Peridigm: \"unexpected array length\")",
            global_ids.len()
        )));
    }
    // Peridigm: the data file's node map must be the mesh's ("node map in mesh file and node
    // map in data file do not match").
    let ids: Vec<u64> = if file.node_num_map.is_empty() {
        (0..n as u64).collect()
    } else {
        file.node_num_map
            .iter()
            .map(|&m| (m - 1).max(0) as u64)
            .collect()
    };
    let column: HashMap<u64, usize> = ids.iter().enumerate().map(|(j, &g)| (g, j)).collect();
    if let Some(g) = global_ids.iter().find(|g| !column.contains_key(g)) {
        return Err(invalid(format!(
            "its node map does not match the mesh's: point {} has no node in it (Peridigm: \"node map in mesh file and node map in data file do not match\")",
            g + 1
        )));
    }
    let Some(k) = file.nodal_var_names.iter().position(|v| v == field) else {
        return Err(DeckError::invalid(
            list.span_of("Field Name"),
            "Field Name",
            format!(
                "{} has no nodal variable {field}; its nodal variables are: {}",
                path.display(),
                file.nodal_var_names.join(", ")
            ),
        ));
    };
    if file.times.len() < 2 {
        return Err(invalid(format!(
            "it stores {} time step(s); interpolating in time needs two or more",
            file.times.len()
        )));
    }
    let steps = (0..file.times.len())
        .map(|s| file.nodal_var(s, k))
        .collect();
    Ok(DataLoader {
        // One field name per run, kept for the output's lifetime.
        field: Box::leak(field.to_string().into_boxed_str()),
        path,
        times: file.times.clone(),
        steps,
        column,
    })
}
