//! Tests of the Exodus writer and reader: round trips, partial files, restarts, and every mesh
//! and gold under the cases folder.

use std::path::{Path, PathBuf};

use super::*;

/// The acceptance cases folder: env `PERIDIGM_CASES`, else `shared/peridigm-cases` beside the
/// crate. `None` (test skipped) only when it is missing and env `CI` is not "true".
pub(crate) fn cases_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("PERIDIGM_CASES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../shared/peridigm-cases"
            ))
        });
    if dir.is_dir() {
        Some(dir)
    } else if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "cases folder {} is missing (set PERIDIGM_CASES)",
            dir.display()
        );
    } else {
        eprintln!("skipped: no cases folder at {}", dir.display());
        None
    }
}

/// Files under `dir` (one level of case folders) whose name ends with one of `suffixes`.
pub(crate) fn case_files(dir: &Path, suffixes: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    for folder in folders {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                let name = p.file_name().unwrap().to_string_lossy().to_string();
                suffixes.iter().any(|s| name.ends_with(s))
            })
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

/// Keeps a copy of a written file in env `EXODUS_TEST_OUT` (to check it with other tools).
fn keep(path: &Path) {
    if let Some(dir) = std::env::var_os("EXODUS_TEST_OUT") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(path, dir.join(path.file_name().unwrap())).unwrap();
    }
}

/// 10 nodes in three blocks (one of them holding nodes out of index order), four node sets (one
/// empty), two globals, four nodal and three element variables, one false truth-table entry.
fn sample() -> (OutputMesh, OutputVariables) {
    let n = 10;
    let mesh = OutputMesh {
        title: "Peridigm".into(),
        coords: (0..n)
            .map(|i| [i as f64 * 0.5, -(i as f64), 1.0 + i as f64 * 0.25])
            .collect(),
        node_num_map: (0..n).map(|i| 100 + 3 * i as i64).collect(),
        blocks: vec![
            OutputBlock {
                id: 1,
                name: "block_1".into(),
                elems: vec![0, 1, 2, 3],
                shape: None,
            },
            OutputBlock {
                id: 7,
                name: "block_7".into(),
                elems: vec![9, 5, 7],
                shape: None,
            },
            OutputBlock {
                id: 3,
                name: "block_3".into(),
                elems: vec![4, 6, 8],
                shape: None,
            },
        ],
        node_sets: vec![
            OutputNodeSet {
                name: "NODELIST_2".into(),
                nodes: vec![9, 8],
            },
            OutputNodeSet {
                name: "RANK_DEFICIENT_NODES".into(),
                nodes: vec![],
            },
            OutputNodeSet {
                name: "NODELIST_11".into(),
                nodes: vec![0, 1, 2],
            },
            OutputNodeSet {
                name: "Max X Node Set".into(),
                nodes: vec![5],
            },
        ],
    };
    let vars = OutputVariables {
        global: vec!["Global_Kinetic_Energy".into(), "Max_DisplacementX".into()],
        nodal: vec![
            "DisplacementX".into(),
            "DisplacementY".into(),
            "DisplacementZ".into(),
            "VelocityX".into(),
        ],
        element: vec!["Element_Id".into(), "Lambda".into(), "Damage".into()],
        truth_table: vec![
            vec![true, false, true],
            vec![true, true, true],
            vec![true, true, false],
        ],
    };
    (mesh, vars)
}

/// (time, globals, nodal arrays, element arrays) of one frame.
type Frame = (f64, Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>);

fn frame_values(step: usize, n: usize) -> Frame {
    let s = step as f64;
    let time = 0.1 * s;
    let global = vec![1.5 * s, -2.0 * s * s];
    let nodal = (0..4)
        .map(|k| {
            (0..n)
                .map(|i| s * 1e-3 * (i as f64 + 1.0) + k as f64)
                .collect()
        })
        .collect();
    let element = (0..3)
        .map(|k| {
            (0..n)
                .map(|i| 10.0 * k as f64 + i as f64 + s * 0.01)
                .collect()
        })
        .collect();
    (time, global, nodal, element)
}

fn write_sample(path: &Path, frames: usize) -> (OutputMesh, OutputVariables) {
    let (mesh, vars) = sample();
    let mut w = ExodusWriter::create(path, &mesh, &vars).unwrap();
    for s in 0..frames {
        put_frame(&mut w, s, mesh.coords.len());
    }
    assert_eq!(w.frames_written(), frames);
    w.finish().unwrap();
    (mesh, vars)
}

