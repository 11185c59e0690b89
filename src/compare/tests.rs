//! Tests of the comparer on the gold files: each gold against itself, against a copy written by
//! [`ExodusWriter`] with the points in another order, and against copies with one value changed.
//! With env `EXOCOMPARE_PYTHON` set to a Python that has netCDF4 and numpy, the verdicts are
//! also checked against `shared/tools/exocompare.py`.

use std::path::{Path, PathBuf};

use super::*;
pub(crate) use crate::exodus::tests::{case_files, cases_dir};
use crate::exodus::{
    ElementShape, ExodusWriter, OutputBlock, OutputMesh, OutputNodeSet, OutputVariables,
};

type Tweak<'a> = &'a dyn Fn(&str, &str, usize, &mut [f64]);

/// How to write a gold's data again.
#[derive(Default)]
pub(crate) struct Rewrite<'a> {
    /// New node index -> gold node index.
    perm: Option<Vec<usize>>,
    /// Gold steps to write (all when `None`).
    steps: Option<Vec<usize>>,
    /// Nodal variables to leave out.
    drop_nodal: Vec<&'a str>,
    /// Changes values before they are written: (category, name, gold step, values in new node
    /// order; one value for "time" and "global").
    tweak: Option<Tweak<'a>>,
}

pub(crate) fn rewrite(gold: &Path, out: &Path, how: &Rewrite) {
    let f = read_exodus(gold).unwrap();
    let n = f.num_nodes();
    let perm: Vec<usize> = how.perm.clone().unwrap_or_else(|| (0..n).collect());
    let mut inverse = vec![0; n];
    for (new, &old) in perm.iter().enumerate() {
        inverse[old] = new;
    }
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if let Some(t) = how.tweak {
            t(cat, name, step, v);
        }
    };
    let mut coords: Vec<[f64; 3]> = perm.iter().map(|&o| f.coords[o]).collect();
    for (c, name) in ["x", "y", "z"].into_iter().enumerate() {
        let mut v: Vec<f64> = coords.iter().map(|p| p[c]).collect();
        tweak("coordinates", name, 0, &mut v);
        for (p, x) in coords.iter_mut().zip(v) {
            p[c] = x;
        }
    }
    // Blocks of points keep their SPHERE elements (one per node, so they follow the node
    // order); other blocks (the QUAD4/TRI3 faces of an interfaces output) keep their element
    // type, order and ids, with their connectivity renumbered.
    let mut first_elem = 0;
    let shapes: Vec<Option<ElementShape>> = f
        .blocks
        .iter()
        .map(|b| {
            let ids = &f.elem_num_map[first_elem..first_elem + b.num_elems];
            first_elem += b.num_elems;
            (!b.elem_type.eq_ignore_ascii_case("SPHERE")).then(|| ElementShape {
                elem_type: b.elem_type.clone(),
                nodes_per_elem: b.nodes_per_elem,
                ids: ids.to_vec(),
            })
        })
        .collect();
    let points_only = shapes.iter().all(Option::is_none);
    let mesh = OutputMesh {
        title: f.title.clone(),
        coords,
        node_num_map: perm.iter().map(|&o| f.node_num_map[o]).collect(),
        blocks: f
            .blocks
            .iter()
            .zip(&shapes)
            .map(|(b, shape)| OutputBlock {
                id: b.id,
                name: b.name.clone(),
                elems: b.connectivity.iter().map(|&o| inverse[o]).collect(),
                shape: shape.clone(),
            })
            .collect(),
        node_sets: f
            .node_sets
            .iter()
            .map(|s| OutputNodeSet {
                name: s.name.clone(),
                nodes: s.nodes.iter().map(|&o| inverse[o]).collect(),
            })
            .collect(),
    };
    let nodal_keep: Vec<usize> = (0..f.nodal_var_names.len())
        .filter(|&k| !how.drop_nodal.contains(&f.nodal_var_names[k].as_str()))
        .collect();
    let vars = OutputVariables {
        global: f.global_var_names.clone(),
        nodal: nodal_keep
            .iter()
            .map(|&k| f.nodal_var_names[k].clone())
            .collect(),
        element: f.element_var_names.clone(),
        truth_table: (0..f.blocks.len())
            .map(|b| {
                (0..f.element_var_names.len())
                    .map(|k| f.element_var_held(k, b))
                    .collect()
            })
            .collect(),
    };
    let mut w = ExodusWriter::create(out, &mesh, &vars).unwrap();
    let steps = how
        .steps
        .clone()
        .unwrap_or_else(|| (0..f.num_steps()).collect());
    for s in steps {
        let mut time = [f.times[s]];
        tweak("time", "time", s, &mut time);
        let mut global = f.global_vars(s);
        for (k, g) in global.iter_mut().enumerate() {
            tweak("global", &f.global_var_names[k], s, std::slice::from_mut(g));
        }
        let nodal: Vec<Vec<f64>> = nodal_keep
            .iter()
            .map(|&k| {
                let old = f.nodal_values(s, k);
                let mut v: Vec<f64> = perm.iter().map(|&o| old[o]).collect();
                tweak("nodal", &f.nodal_var_names[k], s, &mut v);
                v
            })
            .collect();
        let element: Vec<Vec<f64>> = (0..f.element_var_names.len())
            .map(|k| {
                let len = if points_only {
                    n
                } else {
                    f.num_elements().max(n)
                };
                let mut full = vec![0.0; len];
                let mut first = 0;
                for (b, blk) in f.blocks.iter().enumerate() {
                    if let Some(v) = f.element_block_values(s, k, b) {
                        if shapes[b].is_none() {
                            for (&old, &x) in blk.connectivity.iter().zip(v) {
                                full[inverse[old]] = x;
                            }
                        } else {
                            full[first..first + blk.num_elems].copy_from_slice(v);
                        }
                    }
                    first += blk.num_elems;
                }
                tweak("element", &f.element_var_names[k], s, &mut full);
                full
            })
            .collect();
        let nodal: Vec<&[f64]> = nodal.iter().map(Vec::as_slice).collect();
        let element: Vec<&[f64]> = element.iter().map(Vec::as_slice).collect();
        w.write_frame(time[0], &global, &nodal, &element).unwrap();
    }
    w.finish().unwrap();
}

