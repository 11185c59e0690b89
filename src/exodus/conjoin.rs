//! Joins the time series of several Exodus results of one model into one, as SEACAS `conjoin`
//! does in Peridigm's regression scripts: a run with several output lists writes one file per
//! list (`Peridigm_OutputManager_ExodusII.cpp`), and a case such as
//! `Compression_QS_Explicit_MultiFreqOutput_3x2x2` joins `<case>_QS.e` and `<case>_Explicit.e`
//! (`conjoin -output <case>.e <case>_QS.e <case>_Explicit.e`, `np1/<case>.py`) before exodiff
//! compares the joined file with `<case>_gold.e`.
//!
//! The parts are taken in the order given. The mesh (coordinates, maps, blocks, node sets) and
//! the variable names of every part must be those of the first. A later part supersedes an
//! earlier one from its first time on, as conjoin does for a restarted run: the earlier part's
//! steps at or after the first time of any later part are dropped. Parts without steps add
//! nothing.
use super::{ExodusError, ExodusFile};

/// The parts' steps as one file (see the module documentation); the first part's mesh and
/// header. With one part, that part.
///
/// # Errors
/// No parts, or a part whose mesh or variables differ from the first's.
pub fn conjoin(mut parts: Vec<ExodusFile>) -> Result<ExodusFile, ExodusError> {
    if parts.is_empty() {
        return Err(ExodusError::InvalidOutput {
            path: "conjoin".into(),
            message: "no files to join".into(),
        });
    }
    for part in &parts[1..] {
        if let Some(message) = mismatch(&parts[0], part) {
            return Err(ExodusError::Conjoin {
                path: part.path.clone(),
                first: parts[0].path.clone(),
                message,
            });
        }
    }
    // The steps each part keeps: those before the first time of every later part.
    let mut keep: Vec<Vec<usize>> = Vec::with_capacity(parts.len());
    let mut later_start = f64::INFINITY;
    for part in parts.iter().rev() {
        keep.push(
            (0..part.num_steps())
                .filter(|&s| part.times[s] < later_start)
                .collect(),
        );
        if let Some(&t) = part.times.first() {
            later_start = later_start.min(t);
        }
    }
    keep.reverse();
    let mut joined = parts.swap_remove(0);
    let first_keep = &keep[0];
    let n_nodes = joined.num_nodes();
    let rest: Vec<(&ExodusFile, &Vec<usize>)> = parts.iter().zip(&keep[1..]).collect();
    let mut times = Vec::new();
    let mut globals = Vec::new();
    let mut nodal: Vec<Vec<f64>> = vec![Vec::new(); joined.nodal.len()];
    let mut element: Vec<Vec<Option<Vec<f64>>>> = joined
        .element
        .iter()
        .map(|blocks| {
            blocks
                .iter()
                .map(|b| b.as_ref().map(|_| Vec::new()))
                .collect()
        })
        .collect();
    let sources = std::iter::once((&joined, first_keep)).chain(rest.iter().copied());
    for (part, steps) in sources {
        for &s in steps {
            times.push(part.times[s]);
            globals.push(part.globals[s].clone());
            for (k, values) in nodal.iter_mut().enumerate() {
                values.extend_from_slice(&part.nodal[k][s * n_nodes..(s + 1) * n_nodes]);
            }
            for (k, blocks) in element.iter_mut().enumerate() {
                for (b, values) in blocks.iter_mut().enumerate() {
                    if let (Some(out), Some(v)) = (values, &part.element[k][b]) {
                        let n = joined.blocks[b].num_elems;
                        out.extend_from_slice(&v[s * n..(s + 1) * n]);
                    }
                }
            }
        }
    }
    joined.times = times;
    joined.globals = globals;
    joined.nodal = nodal;
    joined.element = element;
    Ok(joined)
}

