//! Acceptance runner for the Peridigm regression cases.
//!
//! Runs every deck of every case folder in `$PERIDIGM_CASES` (default: `shared/peridigm-cases`
//! beside the workspace) with the `peridigm` binary, laid out the way upstream ran it, and
//! compares each Exodus output with the case's gold file through `peridigm compare`. It prints a
//! table (case | deck | status | seconds), writes it to `target/acceptance-report.md`, and fails
//! if a line listed in `tests/peridigm_cases.expected` did not pass.
//!
//! Environment:
//! - `PERIDIGM_CASES`: the cases folder. If it is missing the test is skipped with a note, except
//!   under `CI=true`, where it fails.
//! - `PERIDIGM_CASE_TIMEOUT`: seconds before one run is killed (default 300).
//!
//! The binary's contract: exit 0 = success, with `<Output Filename>.e` written to the current
//! directory; exit 3 = an unsupported keyword, with a stderr line
//! `error: unsupported: <keyword> (<file>:<line>:<col>): <reason>`; 101 = a panic (always a
//! failure); any other exit = an error. `peridigm compare RESULT… GOLD COMP [--steps last]` exits
//! 0 within tolerance, 1 outside it (its table marks the failing rows `FAIL`), 2 on error.
//!
//! Pairing outputs with golds: every `X.e` a deck writes is compared with `X_gold.e` from the
//! case folder when that exists, under the case's only `.comp` file, or under `X.comp` when the
//! case has several. When no output has its own gold but the case has `<deck>_gold.e`, the
//! deck's outputs `<deck>….e` are joined in the order of their first times and compared with
//! it (`peridigm compare A.e B.e GOLD COMP`), as Peridigm's scripts `conjoin` a deck's several
//! output files. A deck that writes no `.e` with a gold fails with `no output`. The restart
//! case (decks `*_Run1`, `*_Run2`, `*_FullSimulation`, no gold) runs Run1 then Run2 in one `np1/`
//! and compares the last step of Run2's output with FullSimulation's output (`--steps last`).

use std::collections::BTreeMap;
use std::fmt;
use std::fs;
use std::io::{self, Read, Seek};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::thread;
use std::time::{Duration, Instant, SystemTime};

/// The binary under test.
const BIN: &str = env!("CARGO_BIN_EXE_peridigm");

#[path = "common/user_material.rs"]
mod user_material;

/// The user routine of `User Correspondence` decks (UserMaterialFortranInterface): the fork
/// links it at build time, this build loads it from `PERIDIGM_USER_LIBRARY`, so the runner
/// builds `tests/user_material/fortran_interface_umat.c` once and names it there (the shared
/// deck stays unchanged). `None` (no C compiler) leaves such decks to fail with exit 2.
fn user_library() -> Option<&'static Path> {
    static LIBRARY: std::sync::OnceLock<Option<PathBuf>> = std::sync::OnceLock::new();
    LIBRARY
        .get_or_init(|| {
            user_material::build("fortran_interface_umat")
                .map_err(|e| eprintln!("note: {e}"))
                .ok()
        })
        .as_deref()
}
/// Where the cases are when `PERIDIGM_CASES` is not set.
const DEFAULT_CASES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/peridigm-cases");
/// The `Case/deck` lines that must pass.
const EXPECTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peridigm_cases.expected");
/// Seconds a deck may run before it is killed, unless `PERIDIGM_CASE_TIMEOUT` says otherwise.
const DEFAULT_TIMEOUT_S: u64 = 300;
/// How long one `peridigm compare` may take.
const COMPARE_TIMEOUT: Duration = Duration::from_secs(120);
/// How many jobs run at once.
const WORKERS: usize = 2;
/// Exit code for an unsupported keyword.
const EXIT_UNSUPPORTED: i32 = 3;
/// Exit code of a Rust panic.
const EXIT_PANIC: i32 = 101;
/// The stderr marker of an unsupported keyword.
const UNSUPPORTED_PREFIX: &str = "error: unsupported: ";
/// File extensions that make a file a deck.
const DECK_EXTENSIONS: [&str; 3] = ["xml", "yaml", "yml"];
/// Status texts longer than this are cut.
const MAX_STATUS_CHARS: usize = 160;