/// (gold, .comp) pairs of the cases folder: every gold with every `.comp` of its folder.
fn gold_comp_pairs(dir: &Path) -> Vec<(PathBuf, PathBuf)> {
    let golds = case_files(dir, &["_gold.e"]);
    let comps = case_files(dir, &[".comp"]);
    let mut out = Vec::new();
    for g in &golds {
        for c in comps.iter().filter(|c| c.parent() == g.parent()) {
            out.push((g.clone(), c.clone()));
        }
    }
    out
}

/// A reversed node order, so that no node sits where the gold has it.
fn reversed(gold: &Path) -> Vec<usize> {
    let n = read_exodus(gold).unwrap().num_nodes();
    (0..n).rev().collect()
}

#[test]
fn every_gold_passes_against_itself() {
    let Some(dir) = cases_dir() else { return };
    let pairs = gold_comp_pairs(&dir);
    assert!(pairs.len() >= 45, "found {}", pairs.len());
    for (gold, comp) in &pairs {
        for last_step_only in [false, true] {
            let opts = CompareOptions { last_step_only };
            let report = compare_files(gold, gold, comp, &opts).unwrap();
            assert!(report.passed, "{}\n{report}", gold.display());
            assert!(report.rows.iter().all(|r| r.worst == 0.0 && r.at == "-"));
            assert!(report.rows.iter().any(|r| r.category == "coordinates"));
            assert!(report.rows.iter().any(|r| r.category == "time"));
            assert!(report.to_string().ends_with("quantities within tolerance"));
        }
    }
}

/// Each gold, written again by the writer with its nodes in reverse order, still matches it:
/// nodes and elements pair through their ids.
#[test]
fn rewritten_golds_in_another_order_pass() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for (gold, comp) in gold_comp_pairs(&dir) {
        let out = tmp.path().join(gold.file_name().unwrap());
        rewrite(
            &gold,
            &out,
            &Rewrite {
                perm: Some(reversed(&gold)),
                ..Rewrite::default()
            },
        );
        let report = compare_files(&out, &gold, &comp, &CompareOptions::default()).unwrap();
        assert!(report.passed, "{}\n{report}", gold.display());
        assert!(
            report.rows.iter().all(|r| r.worst == 0.0),
            "{}\n{report}",
            gold.display()
        );
    }
}

