//! Contact and bad input under `mpirun` (issue 24, docs/MPI.md "Contact" and "Bad input").
//!
//! Every shared contact case on 2 and 3 ranks writes the serial run's files byte for byte
//! (Exodus, CSV), Contact_Ring included: its disks touch the ring at t = 0, so the Verlet
//! initialisation's evaluation already has contact forces, which the ranks once missed (up to
//! 114 m/s off in the velocities). A deck error is reported once with exit 2 on every rank; a
//! mesh that one rank cannot read stops every rank with exit 2 and that rank's message, never
//! a hang (each run has a time limit, so a hang fails the test).
//!
//! Needs the `mpi` feature and OpenMPI's `mpirun` on the PATH:
//! `cargo test --release --features mpi --test mpi_contact`.
#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

/// Seconds after which a run counts as hung (the longest run here takes a few seconds alone;
/// the CI machine is shared).
const LIMIT_S: &str = "300";

/// `program` under `timeout`, so that a hang ends as exit 124; the Exodus QA record's date
/// fixed, so equal runs write equal bytes.
fn limited(program: &str) -> Command {
    let mut c = Command::new("timeout");
    c.args(["--kill-after=10", LIMIT_S, program])
        .env("SOURCE_DATE_EPOCH", "0")
        .env_remove("RAYON_NUM_THREADS");
    c
}

/// `mpirun` with OpenMPI's permissions for CI (root, more ranks than cores), limited.
fn mpirun() -> Command {
    let mut c = limited("mpirun");
    c.arg("--oversubscribe")
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    c
}

/// The binary's arguments: `deck` into `out`, one thread per rank (the CI machine has 2 cores).
fn args<'a>(deck: &'a str, out: &'a Path) -> [&'a std::ffi::OsStr; 5] {
    [
        deck.as_ref(),
        "-o".as_ref(),
        out.as_os_str(),
        "--threads".as_ref(),
        "1".as_ref(),
    ]
}

/// `deck` in `dir` into `out` on `n` ranks (n = 1: the binary alone, under the same limit).
fn run(n: usize, deck: &str, dir: &Path, out: &Path) -> Output {
    let mut c = if n == 1 {
        limited(BIN)
    } else {
        let mut c = mpirun();
        c.args(["-np", &n.to_string(), BIN]);
        c
    };
    c.args(args(deck, out))
        .current_dir(dir)
        .output()
        .expect("timeout and mpirun start")
}