#[test]
fn peridigm_cases() {
    let Some(root) = cases_root() else {
        return;
    };
    let cases = discover_cases(&root)
        .unwrap_or_else(|e| panic!("cannot read the cases folder {}: {e}", root.display()));
    let jobs = plan_jobs(&cases);
    let lines = run_jobs(&jobs, WORKERS, case_timeout());

    let table = render_table(&lines);
    println!("{table}");
    write_report(&table);

    let unmet = unmet_expectations(&read_expected(), &lines);
    assert!(
        unmet.is_empty(),
        "expected cases that did not pass ({}):\n  {}",
        EXPECTED,
        unmet.join("\n  ")
    );
}

// ----------------------------------------------------------------------------------------------
// Cases and jobs

/// One case folder: its files, decks and exodiff command files.
struct Case {
    name: String,
    dir: PathBuf,
    /// Names of all plain files in the folder.
    files: Vec<String>,
    /// Names of the deck files, sorted.
    decks: Vec<String>,
    /// Names of the `.comp` files, sorted.
    comps: Vec<String>,
}

impl Case {
    /// The tolerance file for output `stem`: the case's only `.comp`, else `<stem>.comp`.
    fn comp_for(&self, stem: &str) -> Option<PathBuf> {
        match self.comps.as_slice() {
            [only] => Some(self.dir.join(only)),
            _ => {
                let named = format!("{stem}.comp");
                self.comps.contains(&named).then(|| self.dir.join(named))
            }
        }
    }

    /// The gold file for output `stem`, if the case has one.
    fn gold_for(&self, stem: &str) -> Option<PathBuf> {
        let gold = self.dir.join(format!("{stem}_gold.e"));
        gold.is_file().then_some(gold)
    }

    /// Whether the folder holds reference tables from material unit tests.
    fn has_unit_test_data(&self) -> bool {
        self.files.iter().any(|f| f.ends_with(".gold.dat"))
    }

    /// The deck whose file stem ends with `suffix`.
    fn deck_ending(&self, suffix: &str) -> Option<&str> {
        self.decks
            .iter()
            .map(String::as_str)
            .find(|deck| file_stem(deck).ends_with(suffix))
    }
}

/// One unit of work for a worker thread; it yields one or more table lines.
enum Job<'a> {
    /// A folder without decks.
    NoDeck(&'a Case),
    /// One deck, run in its own workspace and compared with its gold.
    Deck(&'a Case, &'a str),
    /// Run1 then Run2 in one `np1/`, and FullSimulation on its own as the reference.
    Restart {
        case: &'a Case,
        run1: &'a str,
        run2: &'a str,
        full: Option<&'a str>,
    },
}

impl Job<'_> {
    /// Runs the job; the lines come back in table order.
    fn run(&self, timeout: Duration) -> Vec<Line> {
        match *self {
            Job::NoDeck(case) => {
                let reason = if case.has_unit_test_data() {
                    "unit-test data"
                } else {
                    "no deck"
                };
                vec![Line::new(case, "–", Status::NotApplicable(reason), 0.0)]
            }
            Job::Deck(case, deck) => vec![run_plain_deck(case, deck, timeout)],
            Job::Restart {
                case,
                run1,
                run2,
                full,
            } => run_restart(case, run1, run2, full, timeout),
        }
    }
}