fn put_frame(w: &mut ExodusWriter, s: usize, n: usize) {
    let (t, g, nod, el) = frame_values(s, n);
    let nod: Vec<&[f64]> = nod.iter().map(Vec::as_slice).collect();
    let el: Vec<&[f64]> = el.iter().map(Vec::as_slice).collect();
    w.write_frame(t, &g, &nod, &el).unwrap();
}

/// Checks everything `read_exodus` returns against what was written.
fn check_sample(path: &Path, frames: usize) {
    let (mesh, vars) = sample();
    let f = read_exodus(path).unwrap();
    let n = mesh.coords.len();
    assert_eq!(f.format, "CDF-2");
    assert_eq!(f.title, "Peridigm");
    assert_eq!(f.num_dim, 3);
    assert_eq!(f.coord_names, ["x", "y", "z"]);
    assert_eq!(f.coords, mesh.coords);
    assert_eq!(f.node_num_map, mesh.node_num_map);
    let elem_ids: Vec<i64> = mesh
        .blocks
        .iter()
        .flat_map(|b| b.elems.iter().map(|&e| mesh.node_num_map[e]))
        .collect();
    assert_eq!(f.elem_num_map, elem_ids);
    assert_eq!(f.blocks.len(), 3);
    for (got, want) in f.blocks.iter().zip(&mesh.blocks) {
        assert_eq!(got.id, want.id);
        assert_eq!(got.name, want.name);
        assert_eq!(got.elem_type, "SPHERE");
        assert_eq!(got.nodes_per_elem, 1);
        assert_eq!(got.num_elems, want.elems.len());
        assert_eq!(got.connectivity, want.elems);
        assert_eq!(got.num_attr, 0);
    }
    // Sorted by byte order, numbered 1..n.
    let names: Vec<&str> = f.node_sets.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "Max X Node Set",
            "NODELIST_11",
            "NODELIST_2",
            "RANK_DEFICIENT_NODES"
        ]
    );
    assert_eq!(
        f.node_sets.iter().map(|s| s.id).collect::<Vec<_>>(),
        [1, 2, 3, 4]
    );
    assert_eq!(f.node_sets[0].nodes, [5]);
    assert_eq!(f.node_sets[1].nodes, [0, 1, 2]);
    assert_eq!(f.node_sets[2].nodes, [9, 8]);
    assert!(f.node_sets[3].nodes.is_empty());
    assert_eq!(f.qa_records.len(), 1);
    assert_eq!(f.qa_records[0][0], "peridigm");
    assert_eq!(f.qa_records[0][1], env!("CARGO_PKG_VERSION"));
    assert_eq!(f.qa_records[0][2].len(), 8);
    assert_eq!(f.qa_records[0][3].len(), 8);
    assert_eq!(f.global_var_names, vars.global);
    assert_eq!(f.nodal_var_names, vars.nodal);
    assert_eq!(f.element_var_names, vars.element);
    assert_eq!(f.num_steps(), frames);
    for s in 0..frames {
        let (t, g, nod, el) = frame_values(s, n);
        assert_eq!(f.times[s], t);
        assert_eq!(f.global_vars(s), g);
        for (k, want) in nod.iter().enumerate() {
            assert_eq!(&f.nodal_var(s, k), want);
        }
        for (k, full) in el.iter().enumerate() {
            let got = f.element_var(s, k);
            let mut at = 0;
            for (b, blk) in mesh.blocks.iter().enumerate() {
                for &e in &blk.elems {
                    let want = vars.truth_table[b][k].then_some(full[e]);
                    assert_eq!(got[at], want, "step {s} var {k} block {b}");
                    at += 1;
                }
                assert_eq!(f.element_var_held(k, b), vars.truth_table[b][k]);
            }
        }
    }
}

#[test]
fn round_trip_many_frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sample_many.e");
    write_sample(&path, 57);
    check_sample(&path, 57);
    keep(&path);
}

#[test]
fn round_trip_zero_and_one_frame() {
    let dir = tempfile::tempdir().unwrap();
    for frames in [0, 1] {
        let path = dir.path().join(format!("sample_{frames}.e"));
        write_sample(&path, frames);
        check_sample(&path, frames);
        keep(&path);
    }
}