fn body_force(dir: &Path) -> (PathBuf, PathBuf) {
    (
        dir.join("Body_Force/Body_Force_Explicit_gold.e"),
        dir.join("Body_Force/Body_Force.comp"),
    )
}

/// Rewrites `gold` with `tweak`, compares, and returns the report.
fn perturbed(gold: &Path, comp: &Path, tweak: Tweak, out: &Path) -> CompareReport {
    rewrite(
        gold,
        out,
        &Rewrite {
            perm: Some(reversed(gold)),
            tweak: Some(tweak),
            ..Rewrite::default()
        },
    );
    compare_files(out, gold, comp, &CompareOptions::default()).unwrap()
}

fn failed(report: &CompareReport) -> Vec<(&'static str, String)> {
    report
        .failed_rows()
        .map(|r| (r.category, r.name.clone()))
        .collect()
}

#[test]
fn one_value_beyond_tolerance_fails_that_variable() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("perturbed.e");
    let (gold, comp) = body_force(&dir);
    // DisplacementY at step 6 (0-based 5), one node, 2e-9 off under absolute 1e-9.
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if cat == "nodal" && name == "DisplacementY" && step == 5 {
            v[17] += 2e-9;
        }
    };
    let report = perturbed(&gold, &comp, &tweak, &out);
    assert!(!report.passed);
    assert_eq!(failed(&report), [("nodal", "DisplacementY".to_string())]);
    let row = report.failed_rows().next().unwrap();
    assert!((row.worst - 2e-9).abs() < 1e-15, "{}", row.worst);
    assert_eq!(row.tolerance, "absolute 1e-9");
    let f = read_exodus(&out).unwrap();
    assert_eq!(row.at, format!("step 6, id {}", f.node_num_map[17]));
    let text = report.to_string();
    assert!(text.contains("FAIL"), "{text}");
    assert!(
        text.lines().last().unwrap().starts_with("FAIL: 1 of"),
        "{text}"
    );

    // Within tolerance passes.
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if cat == "nodal" && name == "DisplacementY" && step == 5 {
            v[17] += 0.5e-9;
        }
    };
    assert!(perturbed(&gold, &comp, &tweak, &out).passed);

    // A coordinate and a time; Body_Force.comp has no ELEMENT VARIABLES section, so no element
    // variable is compared.
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| match (cat, name, step) {
        ("element", "Dilatation", 3) => v[40] += 1.0,
        ("coordinates", "z", _) => v[3] -= 1e-11,
        ("time", _, 10) => v[0] += 1e-13,
        _ => {}
    };
    let report = perturbed(&gold, &comp, &tweak, &out);
    let mut got = failed(&report);
    got.sort();
    assert_eq!(
        got,
        [
            ("coordinates", "z".to_string()),
            ("time", "time".to_string())
        ]
    );
    assert!(!report.rows.iter().any(|r| r.category == "element"));

    // An element variable where the .comp lists it.
    let gold = dir.join("DeformationGradient/DeformationGradient_PureShear_gold.e");
    let comp = dir.join("DeformationGradient/DeformationGradient.comp");
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if cat == "element" && name == "Deformation_GradientYX" && step == 1 {
            v[7] += 2e-14;
        }
    };
    let report = perturbed(&gold, &comp, &tweak, &out);
    assert_eq!(
        failed(&report),
        [("element", "Deformation_GradientYX".to_string())]
    );
    // A variable the .comp does not list is not compared.
    let tweak = |cat: &str, name: &str, _: usize, v: &mut [f64]| {
        if cat == "element" && name == "Element_Id" {
            v[0] += 1.0;
        }
    };
    assert!(perturbed(&gold, &comp, &tweak, &out).passed);
    // NaN fails.
    let (gold, comp) = body_force(&dir);
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if cat == "nodal" && name == "VelocityX" && step == 2 {
            v[0] = f64::NAN;
        }
    };
    let report = perturbed(&gold, &comp, &tweak, &out);
    assert_eq!(failed(&report), [("nodal", "VelocityX".to_string())]);
    assert!(report.rows.iter().any(|r| r.worst.is_nan()));
}