/// The cases folder, or `None` (after a note) when it is missing outside CI.
fn cases_root() -> Option<PathBuf> {
    let root = std::env::var_os("PERIDIGM_CASES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(DEFAULT_CASES));
    if root.is_dir() {
        return Some(root);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!(
            "acceptance: cases folder {} is missing (set PERIDIGM_CASES); CI=true, so this fails",
            root.display()
        );
    }
    println!(
        "acceptance: skipped, cases folder {} not found (set PERIDIGM_CASES)",
        root.display()
    );
    None
}

/// The per-run timeout, from `PERIDIGM_CASE_TIMEOUT` or the default.
fn case_timeout() -> Duration {
    let seconds = std::env::var("PERIDIGM_CASE_TIMEOUT")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(DEFAULT_TIMEOUT_S);
    Duration::from_secs(seconds)
}

/// Every case folder under `root`, sorted by name.
fn discover_cases(root: &Path) -> io::Result<Vec<Case>> {
    let mut cases = Vec::new();
    for dir in sorted_entries(root)? {
        let name = file_name(&dir);
        if !dir.is_dir() || name.starts_with('.') {
            continue;
        }
        let files: Vec<String> = sorted_entries(&dir)?
            .iter()
            .filter(|p| p.is_file())
            .map(|p| file_name(p))
            .collect();
        let with_extension = |exts: &[&str]| -> Vec<String> {
            files
                .iter()
                .filter(|f| exts.contains(&extension(f)))
                .cloned()
                .collect()
        };
        let decks = with_extension(&DECK_EXTENSIONS);
        let comps = with_extension(&["comp"]);
        cases.push(Case {
            name,
            dir,
            files,
            decks,
            comps,
        });
    }
    Ok(cases)
}

/// The jobs for all cases, in table order.
fn plan_jobs(cases: &[Case]) -> Vec<Job<'_>> {
    let mut jobs = Vec::new();
    for case in cases {
        if case.decks.is_empty() {
            jobs.push(Job::NoDeck(case));
            continue;
        }
        let mut restart_decks = Vec::new();
        if let (Some(run1), Some(run2)) = (case.deck_ending("_Run1"), case.deck_ending("_Run2")) {
            let full = case.deck_ending("_FullSimulation");
            restart_decks.extend([run1, run2]);
            restart_decks.extend(full);
            jobs.push(Job::Restart {
                case,
                run1,
                run2,
                full,
            });
        }
        for deck in &case.decks {
            if !restart_decks.contains(&deck.as_str()) {
                jobs.push(Job::Deck(case, deck));
            }
        }
    }
    jobs
}