/// The file as `netcdf3` sees it: every dimension, variable and value written.
#[test]
fn netcdf3_reads_the_layout() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("layout.e");
    let (mesh, _) = write_sample(&path, 3);
    let mut r = netcdf3::FileReader::open(&path).unwrap();
    assert_eq!(r.version(), netcdf3::Version::Offset64Bit);
    let ds = r.data_set();
    assert_eq!(ds.num_records(), Some(3));
    assert_eq!(ds.dim_size("len_name"), Some(33));
    assert_eq!(ds.dim_size("len_string"), Some(33));
    assert_eq!(ds.dim_size("num_nodes"), Some(10));
    assert_eq!(ds.dim_size("num_elem"), Some(10));
    assert_eq!(ds.dim_size("num_node_sets"), Some(4));
    assert_eq!(ds.dim_size("num_nod_ns4"), None, "empty set has no list");
    assert!(!ds.has_var("node_ns4"));
    assert_eq!(
        ds.get_global_attr_i32("maximum_name_length"),
        Some(&[32][..])
    );
    assert_eq!(
        ds.get_global_attr_i32("floating_point_word_size"),
        Some(&[8][..])
    );
    assert_eq!(
        ds.get_global_attr_as_string("title").as_deref(),
        Some("Peridigm\0")
    );
    assert_eq!(
        ds.get_var_attr_as_string("connect2", "elem_type")
            .as_deref(),
        Some("SPHERE\0")
    );
    assert!(!ds.has_var("vals_elem_var2eb1"));
    assert!(!ds.has_var("vals_elem_var3eb3"));
    assert!(ds.has_var("vals_elem_var3eb2"));
    assert!(!ds.has_var("info_records"));
    assert_eq!(r.read_var_i32("ns_status").unwrap(), [1, 1, 1, 0]);
    assert_eq!(r.read_var_i32("ns_prop1").unwrap(), [1, 2, 3, 4]);
    assert_eq!(r.read_var_i32("eb_prop1").unwrap(), [1, 7, 3]);
    assert_eq!(r.read_var_i32("connect2").unwrap(), [10, 6, 8]);
    assert_eq!(
        r.read_var_i32("elem_var_tab").unwrap(),
        [1, 0, 1, 1, 1, 1, 1, 1, 0]
    );
    assert_eq!(
        r.read_var_f64("coordy").unwrap(),
        mesh.coords.iter().map(|p| p[1]).collect::<Vec<_>>()
    );
    assert_eq!(r.read_var_f64("time_whole").unwrap(), [0.0, 0.1, 0.2]);
    let (_, g, nod, el) = frame_values(2, 10);
    assert_eq!(r.read_record_f64("vals_glo_var", 2).unwrap(), g);
    assert_eq!(r.read_record_f64("vals_nod_var4", 2).unwrap(), nod[3]);
    assert_eq!(
        r.read_record_f64("vals_elem_var2eb2", 2).unwrap(),
        [el[1][9], el[1][5], el[1][7]]
    );
}

/// A run killed while writing a frame leaves the header counting only the frames before it.
#[test]
fn killed_run_keeps_complete_frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("killed.e");
    let (mesh, vars) = sample();
    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    for s in 0..3 {
        put_frame(&mut w, s, 10);
    }
    let frame = w.frame_bytes();
    drop(w);
    // Half of a fourth record reached the disk, not the header update.
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.extend(std::iter::repeat_n(0x5a, frame as usize / 2));
    std::fs::write(&path, &bytes).unwrap();
    check_sample(&path, 3);
    keep(&path);

    // A copy cut short: the header counts 3 frames, the data holds 2.5.
    let cut = dir.path().join("cut_short.e");
    let full_len = bytes.len() - frame as usize / 2;
    std::fs::write(&cut, &bytes[..full_len - frame as usize / 2]).unwrap();
    check_sample(&cut, 2);
    // ... or 2 exactly, or none at all.
    std::fs::write(&cut, &bytes[..full_len - frame as usize]).unwrap();
    check_sample(&cut, 2);
    std::fs::write(&cut, &bytes[..full_len - 3 * frame as usize + 8]).unwrap();
    check_sample(&cut, 0);
}

