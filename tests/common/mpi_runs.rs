//! What the distributed-run tests share (`tests/mpi.rs`, `tests/mpi_model_library.rs`):
//! running a deck on n ranks, comparing two Exodus files bit for bit, and running shared
//! cases on several rank counts against the serial run and their gold. Included with
//! `#[path = "common/mpi_runs.rs"] mod mpi_runs;` beside `mod common;`.
use std::path::Path;
use std::process::{Command, Output};

use peridigm::exodus::{ExodusFile, read_exodus};

pub const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

/// `mpirun -np n peridigm deck -o out extra…` in `dir` (n = 1: the binary alone), one
/// thread per rank: the CI machine has 2 cores.
pub fn run_with(n: usize, deck: &str, dir: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut command = if n == 1 {
        Command::new(BIN)
    } else {
        let mut c = Command::new("mpirun");
        // OpenMPI refuses root without these (CI runs as root) and more ranks than cores
        // without --oversubscribe.
        c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .args(["--oversubscribe", "-np", &n.to_string(), BIN]);
        c
    };
    command
        .arg(deck)
        .arg("-o")
        .arg(out)
        .args(["--threads", "1"])
        .args(extra)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("mpirun (or the binary) starts")
}

pub fn run_ok(n: usize, deck: &str, dir: &Path, out: &Path) -> String {
    run_ok_with(n, deck, dir, out, &[])
}

/// [`run_ok`] with extra command-line arguments; the run's summary line (stdout).
pub fn run_ok_with(n: usize, deck: &str, dir: &Path, out: &Path, extra: &[&str]) -> String {
    let o = run_with(n, deck, dir, out, extra);
    assert!(
        o.status.success(),
        "{deck} on {n} rank(s) failed ({}): {}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The first value whose bits differ between the two files, described, or `None`. Compares
/// frame times, coordinates, maps, every global, nodal and element variable in every frame,
/// except `Proc_Num`.
pub fn first_difference(a: &ExodusFile, b: &ExodusFile) -> Option<String> {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    if bits(&a.times) != bits(&b.times) {
        return Some(format!("frame times {:?} vs {:?}", a.times, b.times));
    }
    let coords = |f: &ExodusFile| -> Vec<f64> { f.coords.iter().flatten().copied().collect() };
    if bits(&coords(a)) != bits(&coords(b)) {
        return Some("coordinates".into());
    }
    if a.elem_num_map != b.elem_num_map || a.node_num_map != b.node_num_map {
        return Some("maps".into());
    }
    if a.global_var_names != b.global_var_names
        || a.nodal_var_names != b.nodal_var_names
        || a.element_var_names != b.element_var_names
    {
        return Some("variable names".into());
    }
    let differ = |what: &str, s: usize, x: &[f64], y: &[f64]| -> Option<String> {
        (0..x.len())
            .find(|&i| x[i].to_bits() != y[i].to_bits())
            .map(|i| format!("{what}, frame {s}, entry {i}: {:e} vs {:e}", x[i], y[i]))
    };
    for s in 0..a.num_steps() {
        if let Some(d) = differ("globals", s, &a.global_vars(s), &b.global_vars(s)) {
            return Some(d);
        }
        for (k, name) in a.nodal_var_names.iter().enumerate() {
            if let Some(d) = differ(name, s, &a.nodal_var(s, k), &b.nodal_var(s, k)) {
                return Some(d);
            }
        }
        for (k, name) in a.element_var_names.iter().enumerate() {
            if name.eq_ignore_ascii_case("Proc_Num") {
                continue;
            }
            let values = |f: &ExodusFile| -> Vec<f64> {
                f.element_var(s, k)
                    .into_iter()
                    .map(|v| v.unwrap_or(f64::NAN))
                    .collect()
            };
            if let Some(d) = differ(name, s, &values(a), &values(b)) {
                return Some(d);
            }
        }
    }
    None
}

/// Asserts that each of the `n` ranks owns points in `file` (its `Proc_Num`, the owning rank,
/// in the first frame).
pub fn assert_every_rank_owns_points(file: &ExodusFile, n: usize) {
    let k = file
        .element_var_names
        .iter()
        .position(|v| v == "Proc_Num")
        .expect("the deck writes Proc_Num");
    let mut ranks: Vec<i64> = file
        .element_var(0, k)
        .into_iter()
        .map(|v| v.expect("one block") as i64)
        .collect();
    ranks.sort_unstable();
    ranks.dedup();
    assert_eq!(
        ranks,
        (0..n as i64).collect::<Vec<_>>(),
        "{n} ranks own points"
    );
}

/// A copy of case folder `case` with the `np1/` subfolder of links Peridigm's test harness
/// runs in (some decks read `./../mesh.csv`); the decks run in the returned `np1/`.
pub fn workspace(case: &Path) -> (tempfile::TempDir, std::path::PathBuf) {
    let tmp = tempfile::tempdir().expect("temporary directory");
    let np1 = tmp.path().join("np1");
    std::fs::create_dir(&np1).expect("np1/");
    for entry in std::fs::read_dir(case).expect("the case folder reads") {
        let name = entry.expect("a folder entry").file_name();
        std::fs::copy(case.join(&name), tmp.path().join(&name)).expect("a case file copies");
        std::os::unix::fs::symlink(Path::new("..").join(&name), np1.join(&name))
            .expect("a link in np1/");
    }
    (tmp, np1)
}

/// Runs each case on 2 and 3 ranks (and, with `serial`, on one, demanding the serial bits)
/// and compares every distributed result with its gold under the case's `.comp` tolerances.
pub fn check_cases(cases: &[(&str, &str)], serial: bool) {
    let cases: Vec<(&str, &str, &[usize])> =
        cases.iter().map(|&(c, d)| (c, d, &[2, 3][..])).collect();
    check_cases_on(&cases, serial);
}

/// [`check_cases`] with each case's rank counts.
pub fn check_cases_on(cases: &[(&str, &str, &[usize])], serial: bool) {
    let mut failures = Vec::new();
    for &(case, deck, ranks) in cases {
        let Some(dir) = super::common::case(case) else {
            return;
        };
        let stem = deck.rsplit_once('.').map_or(deck, |(s, _)| s);
        let (tmp, np1) = workspace(&dir);
        let one = serial.then(|| {
            let out = tmp.path().join("serial");
            run_ok(1, deck, &np1, &out);
            read_exodus(&out.join(format!("{stem}.e"))).expect("serial output reads")
        });
        for &n in ranks {
            let out = tmp.path().join(format!("out{n}"));
            run_ok(n, deck, &np1, &out);
            let result = out.join(format!("{stem}.e"));
            let many = read_exodus(&result).expect("distributed output reads");
            if let Some(d) = one.as_ref().and_then(|one| first_difference(one, &many)) {
                failures.push(format!("{case}/{deck} on {n} ranks: {d}"));
            }
            // The gold comparison, under the case's tolerances, as the acceptance runner does.
            let gold = dir.join(format!("{stem}_gold.e"));
            let comps: Vec<_> = std::fs::read_dir(&dir)
                .expect("the case folder reads")
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "comp"))
                .collect();
            let comp = match comps.as_slice() {
                [only] => only.clone(),
                _ => dir.join(format!("{stem}.comp")),
            };
            assert!(
                gold.is_file() && comp.is_file(),
                "{case}/{deck}: gold and .comp"
            );
            let report = peridigm::compare::compare_files(
                &result,
                &gold,
                &comp,
                &peridigm::compare::CompareOptions::default(),
            )
            .expect("the comparison runs");
            if !report.passed {
                failures.push(format!("{case}/{deck} on {n} ranks against gold: {report}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