/// Runs the jobs on `workers` threads and returns their lines in job order.
fn run_jobs(jobs: &[Job], workers: usize, timeout: Duration) -> Vec<Line> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Vec<Line>>>> = Mutex::new(jobs.iter().map(|_| None).collect());
    thread::scope(|scope| {
        for _ in 0..workers.clamp(1, jobs.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(index) else {
                        break;
                    };
                    let lines = job.run(timeout);
                    for line in &lines {
                        eprintln!(
                            "acceptance: {}/{}: {} ({:.1} s)",
                            line.case, line.deck, line.status, line.seconds
                        );
                    }
                    results.lock().unwrap()[index] = Some(lines);
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .flatten()
        .flatten()
        .collect()
}

// ----------------------------------------------------------------------------------------------
// Results

/// The verdict for one deck.
#[derive(Clone, Debug, PartialEq)]
enum Status {
    Pass,
    Fail(String),
    Unsupported(String),
    NotApplicable(&'static str),
}

impl Status {
    fn is_pass(&self) -> bool {
        *self == Status::Pass
    }

    /// A failure with `reason` squeezed onto one short line.
    fn fail(reason: impl AsRef<str>) -> Self {
        Status::Fail(one_line(reason.as_ref()))
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Pass => write!(f, "pass"),
            Status::Fail(reason) => write!(f, "fail ({reason})"),
            Status::Unsupported(keyword) => write!(f, "unsupported ({keyword})"),
            Status::NotApplicable(reason) => write!(f, "n/a ({reason})"),
        }
    }
}

/// One row of the table.
struct Line {
    case: String,
    deck: String,
    status: Status,
    seconds: f64,
}

impl Line {
    fn new(case: &Case, deck: &str, status: Status, seconds: f64) -> Self {
        Line {
            case: case.name.clone(),
            deck: deck.to_string(),
            status,
            seconds,
        }
    }

    /// The key used in `tests/peridigm_cases.expected`.
    fn key(&self) -> String {
        format!("{}/{}", self.case, self.deck)
    }
}

/// The markdown table of all lines, with a count per kind of status.
fn render_table(lines: &[Line]) -> String {
    let mut out = String::from("| case | deck | status | seconds |\n|---|---|---|---:|\n");
    for line in lines {
        out += &format!(
            "| {} | {} | {} | {:.1} |\n",
            cell(&line.case),
            cell(&line.deck),
            cell(&line.status.to_string()),
            line.seconds
        );
    }
    let count = |pred: fn(&Status) -> bool| lines.iter().filter(|l| pred(&l.status)).count();
    // Worded so that CI does not read it as a test runner's "N passed, N failed" line.
    out += &format!(
        "\nsummary: pass {}, fail {}, unsupported {}, n/a {}\n",
        count(|s| matches!(s, Status::Pass)),
        count(|s| matches!(s, Status::Fail(_))),
        count(|s| matches!(s, Status::Unsupported(_))),
        count(|s| matches!(s, Status::NotApplicable(_))),
    );
    out
}

/// Writes the table to `<target>/acceptance-report.md`; a failure to write only warns.
fn write_report(table: &str) {
    let bin = Path::new(BIN);
    // CARGO_BIN_EXE points at <target>/<profile>/peridigm.
    let target = bin
        .parent()
        .and_then(Path::parent)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/target")));
    let path = target.join("acceptance-report.md");
    let text = format!("# Peridigm acceptance cases\n\n{table}");
    match fs::create_dir_all(&target).and_then(|()| fs::write(&path, text)) {
        Ok(()) => println!("acceptance: report written to {}", path.display()),
        Err(e) => eprintln!("acceptance: cannot write {}: {e}", path.display()),
    }
}

/// The `Case/deck` lines of the expected file (comments after `#` and blank lines dropped).
fn read_expected() -> Vec<String> {
    let text = fs::read_to_string(EXPECTED)
        .unwrap_or_else(|e| panic!("cannot read the expected-cases file {EXPECTED}: {e}"));
    text.lines()
        .map(|line| line.split('#').next().unwrap_or("").trim())
        .filter(|line| !line.is_empty())
        .map(str::to_string)
        .collect()
}

/// `Case/deck: status` for every expected line that did not pass (or did not run at all).
fn unmet_expectations(expected: &[String], lines: &[Line]) -> Vec<String> {
    expected
        .iter()
        .filter_map(|key| match lines.iter().find(|l| l.key() == *key) {
            Some(line) if line.status.is_pass() => None,
            Some(line) => Some(format!("{key}: {}", line.status)),
            None => Some(format!("{key}: not run (no such case or deck)")),
        })
        .collect()
}

// ----------------------------------------------------------------------------------------------
// Running decks

/// A temporary copy of one case laid out as upstream ran it: every case file at the root and
/// `np1/`, the working directory, holding a relative symlink to each, so that both `Bar.g` and
/// `../mesh.csv` resolve. Copies (not links) at the root keep the case folder untouched.
struct Workspace {
    _dir: tempfile::TempDir,
    np1: PathBuf,
}

impl Workspace {
    fn new(case: &Case) -> io::Result<Self> {
        let dir = tempfile::Builder::new()
            .prefix(&format!("peridigm-{}-", case.name))
            .tempdir()?;
        let root = dir.path().to_path_buf();
        let np1 = root.join("np1");
        fs::create_dir(&np1)?;
        for name in &case.files {
            fs::copy(case.dir.join(name), root.join(name))?;
            link_up(&root, name, &np1.join(name))?;
        }
        Ok(Workspace { _dir: dir, np1 })
    }
}

/// Makes `link` point at `../name`.
#[cfg(unix)]
fn link_up(_root: &Path, name: &str, link: &Path) -> io::Result<()> {
    std::os::unix::fs::symlink(Path::new("..").join(name), link)
}

/// Without symlinks, a second copy does the job.
#[cfg(not(unix))]
fn link_up(root: &Path, name: &str, link: &Path) -> io::Result<()> {
    fs::copy(root.join(name), link).map(|_| ())
}

/// How a `peridigm <deck>` run ended.
enum Outcome {
    Success,
    Unsupported(String),
    Failed(String),
}

impl Outcome {
    /// The table status of a run that did not succeed (`Pass` for one that did).
    fn status(&self) -> Status {
        match self {
            Outcome::Success => Status::Pass,
            Outcome::Unsupported(keyword) => Status::Unsupported(one_line(keyword)),
            Outcome::Failed(reason) => Status::fail(reason),
        }
    }
}

/// One finished `peridigm <deck>` run.
struct DeckRun {
    outcome: Outcome,
    /// The `.e` files the run wrote (new or changed), sorted.
    written: Vec<PathBuf>,
    seconds: f64,
}

impl DeckRun {
    /// The status of a run whose outputs are not compared with anything: it must succeed and
    /// write an `.e` file.
    fn status_without_gold(&self) -> Status {
        match self.outcome {
            Outcome::Success if self.written.is_empty() => Status::fail("no output"),
            _ => self.outcome.status(),
        }
    }
}

/// Runs one deck in its own workspace and compares what it wrote.
fn run_plain_deck(case: &Case, deck: &str, timeout: Duration) -> Line {
    let ws = match Workspace::new(case) {
        Ok(ws) => ws,
        Err(e) => return Line::new(case, deck, Status::fail(format!("setup: {e}")), 0.0),
    };
    let run = run_deck(&ws, deck, timeout);
    let started = Instant::now();
    let status = match run.outcome {
        Outcome::Success => compare_with_golds(case, deck, &run.written),
        _ => run.outcome.status(),
    };
    Line::new(
        case,
        deck,
        status,
        run.seconds + started.elapsed().as_secs_f64(),
    )
}

/// The restart case: Run1 then Run2 in one `np1/`; Run2's last step against FullSimulation's.
fn run_restart(
    case: &Case,
    run1: &str,
    run2: &str,
    full: Option<&str>,
    timeout: Duration,
) -> Vec<Line> {
    let (ws, ws_full) = match (Workspace::new(case), Workspace::new(case)) {
        (Ok(ws), Ok(ws_full)) => (ws, ws_full),
        (Err(e), _) | (_, Err(e)) => {
            let failed =
                |deck: &str| Line::new(case, deck, Status::fail(format!("setup: {e}")), 0.0);
            return [run1, run2].into_iter().chain(full).map(failed).collect();
        }
    };
    let first = run_deck(&ws, run1, timeout);
    let second = run_deck(&ws, run2, timeout);
    let reference = full.map(|deck| run_deck(&ws_full, deck, timeout));

    let started = Instant::now();
    let second_status = match (&second.outcome, &reference) {
        (Outcome::Success, Some(reference)) => {
            match (second.written.first(), reference.written.first()) {
                (None, _) => Status::fail("no output"),
                (Some(_), None) => Status::fail(format!(
                    "no reference: FullSimulation {}",
                    reference.status_without_gold()
                )),
                (Some(result), Some(gold)) => match case.comp_for(&file_stem_of(result)) {
                    Some(comp) => compare(&[result.as_path()], gold, &comp, true),
                    None => Status::fail("no .comp file"),
                },
            }
        }
        (Outcome::Success, None) => Status::fail("no FullSimulation deck to compare with"),
        (outcome, _) => outcome.status(),
    };
    let compare_seconds = started.elapsed().as_secs_f64();

    let mut lines = vec![
        Line::new(case, run1, first.status_without_gold(), first.seconds),
        Line::new(case, run2, second_status, second.seconds + compare_seconds),
    ];
    if let (Some(deck), Some(reference)) = (full, &reference) {
        lines.push(Line::new(
            case,
            deck,
            reference.status_without_gold(),
            reference.seconds,
        ));
    }
    lines
}

/// Runs `peridigm <deck>` in the workspace's `np1/`.
fn run_deck(ws: &Workspace, deck: &str, timeout: Duration) -> DeckRun {
    let before = exodus_files(&ws.np1);
    let mut command = Command::new(BIN);
    command
        .arg(deck)
        .current_dir(&ws.np1)
        .env_remove("RAYON_NUM_THREADS");
    if let Some(library) = user_library() {
        command.env("PERIDIGM_USER_LIBRARY", library);
    }
    let (outcome, seconds) = match run_with_timeout(&mut command, timeout) {
        Ok(finished) => (classify_run(&finished), finished.seconds),
        Err(e) => (Outcome::Failed(format!("cannot start {BIN}: {e}")), 0.0),
    };
    let written = exodus_files(&ws.np1)
        .into_iter()
        .filter(|(path, modified)| before.get(path) != Some(modified))
        .map(|(path, _)| path)
        .collect();
    DeckRun {
        outcome,
        written,
        seconds,
    }
}

/// Compares every written `X.e` that has an `X_gold.e`. When none has one but the case has a
/// gold named after the deck, the outputs named `<deck>…` are joined (in the order of their
/// first times) and compared with it, as Peridigm's scripts `conjoin` the files of a deck's
/// several output lists (`Compression_QS_Explicit_MultiFreqOutput_3x2x2`). Fails if nothing
/// was compared.
fn compare_with_golds(case: &Case, deck: &str, written: &[PathBuf]) -> Status {
    let mut compared = 0;
    for output in written {
        let stem = file_stem_of(output);
        let Some(gold) = case.gold_for(&stem) else {
            continue;
        };
        let Some(comp) = case.comp_for(&stem) else {
            return Status::fail(format!("no .comp file for {stem}"));
        };
        compared += 1;
        let status = compare(&[output.as_path()], &gold, &comp, false);
        if !status.is_pass() {
            return status;
        }
    }
    let stem = file_stem(deck);
    if compared == 0
        && let Some(gold) = case.gold_for(stem)
    {
        let Some(comp) = case.comp_for(stem) else {
            return Status::fail(format!("no .comp file for {stem}"));
        };
        let mut parts: Vec<(f64, &Path)> = written
            .iter()
            .filter(|p| file_stem_of(p).starts_with(stem))
            .map(|p| {
                let first = peridigm::exodus::read_exodus(p)
                    .ok()
                    .and_then(|f| f.times.first().copied())
                    .unwrap_or(f64::INFINITY);
                (first, p.as_path())
            })
            .collect();
        parts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(b.1)));
        if !parts.is_empty() {
            let parts: Vec<&Path> = parts.into_iter().map(|(_, p)| p).collect();
            return compare(&parts, &gold, &comp, false);
        }
    }
    if compared == 0 {
        Status::fail("no output")
    } else {
        Status::Pass
    }
}