#[test]
fn globals_and_relative_tolerances() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("perturbed.e");
    // NOX_QS: every global compared at absolute 1e-12.
    let gold = dir.join("NOX_QS/NOX_QS_Newton_NoPrec_gold.e");
    let comp = dir.join("NOX_QS/NOX_QS.comp");
    let names = read_exodus(&gold).unwrap().global_var_names;
    let first = names[0].clone();
    let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
        if cat == "global" && name == first && step == 1 {
            v[0] += 1e-10;
        }
    };
    let report = perturbed(&gold, &comp, &tweak, &out);
    assert_eq!(failed(&report), [("global", first.clone())]);
    assert_eq!(report.failed_rows().next().unwrap().at, "step 2");

    // Pals_Simple_Shear: ForceY relative 1e-3, so 1e-4 relative passes and 2e-3 fails.
    let gold = dir.join("Pals_Simple_Shear/Pals_Simple_Shear_gold.e");
    let comp = dir.join("Pals_Simple_Shear/Pals_Simple_Shear.comp");
    let f = read_exodus(&gold).unwrap();
    let k = f
        .nodal_var_names
        .iter()
        .position(|n| n == "ForceY")
        .unwrap();
    let last = f.num_steps() - 1;
    let big = f
        .nodal_values(last, k)
        .iter()
        .map(|x| x.abs())
        .fold(0.0, f64::max);
    assert!(big > 1.0);
    for (factor, passes) in [(1.0 + 1e-4, true), (1.0 + 2e-3, false)] {
        let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
            if cat == "nodal" && name == "ForceY" && step == last {
                for x in v.iter_mut() {
                    *x *= factor;
                }
            }
        };
        let report = perturbed(&gold, &comp, &tweak, &out);
        assert_eq!(report.passed, passes, "{report}");
        let row = report.rows.iter().find(|r| r.name == "ForceY").unwrap();
        assert!(
            row.tolerance.starts_with("relative 1e-3"),
            "{}",
            row.tolerance
        );
    }
}

#[test]
fn missing_variables_and_steps_fail() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("partial.e");
    let (gold, comp) = body_force(&dir);
    rewrite(
        &gold,
        &out,
        &Rewrite {
            drop_nodal: vec!["VelocityY"],
            ..Rewrite::default()
        },
    );
    let report = compare_files(&out, &gold, &comp, &CompareOptions::default()).unwrap();
    assert!(!report.passed);
    assert!(report.rows.iter().all(|r| r.passed));
    assert_eq!(report.problems.len(), 1, "{report}");
    assert!(report.problems[0].contains("VelocityY"), "{report}");
    assert!(report.problems[0].contains("not in the result"), "{report}");

    // Only the last frame: a full comparison fails on the step count, `last` passes.
    let steps = read_exodus(&gold).unwrap().num_steps();
    rewrite(
        &gold,
        &out,
        &Rewrite {
            steps: Some(vec![steps - 1]),
            ..Rewrite::default()
        },
    );
    let report = compare_files(&out, &gold, &comp, &CompareOptions::default()).unwrap();
    assert!(!report.passed);
    assert!(report.problems[0].starts_with("time steps"), "{report}");
    let opts = CompareOptions {
        last_step_only: true,
    };
    let report = compare_files(&out, &gold, &comp, &opts).unwrap();
    assert!(report.passed, "{report}");

    // Another mesh's ids do not pair up.
    let other = dir.join("Contact_Perforation/Contact_Perforation_gold.e");
    let report = compare_files(&other, &gold, &comp, &CompareOptions::default()).unwrap();
    assert!(!report.passed);
    assert!(
        report.problems.iter().any(|p| p.starts_with("nodes:")),
        "{report}"
    );
}

