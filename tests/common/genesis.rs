//! Writes a small Exodus (genesis) mesh of one element block, for the tests of `Exodus Mesh`
//! bond filters (a surface mesh of triangles or quads). Included with `#[path]` by the tests
//! that need it.
use std::path::Path;

use netcdf3::{DataSet, FileWriter, Version};

/// Writes `coords` and one block of `elem_type` elements (`conn`: 0-based node indices,
/// `nodes_per_elem` per element) to `path`.
pub fn write_surface_mesh(
    path: &Path,
    elem_type: &str,
    nodes_per_elem: usize,
    coords: &[[f64; 3]],
    conn: &[usize],
) {
    let n_elem = conn.len() / nodes_per_elem;
    let mut ds = DataSet::new();
    for (name, len) in [
        ("num_dim", 3),
        ("num_nodes", coords.len()),
        ("num_elem", n_elem),
        ("num_el_blk", 1),
        ("num_el_in_blk1", n_elem),
        ("num_nod_per_el1", nodes_per_elem),
    ] {
        ds.add_fixed_dim(name, len).unwrap();
    }
    for c in ["coordx", "coordy", "coordz"] {
        ds.add_var_f64(c, &["num_nodes"]).unwrap();
    }
    ds.add_var_i32("eb_prop1", &["num_el_blk"]).unwrap();
    ds.add_var_i32("connect1", &["num_el_in_blk1", "num_nod_per_el1"])
        .unwrap();
    ds.add_var_attr_string("connect1", "elem_type", elem_type)
        .unwrap();
    let mut w = FileWriter::open(path).unwrap();
    w.set_def(&ds, Version::Classic, 0).unwrap();
    for (k, c) in ["coordx", "coordy", "coordz"].into_iter().enumerate() {
        let v: Vec<f64> = coords.iter().map(|p| p[k]).collect();
        w.write_var_f64(c, &v).unwrap();
    }
    w.write_var_i32("eb_prop1", &[1]).unwrap();
    let one_based: Vec<i32> = conn.iter().map(|&i| i as i32 + 1).collect();
    w.write_var_i32("connect1", &one_based).unwrap();
    w.close().unwrap();
}