/// Runs `peridigm compare RESULT… GOLD COMP [--steps last]`.
fn compare(results: &[&Path], gold: &Path, comp: &Path, last_step_only: bool) -> Status {
    let mut command = Command::new(BIN);
    command.arg("compare").args(results).arg(gold).arg(comp);
    if last_step_only {
        command.args(["--steps", "last"]);
    }
    let finished = match run_with_timeout(&mut command, COMPARE_TIMEOUT) {
        Ok(finished) => finished,
        Err(e) => return Status::fail(format!("cannot start compare: {e}")),
    };
    match finished.status.map(|s| s.code()) {
        None => Status::fail("compare timeout"),
        Some(Some(0)) => Status::Pass,
        Some(Some(1)) => Status::fail(
            first_failing_row(&finished.stdout)
                .or_else(|| last_line(&finished.stdout))
                .unwrap_or("outside tolerance")
                .replace('|', " "),
        ),
        Some(Some(EXIT_PANIC)) => Status::fail(format!(
            "compare panic: {}",
            panic_message(&finished.stderr)
        )),
        Some(code) => Status::fail(format!(
            "compare error: {}",
            first_line(&finished.stderr).unwrap_or(&format!("exit {code:?}"))
        )),
    }
}

// ----------------------------------------------------------------------------------------------
// Processes and their output