#[test]
fn reopen_continues_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("restart.e");
    let (mesh, vars) = write_sample(&path, 5);
    // A restart from frame 3 keeps frames 0..3 and writes the rest again.
    let mut w = ExodusWriter::reopen(&path, &mesh, &vars, Some(3)).unwrap();
    assert_eq!(w.frames_written(), 3);
    for s in 3..8 {
        put_frame(&mut w, s, 10);
    }
    w.finish().unwrap();
    check_sample(&path, 8);

    // A killed run's partial frame is dropped on reopen.
    let frame = {
        let w = ExodusWriter::reopen(&path, &mesh, &vars, None).unwrap();
        assert_eq!(w.frames_written(), 8);
        w.frame_bytes()
    };
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.extend(std::iter::repeat_n(1u8, frame as usize - 8));
    std::fs::write(&path, &bytes).unwrap();
    let mut w = ExodusWriter::reopen(&path, &mesh, &vars, None).unwrap();
    assert_eq!(w.frames_written(), 8);
    put_frame(&mut w, 8, 10);
    w.finish().unwrap();
    check_sample(&path, 9);

    // Another mesh cannot continue it, and the file is left alone.
    let before = std::fs::read(&path).unwrap();
    let mut other = mesh.clone();
    other.coords[3][0] += 1e-9;
    let err = ExodusWriter::reopen(&path, &other, &vars, None).unwrap_err();
    assert!(err.to_string().contains("restart.e"), "{err}");
    let mut fewer = vars.clone();
    fewer.nodal.pop();
    assert!(ExodusWriter::reopen(&path, &mesh, &fewer, None).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn bad_input_is_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.e");
    let (mesh, vars) = sample();
    let mut long = vars.clone();
    long.nodal[0] = "N".repeat(33);
    let err = ExodusWriter::create(&path, &mesh, &long).unwrap_err();
    assert!(err.to_string().contains("at most 32"), "{err}");
    assert!(err.to_string().contains("bad.e"), "{err}");
    assert!(!path.exists());
    let mut ok = vars.clone();
    ok.nodal[0] = "N".repeat(32);
    ExodusWriter::create(&path, &mesh, &ok).unwrap();

    let mut bad_tab = vars.clone();
    bad_tab.truth_table.pop();
    assert!(ExodusWriter::create(&path, &mesh, &bad_tab).is_err());
    let mut bad_mesh = mesh.clone();
    bad_mesh.blocks[0].elems.push(10);
    assert!(ExodusWriter::create(&path, &bad_mesh, &vars).is_err());
    let mut bad_ids = mesh.clone();
    bad_ids.node_num_map[0] = 1 << 40;
    assert!(ExodusWriter::create(&path, &bad_ids, &vars).is_err());
    let mut dup = mesh.clone();
    dup.blocks[1].id = 1;
    assert!(ExodusWriter::create(&path, &dup, &vars).is_err());

    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    let short = vec![0.0; 9];
    let full = vec![0.0; 10];
    let err = w
        .write_frame(
            0.0,
            &[0.0, 0.0],
            &[&full, &full, &full, &short],
            &[&full, &full, &full],
        )
        .unwrap_err();
    assert!(err.to_string().contains("9 values for 10 nodes"), "{err}");
    assert!(
        w.write_frame(
            0.0,
            &[0.0],
            &[&full, &full, &full, &full],
            &[&full, &full, &full]
        )
        .is_err()
    );
    assert_eq!(w.frames_written(), 0);
    put_frame(&mut w, 0, 10);
    assert_eq!(w.frames_written(), 1);
}

#[test]
fn minimal_files() {
    let dir = tempfile::tempdir().unwrap();
    // No node sets, no variables of any kind: only coordinates and time.
    let path = dir.path().join("bare.e");
    let mesh = OutputMesh {
        title: "Peridigm".into(),
        coords: vec![[0.0; 3]],
        node_num_map: vec![1],
        blocks: vec![OutputBlock {
            id: 1,
            name: "block_1".into(),
            elems: vec![0],
            shape: None,
        }],
        node_sets: vec![],
    };
    let vars = OutputVariables::default();
    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    w.write_frame(0.0, &[], &[], &[]).unwrap();
    w.write_frame(0.5, &[], &[], &[]).unwrap();
    w.finish().unwrap();
    let f = read_exodus(&path).unwrap();
    assert_eq!(f.times, [0.0, 0.5]);
    assert_eq!(f.elem_num_map, [1]);
    keep(&path);

    // A globals-only `.h` file (spec §10.2): one node at the origin, one SPHERE element.
    let path = dir.path().join("globals.h");
    let vars = OutputVariables {
        global: vec!["Global_Kinetic_Energy".into()],
        ..OutputVariables::default()
    };
    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    for s in 0..4 {
        w.write_frame(s as f64, &[s as f64 * 2.0], &[], &[])
            .unwrap();
    }
    w.finish().unwrap();
    let f = read_exodus(&path).unwrap();
    assert_eq!(f.global_vars(3), [6.0]);
    keep(&path);

    // An empty block gets eb_status 0 and no connectivity.
    let path = dir.path().join("empty_block.e");
    let mut m2 = mesh.clone();
    m2.blocks.push(OutputBlock {
        id: 2,
        name: "block_2".into(),
        elems: vec![],
        shape: None,
    });
    let vars = OutputVariables {
        element: vec!["Damage".into()],
        ..OutputVariables::default()
    };
    let mut w = ExodusWriter::create(&path, &m2, &vars).unwrap();
    w.write_frame(0.0, &[], &[], &[&[0.25]]).unwrap();
    w.finish().unwrap();
    let f = read_exodus(&path).unwrap();
    assert_eq!(f.blocks[1].num_elems, 0);
    assert_eq!(f.element_var(0, 0), [Some(0.25)]);
    let mut r = netcdf3::FileReader::open(&path).unwrap();
    assert_eq!(r.read_var_i32("eb_status").unwrap(), [1, 0]);
    keep(&path);
}