fn text(o: &Output) -> String {
    format!(
        "{}\n{}{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// The case's files in a temporary folder, the deck edited by `edit` (its name kept).
fn copy_case(case: &Path, deck: &str, edit: impl Fn(String) -> String) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("temporary directory");
    for entry in std::fs::read_dir(case).expect("the case folder reads") {
        let name = entry.expect("a folder entry").file_name();
        if !name.to_string_lossy().ends_with("_gold.e") {
            std::fs::copy(case.join(&name), tmp.path().join(&name)).expect("a case file copies");
        }
    }
    let path = tmp.path().join(deck);
    let text = std::fs::read_to_string(&path).expect("the deck reads");
    std::fs::write(&path, edit(text)).expect("the deck writes");
    tmp
}

/// Every file the serial run wrote, with the same bytes on 2 and 3 ranks.
fn same_files_on_two_and_three_ranks(dir: &Path, deck: &str) -> Vec<String> {
    let serial = dir.join("serial");
    let o = run(1, deck, dir, &serial);
    assert!(o.status.success(), "{deck} serially: {}", text(&o));
    let mut names: Vec<_> = std::fs::read_dir(&serial)
        .expect("the serial outputs")
        .map(|e| e.expect("an entry").file_name())
        .collect();
    names.sort();
    assert!(!names.is_empty(), "{deck} wrote files");
    let mut failures = Vec::new();
    for n in [2, 3] {
        let out = dir.join(format!("np{n}"));
        let o = run(n, deck, dir, &out);
        assert!(o.status.success(), "{deck} on {n} ranks: {}", text(&o));
        for name in &names {
            let read = |d: &Path| std::fs::read(d.join(name)).unwrap_or_default();
            if read(&serial) != read(&out) {
                failures.push(format!("{deck} on {n} ranks: {}", name.to_string_lossy()));
            }
        }
    }
    failures
}

/// A shared case folder, its deck, and the `Final Time` value replaced (from, to), if any.
type Case = (
    &'static str,
    &'static str,
    Option<(&'static str, &'static str)>,
);

/// The shared contact cases (`Proc_Num`, the owning rank, taken out of their outputs so the
/// files can be compared whole; Contact_Ring cut to 50 of its 250 steps, which keeps its
/// contact from t = 0 on, and Contact_Perforation to 581 of its 2,034, past the impact: its
/// kinetic energy falls from 1.708 to 1.553 by the frame of step 400) on 2 and 3 ranks give
/// the serial bytes. Their serial runs pass their gold (`tests/acceptance.rs`).
#[test]
fn shared_contact_cases_on_two_and_three_ranks_write_the_serial_files() {
    let cases: [Case; 5] = [
        (
            "Contact_Ring",
            "Contact_Ring.xml",
            Some(("value=\"5.0e-4\"", "value=\"1.0e-4\"")),
        ),
        ("Contact_Friction", "Contact_Friction.xml", None),
        ("Contact_2x1x1", "Contact_2x1x1.xml", None),
        ("Contact_Cubes", "Contact_Cubes.xml", None),
        (
            "Contact_Perforation",
            "Contact_Perforation.xml",
            Some(("value=\"7.0e-2\"", "value=\"2.0e-2\"")),
        ),
    ];
    let mut failures = Vec::new();
    for (case, deck, shorten) in cases {
        let Some(dir) = common::case(case) else {
            return;
        };
        let tmp = copy_case(&dir, deck, |d| {
            let d = d.replace(
                "<Parameter name=\"Proc_Num\" type=\"bool\" value=\"true\"/>",
                "",
            );
            match shorten {
                Some((from, to)) => {
                    assert!(d.contains(from), "{deck}: Final Time {from}");
                    d.replacen(from, to, 1)
                }
                None => d,
            }
        });
        failures.extend(same_files_on_two_and_three_ranks(tmp.path(), deck));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Runs one `mpirun` application per working folder (`dirs[r]` is rank r's: OpenMPI's
/// `--wdir`, as ranks on nodes that see different files), each rank under a shell that
/// writes its own exit code to `codes/rc-RANK`. mpirun is told to wait for every rank
/// instead of killing the others when one exits non-zero, so each rank must end by itself:
/// a rank left waiting in a collective hangs, and the time limit turns that into exit 124.
/// Returns the output and every rank's exit code.
fn ranks_in(dirs: &[&Path], deck: &str, codes: &Path) -> (Output, Vec<Option<i32>>) {
    std::fs::create_dir_all(codes).expect("the codes folder");
    let out = codes.join("out");
    let mut c = mpirun();
    c.env("OMPI_MCA_orte_abort_on_non_zero_status", "0");
    let script = "\"$0\" \"$@\"; code=$?; echo $code > \"$CODES/rc-$OMPI_COMM_WORLD_RANK\"; \
                  exit $code";
    for (r, dir) in dirs.iter().enumerate() {
        if r > 0 {
            c.arg(":");
        }
        c.args(["-np", "1", "--wdir"])
            .arg(dir)
            .args(["sh", "-c", script, BIN])
            .args(args(deck, &out));
    }
    let o = c
        .env("CODES", codes)
        .output()
        .expect("timeout and mpirun start");
    let rc = (0..dirs.len())
        .map(|r| {
            std::fs::read_to_string(codes.join(format!("rc-{r}")))
                .ok()
                .and_then(|s| s.trim().parse().ok())
        })
        .collect();
    (o, rc)
}

/// The one `error:` line of a run on two ranks that both ended with exit 2 (`what` names the
/// case in the failure message).
fn the_one_error(o: &Output, rc: &[Option<i32>], what: &str) -> String {
    assert_eq!(
        rc,
        [Some(2), Some(2)],
        "{what}: every rank's code: {}",
        text(o)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{what}: one message: {}", text(o));
    errors[0].to_owned()
}

/// A deck error (a misspelt key), a missing mesh and a damaged mesh, the same on both ranks:
/// one message (rank 0's), exit 2 on every rank.
#[test]
fn a_deck_or_mesh_error_on_two_ranks_is_reported_once_with_exit_2_on_every_rank() {
    let Some(case) = common::case("Contact_Friction") else {
        return;
    };
    let mesh = std::fs::read(case.join("Contact_Friction.g")).expect("the mesh reads");
    for (what, edit, expected) in [
        (
            "a misspelt key",
            ("Search Radius", "Serch Radius"),
            "Serch Radius",
        ),
        (
            "a missing mesh",
            ("\"Contact_Friction.g\"", "\"missing.g\""),
            "missing.g",
        ),
        (
            "a damaged mesh",
            ("\"Contact_Friction.g\"", "\"damaged.g\""),
            "damaged.g",
        ),
    ] {
        let tmp = copy_case(&case, "Contact_Friction.xml", |d| {
            assert!(d.contains(edit.0), "{what}: {}", edit.0);
            d.replacen(edit.0, edit.1, 1)
        });
        // Cut inside the header's variable definitions: the file fails mid-read.
        std::fs::write(tmp.path().join("damaged.g"), &mesh[..1000]).expect("damaged mesh");
        let dir = tmp.path();
        let (o, rc) = ranks_in(&[dir, dir], "Contact_Friction.xml", &dir.join("codes"));
        let error = the_one_error(&o, &rc, what);
        assert!(error.contains(expected), "{what}: {error}");
    }
}

/// A mesh that only one rank cannot read (rank 1's copy of Contact_Friction.g is damaged; then
/// rank 0's), and a text mesh that one rank reads with another point position: every rank
/// stops by itself with exit 2 and one message: the failing rank's, or rank 0's saying that
/// the ranks built different models (which would otherwise pair wrong points silently).
/// Without the agreement ahead of the setup's contact search, the first of these ended with
/// exit 15 and no message at all (MPI aborted on collectives of different sizes).
#[test]
fn a_mesh_that_one_rank_cannot_read_stops_every_rank_with_exit_2_and_its_message() {
    let (Some(contact), Some(text_mesh)) = (
        common::case("Contact_Friction"),
        common::case("Compression_QS_3x2x2_TextFile"),
    ) else {
        return;
    };
    let mesh = std::fs::read(contact.join("Contact_Friction.g")).expect("the mesh reads");
    for bad in [1, 0] {
        let (good, damaged) = (
            copy_case(&contact, "Contact_Friction.xml", |d| d),
            copy_case(&contact, "Contact_Friction.xml", |d| d),
        );
        std::fs::write(damaged.path().join("Contact_Friction.g"), &mesh[..1000])
            .expect("damaged mesh");
        let mut dirs = [good.path(), good.path()];
        dirs[bad] = damaged.path();
        let (o, rc) = ranks_in(&dirs, "Contact_Friction.xml", &good.path().join("codes"));
        let error = the_one_error(&o, &rc, &format!("rank {bad} damaged"));
        assert!(
            error.contains("Contact_Friction.g") && error.contains("damaged"),
            "rank {bad} damaged: {error}"
        );
    }
    let deck = "Compression_QS_3x2x2_TextFile.xml";
    let (same, moved) = (
        copy_case(&text_mesh, deck, |d| d),
        copy_case(&text_mesh, deck, |d| d),
    );
    let points = moved.path().join("Compression_QS_3x2x2_TextFile.txt");
    let lines = std::fs::read_to_string(&points).expect("the text mesh reads");
    assert!(lines.contains("\n-1.0  -0.5   0.5"), "the first point");
    std::fs::write(
        &points,
        lines.replacen("\n-1.0  -0.5   0.5", "\n-1.001 -0.5   0.5", 1),
    )
    .expect("moved point");
    let (o, rc) = ranks_in(
        &[same.path(), moved.path()],
        deck,
        &same.path().join("codes"),
    );
    let error = the_one_error(&o, &rc, "a moved point");
    assert!(
        error.contains("different models") && error.contains("other positions"),
        "{error}"
    );
}