/// What a finished or killed child process left.
struct Finished {
    /// `None` when it ran past the timeout and was killed.
    status: Option<ExitStatus>,
    stdout: String,
    stderr: String,
    seconds: f64,
}

/// Runs `command` with stdout and stderr captured in temporary files (no pipe to fill up),
/// killing it after `timeout`.
fn run_with_timeout(command: &mut Command, timeout: Duration) -> io::Result<Finished> {
    let mut stdout = tempfile::tempfile()?;
    let mut stderr = tempfile::tempfile()?;
    let started = Instant::now();
    let mut child = command
        .stdin(Stdio::null())
        .stdout(stdout.try_clone()?)
        .stderr(stderr.try_clone()?)
        .spawn()?;
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break Some(status);
        }
        if started.elapsed() >= timeout {
            // This kills only our own child, by its handle.
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        thread::sleep(Duration::from_millis(20));
    };
    let seconds = started.elapsed().as_secs_f64();
    Ok(Finished {
        status,
        stdout: read_all(&mut stdout)?,
        stderr: read_all(&mut stderr)?,
        seconds,
    })
}

/// The whole content of a capture file, lossily decoded.
fn read_all(file: &mut fs::File) -> io::Result<String> {
    let mut bytes = Vec::new();
    file.rewind()?;
    file.read_to_end(&mut bytes)?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// Maps a finished `peridigm <deck>` run to its outcome.
fn classify_run(finished: &Finished) -> Outcome {
    let Some(status) = finished.status else {
        return Outcome::Failed("timeout".into());
    };
    let stderr = &finished.stderr;
    match status.code() {
        Some(0) => Outcome::Success,
        Some(EXIT_UNSUPPORTED) => {
            Outcome::Unsupported(unsupported_keyword(stderr).unwrap_or_else(|| {
                format!(
                    "exit 3 without an `{}` line: {}",
                    UNSUPPORTED_PREFIX.trim_end(),
                    first_line(stderr).unwrap_or("no stderr")
                )
            }))
        }
        Some(EXIT_PANIC) => Outcome::Failed(format!("panic: {}", panic_message(stderr))),
        Some(code) => {
            let message = first_line(stderr).map(|line| {
                let line = line.trim_start();
                line.strip_prefix("error:")
                    .unwrap_or(line)
                    .trim()
                    .to_string()
            });
            Outcome::Failed(format!(
                "error: {}",
                message.unwrap_or_else(|| format!("exit {code}, no stderr"))
            ))
        }
        None => Outcome::Failed("killed by a signal".into()),
    }
}

/// The keyword of the first `error: unsupported: <keyword> (<file>:<line>:<col>): ...` line.
fn unsupported_keyword(stderr: &str) -> Option<String> {
    stderr.lines().find_map(|line| {
        let start = line.find(UNSUPPORTED_PREFIX)? + UNSUPPORTED_PREFIX.len();
        let rest = &line[start..];
        Some(
            keyword_before_location(rest)
                .unwrap_or(rest)
                .trim()
                .to_string(),
        )
    })
}

/// `Foo Bar (deck.xml:3:7): reason` → `Foo Bar`: the text before the first ` (<file>:<n>:<n>)`.
fn keyword_before_location(rest: &str) -> Option<&str> {
    rest.match_indices(" (")
        .map(|(at, _)| at)
        .find(|&at| {
            let after = &rest[at + 2..];
            after
                .find(')')
                .is_some_and(|end| is_location(&after[..end]))
        })
        .map(|at| &rest[..at])
}

/// Whether `s` reads `<file>:<line>:<col>`.
fn is_location(s: &str) -> bool {
    let is_number = |part: &str| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit());
    let mut parts = s.rsplitn(3, ':');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(col), Some(line), Some(file)) => {
            !file.is_empty() && is_number(line) && is_number(col)
        }
        _ => false,
    }
}