#[test]
fn not_exodus_files_are_named_in_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("not_netcdf.e");
    std::fs::write(&path, b"hello world").unwrap();
    let err = read_exodus(&path).unwrap_err();
    assert!(err.to_string().contains("not_netcdf.e"), "{err}");
    let hdf5 = dir.path().join("fake_hdf5.e");
    std::fs::write(&hdf5, b"\x89HDF\r\n\x1a\n and more").unwrap();
    let err = read_exodus(&hdf5).unwrap_err();
    assert!(err.to_string().contains("fake_hdf5.e"), "{err}");
    #[cfg(not(feature = "netcdf"))]
    assert!(err.to_string().contains("--features netcdf"), "{err}");
    let missing = dir.path().join("missing.e");
    let err = read_exodus(&missing).unwrap_err();
    assert!(matches!(err, ExodusError::Io { .. }));
    assert!(err.to_string().contains("missing.e"), "{err}");
}

/// Every mesh and gold of the cases folder reads, and what it holds agrees with itself.
#[test]
fn reads_every_case_file() {
    let Some(dir) = cases_dir() else { return };
    let files = case_files(&dir, &[".e", ".g"]);
    assert!(files.len() >= 50, "only {} Exodus files found", files.len());
    for path in &files {
        let f = read_exodus(path).unwrap_or_else(|e| panic!("{e}"));
        let n = f.num_nodes();
        assert!(n > 0, "{}", path.display());
        assert_eq!(f.node_num_map.len(), n);
        assert_eq!(f.elem_num_map.len(), f.num_elements(), "{}", path.display());
        assert!(!f.blocks.is_empty(), "{}", path.display());
        for b in &f.blocks {
            assert_eq!(b.connectivity.len(), b.num_elems * b.nodes_per_elem);
            assert_eq!(b.attributes.len(), b.num_elems * b.num_attr);
            assert!(b.connectivity.iter().all(|&i| i < n));
        }
        for s in 0..f.num_steps() {
            assert_eq!(f.global_vars(s).len(), f.global_var_names.len());
            for k in 0..f.nodal_var_names.len() {
                assert_eq!(f.nodal_values(s, k).len(), n);
            }
            for k in 0..f.element_var_names.len() {
                assert_eq!(f.element_var(s, k).len(), f.num_elements());
            }
        }
        // Each block's node count is its element type's: Peridigm's point output is SPHERE,
        // and other files (a mesh, the interfaces output of `Construct Interfaces`) hold
        // hex, tet, quad or tri elements, several types in one file.
        for b in &f.blocks {
            let expected = match b.elem_type.to_ascii_uppercase().as_str() {
                "SPHERE" | "CIRCLE" => Some(1),
                "TRI3" | "TRI" | "TRIANGLE" | "TRISHELL" | "TRISHELL3" => Some(3),
                "QUAD4" | "QUAD" | "SHELL4" | "SHELL" | "TETRA" | "TETRA4" | "TET4" => Some(4),
                "HEX8" | "HEX" => Some(8),
                _ => None,
            };
            if let Some(n) = expected {
                assert_eq!(b.nodes_per_elem, n, "{} {}", path.display(), b.elem_type);
            }
        }
        if path.to_string_lossy().ends_with("_gold.e") {
            assert_eq!(f.format, "CDF-2");
            assert!(f.num_steps() > 0, "{}", path.display());
        }
    }
}