#[test]
fn bad_comp_file_names_file_and_line() {
    let Some(dir) = cases_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let comp = tmp.path().join("bad.comp");
    std::fs::write(
        &comp,
        "COORDINATES absolute 1e-12\nNODAL VARIABLES\n\tDisplacementX absolute\n",
    )
    .unwrap();
    let (gold, _) = body_force(&dir);
    let err = compare_files(&gold, &gold, &comp, &CompareOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("bad.comp:3: "), "{msg}");
    let missing = tmp.path().join("missing.e");
    let good = dir.join("Body_Force/Body_Force.comp");
    let err = compare_files(&missing, &gold, &good, &CompareOptions::default()).unwrap_err();
    assert!(err.to_string().contains("missing.e"), "{err}");
}

/// The same verdicts as `shared/tools/exocompare.py`, on the same files.
#[test]
fn same_verdicts_as_exocompare() {
    let Some(python) = std::env::var_os("EXOCOMPARE_PYTHON") else {
        eprintln!("skipped: set EXOCOMPARE_PYTHON to a Python with netCDF4 and numpy");
        return;
    };
    let Some(dir) = cases_dir() else { return };
    let script = dir.join("../tools/exocompare.py");
    let tmp = tempfile::tempdir().unwrap();
    let verdict = |result: &Path, gold: &Path, comp: &Path, last: bool| {
        let mut cmd = std::process::Command::new(&python);
        cmd.arg(&script).arg(result).arg(gold).arg(comp);
        if last {
            cmd.args(["--steps", "last"]);
        }
        let out = cmd.output().unwrap();
        match out.status.code() {
            Some(0) => true,
            Some(1) => false,
            _ => panic!("exocompare: {}", String::from_utf8_lossy(&out.stderr)),
        }
    };
    let mut checked = 0;
    for (gold, comp) in gold_comp_pairs(&dir) {
        let out = tmp.path().join(gold.file_name().unwrap());
        let f = read_exodus(&gold).unwrap();
        // Perturb the first nodal (else element) variable the .comp compares, beyond its tolerance.
        let c = CompFile::read(&comp).unwrap();
        let pick = |sec: &Option<VariableSection>, names: &[String]| {
            sec.as_ref().and_then(|s| {
                names
                    .iter()
                    .find(|n| {
                        !s.is_excluded(n)
                            && (s.all || s.variables.iter().any(|v| v.name.eq_ignore_ascii_case(n)))
                    })
                    .map(|n| (n.clone(), s.tolerance_for(n)))
            })
        };
        let target = pick(&c.nodal, &f.nodal_var_names)
            .map(|(n, t)| ("nodal", n, t))
            .or_else(|| pick(&c.element, &f.element_var_names).map(|(n, t)| ("element", n, t)));
        let cases = [(None, true), (target, false)];
        for (target, expect) in cases {
            let Some(steps) = f.num_steps().checked_sub(1) else {
                continue;
            };
            let tweak = |cat: &str, name: &str, step: usize, v: &mut [f64]| {
                if let Some((tc, tn, tol)) = &target
                    && cat == *tc
                    && name == tn
                    && step == steps
                {
                    let i = v.len() / 2;
                    v[i] = if tol.kind == ToleranceKind::Relative {
                        v[i] * (1.0 + 10.0 * tol.value) + 10.0 * tol.value + 1e-300
                    } else {
                        v[i] + 10.0 * tol.value + 10.0 * tol.floor + 1e-12
                    };
                }
            };
            rewrite(
                &gold,
                &out,
                &Rewrite {
                    perm: Some(reversed(&gold)),
                    tweak: Some(&tweak),
                    ..Rewrite::default()
                },
            );
            for last in [false, true] {
                let opts = CompareOptions {
                    last_step_only: last,
                };
                let ours = compare_files(&out, &gold, &comp, &opts).unwrap();
                let theirs = verdict(&out, &gold, &comp, last);
                assert_eq!(ours.passed, theirs, "{} {target:?}\n{ours}", gold.display());
                assert_eq!(ours.passed, expect, "{} {target:?}\n{ours}", gold.display());
                checked += 1;
            }
        }
    }
    assert!(checked >= 150, "{checked}");
}