/// The message of a Rust panic (`thread 'main' panicked at <where>:` then the message).
fn panic_message(stderr: &str) -> String {
    let lines: Vec<&str> = stderr.lines().collect();
    let Some(at) = lines.iter().position(|l| l.contains("panicked at")) else {
        return first_line(stderr).unwrap_or("no message").to_string();
    };
    let location = lines[at]
        .split("panicked at")
        .nth(1)
        .unwrap_or("")
        .trim()
        .trim_end_matches(':');
    match lines.get(at + 1).map(|l| l.trim()) {
        Some(message) if !message.is_empty() && !message.starts_with("note:") => {
            format!("{message} at {location}")
        }
        _ => location.to_string(),
    }
}

/// The first row of a compare table that is marked failing (a word `FAIL`/`FAILED`, any case).
fn first_failing_row(stdout: &str) -> Option<&str> {
    stdout.lines().find(|line| {
        line.split(|c: char| !c.is_alphanumeric())
            .any(|word| word.eq_ignore_ascii_case("fail") || word.eq_ignore_ascii_case("failed"))
    })
}

/// The first non-blank line.
fn first_line(text: &str) -> Option<&str> {
    text.lines().map(str::trim).find(|l| !l.is_empty())
}

/// The last non-blank line.
fn last_line(text: &str) -> Option<&str> {
    text.lines().map(str::trim).rfind(|l| !l.is_empty())
}