/// Blocks of elements other than points (QUAD4 and TRI3 faces, as `Construct Interfaces`
/// writes) keep their type, connectivity, ids and per-element values.
#[test]
fn element_blocks_of_several_nodes_round_trip() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("faces.e");
    let mesh = OutputMesh {
        title: "interfaces.e".into(),
        coords: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
        ],
        node_num_map: vec![1, 2, 3, 4, 5],
        blocks: vec![
            OutputBlock {
                id: 1,
                name: "block_1".into(),
                elems: vec![0, 1, 2, 3],
                shape: Some(ElementShape {
                    elem_type: "QUAD4".into(),
                    nodes_per_elem: 4,
                    ids: vec![7],
                }),
            },
            OutputBlock {
                id: 2,
                name: "block_2".into(),
                elems: vec![1, 4, 2, 0, 1, 3],
                shape: Some(ElementShape {
                    elem_type: "TRI3".into(),
                    nodes_per_elem: 3,
                    ids: vec![8, 9],
                }),
            },
        ],
        node_sets: vec![],
    };
    let vars = OutputVariables {
        element: vec!["interface_aperture".into()],
        truth_table: vec![vec![true], vec![true]],
        ..OutputVariables::default()
    };
    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    w.write_frame(0.5, &[], &[], &[&[0.1, 0.2, 0.3]]).unwrap();
    // An element array must hold one value per element, not per node.
    assert!(w.write_frame(1.0, &[], &[], &[&[0.0; 5]]).is_err());
    w.finish().unwrap();
    let f = read_exodus(&path).unwrap();
    let shapes: Vec<_> = f
        .blocks
        .iter()
        .map(|b| (b.elem_type.as_str(), b.num_elems, b.nodes_per_elem))
        .collect();
    assert_eq!(shapes, [("QUAD4", 1, 4), ("TRI3", 2, 3)]);
    assert_eq!(f.blocks[1].connectivity, [1, 4, 2, 0, 1, 3]);
    assert_eq!(f.elem_num_map, [7, 8, 9]);
    assert_eq!(f.element_var(0, 0), [Some(0.1), Some(0.2), Some(0.3)]);
    // A connectivity that is not a whole number of elements is refused.
    let mut short = mesh.clone();
    short.blocks[1].elems.pop();
    let e = ExodusWriter::create(&tmp.path().join("bad.e"), &short, &vars).unwrap_err();
    assert!(e.to_string().contains("5 connectivity entries"), "{e}");
}

/// Titles and element types of golds that differ from the usual "Peridigm" file of SPHERE
/// points: an empty title (Compression_QS_Explicit_MultiFreqOutput_3x2x2) and the interfaces
/// output of `Construct Interfaces`, which holds a QUAD4 and a TRI3 block (read independently
/// with netCDF4-python).
#[test]
fn gold_titles_and_mixed_element_types() {
    let Some(dir) = cases_dir() else { return };
    let f = read_exodus(&dir.join("Compression_2x1x1/Compression_2x1x1_gold.e")).unwrap();
    assert_eq!(f.title, "Peridigm");
    assert!(f.blocks.iter().all(|b| b.elem_type == "SPHERE"));
    let multi = dir.join(
        "Compression_QS_Explicit_MultiFreqOutput_3x2x2/\
         Compression_QS_Explicit_MultiFreqOutput_3x2x2_gold.e",
    );
    if multi.exists() {
        assert_eq!(read_exodus(&multi).unwrap().title, "");
    }
    let interfaces = dir.join("Interfaces/Interfaces_gold.e");
    if interfaces.exists() {
        let f = read_exodus(&interfaces).unwrap();
        assert_eq!(f.title, "interfaces.e");
        assert_eq!(f.num_nodes(), 156);
        assert_eq!(f.num_elements(), 260);
        let shapes: Vec<_> = f
            .blocks
            .iter()
            .map(|b| (b.elem_type.as_str(), b.num_elems, b.nodes_per_elem))
            .collect();
        assert_eq!(shapes, [("QUAD4", 144, 4), ("TRI3", 116, 3)]);
        assert_eq!(f.element_var_names, ["interface_aperture"]);
    }
}

/// Spot values of two golds, read independently with netCDF4-python when the test was written.
#[test]
fn gold_values() {
    let Some(dir) = cases_dir() else { return };
    let f = read_exodus(&dir.join("Compression_2x1x1/Compression_2x1x1_gold.e")).unwrap();
    assert_eq!(f.times.len(), 6);
    assert_eq!(f.times[3], 3.0000000000000004e-05);
    let names: Vec<&str> = f.node_sets.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        ["MAX_X_NODE_SET", "MIN_X_NODE_SET", "RANK_DEFICIENT_NODES"]
    );
    assert_eq!(f.node_sets[0].nodes, [1]);
    assert_eq!(f.node_sets[1].nodes, [0]);
    assert!(f.node_sets[2].nodes.is_empty());
    assert_eq!(f.blocks[0].name, "block_1");
    assert_eq!(f.nodal_var_names.len(), 15);

    // Bar: Lambda is held by block 2 only.
    let f = read_exodus(&dir.join("Bar_TwoBlocks_TwoDifferentMaterial_QS/Bar_gold.e")).unwrap();
    let k = f
        .element_var_names
        .iter()
        .position(|n| n == "Lambda")
        .unwrap();
    assert!(!f.element_var_held(k, 0));
    assert!(f.element_var_held(k, 1));
    let v = f.element_var(0, k);
    assert!(v[..f.blocks[0].num_elems].iter().all(Option::is_none));
    assert!(v[f.blocks[0].num_elems..].iter().all(Option::is_some));
}