/// What makes `part` differ from `first` in mesh or variables, if anything.
fn mismatch(first: &ExodusFile, part: &ExodusFile) -> Option<String> {
    if part.num_nodes() != first.num_nodes() || part.node_num_map != first.node_num_map {
        return Some(format!(
            "its nodes differ ({} nodes against {})",
            part.num_nodes(),
            first.num_nodes()
        ));
    }
    if part.coords != first.coords {
        return Some("its node coordinates differ".into());
    }
    let shape = |f: &ExodusFile| -> Vec<(i64, usize)> {
        f.blocks.iter().map(|b| (b.id, b.num_elems)).collect()
    };
    if shape(part) != shape(first) || part.elem_num_map != first.elem_num_map {
        return Some("its element blocks differ".into());
    }
    for (what, a, b) in [
        ("global", &part.global_var_names, &first.global_var_names),
        ("nodal", &part.nodal_var_names, &first.nodal_var_names),
        ("element", &part.element_var_names, &first.element_var_names),
    ] {
        if a != b {
            return Some(format!(
                "its {what} variables differ ({} against {})",
                a.join(", "),
                b.join(", ")
            ));
        }
    }
    for k in 0..first.element.len() {
        for b in 0..first.blocks.len() {
            if first.element[k][b].is_some() != part.element[k][b].is_some() {
                return Some(format!(
                    "block {} holds element variable {} in one file only",
                    first.blocks[b].id, first.element_var_names[k]
                ));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two nodes, one block of two elements, nodal `U` and element `D`; step s of `times` holds
    /// U = (10 t, 20 t) and D = (t, 2 t), so every value says which step it came from.
    fn part(name: &str, times: &[f64]) -> ExodusFile {
        let mut f = ExodusFile {
            path: name.into(),
            coords: vec![[0.0; 3], [1.0, 0.0, 0.0]],
            node_num_map: vec![1, 2],
            elem_num_map: vec![1, 2],
            blocks: vec![super::super::ExodusBlock {
                id: 1,
                num_elems: 2,
                ..Default::default()
            }],
            times: times.to_vec(),
            global_var_names: vec!["G".into()],
            nodal_var_names: vec!["U".into()],
            element_var_names: vec!["D".into()],
            ..Default::default()
        };
        f.globals = times.iter().map(|&t| vec![-t]).collect();
        f.nodal = vec![times.iter().flat_map(|&t| [10.0 * t, 20.0 * t]).collect()];
        f.element = vec![vec![Some(
            times.iter().flat_map(|&t| [t, 2.0 * t]).collect(),
        )]];
        f
    }

    #[test]
    fn later_parts_follow_and_supersede_from_their_first_time() {
        // The solver-sequence case: disjoint times, the steps one after the other.
        let j = conjoin(vec![part("qs", &[0.0, 1.0, 2.0]), part("ex", &[2.5, 3.5])]).unwrap();
        assert_eq!(j.times, vec![0.0, 1.0, 2.0, 2.5, 3.5]);
        for (s, &t) in j.times.iter().enumerate() {
            assert_eq!(j.nodal_var(s, 0), vec![10.0 * t, 20.0 * t]);
            assert_eq!(j.element_var(s, 0), vec![Some(t), Some(2.0 * t)]);
            assert_eq!(j.global_vars(s), vec![-t]);
        }
        // A restart: the second part starts at 1.0, so the first part's 1.0 and 2.0 go.
        let j = conjoin(vec![part("a", &[0.0, 1.0, 2.0]), part("b", &[1.0, 3.0])]).unwrap();
        assert_eq!(j.times, vec![0.0, 1.0, 3.0]);
        assert_eq!(j.path, std::path::PathBuf::from("a"));
        // An empty part adds nothing and cuts nothing.
        let j = conjoin(vec![part("a", &[0.0, 1.0]), part("e", &[])]).unwrap();
        assert_eq!(j.times, vec![0.0, 1.0]);
    }

    #[test]
    fn parts_of_another_model_are_refused_naming_both_files() {
        let mut other = part("b.e", &[1.0]);
        other.nodal_var_names = vec!["V".into()];
        let e = conjoin(vec![part("a.e", &[0.0]), other])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("b.e: cannot be joined with a.e"), "{e}");
        assert!(e.contains("nodal variables differ (V against U)"), "{e}");
        let mut moved = part("c.e", &[1.0]);
        moved.coords[1][0] = 2.0;
        let e = conjoin(vec![part("a.e", &[0.0]), moved])
            .unwrap_err()
            .to_string();
        assert!(e.contains("coordinates differ"), "{e}");
        assert!(conjoin(Vec::new()).is_err());
    }
}