/// `text` on one line, blanks collapsed, cut to `MAX_STATUS_CHARS`.
fn one_line(text: &str) -> String {
    let joined = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if joined.chars().count() <= MAX_STATUS_CHARS {
        joined
    } else {
        joined
            .chars()
            .take(MAX_STATUS_CHARS - 1)
            .collect::<String>()
            + "…"
    }
}

/// A markdown table cell (pipes escaped).
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

// ----------------------------------------------------------------------------------------------
// Files

/// The entries of `dir`, sorted by path.
fn sorted_entries(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut entries = fs::read_dir(dir)?
        .map(|entry| entry.map(|e| e.path()))
        .collect::<io::Result<Vec<_>>>()?;
    entries.sort();
    Ok(entries)
}

/// The plain (not symlinked) `.e` files in `dir` with their modification times.
fn exodus_files(dir: &Path) -> BTreeMap<PathBuf, Option<SystemTime>> {
    let Ok(entries) = fs::read_dir(dir) else {
        return BTreeMap::new();
    };
    entries
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter(|e| extension(&e.file_name().to_string_lossy()) == "e")
        .map(|e| (e.path(), e.metadata().and_then(|m| m.modified()).ok()))
        .collect()
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn file_stem_of(path: &Path) -> String {
    file_stem(&file_name(path)).to_string()
}

/// `name` without its last extension.
fn file_stem(name: &str) -> &str {
    name.rsplit_once('.').map_or(name, |(stem, _)| stem)
}

/// The text after the last `.` of `name` (empty if none).
fn extension(name: &str) -> &str {
    name.rsplit_once('.').map_or("", |(_, ext)| ext)
}

// ----------------------------------------------------------------------------------------------
// Tests of the harness's own parsing

#[test]
fn parses_unsupported_keyword() {
    let stderr = "note: reading deck\nerror: unsupported: Type: Exodus (Bar.xml:4:5): issue 4\n";
    assert_eq!(unsupported_keyword(stderr).as_deref(), Some("Type: Exodus"));
    let nested = "error: unsupported: Value (if) (d.yaml:12:3): needs (issue 3)";
    assert_eq!(unsupported_keyword(nested).as_deref(), Some("Value (if)"));
    assert_eq!(unsupported_keyword("error: other"), None);
}

#[test]
fn reads_panic_messages() {
    let stderr =
        "\nthread 'main' panicked at src/main.rs:2:5:\nboom\nnote: run with RUST_BACKTRACE=1\n";
    assert_eq!(panic_message(stderr), "boom at src/main.rs:2:5");
}

#[test]
fn finds_first_failing_compare_row() {
    let table = "variable  worst  tol  result\nDisplacementX 1e-12 1e-9 pass\nVelocityY 3e-7 1e-9 FAIL\nDamage 1 1e-3 FAIL\n";
    assert_eq!(first_failing_row(table), Some("VelocityY 3e-7 1e-9 FAIL"));
    assert_eq!(first_failing_row("all within tolerance\n"), None);
}

#[test]
fn names_and_cells() {
    assert_eq!(file_stem("Bar.xml"), "Bar");
    assert_eq!(extension("mesh.g.4.0"), "0");
    assert_eq!(cell("a | b"), "a \\| b");
    assert_eq!(one_line("a\n  b\tc"), "a b c");
}