/// Writing the mesh and frames of a gold made by Exodus 6.08 again gives that gold's header:
/// the same dimensions, attributes and variables in the same order.
#[test]
fn rewritten_golds_match_their_layout() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for gold in [
        "Body_Force/Body_Force_Explicit_gold.e",
        "Contact_Perforation/Contact_Perforation_gold.e",
        "NOX_QS/NOX_QS_Newton_NoPrec_gold.e",
        "DeformationGradient/DeformationGradient_PureShear_gold.e",
    ] {
        let gold = dir.join(gold);
        let out = tmp.path().join(gold.file_name().unwrap());
        rewrite(&gold, &out);
        let g = netcdf3::FileReader::open(&gold).unwrap();
        let o = netcdf3::FileReader::open(&out).unwrap();
        let (gd, od) = (g.data_set(), o.data_set());
        let dims = |d: &netcdf3::DataSet| {
            d.get_dims()
                .iter()
                .map(|x| (x.name(), x.size()))
                .collect::<Vec<_>>()
        };
        assert_eq!(dims(od), dims(gd), "{}", gold.display());
        let vars = |d: &netcdf3::DataSet| {
            d.get_vars()
                .iter()
                .map(|v| {
                    let attrs: Vec<(String, Option<String>)> = v
                        .get_attrs()
                        .iter()
                        .map(|a| (a.name().to_string(), a.get_as_string()))
                        .collect();
                    (v.name().to_string(), v.dim_names(), v.data_type(), attrs)
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(vars(od), vars(gd), "{}", gold.display());
        let gattrs = |d: &netcdf3::DataSet| {
            let mut a: Vec<String> = d.get_global_attr_names();
            a.sort();
            a
        };
        assert_eq!(gattrs(od), gattrs(gd));
        keep(&out);
    }
}

/// Writes `gold`'s mesh and every frame to `out`, nodes and elements in the gold's order.
pub(crate) fn rewrite(gold: &Path, out: &Path) {
    crate::compare::tests::rewrite(gold, out, &Default::default());
}

/// Write throughput for a large mesh; run with `--ignored --nocapture` in release mode.
#[test]
#[ignore = "benchmark: writes about 5 GB"]
fn write_throughput() {
    let n: usize = std::env::var("EXODUS_BENCH_POINTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let frames: usize = std::env::var("EXODUS_BENCH_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let dir = std::env::var_os("EXODUS_BENCH_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir);
    let path = dir.join("throughput.e");
    let mesh = OutputMesh {
        title: "Peridigm".into(),
        coords: (0..n).map(|i| [i as f64, 0.0, 0.0]).collect(),
        node_num_map: (1..=n as i64).collect(),
        blocks: vec![
            OutputBlock {
                id: 1,
                name: "block_1".into(),
                elems: (0..n / 2).collect(),
                shape: None,
            },
            OutputBlock {
                id: 2,
                name: "block_2".into(),
                elems: (n / 2..n).collect(),
                shape: None,
            },
        ],
        node_sets: vec![],
    };
    let vars = OutputVariables {
        global: vec!["Global_Kinetic_Energy".into()],
        nodal: [
            "DisplacementX",
            "DisplacementY",
            "DisplacementZ",
            "VelocityX",
            "VelocityY",
            "VelocityZ",
        ]
        .map(String::from)
        .to_vec(),
        element: ["Damage", "Dilatation"].map(String::from).to_vec(),
        truth_table: vec![],
    };
    let data: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let nodal: Vec<&[f64]> = vec![&data; 6];
    let element: Vec<&[f64]> = vec![&data; 2];
    let start = std::time::Instant::now();
    let mut w = ExodusWriter::create(&path, &mesh, &vars).unwrap();
    for s in 0..frames {
        w.write_frame(s as f64, &[s as f64], &nodal, &element)
            .unwrap();
    }
    w.finish().unwrap();
    let secs = start.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path).unwrap().len() as f64;
    println!(
        "{n} points x {frames} frames: {:.0} MB in {secs:.2} s = {:.0} MB/s",
        bytes / 1e6,
        bytes / 1e6 / secs
    );
    let start = std::time::Instant::now();
    let f = read_exodus(&path).unwrap();
    println!("read back in {:.2} s", start.elapsed().as_secs_f64());
    assert_eq!(f.num_steps(), frames);
    assert_eq!(f.nodal_values(frames - 1, 5), &data[..]);
    if std::env::var_os("EXODUS_BENCH_KEEP").is_none() {
        std::fs::remove_file(&path).unwrap();
    }
}

/// netCDF-4 copies of golds (made here with the `netcdf` crate) read exactly like the CDF-2
/// originals.
#[cfg(feature = "netcdf")]
#[test]
fn netcdf4_files_read_like_classic() {
    use netcdf::types::{NcTypeDescriptor, NcVariableType};
    use netcdf3::DataType;

    #[repr(transparent)]
    #[derive(Copy, Clone)]
    struct NcChar(#[allow(dead_code, reason = "written through the C library")] u8);
    // SAFETY: a one-byte value written as NC_CHAR, as the crate's own docs show.
    unsafe impl NcTypeDescriptor for NcChar {
        fn type_descriptor() -> NcVariableType {
            NcVariableType::Char
        }
    }

    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for gold in case_files(&dir, &["_gold.e"]) {
        let copy = tmp.path().join(gold.file_name().unwrap());
        let meta = netcdf3::FileReader::open(&gold).unwrap();
        let ds = meta.data_set();
        let mut r = netcdf3::FileReader::open(&gold).unwrap();
        let mut out = netcdf::create(&copy).unwrap();
        for d in ds.get_dims() {
            if ds.get_unlimited_dim().is_some_and(|u| u.name() == d.name()) {
                out.add_unlimited_dimension(&d.name()).unwrap();
            } else {
                out.add_dimension(&d.name(), d.size()).unwrap();
            }
        }
        let attr_value = |a: &netcdf3::Attribute| -> netcdf::AttributeValue {
            match a.data_type() {
                DataType::U8 => a.get_as_string().unwrap().into(),
                DataType::I32 => a.get_i32().unwrap().to_vec().into(),
                DataType::F32 => a.get_f32().unwrap().to_vec().into(),
                DataType::F64 => a.get_f64().unwrap().to_vec().into(),
                other => panic!("attribute type {other:?}"),
            }
        };
        for a in ds.get_global_attrs() {
            out.add_attribute(a.name(), attr_value(a)).unwrap();
        }
        for v in ds.get_vars() {
            let dims: Vec<String> = v.dim_names();
            let dims: Vec<&str> = dims.iter().map(String::as_str).collect();
            let shape: Vec<std::ops::Range<usize>> = v
                .get_dims()
                .iter()
                .map(|d| {
                    if v.is_record_var() && d.name() == dims[0] {
                        0..ds.num_records().unwrap()
                    } else {
                        0..d.size()
                    }
                })
                .collect();
            let data = r.read_var(v.name()).unwrap();
            let mut var = match v.data_type() {
                DataType::F64 => out.add_variable::<f64>(v.name(), &dims).unwrap(),
                // Interfaces_gold.e (an interfaces output) holds 4-byte floats.
                DataType::F32 => out.add_variable::<f32>(v.name(), &dims).unwrap(),
                DataType::I32 => out.add_variable::<i32>(v.name(), &dims).unwrap(),
                DataType::U8 => out.add_variable::<NcChar>(v.name(), &dims).unwrap(),
                other => panic!("variable type {other:?}"),
            };
            for a in v.get_attrs() {
                var.put_attribute(a.name(), attr_value(a)).unwrap();
            }
            if data.is_empty() {
                continue;
            }
            match data {
                netcdf3::DataVector::F64(x) => var.put_values(&x, shape).unwrap(),
                netcdf3::DataVector::F32(x) => var.put_values(&x, shape).unwrap(),
                netcdf3::DataVector::I32(x) => var.put_values(&x, shape).unwrap(),
                netcdf3::DataVector::U8(x) => {
                    let x: Vec<NcChar> = x.into_iter().map(NcChar).collect();
                    var.put_values(&x, shape).unwrap()
                }
                _ => unreachable!(),
            }
        }
        out.close().unwrap();
        let a = read_exodus(&gold).unwrap();
        let b = read_exodus(&copy).unwrap();
        assert_eq!(b.format, "netCDF-4");
        assert_eq!(b.title, a.title);
        assert_eq!(b.coords, a.coords);
        assert_eq!(b.node_num_map, a.node_num_map);
        assert_eq!(b.elem_num_map, a.elem_num_map);
        assert_eq!(b.blocks, a.blocks);
        assert_eq!(b.node_sets, a.node_sets);
        assert_eq!(b.qa_records, a.qa_records);
        assert_eq!(b.times, a.times);
        assert_eq!(b.global_var_names, a.global_var_names);
        assert_eq!(b.nodal_var_names, a.nodal_var_names);
        assert_eq!(b.element_var_names, a.element_var_names);
        for s in 0..a.num_steps() {
            assert_eq!(b.global_vars(s), a.global_vars(s));
            for k in 0..a.nodal_var_names.len() {
                assert_eq!(b.nodal_values(s, k), a.nodal_values(s, k));
            }
            for k in 0..a.element_var_names.len() {
                assert_eq!(b.element_var(s, k), a.element_var(s, k));
            }
        }
    }
}
